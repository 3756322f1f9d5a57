//! Two-level acceleration structure: one bottom-level BVH (obvhs CWBVH) per mesh in the mesh's local
//! frame, and a top-level BVH over instances. Rays are traced in a scene frame centred on the scene
//! (f64 origin kept aside), so geometry far from the world origin keeps its precision.
//! Meshes placed by the identity transform (all file geometry) share one bottom level, which keeps
//! overlapping meshes (a room inside a ground plane) from being traversed one by one; meshes with
//! their own transforms get their own bottom level, so moving them rebuilds only the top level.

pub mod gpu_layout;

use crate::scene::{MaterialId, Scene};
use glam::{Affine3A, DAffine3, DVec3, Mat3A, Vec3, Vec3A};
use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    bvh2::reinsertion::ReinsertionOptimizer,
    cwbvh::{CwBvh, bvh2_to_cwbvh::bvh2_to_cwbvh},
    ploc::PlocBuilder,
    ray::{Ray, RayHit},
    triangle::Triangle,
};
use std::sync::Arc;

/// A mesh's triangles in BVH order, with their geometric normals.
pub struct Blas {
    pub bvh: CwBvh,
    /// Triangles in leaf order (`bvh.primitive_indices` applied), so traversal indexes them directly.
    pub triangles: Vec<RtTri>,
    /// Unit geometric normals (local frame), same order.
    pub normals: Vec<Vec3>,
    /// Scene mesh of each leaf slot.
    pub mesh_of_slot: Vec<u32>,
    pub local_bounds: Aabb,
}

impl Blas {
    /// Build from triangles already in the BLAS's local frame, each tagged with its scene mesh.
    pub fn build(tris: Vec<Triangle>, mesh_of_tri: Vec<u32>) -> Blas {
        // Two triangles per leaf measured fastest (bench trace, office: 5.4 Mrays/s against 4.6 for
        // fast_build with 4; detailed office: all within noise of each other).
        let params = BvhBuildParams { max_prims_per_leaf: 2, ..BvhBuildParams::medium_build() };
        let boxes: Vec<Aabb> = tris.iter().map(Triangle::aabb).collect();
        let bvh = build_tree(&boxes, params);
        let ordered: Vec<RtTri> = bvh.primitive_indices.iter().map(|&i| RtTri::new(&tris[i as usize])).collect();
        let mesh_of_slot = bvh.primitive_indices.iter().map(|&i| mesh_of_tri[i as usize]).collect();
        let normals = ordered.iter().map(|t| Vec3::from(t.e1.cross(t.e2)).normalize_or_zero()).collect();
        let mut local_bounds = Aabb::empty();
        for t in &tris {
            local_bounds = local_bounds.union(&t.aabb());
        }
        Blas { bvh, triangles: ordered, normals, mesh_of_slot, local_bounds }
    }

    /// One mesh in its own local frame.
    pub fn from_mesh(positions: &[Vec3], triangles: &[[u32; 3]], mesh: u32) -> Blas {
        let tris = triangles
            .iter()
            .map(|t| Triangle {
                v0: positions[t[0] as usize].into(),
                v1: positions[t[1] as usize].into(),
                v2: positions[t[2] as usize].into(),
            })
            .collect();
        Blas::build(tris, vec![mesh; triangles.len()])
    }
}

/// obvhs' `build_cwbvh` with the topology chosen on [`tie_broken`] boxes and the bounds refitted
/// to the true ones before the wide tree is made: traversal culls exactly as with plain boxes
/// (grown boxes let rays reach the triangle test's edge slack, 2e-6 of a 200 m polygon, and a
/// penumbra test saw 2 % more shadow).
fn build_tree(boxes: &[Aabb], params: BvhBuildParams) -> CwBvh {
    let indices = (0..boxes.len() as u32).collect();
    let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
        params.ploc_search_distance,
        &tie_broken(boxes),
        indices,
        params.sort_precision,
        params.search_depth_threshold,
    );
    ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
    let primitive_indices = &bvh2.primitive_indices;
    for node in bvh2.nodes.iter_mut().filter(|n| n.is_leaf()) {
        let first = node.first_index as usize;
        let mut b = Aabb::empty();
        for &p in &primitive_indices[first..first + node.prim_count as usize] {
            b = b.union(&boxes[p as usize]);
        }
        node.set_aabb(b);
    }
    bvh2.refit_all();
    bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false)
}

