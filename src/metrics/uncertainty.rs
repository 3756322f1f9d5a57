//! Standard errors of image metrics from per-pixel noise: a progressive render knows each
//! pixel's variance of its mean (from the spread of its passes), and the metrics that are
//! weighted sums of pixels (Ev, a region's or a source's mean luminance) inherit
//! Var(Σ wᵢLᵢ) = Σ wᵢ² Var(Lᵢ), pixels being independent.

use super::geometry::PixelGeometry;
use super::glare::GlareResult;
use super::regions::Region;

/// Standard error of Σ w(x, row)·L over the valid pixels, given each pixel's variance
/// (row-major from the top, (cd/m²)²).
fn weighted_sum_se(geom: &PixelGeometry, variance: &[f32], weight: impl Fn(usize, usize) -> f64) -> f64 {
    let (w, h) = (geom.width(), geom.height());
    let mut s = 0.0;
    for row in 0..h {
        for x in 0..w {
            if !geom.is_valid(x, row) {
                continue;
            }
            let k = weight(x, row);
            if k != 0.0 {
                s += k * k * variance[row * w + x] as f64;
            }
        }
    }
    s.sqrt()
}

/// A pixel's weight in Ev = Σ L·cosθ·ω: cosθ·ω in front of the eye, 0 behind it (callers
/// skip pixels outside the view).
pub fn ev_weight(geom: &PixelGeometry, x: usize, row: usize) -> f64 {
    let vd = geom.view().vdir;
    let d = geom.direction(x, row).unwrap_or([0.0; 3]);
    let cos = d[0] * vd.x + d[1] * vd.y + d[2] * vd.z;
    if cos > 0.0 { cos * geom.omega(x, row) } else { 0.0 }
}

/// Standard error of Ev = Σ L·cosθ·ω (lux).
pub fn ev_std_error(geom: &PixelGeometry, variance: &[f32]) -> f64 {
    weighted_sum_se(geom, variance, |x, row| ev_weight(geom, x, row))
}

/// Standard error of a region's ω-weighted mean luminance (cd/m²):
/// √(Σ ω²·Var L) / Σ ω over the region's valid pixels.
pub fn region_std_error(geom: &PixelGeometry, variance: &[f32], region: &Region) -> f64 {
    let (w, h) = (geom.width(), geom.height());
    let (mut omega, mut var) = (0.0, 0.0);
    for row in 0..h {
        for x in 0..w {
            if geom.is_valid(x, row) && region.contains(geom, x, row) {
                let om = geom.omega(x, row);
                omega += om;
                var += om * om * variance[row * w + x] as f64;
            }
        }
    }
    if omega > 0.0 { var.sqrt() / omega } else { 0.0 }
}

/// Standard error of each glare source's luminance Σω·L/Σω over its pixels (cd/m²), in the
/// order of `result.sources`. (The noise that decides *which* pixels are sources is not in
/// it.)
pub fn source_std_errors(geom: &PixelGeometry, variance: &[f32], result: &GlareResult) -> Vec<f64> {
    let w = geom.width();
    let mut acc = vec![(0.0f64, 0.0f64); result.sources.len()];
    for (k, &src) in result.pixel_source.iter().enumerate() {
        if src >= 0 {
            let om = geom.omega(k % w, k / w);
            let a = &mut acc[src as usize];
            a.0 += om * om * variance[k] as f64;
            a.1 += om;
        }
    }
    acc.iter().map(|&(v, om)| if om > 0.0 { v.sqrt() / om } else { 0.0 }).collect()
}
