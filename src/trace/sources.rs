//! Everything that emits: distant sources (sun discs, sky and ground glows) in RADIANCE's
//! `sourcehit` order, a tabulated sky distribution for explicit sky sampling, window "portals"
//! (glass surfaces, through which daylight enters), and emitting surfaces (`light` and `illum`
//! geometry).

use super::sampling::{GuidedCdf, sample_cdf, triangle_point, uniform_cone};
use crate::accel::Accel;
use crate::color::bright_f32;
use crate::material::Material;
use crate::scene::{PatternContext, Scene, SceneMaterial};
use glam::Vec3;
use std::f32::consts::PI;

/// A distant source as RADIANCE tests it: direction, solid angle, emitting material.
#[derive(Clone, Debug)]
pub struct Distant {
    pub dir: Vec3,
    pub solid_angle: f32,
    pub cos_half: f32,
    /// `light` (a direct source, sampled explicitly) or `glow` (sky/ground, seen by indirect rays).
    pub is_light: bool,
    pub material: u32,
}

impl Distant {
    /// Whether unit direction `dir` lies in the source's disc (RADIANCE's `sourcehit` test).
    #[inline]
    pub fn contains(&self, dir: Vec3) -> bool {
        2.0 * PI * (1.0 - self.dir.dot(dir)) <= self.solid_angle
    }
}

/// The world beyond the geometry.
pub struct Environment {
    pub distant: Vec<Distant>,
    materials: Vec<SceneMaterial>,
}

impl Environment {
    pub fn new(scene: &Scene) -> Environment {
        let distant = scene
            .distant
            .iter()
            .filter_map(|d| {
                let m = &scene.materials[d.material as usize];
                let is_light = match &m.material {
                    Material::Light(_) => true,
                    Material::Glow(_) => false,
                    _ => return None, // a non-emitting material on a source emits nothing
                };
                let half = (d.angle_deg.to_radians() * 0.5).min(std::f64::consts::PI);
                Some(Distant {
                    dir: d.direction.as_vec3(),
                    solid_angle: d.solid_angle() as f32,
                    cos_half: half.cos() as f32,
                    is_light,
                    material: d.material,
                })
            })
            .collect();
        Environment { distant, materials: scene.materials.clone() }
    }

    /// What distant source `d` emits toward `dir` (its material's radiance times its patterns).
    pub fn emitted(&self, d: &Distant, dir: Vec3) -> Vec3 {
        let m = &self.materials[d.material as usize];
        let base = match &m.material {
            Material::Light(l) => l.radiance,
            Material::Glow(g) => g.radiance,
            _ => Vec3::ZERO,
        };
        base * m.pattern_at(&PatternContext::distant(dir))
    }

    /// Radiance seen by a ray that escapes the scene. `indirect` rays (after any diffuse or rough
    /// specular event) see black where a `light` source is, as in RADIANCE, because source sampling
    /// counts it; glows are seen by every ray.
    #[inline]
    pub fn escaped(&self, dir: Vec3, indirect: bool) -> Vec3 {
        let mut glow: Option<&Distant> = None;
        for d in &self.distant {
            if !d.contains(dir) {
                continue;
            }
            if d.is_light {
                return if indirect { Vec3::ZERO } else { self.emitted(d, dir) };
            }
            if glow.is_none() {
                glow = Some(d);
            }
        }
        glow.map_or(Vec3::ZERO, |g| self.emitted(g, dir))
    }

    /// The distant `light` sources (suns) for explicit sampling, with their radiance.
    pub fn suns(&self) -> impl Iterator<Item = (&Distant, Vec3)> {
        self.sun_indices().map(|i| {
            let d = &self.distant[i];
            (d, self.emitted(d, d.dir))
        })
    }

    /// Each sun's index in `distant`, in [`Environment::suns`] order.
    pub fn sun_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.distant.iter().enumerate().filter(|(_, d)| d.is_light).map(|(i, _)| i)
    }

    pub fn has_glow(&self) -> bool {
        self.distant.iter().any(|d| !d.is_light)
    }

    /// A sun direction sample: uniform in its cone.
    #[inline]
    pub fn sample_sun(d: &Distant, u1: f32, u2: f32) -> Vec3 {
        uniform_cone(d.dir, d.cos_half, u1, u2)
    }
}

/// Sky and ground radiance tabulated on an equal-solid-angle grid (uniform in z and φ), for
/// sampling directions in proportion to brightness.
pub struct SkyDistribution {
    cdf: GuidedCdf,
}

