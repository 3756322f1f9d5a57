//! The daylight-coefficient kernel's driver (`shaders/coefficients.wgsl`): the CPU engine's
//! [`daylight_coefficients`](crate::annual::coefficients::daylight_coefficients) on the GPU, with
//! the same paths (sampler keys (seed, sensor, sample index)) and the same estimator.
//!
//! The kernel is the sensor kernel's megakernel with the integrator's sky hook set to tally
//! (`FLAG_SKY_TALLY`): every sky term goes into the patch of its direction. Layout: one sensor
//! row per sensor of a block, accumulated on the device across the block's dispatches by u32
//! atomics on 64-bit fixed-point sums (32 fraction bits), read back once per block. Why that
//! and not one partial row per workgroup reduced by a second pass: a partial row is
//! patches × 6 floats (3.5 KB at MF 1, 55 KB at MF 4) per 64 paths, most of it zeros, since a
//! path records a handful of terms; writing and reducing them costs more memory traffic than
//! the few atomics a path makes, and it does not fit workgroup memory at MF 4. Integer atomics
//! also make the sums independent of the order invocations finish in, so a run is repeatable
//! bit for bit. Rounding to 2^-32 per term is far below the coefficients' noise (a patch's
//! coefficient is a sum of thousands of terms of order 10⁻³–10⁰).

use super::context::Gpu;
use super::scene::{self, FLAG_SKY_MIXTURE, FLAG_SKY_TALLY};
use super::sensors::{CHUNK, CHUNKS_PER_DISPATCH, entry, pipeline, read_back, uniform};
use super::shaders::Stage;
use crate::annual::skymtx::PatchBasis;
use crate::error::{Error, ErrorKind, Result};
use crate::trace::{PreparedScene, TraceSettings};
use glam::Vec3;
use std::sync::atomic::{AtomicBool, Ordering};

/// u32 words per (sensor, patch): total then indirect RGB, each a (low, high) pair.
const WORDS_PER_PATCH: usize = 12;
/// Words before the first row: word 0 is set when a traversal stack overflowed.
const HEADER_WORDS: usize = 4;
/// The accumulator of one sensor block is at most this many bytes (and within the adapter's
/// binding limits): 256 MiB holds ~5,600 sensors at MF 1 and ~2,400 at MF 4.
const MAX_BLOCK_BYTES: u64 = 256 << 20;
/// Dispatches between waits for the device, at which progress is reported and cancel checked.
const DISPATCHES_PER_WAIT: usize = 16;
/// Sky bands the band table holds (7·MF + 1 ≤ 256: MF ≤ 36, above the CPU's 32).
const MAX_BANDS: usize = 256;

/// The coefficients of every sensor (row-major sensor × patch, as
/// [`DaylightCoefficients`](crate::annual::coefficients::DaylightCoefficients)): total, indirect.
pub type Rows = (Vec<[f32; 3]>, Vec<[f32; 3]>);