/// `boxes` each grown by small, deterministic, pseudo-random amounts, for the builder only (the
/// bounds stay conservative). obvhs' PLOC pairs nodes that choose each other as their cheapest
/// neighbour and breaks ties one way, so a regular array of equal objects (`xform -a`, a façade
/// of equal panels) paired one node per pass: 240,000 triangles took 12 s to build, 1.2 million
/// minutes; copies at one place (`xform -a 230` without a move) were as slow. Unequal costs pair
/// nodes everywhere, as on irregular geometry (300,000 boxes: 0.3–0.7 s in all three cases).
fn tie_broken(boxes: &[Aabb]) -> Vec<Aabb> {
    boxes
        .iter()
        .enumerate()
        .map(|(i, b)| {
            // A few f32 ulps of the box's position (ties between coordinates that large must
            // differ after rounding) plus a thousandth of its size, times u, v in [0.5, 1); both
            // corners, by different amounts, so that unions of coincident boxes differ too.
            let magnitude = b.min.abs().max(b.max.abs()).max_element();
            let size = (b.max - b.min).max_element();
            let grow = 8.0 * f32::EPSILON * magnitude + 1e-3 * size;
            let hash = (i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
            let u = 0.5 + (hash >> 40) as f32 / (1u64 << 25) as f32;
            let v = 0.5 + ((hash >> 16) & 0xff_ffff) as f32 / (1u64 << 25) as f32;
            Aabb { min: b.min - Vec3A::new(v, u, v) * grow, max: b.max + Vec3A::new(u, v, u) * grow }
        })
        .collect()
}

/// A triangle laid out for intersection: a vertex and two edges (Möller–Trumbore).
#[derive(Clone, Copy, Debug)]
pub struct RtTri {
    pub v0: Vec3A,
    pub e1: Vec3A,
    pub e2: Vec3A,
}

/// Barycentric slack: edges shared by two triangles are hit by at least one of them (obvhs' own
/// test rejects −0.0 and lets rays slip through shared edges and polygon diagonals).
const EDGE_EPSILON: f32 = 2e-6;

impl RtTri {
    pub fn new(t: &Triangle) -> RtTri {
        RtTri { v0: t.v0, e1: t.v1 - t.v0, e2: t.v2 - t.v0 }
    }

    pub fn vertices(&self) -> [Vec3A; 3] {
        [self.v0, self.v0 + self.e1, self.v0 + self.e2]
    }

    /// Distance to the hit within (ray.tmin, ray.tmax], or infinity.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> f32 {
        let p = ray.direction.cross(self.e2);
        let det = self.e1.dot(p);
        if det == 0.0 {
            return f32::INFINITY;
        }
        let inv = 1.0 / det;
        let s = ray.origin - self.v0;
        let u = s.dot(p) * inv;
        let q = s.cross(self.e1);
        let v = ray.direction.dot(q) * inv;
        if u < -EDGE_EPSILON || v < -EDGE_EPSILON || u + v > 1.0 + EDGE_EPSILON {
            return f32::INFINITY;
        }
        let t = self.e2.dot(q) * inv;
        if t > ray.tmin && t <= ray.tmax { t } else { f32::INFINITY }
    }
}

/// One placed bottom level.
#[derive(Clone)]
pub struct Instance {
    pub blas: u32,
    /// Local → scene frame.
    pub to_scene: Affine3A,
    /// Scene frame → local.
    pub to_local: Affine3A,
    /// For normals: inverse transpose of the linear part.
    pub normal_matrix: Mat3A,
    /// Pure translation: rays need only be shifted, normals are unchanged.
    pub translation_only: bool,
    pub bounds: Aabb,
}

impl Instance {
    /// A scene-frame ray in the instance's local frame, over (r.tmin, tmax]. The direction is not
    /// renormalised, so distances along the ray are the scene frame's.
    #[inline]
    fn local_ray(&self, r: &Ray, tmax: f32) -> Ray {
        if self.translation_only {
            // Same direction, so the same inverse: no need to recompute it.
            Ray { origin: r.origin + self.to_local.translation, tmax, ..*r }
        } else {
            Ray::new(
                self.to_local.transform_point3a(r.origin),
                self.to_local.transform_vector3a(r.direction),
                r.tmin,
                tmax,
            )
        }
    }
}

