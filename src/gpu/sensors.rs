//! The sensor irradiance kernel's driver: uploads the scene and sensors once per call, then
//! evaluates each refinement round's work (sensor, first sample, count) in chunks of 64 samples,
//! one workgroup each, at most [`CHUNKS_PER_DISPATCH`] per dispatch.

use super::context::Gpu;
use super::scene::{self, SceneRecords};
use super::shaders::Stage;
use crate::error::{Error, Result};
use crate::trace::PreparedScene;
use crate::trace::sensors::SensorOptions;
use glam::Vec3;

/// Samples per workgroup (the kernel's workgroup size).
pub const CHUNK: u32 = 64;
/// Workgroups per dispatch: 1024 × 64 = 65,536 paths, a few milliseconds of a current GPU on the
/// sample office, well inside the ~50 ms that keeps clear of Windows' driver watchdog (and
/// within the chunk table's 4095 entries).
pub const CHUNKS_PER_DISPATCH: usize = 1024;
/// Chunks per read-back (bounds the sums buffer: 32 bytes a chunk).
const CHUNKS_PER_READBACK: usize = 1 << 18;

/// The sums of one work item: RGB irradiance, lux, lux².
pub type Sums = [f64; 5];

/// A scene and its sensors on the device, with the kernel ready.
pub struct SensorKernel<'g> {
    gpu: &'g Gpu,
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    chunk_table: wgpu::Buffer,
    sums: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// Build a compute pipeline for `stage` from `source` (the stage's own, or a test's) with the
/// overridable `constants` (a path-tracing stage's [`Specialization::constants`], else none),
/// turning shader errors into messages that name the file and line (`traverse.wgsl:12:5: ...`).
pub fn pipeline(gpu: &Gpu, stage: Stage, source: &str, constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline> {
    let module = shader_module(gpu, stage, source)?;
    entry_pipeline(gpu, &module, stage.entry_point(), None, constants)
}

/// Compile `source` for `stage` (see [`pipeline`] for the errors).
pub fn shader_module(gpu: &Gpu, stage: Stage, source: &str) -> Result<wgpu::ShaderModule> {
    let what = format!("GPU stage {}", stage.entry_point());
    gpu.check(&what)?;
    let validation = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = gpu.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(stage.entry_point()),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    if let Some(e) = pollster::block_on(validation.pop()) {
        let info = pollster::block_on(module.get_compilation_info());
        let own = source == stage.source();
        let messages: Vec<String> = info
            .messages
            .iter()
            .map(|m| match &m.location {
                Some(l) => {
                    let line = l.line_number as usize;
                    let place = match super::shaders::stage_file_at(stage, line).filter(|_| own) {
                        Some((file, n)) => format!("{file}:{n}"),
                        None => format!("line {line}"),
                    };
                    format!("{place}:{}: {}", l.line_position, m.message)
                }
                None => m.message.clone(),
            })
            .collect();
        let detail = if messages.is_empty() { e.to_string() } else { messages.join("; ") };
        return Err(Error::gpu(format!("{what}: shader error on {}: {detail}", gpu.describe())));
    }
    Ok(module)
}

/// The pipeline of entry point `entry` of a compiled module, with `layout` (None: derived from
/// the bindings that entry point uses).
pub fn entry_pipeline(
    gpu: &Gpu,
    module: &wgpu::ShaderModule,
    entry: &str,
    layout: Option<&wgpu::PipelineLayout>,
    constants: &[(&str, f64)],
) -> Result<wgpu::ComputePipeline> {
    gpu.scoped(&format!("GPU stage {entry}"), || {
        gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout,
            module,
            entry_point: Some(entry),
            // Every stage writes its workgroup memory before reading it (the sensors' partial
            // sums, the pattern interpreter's slots), so wgpu's zeroing pass at each dispatch's
            // start would only cost time (and keep pattern.wgsl's slots alive where
            // CAL_PATTERNS compiles the interpreter away).
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                zero_initialize_workgroup_memory: false,
            },
            cache: None,
        })
    })
}