/// Daylight coefficients on `gpu` for sensors given in the scene's frame (position, unit
/// normal), `samples` paths each with sampler seed `seed`, Reinhart subdivision `mf`. The
/// arguments were checked by the caller. `progress` gets the fraction done; `cancel` is
/// checked between groups of dispatches.
#[allow(clippy::too_many_arguments)]
pub fn daylight_coefficients_on(
    gpu: &Gpu,
    scene: &PreparedScene,
    sensors: &[(Vec3, Vec3)],
    mf: u32,
    samples: u32,
    seed: u32,
    trace: &TraceSettings,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<Rows> {
    const WHAT: &str = "the daylight-coefficient kernel";
    if sensors.len() > u32::MAX as usize {
        return Err(Error::invalid(format!("{} sensors: at most 2^32 on the GPU engine", sensors.len())));
    }
    let basis = PatchBasis::new(mf)?;
    let patches = basis.count();
    let bands = 7 * mf as usize + 1;
    if bands > MAX_BANDS {
        return Err(Error::invalid(format!("daylight coefficients on the GPU: MF {mf} is over 36")));
    }
    let mut rec = scene::build(scene, trace, seed)?;
    // Tracer::for_uniform_sky with PatchTally: no scene sources, the sky tallied per patch
    // (portal sampling stays as `build` set it from the settings).
    rec.params.n_distant = 0;
    rec.params.n_lights = 0;
    rec.params.flags = (rec.params.flags & !FLAG_SKY_MIXTURE) | FLAG_SKY_TALLY;

    let row_bytes = (patches * WORDS_PER_PATCH * 4) as u64;
    let limit = gpu.limits.max_buffer_size.min(gpu.limits.max_storage_buffer_binding_size).min(MAX_BLOCK_BYTES);
    let header = (HEADER_WORDS * 4) as u64;
    let block = (limit.saturating_sub(header) / row_bytes).clamp(1, sensors.len().max(1) as u64) as usize;
    let acc_bytes = header + block as u64 * row_bytes;
    gpu.check_buffer("the daylight-coefficient rows", acc_bytes)?;

    let pipeline = pipeline(
        gpu,
        Stage::DaylightCoefficients,
        &Stage::DaylightCoefficients.source(),
        rec.specialization().constants(),
    )?;
    let params = uniform(gpu, "GPU parameters", std::mem::size_of::<scene::Params>() as u64)?;
    gpu.queue.write_buffer(&params, 0, bytemuck::bytes_of(&rec.params));
    let [nodes, tris, instances, meshes, materials, tables] = rec.upload_buffers(gpu)?;
    let sensor_data: Vec<[f32; 4]> =
        sensors.iter().flat_map(|(p, n)| [[p.x, p.y, p.z, 0.0], [n.x, n.y, n.z, 0.0]]).collect();
    let sensor_buf = gpu.storage("the sensors", bytemuck::cast_slice(&sensor_data))?;
    let make = |what: &str, usage| {
        gpu.scoped(what, || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(what),
                size: acc_bytes,
                usage,
                mapped_at_creation: false,
            })
        })
    };
    let acc = make(
        "the daylight-coefficient rows",
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    )?;
    let readback =
        make("the daylight-coefficient read-back", wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)?;
    let chunk_table = uniform(gpu, "the chunk table", 4096 * 16)?;
    let band_table = uniform(gpu, "the sky band table", (MAX_BANDS * 16) as u64)?;
    let band_rows: Vec<[u32; 4]> =
        (0..bands).map(|r| [basis.patches_below(r) as u32, basis.band_count(r) as u32, 0, 0]).collect();
    gpu.queue.write_buffer(&band_table, 0, bytemuck::cast_slice(&band_rows));
    let layout = pipeline.get_bind_group_layout(0);
    let bind_group = gpu.scoped("the daylight-coefficient kernel's bindings", || {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("coefficients"),
            layout: &layout,
            entries: &[
                entry(0, &params),
                entry(1, &nodes),
                entry(2, &tris),
                entry(3, &instances),
                entry(4, &meshes),
                entry(5, &materials),
                entry(6, &tables),
                entry(7, &sensor_buf),
                entry(8, &acc),
                entry(9, &chunk_table),
                entry(10, &band_table),
            ],
        })
    })?;

    let chunks_per_sensor = samples.div_ceil(CHUNK) as usize;
    let total_dispatches: usize = (0..sensors.len())
        .step_by(block)
        .map(|first| ((sensors.len() - first).min(block) * chunks_per_sensor).div_ceil(CHUNKS_PER_DISPATCH))
        .sum();
    let mut dispatched = 0usize;
    let mut total = vec![[0f32; 3]; sensors.len() * patches];
    let mut indirect = vec![[0f32; 3]; sensors.len() * patches];
    let scale = 1.0 / f64::from(samples);
    if sensors.is_empty() {
        progress(1.0);
    }
    for first in (0..sensors.len()).step_by(block) {
        let last = (first + block).min(sensors.len());
        let cancelled = || {
            Error::new(
                ErrorKind::Cancelled,
                format!("daylight coefficients cancelled after {first} of {} sensors", sensors.len()),
            )
        };
        if cancel.load(Ordering::Relaxed) {
            return Err(cancelled());
        }
        let chunks: Vec<[u32; 4]> = (first..last)
            .flat_map(|s| (0..samples).step_by(CHUNK as usize).map(move |k| [s as u32, k, CHUNK.min(samples - k), 0]))
            .collect();
        gpu.scoped(WHAT, || {
            let mut enc = gpu.device.create_command_encoder(&Default::default());
            enc.clear_buffer(&acc, 0, None);
            gpu.queue.submit([enc.finish()]);
        })?;
        for (d, batch) in chunks.chunks(CHUNKS_PER_DISPATCH).enumerate() {
            gpu.scoped(WHAT, || {
                let mut table: Vec<[u32; 4]> = Vec::with_capacity(batch.len() + 1);
                table.push([first as u32, patches as u32, mf, 0]);
                table.extend_from_slice(batch);
                gpu.queue.write_buffer(&chunk_table, 0, bytemuck::cast_slice(&table));
                let mut enc = gpu.device.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(&pipeline);
                    pass.set_bind_group(0, &bind_group, &[]);
                    pass.dispatch_workgroups(batch.len() as u32, 1, 1);
                }
                gpu.queue.submit([enc.finish()]);
            })?;
            dispatched += 1;
            if (d + 1) % DISPATCHES_PER_WAIT == 0 {
                gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| {
                    Error::gpu(format!("{WHAT}: waiting for the GPU failed on {}: {e}", gpu.describe()))
                })?;
                gpu.check(WHAT)?;
                progress(dispatched as f64 / total_dispatches.max(1) as f64);
                if cancel.load(Ordering::Relaxed) {
                    return Err(cancelled());
                }
            }
        }
        let bytes = header + (last - first) as u64 * row_bytes;
        gpu.scoped(WHAT, || {
            let mut enc = gpu.device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(&acc, 0, &readback, 0, bytes);
            gpu.queue.submit([enc.finish()]);
        })?;
        let v4 = read_back(gpu, &readback, bytes, WHAT)?;
        let words: &[u32] = bytemuck::cast_slice(&v4);
        if words[0] != 0 {
            return Err(Error::gpu(format!(
                "{WHAT}: a BVH traversal stack overflowed on {} (the tree is deeper than the kernel's stack)",
                gpu.describe()
            )));
        }
        let fixed = |w: &[u32]| (f64::from(w[1]) * 4294967296.0 + f64::from(w[0])) / 4294967296.0 * scale;
        for (r, row) in words[HEADER_WORDS..].chunks_exact(patches * WORDS_PER_PATCH).enumerate() {
            let base = (first + r) * patches;
            for (p, w) in row.chunks_exact(WORDS_PER_PATCH).enumerate() {
                let rgb = |o: usize| [fixed(&w[o..]) as f32, fixed(&w[o + 2..]) as f32, fixed(&w[o + 4..]) as f32];
                total[base + p] = rgb(0);
                indirect[base + p] = rgb(6);
            }
        }
        progress(dispatched as f64 / total_dispatches.max(1) as f64);
    }
    Ok((total, indirect))
}
