//! RAMMG (Rushmeier et al. 1995): the mean over mip-map levels of the RMS difference
//! between two images, a noise/convergence measure for progressive renders.
//!
//! Both images are reduced level by level (each level averages 2×2 blocks of the
//! previous one; at odd sizes the last row or column averages the pixels it has) down
//! to 1×1. At each level the RMS of the pixel differences is taken; RAMMG is their
//! mean over all levels, the full-resolution level included. The values are used as
//! given (pass luminance, log luminance or display values as the application needs).

use crate::error::{Error, Result};

/// One mip-map reduction step.
fn reduce(v: &[f64], w: usize, h: usize) -> (Vec<f64>, usize, usize) {
    let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
    let mut out = vec![0.0; nw * nh];
    for y in 0..nh {
        for x in 0..nw {
            let (mut s, mut n) = (0.0, 0.0);
            for yy in 2 * y..(2 * y + 2).min(h) {
                for xx in 2 * x..(2 * x + 2).min(w) {
                    s += v[yy * w + xx];
                    n += 1.0;
                }
            }
            out[y * nw + x] = s / n;
        }
    }
    (out, nw, nh)
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    let s: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    (s / a.len() as f64).sqrt()
}

/// RAMMG of two `w`×`h` images (row-major). Errors for mismatched lengths, an empty
/// image or non-finite values.
pub fn rammg(a: &[f32], b: &[f32], w: usize, h: usize) -> Result<f64> {
    if w == 0 || h == 0 {
        return Err(Error::invalid("rammg: empty image"));
    }
    if a.len() != w * h || b.len() != w * h {
        return Err(Error::invalid(format!(
            "rammg: images must have {w}x{h} = {} values, got {} and {}",
            w * h,
            a.len(),
            b.len()
        )));
    }
    if let Some(i) = a.iter().chain(b).position(|v| !v.is_finite()) {
        return Err(Error::invalid(format!("rammg: non-finite value at index {}", i % (w * h))));
    }
    let mut la: Vec<f64> = a.iter().map(|&v| v as f64).collect();
    let mut lb: Vec<f64> = b.iter().map(|&v| v as f64).collect();
    let (mut cw, mut ch) = (w, h);
    let (mut sum, mut levels) = (rms_diff(&la, &lb), 1.0);
    while cw > 1 || ch > 1 {
        let (na, nw, nh) = reduce(&la, cw, ch);
        let (nb, _, _) = reduce(&lb, cw, ch);
        la = na;
        lb = nb;
        cw = nw;
        ch = nh;
        sum += rms_diff(&la, &lb);
        levels += 1.0;
    }
    Ok(sum / levels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_are_zero() {
        let a = vec![1.0f32; 12];
        assert_eq!(rammg(&a, &a, 4, 3).unwrap(), 0.0);
    }

    #[test]
    fn constant_offset_is_the_offset() {
        let a = vec![1.0f32; 64];
        let b = vec![3.0f32; 64];
        assert!((rammg(&a, &b, 8, 8).unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn noise_averages_out_at_coarse_levels() {
        // ±1 checkerboard: RMS 1 at full resolution, 0 at every coarser level
        let a: Vec<f32> = (0..16).map(|i| if (i % 4 + i / 4) % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let z = vec![0.0f32; 16];
        let r = rammg(&a, &z, 4, 4).unwrap();
        assert!((r - 1.0 / 3.0).abs() < 1e-12, "{r}"); // levels 4x4, 2x2, 1x1
        assert!(rammg(&a, &z[..8], 4, 4).is_err());
        assert!(rammg(&[f32::NAN], &[0.0], 1, 1).is_err());
    }
}