pub(crate) fn uniform(gpu: &Gpu, what: &str, size: u64) -> Result<wgpu::Buffer> {
    gpu.scoped(what, || {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(what),
            size,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })
}

pub(crate) fn entry(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }
}

impl<'g> SensorKernel<'g> {
    /// Upload `scene` and the sensors (scene-frame position, unit direction).
    pub fn new(
        gpu: &'g Gpu,
        scene: &PreparedScene,
        sensors: &[(Vec3, Vec3)],
        options: &SensorOptions,
    ) -> Result<SensorKernel<'g>> {
        let rec: SceneRecords = scene::build(scene, &options.trace, options.seed)?;
        let pipeline = pipeline(
            gpu,
            Stage::SensorIrradiance,
            &Stage::SensorIrradiance.source(),
            rec.specialization().constants(),
        )?;
        let params = uniform(gpu, "GPU parameters", std::mem::size_of::<scene::Params>() as u64)?;
        gpu.queue.write_buffer(&params, 0, bytemuck::bytes_of(&rec.params));
        let [nodes, tris, instances, meshes, materials, tables] = rec.upload_buffers(gpu)?;
        let sensor_data: Vec<[f32; 4]> =
            sensors.iter().flat_map(|(p, n)| [[p.x, p.y, p.z, 0.0], [n.x, n.y, n.z, 0.0]]).collect();
        let sensor_buf = gpu.storage("the sensors", bytemuck::cast_slice(&sensor_data))?;
        let sums_size = (CHUNKS_PER_READBACK * 32) as u64;
        gpu.check_buffer("the sensor sums", sums_size)?;
        let sums = gpu.scoped("the sensor sums", || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sums"),
                size: sums_size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        })?;
        let readback = gpu.scoped("the sensor read-back", || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: sums_size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        })?;
        let chunk_table = uniform(gpu, "the chunk table", 4096 * 16)?;
        let layout = pipeline.get_bind_group_layout(0);
        let bind_group = gpu.scoped("the sensor kernel's bindings", || {
            gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("sensors"),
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
                    entry(8, &sums),
                    entry(9, &chunk_table),
                ],
            })
        })?;
        Ok(SensorKernel { gpu, pipeline, bind_group, chunk_table, sums, readback })
    }

    /// Trace `work` (sensor, first sample index, sample count) and return each item's sums.
    pub fn run(&self, work: &[(usize, u32, u32)]) -> Result<Vec<Sums>> {
        let mut chunks: Vec<(usize, [u32; 4])> = Vec::new();
        for (k, &(sensor, start, count)) in work.iter().enumerate() {
            let mut done = 0;
            while done < count {
                let n = (count - done).min(CHUNK);
                chunks.push((k, [sensor as u32, start + done, n, 0]));
                done += n;
            }
        }
        let mut out = vec![[0.0f64; 5]; work.len()];
        for group in chunks.chunks(CHUNKS_PER_READBACK) {
            let sums = self.run_group(group)?;
            for ((k, _), s) in group.iter().zip(sums) {
                for c in 0..5 {
                    out[*k][c] += s[c];
                }
            }
        }
        Ok(out)
    }

    fn run_group(&self, group: &[(usize, [u32; 4])]) -> Result<Vec<Sums>> {
        let gpu = self.gpu;
        let bytes = (group.len() * 32) as u64;
        gpu.scoped("the sensor kernel", || {
            for (d, batch) in group.chunks(CHUNKS_PER_DISPATCH).enumerate() {
                let mut table: Vec<[u32; 4]> = Vec::with_capacity(batch.len() + 1);
                table.push([(d * CHUNKS_PER_DISPATCH) as u32, 0, 0, 0]);
                table.extend(batch.iter().map(|(_, c)| *c));
                gpu.queue.write_buffer(&self.chunk_table, 0, bytemuck::cast_slice(&table));
                let mut enc = gpu.device.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(&self.pipeline);
                    pass.set_bind_group(0, &self.bind_group, &[]);
                    pass.dispatch_workgroups(batch.len() as u32, 1, 1);
                }
                gpu.queue.submit([enc.finish()]);
            }
            let mut enc = gpu.device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(&self.sums, 0, &self.readback, 0, bytes);
            gpu.queue.submit([enc.finish()]);
        })?;
        let v4 = read_back(gpu, &self.readback, bytes, "the sensor kernel")?;
        let values: Vec<[f32; 8]> =
            v4.chunks(2).map(|c| [c[0][0], c[0][1], c[0][2], c[0][3], c[1][0], c[1][1], c[1][2], c[1][3]]).collect();
        if values.iter().any(|v| v[5] > 0.0) {
            return Err(Error::gpu(format!(
                "the sensor kernel: a BVH traversal stack overflowed on {} (the tree is deeper than the kernel's stack)",
                gpu.describe()
            )));
        }
        Ok(values.iter().map(|v| [v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64, v[4] as f64]).collect())
    }
}