/// How far back along the ray traversal starts. obvhs' CWBVH node test raises every child box's
/// entry distance to 1e-4 (`cwbvh::node::EPSILON`), so a box the ray leaves within 0.1 mm of its
/// origin is skipped: a path vertex within 0.1 mm of a wall (a floor point next to the wall it meets)
/// saw through that wall, and the irradiance cache, which gathers from millions of such vertices,
/// spread that light through closed rooms. Traversing from `origin − BACKOFF·dir` with tmin =
/// BACKOFF puts every surface at t ≥ 0 beyond the clamp and still ignores everything behind the
/// true origin.
pub(crate) const BACKOFF: f32 = 2.5e-4;

/// A ray over (0, tmax] of `origin + t·dir`, laid out for traversal (see [`BACKOFF`]): its
/// distances are the true ones plus BACKOFF.
#[inline]
pub(crate) fn traversal_ray(origin: Vec3A, dir: Vec3A, tmax: f32) -> Ray {
    Ray::new(origin - dir * BACKOFF, dir, BACKOFF, tmax + BACKOFF)
}

/// Up to this many instances, rays test the instances' boxes in turn instead of traversing
/// the top level.
const SMALL_TOP_LEVEL: usize = 8;

/// What a cached bottom level was built from.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum BlasKey {
    /// The shared bottom level of one layer's file meshes: (mesh, geometry revision) each.
    Group(Vec<(u32, u64)>),
    /// One mesh in its own frame: (mesh, geometry revision).
    Single(u32, u64),
}

/// Bottom levels kept between builds, with the world origin of each one's frame.
#[derive(Default)]
pub struct BlasCache {
    entries: std::collections::HashMap<BlasKey, (Arc<Blas>, DVec3)>,
}

