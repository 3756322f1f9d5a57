//! Per-pixel sums of rendered passes: the running mean image and each pixel's luminance
//! variance, in f64 so that the mean stays exact to f32 precision over many thousand passes.

use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use crate::image::Picture;

/// Accumulated passes of one view at one resolution.
#[derive(Clone, Debug)]
pub struct Accumulation {
    pub width: usize,
    pub height: usize,
    /// Number of passes added.
    pub passes: u32,
    /// Σ radiance (W/sr/m² RGB) per pixel, rows from the top.
    sum: Vec<[f64; 3]>,
    /// Σ luminance² (cd/m²)² per pixel, for the per-pixel standard error.
    sum_lum_sq: Vec<f64>,
}

#[inline]
fn lum(c: [f64; 3]) -> f64 {
    WHITE_EFFICACY * (LUMINANCE_WEIGHTS[0] * c[0] + LUMINANCE_WEIGHTS[1] * c[1] + LUMINANCE_WEIGHTS[2] * c[2])
}

impl Accumulation {
    pub fn new(width: usize, height: usize) -> Accumulation {
        Accumulation {
            width,
            height,
            passes: 0,
            sum: vec![[0.0; 3]; width * height],
            sum_lum_sq: vec![0.0; width * height],
        }
    }

    /// The accumulation of `passes` passes from their per-pixel sums: Σ radiance (RGB) and
    /// Σ luminance² (cd/m²)², rows from the top (what the GPU engine reads back).
    pub fn from_sums(
        width: usize,
        height: usize,
        passes: u32,
        sum: Vec<[f64; 3]>,
        sum_lum_sq: Vec<f64>,
    ) -> Accumulation {
        assert!(sum.len() == width * height && sum_lum_sq.len() == width * height, "sums must cover the picture");
        Accumulation { width, height, passes, sum, sum_lum_sq }
    }

    /// Forget all passes (after a view or scene change).
    pub fn clear(&mut self) {
        self.passes = 0;
        self.sum.iter_mut().for_each(|s| *s = [0.0; 3]);
        self.sum_lum_sq.iter_mut().for_each(|s| *s = 0.0);
    }

    /// Add one pass: one radiance estimate per pixel (rows from the top).
    pub fn add_pass(&mut self, pass: &[[f32; 3]]) {
        assert_eq!(pass.len(), self.sum.len(), "pass size must match the accumulation");
        for ((s, q), p) in self.sum.iter_mut().zip(self.sum_lum_sq.iter_mut()).zip(pass) {
            let c = [p[0] as f64, p[1] as f64, p[2] as f64];
            for k in 0..3 {
                s[k] += c[k];
            }
            let l = lum(c);
            *q += l * l;
        }
        self.passes += 1;
    }

    /// Mean radiance of pixel `i` (row-major from the top).
    pub fn mean(&self, i: usize) -> [f32; 3] {
        let n = self.passes.max(1) as f64;
        let s = self.sum[i];
        [(s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32]
    }

    /// Mean luminance (cd/m²) of pixel `i`.
    pub fn mean_luminance(&self, i: usize) -> f64 {
        lum(self.sum[i]) / self.passes.max(1) as f64
    }

    /// Variance of pixel `i`'s mean luminance (cd/m²)², from the spread of its passes;
    /// 0 with fewer than two passes.
    pub fn luminance_variance_of_mean(&self, i: usize) -> f64 {
        if self.passes < 2 {
            return 0.0;
        }
        let n = self.passes as f64;
        let m = lum(self.sum[i]) / n;
        let var = ((self.sum_lum_sq[i] / n - m * m) * n / (n - 1.0)).max(0.0);
        var / n
    }

    /// Mean luminance image (cd/m²), rows from the top.
    pub fn luminance_image(&self) -> Vec<f32> {
        (0..self.sum.len()).map(|i| self.mean_luminance(i) as f32).collect()
    }

    /// Per-pixel variance of the mean luminance (cd/m²)², rows from the top.
    pub fn variance_image(&self) -> Vec<f32> {
        (0..self.sum.len()).map(|i| self.luminance_variance_of_mean(i) as f32).collect()
    }

    /// The mean image as a picture (exposure 1, no view).
    pub fn picture(&self) -> Picture {
        let mut pic = Picture::new(self.width, self.height);
        for (i, p) in pic.pixels.iter_mut().enumerate() {
            *p = self.mean(i);
        }
        pic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_variance() {
        let mut a = Accumulation::new(1, 1);
        for v in [1.0f32, 2.0, 3.0, 4.0] {
            a.add_pass(&[[v, v, v]]);
        }
        let scale = WHITE_EFFICACY * LUMINANCE_WEIGHTS.iter().sum::<f64>();
        assert!((a.mean_luminance(0) - 2.5 * scale).abs() < 1e-9);
        // sample variance of 1..4 is 5/3; of the mean, 5/12
        assert!((a.luminance_variance_of_mean(0) - 5.0 / 12.0 * scale * scale).abs() < 1e-6);
    }

    #[test]
    fn sums_stay_exact_over_many_passes() {
        let mut a = Accumulation::new(1, 1);
        for k in 0..10_000 {
            let v = if k % 2 == 0 { 0.1f32 } else { 1000.0 };
            a.add_pass(&[[v; 3]]);
        }
        let m = a.mean(0)[0] as f64;
        let exact = (0.1f32 as f64 + 1000.0) / 2.0;
        assert!((m - exact).abs() / exact < 1e-7, "{m} vs {exact}");
    }
}