/// The first draws of the sample sequence for each (seed, key, index, _) in `keys`, traced by
/// the `sampler_check` stage: two vec4 per key, (2D pair, 1D, 1D) then, after twelve more pairs,
/// (2D pair, 1D, 0). For tests comparing the kernels' sequences with the CPU engine's.
pub fn sampler_check(gpu: &Gpu, keys: &[[u32; 4]]) -> Result<Vec<[f32; 4]>> {
    let pipeline = pipeline(gpu, Stage::SamplerCheck, &Stage::SamplerCheck.source(), &[])?;
    let keys_buf = gpu.storage("sampler keys", bytemuck::cast_slice(keys))?;
    let values = run_check(gpu, &pipeline, &[(0, &keys_buf)], 1, keys.len(), 2, "the sampler check")?;
    Ok(values[..keys.len() * 2].to_vec())
}

/// One dispatch of a test stage's `pipeline` over `n` items (64 a workgroup): `inputs` bound at
/// their bindings, an output of `per_item` vec4s an item at binding `out`, which is read back.
pub(crate) fn run_check(
    gpu: &Gpu,
    pipeline: &wgpu::ComputePipeline,
    inputs: &[(u32, &wgpu::Buffer)],
    out: u32,
    n: usize,
    per_item: usize,
    what: &str,
) -> Result<Vec<[f32; 4]>> {
    let bytes = (n.max(1) * per_item * 16) as u64;
    let make = |usage| {
        gpu.scoped(what, || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        })
    };
    let results = make(wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC)?;
    let readback = make(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)?;
    let layout = pipeline.get_bind_group_layout(0);
    gpu.scoped(what, || {
        let mut entries: Vec<wgpu::BindGroupEntry> = inputs.iter().map(|&(b, buf)| entry(b, buf)).collect();
        entries.push(entry(out, &results));
        let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &layout,
            entries: &entries,
        });
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(64).max(1), 1, 1);
        }
        enc.copy_buffer_to_buffer(&results, 0, &readback, 0, bytes);
        gpu.queue.submit([enc.finish()]);
    })?;
    read_back(gpu, &readback, bytes, what)
}

/// Map `buffer`'s first `bytes` and copy them out as vec4s.
pub(crate) fn read_back(gpu: &Gpu, buffer: &wgpu::Buffer, bytes: u64, what: &str) -> Result<Vec<[f32; 4]>> {
    Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&read_back_bytes(gpu, buffer, bytes, what)?).to_vec())
}

/// Map the first `bytes` of a mappable `buffer` (its copies submitted) and copy them out.
pub(crate) fn read_back_bytes(gpu: &Gpu, buffer: &wgpu::Buffer, bytes: u64, what: &str) -> Result<Vec<u8>> {
    let slice = buffer.slice(0..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::gpu(format!("{what}: waiting for the GPU failed on {}: {e}", gpu.describe())))?;
    gpu.check(what)?;
    match rx.recv() {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(Error::gpu(format!("{what}: reading results failed: {e}"))),
        Err(_) => return Err(Error::gpu(format!("{what}: the GPU never returned its results"))),
    }
    let values = {
        let view = slice.get_mapped_range().map_err(|e| Error::gpu(format!("{what}: reading results failed: {e}")))?;
        view.to_vec()
    };
    buffer.unmap();
    Ok(values)
}