impl BlasCache {
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// One layer's file meshes in a frame centred on their bounds (f64 → f32 after centring).
fn group_blas(scene: &Scene, members: &[(u32, u64)]) -> (Arc<Blas>, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for &(i, _) in members {
        let m = &scene.meshes[i as usize];
        for p in &m.positions {
            let w = m.local_origin + p.as_dvec3();
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    let origin = crate::scene::anchor(lo, hi);
    let mut tris = Vec::new();
    let mut mesh_of_tri = Vec::new();
    for &(i, _) in members {
        let m = &scene.meshes[i as usize];
        let local =
            |k: u32| -> Vec3A { (m.local_origin + m.positions[k as usize].as_dvec3() - origin).as_vec3().into() };
        for t in &m.triangles {
            tris.push(Triangle { v0: local(t[0]), v1: local(t[1]), v2: local(t[2]) });
            mesh_of_tri.push(i);
        }
    }
    (Arc::new(Blas::build(tris, mesh_of_tri)), origin)
}

/// Closest-hit record.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    pub instance: u32,
    /// Leaf slot in the instance's BLAS.
    pub slot: u32,
    /// Scene mesh, its material and flatness.
    pub mesh: u32,
    pub material: MaterialId,
    pub flat: bool,
}

pub struct Accel {
    pub blas: Vec<Arc<Blas>>,
    pub instances: Vec<Instance>,
    pub tlas: CwBvh,
    /// Per scene mesh: material and flatness (RADIANCE's SP_FLAT).
    pub mesh_material: Vec<MaterialId>,
    pub mesh_flat: Vec<bool>,
    /// World position of the scene frame's origin.
    pub center: DVec3,
    /// Largest extent of the scene (for epsilons and default radii).
    pub size: f32,
}

impl Accel {
    /// Build everything from a scene (live meshes on visible layers).
    pub fn build(scene: &Scene) -> Accel {
        Self::build_cached(scene, &mut BlasCache::default())
    }

    /// Build, reusing the bottom levels in `cache` whose geometry is unchanged: a layer toggle,
    /// a transform or a material swap only rebuilds the top level; a mesh replace rebuilds that
    /// mesh's bottom level (or its layer's shared one, for file geometry). The cache keeps only
    /// what this build used, so memory follows the scene.
    pub fn build_cached(scene: &Scene, cache: &mut BlasCache) -> Accel {
        let (lo, hi) = scene.bounds().unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let center = (lo + hi) * 0.5;
        let size = (hi - lo).max_element().max(1e-3) as f32;
        // File meshes at the identity transform share one bottom level per layer, which keeps
        // overlapping meshes (a room inside a ground plane) from being traversed one by one.
        let mut groups: std::collections::BTreeMap<u32, Vec<(u32, u64)>> = Default::default();
        let mut singles: Vec<(u32, u64)> = Vec::new();
        for (i, m) in scene.meshes.iter().enumerate() {
            if !scene.mesh_is_live(i) {
                continue;
            }
            if m.grouped && m.transform == glam::DMat4::IDENTITY {
                groups.entry(m.layer).or_default().push((i as u32, m.revision));
            } else {
                singles.push((i as u32, m.revision));
            }
        }
        let mut used = std::collections::HashMap::new();
        let mut blas = Vec::new();
        let mut placements: Vec<DAffine3> = Vec::new();
        for (_, members) in groups {
            let key = BlasKey::Group(members);
            let (b, origin) = cache.entries.remove(&key).unwrap_or_else(|| {
                let BlasKey::Group(members) = &key else { unreachable!() };
                group_blas(scene, members)
            });
            placements.push(DAffine3::from_translation(origin - center));
            blas.push(b.clone());
            used.insert(key, (b, origin));
        }
        for (i, revision) in singles {
            let key = BlasKey::Single(i, revision);
            let m = &scene.meshes[i as usize];
            let (b, origin) = cache
                .entries
                .remove(&key)
                .unwrap_or_else(|| (Arc::new(Blas::from_mesh(&m.positions, &m.triangles, i)), DVec3::ZERO));
            let t = DAffine3::from_mat4(m.transform);
            placements.push(DAffine3::from_translation(-center) * t * DAffine3::from_translation(m.local_origin));
            blas.push(b.clone());
            used.insert(key, (b, origin));
        }
        cache.entries = used;
        let mut accel = Accel {
            blas: Vec::new(),
            instances: Vec::new(),
            tlas: CwBvh::default(),
            mesh_material: scene.meshes.iter().map(|m| m.material).collect(),
            mesh_flat: scene.meshes.iter().map(|m| m.flat).collect(),
            center,
            size,
        };
        accel.set_instances(blas, placements);
        accel
    }

    /// Place bottom levels (local → scene frame, f64) and rebuild the top level.
    pub fn set_instances(&mut self, blas: Vec<Arc<Blas>>, placements: Vec<DAffine3>) {
        let mut instances = Vec::new();
        for (i, to_scene_d) in placements.iter().enumerate() {
            let to_scene =
                Affine3A::from_mat3_translation(to_scene_d.matrix3.as_mat3(), to_scene_d.translation.as_vec3());
            let to_local_d = to_scene_d.inverse();
            let to_local =
                Affine3A::from_mat3_translation(to_local_d.matrix3.as_mat3(), to_local_d.translation.as_vec3());
            let translation_only = to_scene_d.matrix3 == glam::DMat3::IDENTITY;
            let normal_matrix = to_local.matrix3.transpose();
            let b = &blas[i].local_bounds;
            let mut bounds = Aabb::empty();
            for k in 0..8 {
                let c = Vec3A::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                );
                bounds.extend(to_scene.transform_point3a(c));
            }
            instances.push(Instance { blas: i as u32, to_scene, to_local, normal_matrix, translation_only, bounds });
        }
        let aabbs: Vec<Aabb> = instances.iter().map(|i| i.bounds).collect();
        self.tlas =
            if aabbs.is_empty() { CwBvh::default() } else { build_tree(&aabbs, BvhBuildParams::medium_build()) };
        self.blas = blas;
        self.instances = instances;
    }

    /// World point → scene frame.
    pub fn to_frame(&self, p: DVec3) -> Vec3 {
        (p - self.center).as_vec3()
    }

    /// Closest hit along origin + t·dir for t in (0, tmax).
    #[inline]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        #[cfg(feature = "count-rays")]
        RAYS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if self.instances.is_empty() {
            return None;
        }
        if self.instances.len() == 1 && self.instances[0].translation_only {
            // One bottom level (all static geometry): skip the top level.
            let inst = &self.instances[0];
            let blas = &self.blas[inst.blas as usize];
            let local = traversal_ray(Vec3A::from(origin) + inst.to_local.translation, dir.into(), tmax);
            let mut h = RayHit::none();
            if !blas.bvh.ray_traverse(local, &mut h, |lr, slot| blas.triangles[slot].intersect(lr)) {
                return None;
            }
            let mesh = blas.mesh_of_slot[h.primitive_id as usize];
            return Some(Hit {
                t: h.t - BACKOFF,
                instance: 0,
                slot: h.primitive_id,
                mesh,
                material: self.mesh_material[mesh as usize],
                flat: self.mesh_flat[mesh as usize],
            });
        }
        let ray = traversal_ray(origin.into(), dir.into(), tmax);
        let tmax = ray.tmax;
        let mut best = Hit { t: tmax, instance: u32::MAX, slot: 0, mesh: 0, material: 0, flat: false };
        let in_instance = |inst_index: u32, r: &Ray, best: &mut Hit| -> f32 {
            let inst = &self.instances[inst_index as usize];
            let blas = &self.blas[inst.blas as usize];
            let local = inst.local_ray(r, best.t);
            let mut h = RayHit::none();
            if blas.bvh.ray_traverse(local, &mut h, |lr, slot| blas.triangles[slot].intersect(lr)) && h.t < best.t {
                best.t = h.t;
                best.instance = inst_index;
                best.slot = h.primitive_id;
                return h.t;
            }
            f32::INFINITY
        };
        if self.instances.len() <= SMALL_TOP_LEVEL {
            // A few instances (the static room and a host object or two): their boxes, nearest
            // first, cost less than a top-level traversal.
            let mut order = [(0.0f32, 0u32); SMALL_TOP_LEVEL];
            let mut n = 0;
            for (k, inst) in self.instances.iter().enumerate() {
                let t = inst.bounds.intersect_ray(&ray);
                if t < tmax {
                    let mut j = n;
                    while j > 0 && order[j - 1].0 > t {
                        order[j] = order[j - 1];
                        j -= 1;
                    }
                    order[j] = (t, k as u32);
                    n += 1;
                }
            }
            for &(t_box, k) in &order[..n] {
                if t_box >= best.t {
                    break;
                }
                in_instance(k, &ray, &mut best);
            }
        } else {
            let mut tlas_hit = RayHit::none();
            self.tlas
                .ray_traverse(ray, &mut tlas_hit, |r, id| in_instance(self.tlas.primitive_indices[id], r, &mut best));
        }
        if best.instance == u32::MAX {
            return None;
        }
        let mesh = self.blas[self.instances[best.instance as usize].blas as usize].mesh_of_slot[best.slot as usize];
        best.mesh = mesh;
        best.material = self.mesh_material[mesh as usize];
        best.flat = self.mesh_flat[mesh as usize];
        best.t -= BACKOFF;
        Some(best)
    }