const SKY_NZ: usize = 64;
const SKY_NPHI: usize = 128;
const CELL_SOLID_ANGLE: f32 = 4.0 * PI / (SKY_NZ * SKY_NPHI) as f32;

impl SkyDistribution {
    pub fn new(env: &Environment) -> Option<SkyDistribution> {
        if !env.has_glow() {
            return None;
        }
        let dir = |z: f32, phi: f32| {
            let r = (1.0 - z * z).max(0.0).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        };
        let mut weights = Vec::with_capacity(SKY_NZ * SKY_NPHI);
        for iz in 0..SKY_NZ {
            for ip in 0..SKY_NPHI {
                let mut w = 0.0f32;
                for (fz, fp) in [(0.5, 0.5), (0.02, 0.02), (0.98, 0.02), (0.02, 0.98), (0.98, 0.98)] {
                    let z = -1.0 + 2.0 * (iz as f32 + fz) / SKY_NZ as f32;
                    let phi = 2.0 * PI * (ip as f32 + fp) / SKY_NPHI as f32;
                    w = w.max(bright_f32(env.escaped(dir(z, phi), true)));
                }
                weights.push(w);
            }
        }
        let mean = weights.iter().sum::<f32>() / weights.len() as f32;
        if mean <= 0.0 {
            return None;
        }
        let mut cdf = Vec::with_capacity(weights.len());
        let mut acc = 0.0f32;
        for w in weights {
            acc += w + 0.01 * mean; // a floor keeps every direction reachable
            cdf.push(acc);
        }
        Some(SkyDistribution { cdf: GuidedCdf::new(cdf) })
    }

    /// Sample a direction; returns it and its solid-angle pdf.
    #[inline]
    pub fn sample(&self, u1: f32, u2: f32) -> (Vec3, f32) {
        let cell = self.cdf.sample(u1);
        let (lo, hi) = self.cdf.range(cell);
        let w = hi - lo;
        let total = self.cdf.total();
        // Reuse the remainder of u1 within the cell for z; u2 for φ.
        let frac = ((u1 * total - lo) / w.max(1e-30)).clamp(0.0, 0.9999999);
        let iz = cell / SKY_NPHI;
        let ip = cell % SKY_NPHI;
        let z = -1.0 + 2.0 * (iz as f32 + frac) / SKY_NZ as f32;
        let phi = 2.0 * PI * (ip as f32 + u2) / SKY_NPHI as f32;
        let r = (1.0 - z * z).max(0.0).sqrt();
        (Vec3::new(r * phi.cos(), r * phi.sin(), z), w / total / CELL_SOLID_ANGLE)
    }

    /// The cumulative weights of the cells (z-major, 64 × 128), for the GPU engine's copy.
    pub fn cdf_values(&self) -> &[f32] {
        self.cdf.values()
    }

    #[inline]
    pub fn pdf(&self, dir: Vec3) -> f32 {
        let z = dir.z.clamp(-1.0, 1.0);
        let iz = (((z + 1.0) * 0.5 * SKY_NZ as f32) as usize).min(SKY_NZ - 1);
        let mut phi = dir.y.atan2(dir.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let ip = ((phi / (2.0 * PI) * SKY_NPHI as f32) as usize).min(SKY_NPHI - 1);
        let cell = iz * SKY_NPHI + ip;
        let (lo, hi) = self.cdf.range(cell);
        (hi - lo) / self.cdf.total() / CELL_SOLID_ANGLE
    }
}

/// Glass surfaces sampled by area: daylight reaches an interior through them. A BVH of their own
/// gives the solid-angle density of portal sampling along any line.
/// Up to this many portal triangles, portal pdfs test each triangle instead of traversing.
const LINEAR_PORTALS: usize = 16;

/// A portal triangle set up for the line tests of portal pdfs: obvhs' Möller–Trumbore test
/// (the same operations, so the same results) with its edges and normal computed once.
#[derive(Clone, Copy, Debug)]
struct PortalTri {
    v0: glam::Vec3A,
    /// v0 − v1 and v2 − v0, as obvhs orients them.
    e1: glam::Vec3A,
    e2: glam::Vec3A,
    /// e1 × e2 (unnormalised).
    n: glam::Vec3A,
    unit_normal: Vec3,
}

impl PortalTri {
    fn new(t: &obvhs::triangle::Triangle) -> PortalTri {
        let (e1, e2) = (t.v0 - t.v1, t.v2 - t.v0);
        let unit_normal = Vec3::from((t.v1 - t.v0).cross(t.v2 - t.v0)).normalize_or_zero();
        PortalTri { v0: t.v0, e1, e2, n: e1.cross(e2), unit_normal }
    }

