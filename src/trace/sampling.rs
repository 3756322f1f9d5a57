//! Direction and area sampling used by every tracer.

use glam::Vec3;
use std::f32::consts::PI;

/// A right-handed orthonormal basis (u, v) with n (Duff et al. 2017, branchless).
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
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

#[cfg(test)]
mod tests {
    use super::*;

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