    /// Unit geometric normal of a hit in the scene frame (winding orientation, not flipped).
    #[inline]
    pub fn normal(&self, hit: &Hit) -> Vec3 {
        self.normal_of(hit.instance, hit.slot)
    }

    #[inline]
    pub fn normal_of(&self, instance: u32, slot: u32) -> Vec3 {
        let inst = &self.instances[instance as usize];
        let n = self.blas[inst.blas as usize].normals[slot as usize];
        if inst.translation_only { n } else { Vec3::from(inst.normal_matrix * Vec3A::from(n)).normalize_or_zero() }
    }

    /// A shadow query in one traversal: `visit(mesh, instance, slot, t)` is called for surfaces
    /// along the segment (in no particular order) and returns true for an opaque one, which ends
    /// the query. Returns true when nothing opaque was found.
    #[inline]
    pub fn unoccluded<F: FnMut(u32, u32, u32, f32) -> bool>(
        &self,
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        mut visit: F,
    ) -> bool {
        #[cfg(feature = "count-rays")]
        SHADOWS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut clear = true;
        let mut one = |inst_index: u32, r: &Ray| {
            let inst = &self.instances[inst_index as usize];
            let blas = &self.blas[inst.blas as usize];
            let local = inst.local_ray(r, r.tmax);
            blas.bvh.ray_traverse_miss(local, |lr, slot| {
                let t = blas.triangles[slot].intersect(lr);
                if t.is_finite() && visit(blas.mesh_of_slot[slot], inst_index, slot as u32, t - BACKOFF) {
                    t
                } else {
                    f32::INFINITY
                }
            })
        };
        let ray = traversal_ray(origin.into(), dir.into(), tmax);
        let tmax = ray.tmax;
        if self.instances.len() == 1 {
            return one(0, &ray);
        }
        if self.instances.len() <= SMALL_TOP_LEVEL {
            return self
                .instances
                .iter()
                .enumerate()
                .all(|(k, inst)| inst.bounds.intersect_ray(&ray) >= tmax || one(k as u32, &ray));
        }
        self.tlas.ray_traverse_anyhit(ray, |r, id| {
            if clear {
                clear = one(self.tlas.primitive_indices[id], r);
            }
        });
        clear
    }

