//! Record radii from a bound on the irradiance's Hessian (issue 16, "Hessian-based record
//! radii"): the geometric Hessian of Jarosz et al. 2012 and Schwarzhaupt et al. 2012 in the form
//! this cache can compute at placement, before any irradiance is known.
//!
//! **One probe ray.** A ray in direction ω (θ from the normal) that meets a surface at distance
//! r stands for a patch facing the record that sends it unit radiance over its share of the
//! cosine-weighted hemisphere. Moving the record's point by t in its tangent plane, the patch's
//! contribution changes, to second order, by the factor
//!   1 + 3 (t·ω)/r + [8 (t·ω)² − 2 |t|²]/r²,
//! so its tangential Hessian is (−4 I + 16 ω_t ω_tᵀ)/r², where ω_t is ω's tangential part
//! (|ω_t| = sin θ; checked against finite differences in the tests).
//!
//! **The bound.** Without radiance values any patch may be bright or dark, so each sample's
//! Hessian is taken with its eigenvalues made positive and the samples are summed:
//!   H = (1/N) Σ_k [4 (I − ŵ_k ŵ_kᵀ) + |16 sin²θ_k − 4| ŵ_k ŵ_kᵀ] / r_k²
//! (ŵ_k: the unit azimuth of ω_k; misses, r = ∞, add nothing). H's eigenvalues λ₁ ≥ λ₂ say how
//! fast the irradiance may curve along its two eigenvectors.
//!
//! **Radii.** In a split sphere (every hit at distance R) the mean of H under cosine sampling is
//! 4.5/R² · I (E[ŵŵᵀ] = I/2, sin²θ uniform on [0, 1], E|16 u − 4| = 5), so radius_i =
//! √(4.5/λ_i) is the split-sphere radius there and `-aa` keeps its RADIANCE meaning (a record is
//! valid within accuracy × radius). Elsewhere the radii follow the curvature: shorter towards a
//! near wall than along it (an ellipse, at most 2:1 as in RADIANCE), and weighted by 1/r² instead
//! of the split sphere's 1/r, so that a near occluder shrinks a record more than far walls
//! enlarge it. Each radius is clamped to [r_min, r_max].

use glam::Vec3;

/// E[H] · R² in a split sphere of radius R (see the module docs).
const SPLIT_SPHERE_EIGENVALUE: f32 = 4.5;
/// The longer radius is at most this many times the shorter one (RADIANCE's cap).
pub const MAX_ELONGATION: f32 = 2.0;

/// The bound H accumulated over a record's probe rays, in a tangent frame (u, v) of its normal.
#[derive(Clone, Copy, Debug)]
pub struct HessianBound {
    n: Vec3,
    u: Vec3,
    v: Vec3,
    /// Σ over samples of the 2×2 symmetric matrix [[uu, uv], [uv, vv]].
    uu: f32,
    uv: f32,
    vv: f32,
    samples: u32,
}

/// A record's validity ellipse: radius `radii[0]` along the unit tangent `axis`, `radii[1]`
/// along normal × axis; radii[0] ≤ radii[1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radii {
    pub axis: Vec3,
    pub radii: [f32; 2],
}

impl HessianBound {
    pub fn new(n: Vec3) -> HessianBound {
        let u = n.any_orthonormal_vector();
        HessianBound { n, u, v: n.cross(u), uu: 0.0, uv: 0.0, vv: 0.0, samples: 0 }
    }

    /// A probe ray along unit `dir` that met a surface at `distance` (None: it left the scene).
    pub fn add(&mut self, dir: Vec3, distance: Option<f32>) {
        self.add_weighted(dir, distance, 1.0);
    }

    /// [`HessianBound::add`] for a patch of relative radiance `weight`.
    pub fn add_weighted(&mut self, dir: Vec3, distance: Option<f32>, weight: f32) {
        self.samples += 1;
        let Some(r) = distance else { return };
        let inv_r2 = weight / (r * r).max(1e-12);
        let (a, b) = (dir.dot(self.u), dir.dot(self.v));
        let sin2 = a * a + b * b;
        // Unit azimuth ŵ; at the pole any direction will do (both eigenvalues are then 4).
        let (wa, wb) = if sin2 > 1e-12 { (a / sin2.sqrt(), b / sin2.sqrt()) } else { (1.0, 0.0) };
        let along = (16.0 * sin2 - 4.0).abs();
        // 4 (I − ŵŵᵀ) + along · ŵŵᵀ = 4 I + (along − 4) ŵŵᵀ.
        let k = along - 4.0;
        self.uu += inv_r2 * (4.0 + k * wa * wa);
        self.uv += inv_r2 * (k * wa * wb);
        self.vv += inv_r2 * (4.0 + k * wb * wb);
    }

