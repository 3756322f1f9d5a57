//! Two-level acceleration structure: one bottom-level BVH (obvhs CWBVH) per mesh in the mesh's local
//! frame, and a top-level BVH over instances. Rays are traced in a scene frame centred on the scene
//! (f64 origin kept aside), so geometry far from the world origin keeps its precision.
//! A layer toggle, transform or material change rebuilds only the top level (`refit_instances`).

pub mod gpu_layout;

use crate::scene::{MaterialId, Scene};
use glam::{Affine3A, DAffine3, DVec3, Mat3A, Vec3, Vec3A};
use obvhs::{
    BvhBuildParams,
    aabb::Aabb,
    cwbvh::{CwBvh, builder::build_cwbvh, builder::build_cwbvh_from_tris},
    ray::{Ray, RayHit},
    triangle::Triangle,
};
use std::sync::Arc;
use std::time::Duration;

/// A mesh's triangles in BVH order, with their geometric normals.
pub struct Blas {
    pub bvh: CwBvh,
    /// Triangles in leaf order (`bvh.primitive_indices` applied), so traversal indexes them directly.
    pub triangles: Vec<Triangle>,
    /// Unit geometric normals (local frame), same order.
    pub normals: Vec<Vec3>,
    /// Original triangle index for each leaf slot.
    pub original: Vec<u32>,
    pub local_bounds: Aabb,
}

impl Blas {
    pub fn build(positions: &[Vec3], triangles: &[[u32; 3]]) -> Blas {
        let tris: Vec<Triangle> = triangles
            .iter()
            .map(|t| Triangle {
                v0: positions[t[0] as usize].into(),
                v1: positions[t[1] as usize].into(),
                v2: positions[t[2] as usize].into(),
            })
            .collect();
        let bvh = build_cwbvh_from_tris(&tris, BvhBuildParams::medium_build(), &mut Duration::default());
        let ordered: Vec<Triangle> = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
        let normals = ordered
            .iter()
            .map(|t| Vec3::from((t.v1 - t.v0).cross(t.v2 - t.v0)).normalize_or_zero())
            .collect();
        let mut local_bounds = Aabb::empty();
        for t in &tris {
            local_bounds = local_bounds.union(&t.aabb());
        }
        Blas { original: bvh.primitive_indices.clone(), bvh, triangles: ordered, normals, local_bounds }
    }
}

/// One placed mesh.
#[derive(Clone)]
pub struct Instance {
    pub mesh: u32,
    pub material: MaterialId,
    pub flat: bool,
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

/// Closest-hit record.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f32,
    pub instance: u32,
    /// Leaf slot in the instance's BLAS.
    pub slot: u32,
}

pub struct Accel {
    pub blas: Vec<Arc<Blas>>,
    pub instances: Vec<Instance>,
    pub tlas: CwBvh,
    /// World position of the scene frame's origin.
    pub center: DVec3,
    /// Largest extent of the scene (for epsilons and default radii).
    pub size: f32,
}

impl Accel {
    /// Build everything from a scene (all meshes visible).
    pub fn build(scene: &Scene) -> Accel {
        let blas: Vec<Arc<Blas>> = scene.meshes.iter().map(|m| Arc::new(Blas::build(&m.positions, &m.triangles))).collect();
        Self::with_blas(scene, blas, &|_| true)
    }

    /// Build the top level over existing bottom levels (one per scene mesh, same order).
    pub fn with_blas(scene: &Scene, blas: Vec<Arc<Blas>>, visible: &dyn Fn(usize) -> bool) -> Accel {
        let (lo, hi) = scene.bounds().unwrap_or((DVec3::ZERO, DVec3::ZERO));
        let center = (lo + hi) * 0.5;
        let size = (hi - lo).max_element().max(1e-3) as f32;
        let mut instances = Vec::new();
        for (i, m) in scene.meshes.iter().enumerate() {
            if !visible(i) || m.triangles.is_empty() {
                continue;
            }
            // local → world: T·(o + p); scene frame subtracts the centre. Composed in f64.
            let t = DAffine3::from_mat4(m.transform);
            let to_scene_d = DAffine3::from_translation(-center) * t * DAffine3::from_translation(m.local_origin);
            let to_scene = Affine3A::from_mat3_translation(to_scene_d.matrix3.as_mat3(), to_scene_d.translation.as_vec3());
            let to_local_d = to_scene_d.inverse();
            let to_local = Affine3A::from_mat3_translation(to_local_d.matrix3.as_mat3(), to_local_d.translation.as_vec3());
            let translation_only = to_scene_d.matrix3 == glam::DMat3::IDENTITY;
            let normal_matrix = Mat3A::from(to_local.matrix3).transpose();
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
            instances.push(Instance {
                mesh: i as u32,
                material: m.material,
                flat: m.flat,
                to_scene,
                to_local,
                normal_matrix,
                translation_only,
                bounds,
            });
        }
        let aabbs: Vec<Aabb> = instances.iter().map(|i| i.bounds).collect();
        let tlas = if aabbs.is_empty() {
            CwBvh::default()
        } else {
            build_cwbvh(&aabbs, BvhBuildParams::medium_build(), &mut Duration::default())
        };
        Accel { blas, instances, tlas, center, size }
    }

    /// World point → scene frame.
    pub fn to_frame(&self, p: DVec3) -> Vec3 {
        (p - self.center).as_vec3()
    }

    /// Closest hit along origin + t·dir for t in (0, tmax).
    #[inline]
    pub fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        if self.instances.is_empty() {
            return None;
        }
        let ray = Ray::new(origin.into(), dir.into(), 0.0, tmax);
        let mut best = Hit { t: tmax, instance: u32::MAX, slot: 0 };
        let mut tlas_hit = RayHit::none();
        self.tlas.ray_traverse(ray, &mut tlas_hit, |r, id| {
            let inst_index = self.tlas.primitive_indices[id];
            let inst = &self.instances[inst_index as usize];
            let blas = &self.blas[inst.mesh as usize];
            let local = if inst.translation_only {
                Ray::new(r.origin + inst.to_local.translation, r.direction, 0.0, r.tmax)
            } else {
                Ray::new(
                    inst.to_local.transform_point3a(r.origin),
                    inst.to_local.transform_vector3a(r.direction),
                    0.0,
                    r.tmax,
                )
            };
            let mut h = RayHit::none();
            if blas.bvh.ray_traverse(local, &mut h, |lr, slot| blas.triangles[slot].intersect(lr)) && h.t < best.t {
                best = Hit { t: h.t, instance: inst_index, slot: h.primitive_id };
                return h.t;
            }
            f32::INFINITY
        });
        if best.instance == u32::MAX { None } else { Some(best) }
    }

    /// Unit geometric normal of a hit in the scene frame (winding orientation, not flipped).
    #[inline]
    pub fn normal(&self, hit: &Hit) -> Vec3 {
        let inst = &self.instances[hit.instance as usize];
        let n = self.blas[inst.mesh as usize].normals[hit.slot as usize];
        if inst.translation_only { n } else { Vec3::from(inst.normal_matrix * Vec3A::from(n)).normalize_or_zero() }
    }

    /// Area of a hit triangle in the scene frame.
    pub fn triangle_world(&self, instance: u32, slot: u32) -> [Vec3; 3] {
        let inst = &self.instances[instance as usize];
        let t = &self.blas[inst.mesh as usize].triangles[slot as usize];
        [t.v0, t.v1, t.v2].map(|v| Vec3::from(inst.to_scene.transform_point3a(v)))
    }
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