    /// Distance along o + t·d to the triangle for t ≥ `tmin`, or infinity.
    #[inline]
    fn intersect(&self, o: glam::Vec3A, d: glam::Vec3A, tmin: f32) -> f32 {
        let c = self.v0 - o;
        let r = d.cross(c);
        let inv_det = 1.0 / self.n.dot(d);
        let u = r.dot(self.e2) * inv_det;
        let v = r.dot(self.e1) * inv_det;
        let w = 1.0 - u - v;
        // As obvhs: a negative zero counts as outside.
        let signs = u.to_bits() | v.to_bits() | w.to_bits();
        if inv_det != 0.0 && signs & 0x8000_0000 == 0 {
            let t = self.n.dot(c) * inv_det;
            if t >= tmin {
                return t;
            }
        }
        f32::INFINITY
    }
}

/// An order of world triangles by centroid, then corners: sampling tables built in this order,
/// not in the order of meshes and BVH slots, give the same samples however a host split the
/// surfaces into meshes (one mesh per object, or one polygon per triangle in a .rad file), so
/// that a scene file exported from a host gives the host's own numbers.
fn world_order(a: &[Vec3; 3], b: &[Vec3; 3]) -> std::cmp::Ordering {
    let key = |t: &[Vec3; 3]| {
        let c = (t[0] + t[1] + t[2]) / 3.0;
        [c.x, c.y, c.z, t[0].x, t[0].y, t[0].z, t[1].x, t[1].y, t[1].z]
    };
    let (ka, kb) = (key(a), key(b));
    ka.iter().zip(&kb).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal)
}

pub struct Portals {
    tris: Vec<[Vec3; 3]>,
    /// Unit normal of each of `tris`.
    normals: Vec<Vec3>,
    cdf: Vec<f32>,
    pub total_area: f32,
    /// Per scene mesh: is it a portal?
    pub is_portal: Vec<bool>,
    bvh: obvhs::cwbvh::CwBvh,
    /// Portal triangles in BVH leaf order, with unit normals.
    bvh_tris: Vec<PortalTri>,
}

impl Portals {
    pub fn new(accel: &Accel, materials: &[SceneMaterial]) -> Option<Portals> {
        let mut tris = Vec::new();
        let mut cdf = Vec::new();
        let mut acc = 0.0f32;
        let is_portal: Vec<bool> =
            accel.mesh_material.iter().map(|&m| matches!(materials[m as usize].material, Material::Glass(_))).collect();
        for (ii, inst) in accel.instances.iter().enumerate() {
            let blas = &accel.blas[inst.blas as usize];
            for slot in 0..blas.triangles.len() {
                if is_portal[blas.mesh_of_slot[slot] as usize] {
                    tris.push(accel.triangle_world(ii as u32, slot as u32));
                }
            }
        }
        tris.sort_by(world_order);
        for t in &tris {
            acc += 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
            cdf.push(acc);
        }
        if tris.is_empty() || acc <= 0.0 {
            return None;
        }
        let soup: Vec<obvhs::triangle::Triangle> = tris
            .iter()
            .map(|t| obvhs::triangle::Triangle { v0: t[0].into(), v1: t[1].into(), v2: t[2].into() })
            .collect();
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &soup,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let bvh_tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| {
                let t = soup[i as usize];
                PortalTri::new(&t)
            })
            .collect();
        let normals = tris.iter().map(|t| (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()).collect();
        Some(Portals { tris, normals, cdf, total_area: acc, is_portal, bvh, bvh_tris })
    }

    /// Solid-angle pdf at `origin` of the direction `dir` under uniform-area portal sampling:
    /// Σ t²/(A·|cos|) over every portal the line crosses (visibility plays no part).
    #[inline]
    pub fn pdf_along(&self, origin: Vec3, dir: Vec3) -> f32 {
        let (o, d) = (glam::Vec3A::from(origin), glam::Vec3A::from(dir));
        let mut sum = 0.0f32;
        let mut add = |tri: &PortalTri| {
            let t = tri.intersect(o, d, 1e-6);
            if t.is_finite() {
                sum += t * t / tri.unit_normal.dot(dir).abs().max(1e-6);
            }
        };
        // A few panes (most rooms) are cheaper to test one by one than through the BVH.
        if self.bvh_tris.len() <= LINEAR_PORTALS {
            self.bvh_tris.iter().for_each(add);
        } else {
            // Traversed from behind the origin (obvhs skips boxes left within 1e-4: see
            // accel::BACKOFF); `add` tests each pane from the true origin.
            let ray = crate::accel::traversal_ray(o, d, f32::INFINITY);
            self.bvh.ray_traverse_anyhit(ray, |_, slot| add(&self.bvh_tris[slot]));
        }
        sum / self.total_area
    }