    /// The validity radii, each clamped to `limits` (r_min, r_max).
    pub fn radii(&self, limits: (f32, f32)) -> Radii {
        let n = self.samples.max(1) as f32;
        let (a, b, c) = (self.uu / n, self.uv / n, self.vv / n);
        // Eigenvalues of [[a, b], [b, c]] and the eigenvector of the larger one.
        let mean = 0.5 * (a + c);
        let spread = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        let (l1, l2) = (mean + spread, (mean - spread).max(0.0));
        let angle = 0.5 * (2.0 * b).atan2(a - c);
        let axis = (self.u * angle.cos() + self.v * angle.sin()).normalize_or(self.u);
        let radius = |l: f32| if l > 0.0 { (SPLIT_SPHERE_EIGENVALUE / l).sqrt() } else { f32::INFINITY };
        let r0 = radius(l1).clamp(limits.0, limits.1);
        let r1 = radius(l2).clamp(r0, (MAX_ELONGATION * r0).min(limits.1).max(r0));
        debug_assert!(axis.dot(self.n).abs() < 1e-3);
        Radii { axis, radii: [r0, r1] }
    }
}

/// The radiometric form of the bound (RADIANCE 5's choice of weights, its `doambient`): each
/// gather sample's patch sends its own radiance, relative to the mean, 0.99 L_k / L̄ + 0.01, so
/// that a bright patch close by (a sun patch on a wall) shrinks the record and a dark one does
/// not; where every sample is black the geometric bound is taken. Computed from the gather
/// samples, so it needs no rays of its own; the radii replace the placement's after sampling.
pub struct RadiometricBound {
    weighted: HessianBound,
    geometric: HessianBound,
    luminance_sum: f32,
}

impl RadiometricBound {
    pub fn new(n: Vec3) -> RadiometricBound {
        RadiometricBound { weighted: HessianBound::new(n), geometric: HessianBound::new(n), luminance_sum: 0.0 }
    }

    /// A gather sample along `dir` that met a surface at `distance` and brought `value` back.
    pub fn add(&mut self, dir: Vec3, distance: Option<f32>, value: Vec3) {
        let [r, g, b] = crate::color::LUMINANCE_WEIGHTS.map(|w| w as f32);
        let l = Vec3::new(r, g, b).dot(value).max(0.0);
        self.luminance_sum += l;
        self.weighted.add_weighted(dir, distance, l);
        self.geometric.add(dir, distance);
    }

