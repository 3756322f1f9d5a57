//! Glare metrics of a progressive render, every frame, with standard errors — and the remedy for
//! early frames.
//!
//! The trouble (Accelerad thesis, ch. 7): after one or two frames a pixel of a diffuse wall
//! occasionally holds one very bright path sample, and evalglare's detection counts such noise
//! pixels above the 2000 cd/m² threshold as glare sources, so DGP is over-predicted.
//!
//! The remedy: *which* pixels are sources is decided on a denoised luminance, while every
//! number is computed from the unbiased mean image.
//! 1. Detection image: the mean luminance box-filtered over (2r+1)² pixels, with r = 2 for
//!    frames 1–2, 1 for frames 3–15 and 0 (no filter, evalglare's own detection) from frame 16
//!    on. A real source (a window, the sun, a specular highlight of a few pixels) stays above the
//!    threshold when it is averaged with its neighbours; a lone noise pixel falls below it.
//! 2. Evaluation image: the mean luminance where the detection found a source, and elsewhere the
//!    mean luminance capped just below the source threshold, so that nothing else becomes a
//!    source. evalglare's metrics run on it, with Ev taken from the mean image itself (evalglare's
//!    `-i`), so Ev, DGPs and each source's luminance stay unbiased.
//!
//! From frame 16 on both images equal the mean image wherever evalglare would find no source,
//! so the converged numbers are evalglare's.
//!
//! Standard errors come from the per-pixel frame-to-frame variance (`metrics::uncertainty`),
//! propagated to DGP and UGR to first order through Ev and each source's luminance (treated as
//! independent; the noise in which pixels are sources is not in them).

use crate::error::Result;
use crate::metrics::uncertainty::{ev_std_error, region_std_error, source_std_errors};
use crate::metrics::{GlareOptions, GlareResult, LuminanceImage, PixelGeometry, Region, evaluate};
use std::f64::consts::LN_10;

/// A region whose task-area luminance (TAL, the ω-weighted mean luminance) and contrast are
/// reported every frame.
#[derive(Clone, Debug)]
pub struct SessionRegion {
    pub name: String,
    pub region: Region,
    /// What the contrast divides by; None: the rest of the view.
    pub surround: Option<Region>,
}

/// A region's figures with their standard errors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RegionEstimate {
    pub name: String,
    /// Task-area luminance: the region's ω-weighted mean luminance (cd/m²).
    pub tal: f64,
    pub tal_se: f64,
    /// L_region / L_surround (the first name of this figure, kept for compatibility; it is 1/CRd).
    pub contrast: f64,
    pub contrast_se: f64,
    /// Visual contrast CRv = L_high / L_low of the region and its surround (thesis eq. 2.1), ≥ 1.
    pub crv: f64,
    pub crv_se: f64,
    /// Luminance ratio CRd = L_surround / L_task, the region being the task (thesis eq. 5.6).
    pub crd: f64,
    pub crd_se: f64,
}

/// The glare figures of one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GlareEstimate {
    /// Frames accumulated in the image these figures describe (frame 0 included).
    pub frames: u32,
    /// Frames in the accumulation measured (frame 0 and, in cache mode, the frames of the
    /// other estimate excluded).
    pub passes: u32,
    pub ev: f64,
    pub ev_se: f64,
    pub dgp: f64,
    pub dgp_se: f64,
    pub dgps: f64,
    pub dgps_se: f64,
    pub ugr: f64,
    pub ugr_se: f64,
    /// Glare sources found.
    pub sources: usize,
    pub regions: Vec<RegionEstimate>,
    /// ∂DGP/∂Ev with the glare sources held fixed (1/lux; 0 where DGP is capped at 1).
    pub dgp_d_ev: f64,
    /// The figures are of cached frames: the cache's error in Ev and DGP (measured on the view,
    /// see `session::cached`), which the standard errors do not include.
    pub cached: bool,
    pub ev_cache_bias: f64,
    pub ev_cache_bias_std_error: f64,
    pub dgp_cache_bias: f64,
    pub dgp_cache_bias_std_error: f64,
}

/// Box-filter radius of the detection image after `frames` frames.
pub fn detection_radius(frames: u32) -> usize {
    match frames {
        0..=2 => 2,
        3..=15 => 1,
        _ => 0,
    }
}

