//! Direction and area sampling used by every tracer.

use glam::Vec3;
use std::f32::consts::PI;

/// A right-handed orthonormal basis (u, v) with n (Duff et al. 2017, branchless).
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// Concentric square-to-disk map (Shirley–Chiu), which RADIANCE also uses for ambient samples.
#[inline]
pub fn square_to_disk(u1: f32, u2: f32) -> (f32, f32) {
    let a = 2.0 * u1 - 1.0;
    let b = 2.0 * u2 - 1.0;
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (r, phi) = if a * a > b * b { (a, (PI / 4.0) * (b / a)) } else { (b, PI / 2.0 - (PI / 4.0) * (a / b)) };
    (r * phi.cos(), r * phi.sin())
}

/// Cosine-weighted direction about `n`; pdf = cos θ / π.
#[inline]
pub fn cosine_hemisphere(n: Vec3, u1: f32, u2: f32) -> Vec3 {
    let (x, y) = square_to_disk(u1, u2);
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    let (u, v) = orthonormal_basis(n);
    (u * x + v * y + n * z).normalize()
}

/// Uniform direction within a cone of half-angle with cosine `cos_max` about `axis`.
#[inline]
pub fn uniform_cone(axis: Vec3, cos_max: f32, u1: f32, u2: f32) -> Vec3 {
    let cos_t = 1.0 - u1 * (1.0 - cos_max);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * PI * u2;
    let (u, v) = orthonormal_basis(axis);
    (u * (sin_t * phi.cos()) + v * (sin_t * phi.sin()) + axis * cos_t).normalize()
}

/// Uniform point on a triangle.
#[inline]
pub fn triangle_point(a: Vec3, b: Vec3, c: Vec3, u1: f32, u2: f32) -> Vec3 {
    let s = u1.sqrt();
    a * (1.0 - s) + b * (s * (1.0 - u2)) + c * (s * u2)
}

/// Index into a cumulative distribution (last entry = total) for u in [0,1).
#[inline]
pub fn sample_cdf(cdf: &[f32], u: f32) -> usize {
    let total = *cdf.last().unwrap_or(&0.0);
    let target = u * total;
    let i = cdf.partition_point(|&c| c <= target);
    i.min(cdf.len().saturating_sub(1))
}

/// A cumulative distribution with a guide table (Chen & Asau): bucket g of G equal parts of
/// [0, 1) starts the search at the first entry that any u in it can pick, so a sample costs a
/// step or two instead of a binary search over thousands of cells (the sky's 8192, sampled at
/// every vertex). It picks exactly the index [`sample_cdf`] picks.
#[derive(Clone, Debug)]
pub struct GuidedCdf {
    cdf: Vec<f32>,
    guide: Vec<u32>,
}

impl GuidedCdf {
    /// `cdf`: non-decreasing, last entry the total, at least one entry.
    pub fn new(cdf: Vec<f32>) -> GuidedCdf {
        // A power of two, so that u·G and g/G are exact and a bucket's start never exceeds
        // the target of a u inside it.
        let buckets = cdf.len().next_power_of_two().max(1);
        let total = *cdf.last().unwrap_or(&0.0);
        let guide = (0..buckets)
            .map(|g| {
                let start = (g as f32 / buckets as f32) * total;
                cdf.partition_point(|&c| c <= start).min(cdf.len().saturating_sub(1)) as u32
            })
            .collect();
        GuidedCdf { cdf, guide }
    }

    /// Where entry `i`'s weight lies: from the entry before it (0 for the first) to its own.
    #[inline]
    pub fn range(&self, i: usize) -> (f32, f32) {
        (if i == 0 { 0.0 } else { self.cdf[i - 1] }, self.cdf[i])
    }

    /// The cumulative values.
    pub fn values(&self) -> &[f32] {
        &self.cdf
    }

    #[inline]
    pub fn total(&self) -> f32 {
        *self.cdf.last().unwrap_or(&0.0)
    }

    /// Index for u in [0, 1): the first entry above u × total.
    #[inline]
    pub fn sample(&self, u: f32) -> usize {
        let last = self.cdf.len().saturating_sub(1);
        let target = u * self.total();
        let g = ((u * self.guide.len() as f32) as usize).min(self.guide.len() - 1);
        let mut i = self.guide[g] as usize;
        while i < last && self.cdf[i] <= target {
            i += 1;
        }
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guided_cdf_picks_what_a_binary_search_picks() {
        // Steep, flat and zero-weight stretches, as a clear sky's cells have.
        let mut cdf = Vec::new();
        let mut acc = 0.0f32;
        for k in 0..1000u32 {
            let w = match k % 97 {
                0 => 50.0,
                1..=9 => 0.0,
                _ => 0.01 + (k % 7) as f32 * 0.3,
            };
            acc += w;
            cdf.push(acc);
        }
        let guided = GuidedCdf::new(cdf.clone());
        let mut x = 1u32;
        for _ in 0..200_000 {
            x = x.wrapping_mul(1664525).wrapping_add(1013904223);
            let u = (x >> 8) as f32 / 16_777_216.0;
            assert_eq!(guided.sample(u), sample_cdf(&cdf, u), "u = {u}");
        }
        for u in [0.0, 0.5, 1.0 - f32::EPSILON / 2.0] {
            assert_eq!(guided.sample(u), sample_cdf(&cdf, u), "u = {u}");
        }
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.5, 0.81).normalize(), Vec3::X] {
            let (u, v) = orthonormal_basis(n);
            assert!(u.dot(v).abs() < 1e-6 && u.dot(n).abs() < 1e-6 && v.dot(n).abs() < 1e-6);
            assert!((u.length() - 1.0).abs() < 1e-5 && (v.length() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn cdf_sampling_picks_by_weight() {
        let cdf = [1.0, 1.0, 4.0];
        assert_eq!(sample_cdf(&cdf, 0.1), 0);
        assert_eq!(sample_cdf(&cdf, 0.5), 2);
    }
}
