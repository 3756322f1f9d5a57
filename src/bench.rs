//! Raw ray-throughput benchmark on the binary inputs the Embree benchmark reads
//! (`bench/embree/README.md`): a triangle soup and a ray list. Same rays, same checksum.

use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::material::{Material, Normal, NormalKind};
use crate::scene::{ModifierDef, Scene, rad::mesh_from_triangles};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;

fn read_u32_prefixed_f32(path: &Path, per_item: usize, what: &str) -> Result<Vec<f32>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(format!("{}: cannot read {what}: {e}", path.display())))?;
    if bytes.len() < 4 {
        return Err(Error::parse(format!("{}: {what} file is truncated (no count)", path.display())));
    }
    let n = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as usize;
    let need = 4 + n * per_item * 4;
    if bytes.len() < need {
        return Err(Error::parse(format!(
            "{}: {what} file is truncated: {n} items need {need} bytes, file has {}",
            path.display(),
            bytes.len()
        )));
    }
    Ok(bytes[4..need].chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

/// Build a one-mesh scene from a triangle soup (world coordinates).
pub fn scene_from_soup(v: &[f32]) -> Scene {
    let mut scene = Scene::new();
    let m = Material::Normal(Normal::new(NormalKind::Plastic, Vec3::splat(0.5), 0.0, 0.0, 0.0, 0.0));
    scene.define_modifier("bench", ModifierDef::Material { material: m, parent: None }, "bench".into());
    let id = scene.resolve_material("bench").ok().flatten().unwrap_or(0);
    let tris: Vec<[DVec3; 3]> = v
        .chunks_exact(9)
        .map(|t| {
            [
                DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64),
                DVec3::new(t[3] as f64, t[4] as f64, t[5] as f64),
                DVec3::new(t[6] as f64, t[7] as f64, t[8] as f64),
            ]
        })
        .collect();
    if let Some(mesh) = mesh_from_triangles("soup".into(), &tris, id, true) {
        scene.meshes.push(mesh);
    }
    scene
}

fn trace_all(accel: &Accel, rays: &[f32], parallel: bool) -> (u64, f64) {
    let one = |r: &[f32]| -> (u64, f64) {
        let o = accel.to_frame(DVec3::new(r[0] as f64, r[1] as f64, r[2] as f64));
        let d = Vec3::new(r[3], r[4], r[5]);
        match accel.intersect(o, d, f32::INFINITY) {
            Some(h) => (1, h.t as f64),
            None => (0, 0.0),
        }
    };
    if parallel {
        rays.par_chunks(6 * 1024)
            .map(|c| c.chunks_exact(6).map(one).fold((0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1)))
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    } else {
        rays.chunks_exact(6).map(one).fold((0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    v[v.len() / 2]
}

/// Print JSON: triangles, rays, build time, Mrays/s on one thread and on all threads, checksum.
pub fn trace_benchmark(mesh: &Path, rays_path: &Path, repeats: usize) -> Result<()> {
    let soup = read_u32_prefixed_f32(mesh, 9, "triangle")?;
    let rays = read_u32_prefixed_f32(rays_path, 6, "ray")?;
    let scene = scene_from_soup(&soup);
    let t0 = Instant::now();
    let accel = Accel::build(&scene);
    let build_ms = t0.elapsed().as_secs_f64() * 1e3;
    let n_rays = rays.len() / 6;
    let repeats = repeats.max(1);
    let mut single = Vec::new();
    let mut all = Vec::new();
    let mut checksum = (0, 0.0);
    for _ in 0..repeats {
        let t = Instant::now();
        checksum = trace_all(&accel, &rays, false);
        single.push(n_rays as f64 / t.elapsed().as_secs_f64() / 1e6);
        let t = Instant::now();
        trace_all(&accel, &rays, true);
        all.push(n_rays as f64 / t.elapsed().as_secs_f64() / 1e6);
    }
    // Through serde_json, so that a non-finite figure prints as null rather than invalid JSON.
    let round = |x: f64, digits: i32| {
        let k = 10f64.powi(digits);
        (x * k).round() / k
    };
    let line = serde_json::json!({
        "tracer": "solstice",
        "triangles": soup.len() / 9,
        "rays": n_rays,
        "build_ms": round(build_ms, 1),
        "threads": rayon::current_num_threads(),
        "mrays_per_s_1thread_median": round(median(single), 3),
        "mrays_per_s_all_median": round(median(all), 3),
        "hits": checksum.0,
        "hit_t_sum": round(checksum.1, 3),
    });
    println!("{line}");
    Ok(())
}