    /// The portal triangles in sampling order with their unit normals and cumulative areas (for
    /// the GPU engine's copy).
    pub fn triangles(&self) -> impl Iterator<Item = (&[Vec3; 3], Vec3, f32)> {
        self.tris.iter().zip(&self.normals).zip(&self.cdf).map(|((t, n), c)| (t, *n, *c))
    }

    /// A uniformly distributed point on the portal set (pdf 1/total_area per unit area), with the
    /// unit normal of its triangle.
    #[inline]
    pub fn sample_point(&self, u1: f32, u2: f32, u3: f32) -> (Vec3, Vec3) {
        let i = sample_cdf(&self.cdf, u1);
        let t = &self.tris[i];
        (triangle_point(t[0], t[1], t[2], u2, u3), self.normals[i])
    }

    /// A uniformly distributed point on the portal set from one 2D sample: `u1` picks the
    /// triangle and, rescaled within its share, places the point with `u2`, so a stratified
    /// (u1, u2) sequence stays stratified over the portals' area.
    #[inline]
    pub fn sample_point_2d(&self, u1: f32, u2: f32) -> Vec3 {
        let i = sample_cdf(&self.cdf, u1);
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let w = self.cdf[i] - lo;
        let v = ((u1 * self.total_area - lo) / w.max(1e-30)).clamp(0.0, 0.99999994);
        let t = &self.tris[i];
        triangle_point(t[0], t[1], t[2], v, u2)
    }
}

/// One emitting triangle of `light` or `illum` geometry.
pub struct LightTriangle {
    pub v: [Vec3; 3],
    /// Unit normal: the side it emits to.
    pub normal: Vec3,
    pub area: f32,
    /// The material's radiance, before its patterns.
    pub radiance: Vec3,
    /// Its scene material, whose patterns (mkillum's distribution) scale the radiance per direction.
    pub material: crate::scene::MaterialId,
    /// An illum (mkillum's secondary source) rather than a `light`.
    pub illum: bool,
}

/// `light` and `illum` surfaces for explicit sampling, chosen by power (area × brightness, the
/// pattern left out: it only shapes the density, the estimate stays unbiased).
pub struct SurfaceLights {
    tris: Vec<LightTriangle>,
    cdf: Vec<f32>,
}

/// A point sampled on an emitting surface.
pub struct LightSample {
    pub point: Vec3,
    pub normal: Vec3,
    /// The material's radiance, before its patterns (the caller evaluates them for its ray).
    pub radiance: Vec3,
    /// The surface's scene material (its patterns apply along the shadow ray's direction).
    pub material: crate::scene::MaterialId,
    /// Probability of picking this triangle × 1/area (area pdf).
    pub pdf_area: f32,
    /// An illum (mkillum's secondary source): its shadow ray is blocked by other illums' fronts.
    pub illum: bool,
}

impl SurfaceLights {
    pub fn new(accel: &Accel, materials: &[SceneMaterial]) -> Option<SurfaceLights> {
        let mut tris = Vec::new();
        for (ii, inst) in accel.instances.iter().enumerate() {
            let blas = &accel.blas[inst.blas as usize];
            for slot in 0..blas.triangles.len() {
                let mesh = blas.mesh_of_slot[slot] as usize;
                let material = accel.mesh_material[mesh];
                let (radiance, illum) = match &materials[material as usize].material {
                    Material::Light(l) => (l.radiance, false),
                    Material::Illum(il) => (il.radiance, true),
                    _ => continue,
                };
                let v = accel.triangle_world(ii as u32, slot as u32);
                let c = (v[1] - v[0]).cross(v[2] - v[0]);
                let area = 0.5 * c.length();
                if area > 0.0 {
                    tris.push(LightTriangle { v, normal: c.normalize(), area, radiance, material, illum });
                }
            }
        }
        tris.sort_by(|a, b| world_order(&a.v, &b.v));
        let mut acc = 0.0;
        let cdf: Vec<f32> = tris
            .iter()
            .map(|t| {
                acc += t.area * bright_f32(t.radiance).max(1e-12);
                acc
            })
            .collect();
        if tris.is_empty() {
            return None;
        }
        Some(SurfaceLights { tris, cdf })
    }