/// Mean of `lum` over a (2r+1)² window (rows from the top), counting only pixels in the view.
fn box_filter(lum: &[f32], valid: &[bool], w: usize, h: usize, r: usize) -> Vec<f32> {
    if r == 0 {
        return lum.to_vec();
    }
    // Separable: rows then columns, each over valid pixels only.
    let pass = |src: &[f32], cnt: &[f32], horizontal: bool| -> (Vec<f32>, Vec<f32>) {
        let mut out = vec![0.0f32; w * h];
        let mut out_cnt = vec![0.0f32; w * h];
        for row in 0..h {
            for x in 0..w {
                let (mut s, mut c) = (0.0f32, 0.0f32);
                for d in -(r as isize)..=(r as isize) {
                    let (xx, yy) =
                        if horizontal { (x as isize + d, row as isize) } else { (x as isize, row as isize + d) };
                    if xx < 0 || yy < 0 || xx >= w as isize || yy >= h as isize {
                        continue;
                    }
                    let k = yy as usize * w + xx as usize;
                    s += src[k];
                    c += cnt[k];
                }
                out[row * w + x] = s;
                out_cnt[row * w + x] = c;
            }
        }
        (out, out_cnt)
    };
    let masked: Vec<f32> = lum.iter().zip(valid).map(|(&l, &v)| if v { l } else { 0.0 }).collect();
    let ones: Vec<f32> = valid.iter().map(|&v| if v { 1.0 } else { 0.0 }).collect();
    let (s1, c1) = pass(&masked, &ones, true);
    let (s2, c2) = pass(&s1, &c1, false);
    s2.iter().zip(&c2).zip(lum).zip(valid).map(|(((&s, &c), &l), &v)| if v && c > 0.0 { s / c } else { l }).collect()
}

/// The glare figures of a mean luminance image (`lum`, cd/m², rows from the top) whose per-pixel
/// variance of the mean is `variance`, after `frames` frames.
pub fn estimate(
    lum: &[f32],
    variance: &[f32],
    frames: u32,
    geom: &PixelGeometry,
    opts: &GlareOptions,
    regions: &[SessionRegion],
) -> Result<GlareEstimate> {
    let (w, h) = (geom.width(), geom.height());
    let view = *geom.view();
    // The session knows its view: evalglare's guard against fisheyes mislabelled as perspective
    // (black corners) would only refuse dark early frames of real perspective views.
    let forced;
    let opts = if opts.force {
        opts
    } else {
        forced = GlareOptions { force: true, ..opts.clone() };
        &forced
    };
    let valid: Vec<bool> = (0..w * h).map(|k| geom.is_valid(k % w, k / w)).collect();
    let mean_img = LuminanceImage::new(w, h, lum.to_vec(), view)?;
    let plain = evaluate(&mean_img, geom, opts)?;
    let r = detection_radius(frames);
    let result = if r == 0 {
        plain.clone()
    } else {
        let det_img = LuminanceImage::new(w, h, box_filter(lum, &valid, w, h, r), view)?;
        let detected = evaluate(&det_img, geom, opts)?;
        let cap = (detected.threshold * 0.999) as f32;
        let hybrid: Vec<f32> =
            lum.iter().zip(&detected.pixel_source).map(|(&l, &s)| if s >= 0 { l } else { l.min(cap) }).collect();
        let hybrid_img = LuminanceImage::new(w, h, hybrid, view)?;
        let o = GlareOptions { external_ev: Some(plain.ev), ..opts.clone() };
        let mut res = evaluate(&hybrid_img, geom, &o)?;
        res.ev = plain.ev;
        res.dgps = plain.dgps;
        res
    };
    let ev_se = ev_std_error(geom, variance);
    let src_se = source_std_errors(geom, variance, &result);
    let (dgp_se, ugr_se, dgp_d_ev) = propagate(&result, ev_se, &src_se, opts);
    let mut out = GlareEstimate {
        frames,
        ev: result.ev,
        ev_se,
        dgp: result.dgp,
        dgp_se,
        dgps: result.dgps,
        dgps_se: 6.22e-5 * ev_se,
        ugr: result.ugr,
        ugr_se,
        sources: result.sources.len(),
        regions: Vec::new(),
        dgp_d_ev,
        ..Default::default()
    };
    for reg in regions {
        out.regions.push(region_estimate(&mean_img, geom, variance, reg)?);
    }
    Ok(out)
}