    pub fn radii(&self, limits: (f32, f32)) -> Radii {
        let n = self.geometric.samples.max(1) as f32;
        let mean = self.luminance_sum / n;
        if !(mean > 0.0 && mean.is_finite()) {
            return self.geometric.radii(limits);
        }
        let (w, g) = (0.99 / mean, 0.01);
        let mut h = self.geometric;
        h.uu = w * self.weighted.uu + g * h.uu;
        h.uv = w * self.weighted.uv + g * h.uv;
        h.vv = w * self.weighted.vv + g * h.vv;
        h.radii(limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::rng::Sampler;
    use crate::trace::sampling::cosine_hemisphere;
    use glam::DVec3;

    /// A unit-radiance patch facing the origin from `q`: its cosine-weighted solid angle seen
    /// from the point x (normal +z), per unit patch area (f64: the test takes second
    /// differences).
    fn patch(x: DVec3, q: DVec3) -> f64 {
        let v = q - x;
        let d2 = v.length_squared();
        let facing = q.normalize(); // the patch faces the origin, not x
        (v.z / d2.sqrt()) * (v.dot(facing) / d2.sqrt()) / d2
    }

    /// The per-sample Hessian (−4 I + 16 ω_t ω_tᵀ)/r² (relative to the patch's value) against
    /// second differences of the patch's form factor.
    #[test]
    fn one_sample_hessian_matches_finite_differences() {
        for (theta, phi, r) in [(0.3f64, 0.4f64, 2.0f64), (1.2, 2.0, 0.7), (0.8, -1.0, 5.0)] {
            let w = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let q = w * r;
            let f0 = patch(DVec3::ZERO, q);
            let h = 1e-4 * r;
            let e = [DVec3::X, DVec3::Y];
            for i in 0..2 {
                for j in 0..2 {
                    let f = |s: f64, t: f64| patch(e[i] * s + e[j] * t, q);
                    let fd = if i == j {
                        (f(h, 0.0) - 2.0 * f0 + f(-h, 0.0)) / (h * h) / f0
                    } else {
                        (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4.0 * h * h) / f0
                    };
                    let delta = if i == j { 1.0 } else { 0.0 };
                    let analytic = (-4.0 * delta + 16.0 * w[i] * w[j]) / (r * r);
                    assert!(
                        (fd - analytic).abs() < 1e-4 / (r * r),
                        "θ {theta} φ {phi} r {r} ({i},{j}): finite differences {fd}, formula {analytic}"
                    );
                }
            }
        }
    }

    /// `n` cosine-distributed directions about +z from sampler stream (seed, key).
    fn directions(seed: u32, key: u32, n: u32) -> impl Iterator<Item = Vec3> {
        (0..n).map(move |k| {
            let (u1, u2) = Sampler::new(seed, key, k).next_2d();
            cosine_hemisphere(Vec3::Z, u1, u2)
        })
    }

    /// Every hit at distance R: both radii R (the calibration), within the sampling noise.
    #[test]
    fn split_sphere_gives_its_radius() {
        let mut h = HessianBound::new(Vec3::Z);
        for d in directions(3, 5, 20_000) {
            h.add(d, Some(2.0));
        }
        let r = h.radii((0.01, 100.0));
        for x in r.radii {
            assert!((x - 2.0).abs() < 0.03, "radii {:?}", r.radii);
        }
    }

    /// A wall close by on the +x side (hits there at 0.2 m, the rest at 5 m): the short radius
    /// points at the wall, the long one runs along it, and both are shorter than far away.
    #[test]
    fn near_wall_shortens_the_radius_towards_it() {
        let mut h = HessianBound::new(Vec3::Z);
        for d in directions(9, 1, 4096) {
            // The wall x = 0.2 m: distance along d to it, when that is before 5 m.
            let to_wall = if d.x > 0.0 { 0.2 / d.x } else { f32::INFINITY };
            h.add(d, Some(to_wall.min(5.0)));
        }
        let r = h.radii((1e-3, 100.0));
        assert!(r.axis.x.abs() > 0.95, "short axis {:?} does not point at the wall", r.axis);
        assert!(r.radii[0] < r.radii[1] && r.radii[1] < 5.0, "radii {:?}", r.radii);
        assert!(r.radii[1] <= MAX_ELONGATION * r.radii[0] * 1.0001);
    }

    /// Equal radiance everywhere: the radiometric bound is the geometric one. A bright patch on
    /// the near wall (the +x side) shrinks the radius towards it; a black one leaves it long.
    #[test]
    fn radiometric_bound_follows_bright_patches() {
        let run = |wall: f32| {
            let (mut rad, mut geo) = (RadiometricBound::new(Vec3::Z), HessianBound::new(Vec3::Z));
            for d in directions(4, 2, 4096) {
                let to_wall = if d.x > 0.0 { 0.3 / d.x } else { f32::INFINITY };
                let (dist, value) = if to_wall < 4.0 { (to_wall, wall) } else { (4.0, 1.0) };
                rad.add(d, Some(dist), Vec3::splat(value));
                geo.add(d, Some(dist));
            }
            (rad.radii((1e-3, 100.0)), geo.radii((1e-3, 100.0)))
        };
        let (uniform, geometric) = run(1.0);
        for k in 0..2 {
            assert!(
                (uniform.radii[k] - geometric.radii[k]).abs() < 1e-4 * geometric.radii[k],
                "{uniform:?} {geometric:?}"
            );
        }
        let (bright, _) = run(20.0);
        let (black, _) = run(0.0);
        assert!(bright.radii[0] < 0.8 * uniform.radii[0], "bright {bright:?} uniform {uniform:?}");
        assert!(black.radii[0] > 1.5 * uniform.radii[0], "black {black:?} uniform {uniform:?}");
    }

    #[test]
    fn misses_give_the_largest_radius_and_limits_clamp() {
        let mut h = HessianBound::new(Vec3::Y);
        for _ in 0..8 {
            h.add(Vec3::Y, None);
        }
        assert_eq!(h.radii((0.1, 3.0)).radii, [3.0, 3.0]);
        h.add(Vec3::Y, Some(1e-4));
        assert_eq!(h.radii((0.1, 3.0)).radii[0], 0.1);
    }
}