    /// A triangle's vertices in the scene frame.
    pub fn triangle_world(&self, instance: u32, slot: u32) -> [Vec3; 3] {
        let inst = &self.instances[instance as usize];
        let t = &self.blas[inst.blas as usize].triangles[slot as usize];
        t.vertices().map(|v| Vec3::from(inst.to_scene.transform_point3a(v)))
    }
}

/// Number of closest-hit queries (only counted with the `count-rays` feature).
#[cfg(feature = "count-rays")]
pub static RAYS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
/// Number of shadow queries (`unoccluded`; only counted with the `count-rays` feature).
#[cfg(feature = "count-rays")]
pub static SHADOWS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// (closest-hit, shadow) queries so far (with the `count-rays` feature).
#[cfg(feature = "count-rays")]
pub fn ray_counts() -> (u64, u64) {
    use std::sync::atomic::Ordering::Relaxed;
    (RAYS.load(Relaxed), SHADOWS.load(Relaxed))
}

/// Offset a point off a surface along its normal far enough that a ray leaving it cannot hit the same
/// surface (Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection", RT Gems ch. 6).
#[inline]
pub fn offset_point(p: Vec3, n: Vec3) -> Vec3 {
    const ORIGIN: f32 = 1.0 / 32.0;
    const FLOAT_SCALE: f32 = 1.0 / 65536.0;
    const INT_SCALE: f32 = 256.0;
    let of = (n * INT_SCALE).to_array().map(|x| x as i32);
    let pi = [0, 1, 2].map(|k| {
        let bits = p[k].to_bits() as i32;
        f32::from_bits((bits + if p[k] < 0.0 { -of[k] } else { of[k] }) as u32)
    });
    let mut out = Vec3::ZERO;
    for k in 0..3 {
        out[k] = if p[k].abs() < ORIGIN { p[k] + FLOAT_SCALE * n[k] } else { pi[k] };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deepest node of a CWBVH (the root at depth 1).
    fn depth(bvh: &CwBvh) -> usize {
        let parents = bvh.compute_parents();
        (0..bvh.nodes.len())
            .map(|mut i| {
                let mut d = 1;
                while i != 0 {
                    i = parents[i] as usize;
                    d += 1;
                }
                d
            })
            .max()
            .unwrap_or(0)
    }

    fn quads(corners: impl Iterator<Item = Vec3>) -> Vec<Triangle> {
        corners
            .flat_map(|c| {
                let v = |x: f32, y: f32| (c + Vec3::new(x, y, 0.0)).into();
                [
                    Triangle { v0: v(0., 0.), v1: v(1., 0.), v2: v(1., 2.) },
                    Triangle { v0: v(0., 0.), v1: v(1., 2.), v2: v(0., 2.) },
                ]
            })
            .collect()
    }

    /// A regular array of equal quads and copies at one place (what `xform -a` makes) build trees
    /// as shallow as irregular geometry's. Without tie-breaking PLOC paired one node per pass and
    /// the array's tree was a chain thousands of nodes deep (and its build quadratic).
    #[test]
    fn regular_arrays_build_balanced_trees() {
        let n = 20_000;
        let line = quads((0..n).map(|i| Vec3::new(2.0 * i as f32, 0.0, 0.0)));
        let stacked = quads((0..n).map(|i| Vec3::new((i % 26) as f32, 0.0, 0.0)));
        for (name, tris) in [("line", line), ("stacked", stacked)] {
            let count = tris.len();
            let blas = Blas::build(tris, vec![0; count]);
            let d = depth(&blas.bvh);
            // 40,000 triangles, two per leaf, eight children a node: 5 levels when perfectly balanced.
            assert!(d <= 24, "{name}: tree {d} nodes deep");
        }
    }
}