/// First-order standard errors of DGP and UGR from those of Ev and of each source's luminance,
/// and ∂DGP/∂Ev.
fn propagate(r: &GlareResult, ev_se: f64, src_se: &[f64], opts: &GlareOptions) -> (f64, f64, f64) {
    let c = &opts.dgp_coefficients;
    let e = r.ev.max(1e-9);
    let terms: Vec<f64> =
        r.sources.iter().map(|s| s.luminance.powf(c.a1) * s.omega.powf(c.a2) / s.position_index.powf(c.a4)).collect();
    let sum: f64 = terms.iter().sum();
    let q = 1.0 + sum * e.powf(-c.a3);
    // DGP = c1·E^a5 + c2·log10(q) + c3 (capped at 1, where its error is 0).
    let (dgp_se, d_e) = if r.dgp >= 1.0 {
        (0.0, 0.0)
    } else {
        let d_e = c.c1 * c.a5 * e.powf(c.a5 - 1.0) - c.c2 / LN_10 * c.a3 * sum * e.powf(-c.a3 - 1.0) / q;
        let mut var = (d_e * ev_se).powi(2);
        for ((s, t), se) in r.sources.iter().zip(&terms).zip(src_se) {
            let d_l = c.c2 / LN_10 * c.a1 * t / s.luminance.max(1e-30) * e.powf(-c.a3) / q;
            var += (d_l * se).powi(2);
        }
        (var.sqrt(), d_e)
    };
    // UGR = 8·log10(0.25·Σ L²ω/P² / L_b).
    let ugr_sum: f64 = r.sources.iter().map(|s| (s.luminance / s.position_index).powi(2) * s.omega).sum();
    let ugr_se = if ugr_sum > 0.0 {
        let var: f64 = r
            .sources
            .iter()
            .zip(src_se)
            .map(|(s, se)| {
                (8.0 / LN_10 * 2.0 * s.luminance * s.omega / s.position_index.powi(2) / ugr_sum * se).powi(2)
            })
            .sum();
        var.sqrt()
    } else {
        0.0
    };
    (dgp_se, ugr_se, d_e)
}

fn region_estimate(
    img: &LuminanceImage,
    geom: &PixelGeometry,
    variance: &[f32],
    reg: &SessionRegion,
) -> Result<RegionEstimate> {
    let (w, h) = (geom.width(), geom.height());
    let tal = crate::metrics::region_luminance(img, geom, &reg.region)?.mean;
    let tal_se = region_std_error(geom, variance, &reg.region);
    // The surround: a given region, or every valid pixel outside the region.
    let (mut om, mut sum, mut var) = (0.0, 0.0, 0.0);
    for row in 0..h {
        for x in 0..w {
            if !geom.is_valid(x, row) {
                continue;
            }
            let inside = match &reg.surround {
                Some(s) => s.contains(geom, x, row) && !reg.region.contains(geom, x, row),
                None => !reg.region.contains(geom, x, row),
            };
            if inside {
                let o = geom.omega(x, row);
                om += o;
                sum += o * img.get(x, row) as f64;
                var += o * o * variance[row * w + x] as f64;
            }
        }
    }
    let (surround, surround_se) = if om > 0.0 { (sum / om, var.sqrt() / om) } else { (0.0, 0.0) };
    if !(surround > 0.0 && tal > 0.0) {
        return Ok(RegionEstimate { name: reg.name.clone(), tal, tal_se, ..RegionEstimate::default() });
    }
    // Every ratio of the two means has the same relative standard error (first order).
    let rel_se = ((tal_se / tal).powi(2) + (surround_se / surround).powi(2)).sqrt();
    let (contrast, crd) = (tal / surround, surround / tal);
    let crv = contrast.max(crd);
    Ok(RegionEstimate {
        name: reg.name.clone(),
        tal,
        tal_se,
        contrast,
        contrast_se: contrast * rel_se,
        crv,
        crv_se: crv * rel_se,
        crd,
        crd_se: crd * rel_se,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_filter_keeps_flat_images_and_spreads_spikes() {
        let (w, h) = (7, 5);
        let valid = vec![true; w * h];
        let flat = vec![3.0f32; w * h];
        assert!(box_filter(&flat, &valid, w, h, 2).iter().all(|&v| (v - 3.0).abs() < 1e-6));
        let mut spike = vec![0.0f32; w * h];
        spike[2 * w + 3] = 25.0;
        let f = box_filter(&spike, &valid, w, h, 2);
        assert!((f[2 * w + 3] - 1.0).abs() < 1e-6);
        assert!((f.iter().sum::<f32>() - 25.0).abs() > 0.0); // edges renormalise
    }

    #[test]
    fn radius_shrinks_to_evalglare() {
        assert_eq!(detection_radius(1), 2);
        assert_eq!(detection_radius(5), 1);
        assert_eq!(detection_radius(16), 0);
    }
}
