//! Plain `#[repr(C)]` records for uploading the acceleration structure and rays to the GPU engine.
//! The CWBVH nodes themselves (obvhs `CwBvhNode`, 80 bytes) are already GPU-ready.

use super::Accel;

/// A triangle as the GPU reads it: vertices in the instance's local frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuTriangle {
    pub v0: [f32; 4],
    pub v1: [f32; 4],
    pub v2: [f32; 4],
}

/// An instance: scene-to-local transform (3 rows of a 3×4 matrix) and BLAS offsets (materials are
/// per triangle, through the mesh of each leaf slot).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuInstance {
    pub to_local: [[f32; 4]; 3],
    pub node_offset: u32,
    pub triangle_offset: u32,
    pub material: u32,
    pub flags: u32,
}

/// A ray and its payload slot, as the wavefront kernels pass it between stages.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuRay {
    pub origin: [f32; 3],
    pub tmax: f32,
    pub direction: [f32; 3],
    pub pixel: u32,
    pub throughput: [f32; 3],
    pub depth: u32,
}

const _: () = assert!(std::mem::size_of::<GpuTriangle>() == 48);
const _: () = assert!(std::mem::size_of::<GpuInstance>() == 64);
const _: () = assert!(std::mem::size_of::<GpuRay>() == 48);
const _: () = assert!(std::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>() == 80);

/// Flatten triangles and instances into GPU records.
pub fn flatten(accel: &Accel) -> (Vec<GpuTriangle>, Vec<GpuInstance>) {
    let mut tris = Vec::new();
    let mut offsets = Vec::new();
    let mut node_offsets = Vec::new();
    let mut nodes = 0u32;
    for b in &accel.blas {
        offsets.push(tris.len() as u32);
        node_offsets.push(nodes);
        nodes += b.bvh.nodes.len() as u32;
        for t in &b.triangles {
            let [v0, v1, v2] = t.vertices();
            tris.push(GpuTriangle {
                v0: [v0.x, v0.y, v0.z, 0.0],
                v1: [v1.x, v1.y, v1.z, 0.0],
                v2: [v2.x, v2.y, v2.z, 0.0],
            });
        }
    }
    let inst = accel
        .instances
        .iter()
        .map(|i| {
            let m = i.to_local.matrix3;
            let t = i.to_local.translation;
            GpuInstance {
                to_local: [
                    [m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x],
                    [m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y],
                    [m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z],
                ],
                node_offset: node_offsets[i.blas as usize],
                triangle_offset: offsets[i.blas as usize],
                material: 0,
                flags: 0,
            }
        })
        .collect();
    (tris, inst)
}