    /// Each emitting triangle in sampling order with its cumulative power (for the GPU engine's
    /// copy).
    pub fn triangles(&self) -> impl Iterator<Item = (&LightTriangle, f32)> + '_ {
        self.tris.iter().zip(self.cdf.iter().copied())
    }

    #[inline]
    pub fn sample(&self, u1: f32, u2: f32, u3: f32) -> LightSample {
        let i = sample_cdf(&self.cdf, u1);
        let t = &self.tris[i];
        let lo = if i == 0 { 0.0 } else { self.cdf[i - 1] };
        let p_pick = (self.cdf[i] - lo) / self.cdf.last().unwrap();
        LightSample {
            point: triangle_point(t.v[0], t.v[1], t.v[2], u2, u3),
            normal: t.normal,
            radiance: t.radiance,
            material: t.material,
            pdf_area: p_pick / t.area,
            illum: t.illum,
        }
    }
}

/// One plane of `mirror` surfaces: the front side of a virtual source (RADIANCE's -dr 1 relay).
/// A distant source in front of it has a virtual image at its reflected direction; a shadow ray
/// toward that image counts only if it meets a mirror triangle of this plane (the aperture) and,
/// reflected there, reaches the source.
#[derive(Clone, Debug)]
pub struct MirrorPlane {
    /// Unit front normal (the side that reflects).
    pub normal: Vec3,
    /// normal · x for points x of the plane.
    pub offset: f32,
    /// Bounds of the plane's mirror triangles (the aperture pretest).
    pub lo: Vec3,
    pub hi: Vec3,
}

impl MirrorPlane {
    /// Whether a world triangle with unit normal `n` through point `p` lies in this plane.
    #[inline]
    pub fn contains(&self, n: Vec3, p: Vec3) -> bool {
        n.dot(self.normal) > 1.0 - 1e-4 && (p.dot(self.normal) - self.offset).abs() <= 1e-4 * (1.0 + self.offset.abs())
    }

    /// Where the line from `p` along `dir` meets the plane, if ahead and within the bounds.
    #[inline]
    pub fn aperture_hit(&self, p: Vec3, dir: Vec3) -> Option<Vec3> {
        let denom = dir.dot(self.normal);
        if denom >= -1e-6 {
            return None; // not toward the front
        }
        let t = (self.offset - p.dot(self.normal)) / denom;
        if t <= 0.0 {
            return None;
        }
        let q = p + dir * t;
        let pad = Vec3::splat(1e-3 * (1.0 + (self.hi - self.lo).max_element()));
        if q.cmpge(self.lo - pad).all() && q.cmple(self.hi + pad).all() { Some(q) } else { None }
    }
}

/// Most mirror planes given virtual sources: each costs a shadow ray per sun at every diffuse
/// vertex whose ray meets its bounds.
pub const MAX_MIRROR_PLANES: usize = 64;

/// The planes of the scene's flat `mirror` meshes (polygons and rings; curved mirrors get no
/// virtual sources, as in RADIANCE).
pub fn mirror_planes(accel: &Accel, materials: &[SceneMaterial]) -> Vec<MirrorPlane> {
    let mut planes: Vec<MirrorPlane> = Vec::new();
    for (ii, inst) in accel.instances.iter().enumerate() {
        let blas = &accel.blas[inst.blas as usize];
        for slot in 0..blas.triangles.len() {
            let mesh = blas.mesh_of_slot[slot] as usize;
            if !accel.mesh_flat[mesh]
                || !matches!(materials[accel.mesh_material[mesh] as usize].material, Material::Mirror(_))
            {
                continue;
            }
            let v = accel.triangle_world(ii as u32, slot as u32);
            let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
            if n == Vec3::ZERO {
                continue;
            }
            let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
            match planes.iter_mut().find(|pl| pl.contains(n, v[0])) {
                Some(pl) => {
                    pl.lo = pl.lo.min(lo);
                    pl.hi = pl.hi.max(hi);
                }
                None => planes.push(MirrorPlane { normal: n, offset: n.dot(v[0]), lo, hi }),
            }
        }
    }
    planes
}
