//! The render kernel's driver (`shaders/render.wgsl`): passes of one sample per pixel, traced
//! and accumulated on the device, read back once when the caller asks for the image.
//!
//! What each pass computes is the CPU renderer's [`Renderer::pass`] (src/render/renderer.rs):
//! the same sampler keys (seed, pixel index, pass), the same jittered point per pixel, RADIANCE's
//! `viewray` for every view type (-vtv, -vtl, -vth, -vta, -vts, -vtc), the sensor kernel's path
//! integrator for the radiance along the ray (`radiance_sample` in integrator.wgsl), and the
//! sun pixels' exact sun term (found by the CPU renderer's scan, once per camera, then traced on
//! the device every pass with the CPU's choice of sub-pixel directions). Per-pixel sums of
//! radiance and of luminance² stay on the device, so the image's per-pixel variance (for the
//! glare standard errors) costs no read-back per pass.
//!
//! What the CPU renderer does that this kernel does not (yet):
//! - the sunlit-patch strategy and its per-pass sun landings (as in the sensor kernel: its MIS
//!   partner weight is 1, which keeps the estimate unbiased; sunlit floors are noisier per pass);
//! - the block preview of [`Renderer::pass_in_blocks`] (a session's frame 0): not offered here;
//! - scenes the GPU engine refuses as a whole (antimatter, planar mirrors with a sun, patterns it
//!   lacks: see src/gpu/scene.rs): [`RenderKernel::new`] fails with a GPU or unsupported error,
//!   on which `--engine auto` renders on the CPU engine instead.

use super::context::Gpu;
use super::scene::{self, SceneRecords};
use super::sensors::{entry, entry_pipeline, read_back, shader_module, uniform};
use super::shaders::{RENDER_ACCUMULATE, RENDER_SUNS, Stage};
use crate::error::{Error, Result};
use crate::image::ViewType;
use crate::render::renderer::SunPixel;
use crate::render::{Accumulation, Camera, Renderer};
use crate::trace::PreparedScene;
use crate::trace::integrator::TraceSettings;
use std::sync::Arc;

/// Side of the square tiles one dispatch traces. 256² = 65,536 paths, the sensor kernel's
/// paths per dispatch (1024 workgroups × 64). Chosen from the budget rather than measured on a
/// GPU (none was available): the acceptance target of a 512² frame in ≤ 10 ms on an H100 is
/// 4 such dispatches of ≤ 2.5 ms, so a GPU 20× slower than that target still stays inside the
/// ~50 ms that Windows' driver watchdog allows. On lavapipe (2 shared CPU cores) a 256² tile
/// of the sample office takes 10–25 s (BENCHMARKS.md §10); lavapipe has no watchdog.
pub const TILE: usize = 256;

/// The camera as `render.wgsl` reads it (its `Camera`).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct CameraRecord {
    vp: [f32; 4],
    vdir: [f32; 4],
    hvec: [f32; 4],
    vvec: [f32; 4],
    shift: [f32; 4],
    size: [u32; 4],
    suns: [u32; 4],
}

/// One dispatch's tile and pass (`render.wgsl`'s `Tile`).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct TileRecord {
    area: [u32; 4],
    pass_no: [u32; 4],
}

fn view_type_code(t: ViewType) -> u32 {
    match t {
        ViewType::Perspective => 0,
        ViewType::Parallel => 1,
        ViewType::Hemispherical => 2,
        ViewType::Angular => 3,
        ViewType::Planisphere => 4,
        ViewType::Cylindrical => 5,
    }
}

/// The sun pixels as `render.wgsl`'s `suns` buffer: per distinct pixel (pixel, first record,
/// records), then per record (first direction, directions) and radiance × coverage, then the
/// directions. Returns (buffer words, pixel count, record offset, direction offset).
fn sun_table(suns: &[SunPixel]) -> (Vec<[u32; 4]>, u32, u32, u32) {
    let mut order: Vec<usize> = (0..suns.len()).collect();
    order.sort_by_key(|&k| suns[k].pixel);
    let mut groups: Vec<[u32; 4]> = Vec::new();
    let mut records: Vec<[u32; 4]> = Vec::new();
    let mut dirs: Vec<[u32; 4]> = Vec::new();
    for (r, &k) in order.iter().enumerate() {
        let sp = &suns[k];
        match groups.last_mut() {
            Some(g) if g[0] == sp.pixel as u32 => g[2] += 1,
            _ => groups.push([sp.pixel as u32, r as u32, 1, 0]),
        }
        let add = sp.radiance * sp.coverage;
        records.push([dirs.len() as u32, sp.dirs.len() as u32, 0, 0]);
        records.push([add.x.to_bits(), add.y.to_bits(), add.z.to_bits(), 0]);
        dirs.extend(sp.dirs.iter().map(|d| [d.x.to_bits(), d.y.to_bits(), d.z.to_bits(), 0]));
    }
    let n = groups.len() as u32;
    let record_off = n;
    let dir_off = n + records.len() as u32;
    let mut words = groups;
    words.extend(records);
    words.extend(dirs);
    (words, n, record_off, dir_off)
}

/// Storage (`rw`: read-write) or uniform binding `b` for a compute shader.
fn layout_entry(b: u32, kind: Binding) -> wgpu::BindGroupLayoutEntry {
    let ty = match kind {
        Binding::Uniform => wgpu::BufferBindingType::Uniform,
        Binding::Read => wgpu::BufferBindingType::Storage { read_only: true },
        Binding::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
    };
    wgpu::BindGroupLayoutEntry {
        binding: b,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

#[derive(Clone, Copy)]
enum Binding {
    Uniform,
    Read,
    ReadWrite,
}

/// A pipeline with its own bind group.
struct Bound {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
}

/// A camera's render on the device: the scene, the sun pixels and the per-pixel sums.
pub struct RenderKernel {
    gpu: Arc<Gpu>,
    camera: Camera,
    sample: Bound,
    suns: Option<Bound>,
    n_sun_pixels: u32,
    accumulate: Bound,
    tile: wgpu::Buffer,
    pass_rgb: wgpu::Buffer,
    sums: wgpu::Buffer,
    overflows: wgpu::Buffer,
    passes: u32,
}

impl RenderKernel {
    /// Upload `scene` and `camera`'s sun pixels (scanned here, as [`Renderer::new`] does) and
    /// compile the stage. The sample sequences are the CPU renderer's for `seed`.
    pub fn new(
        gpu: Arc<Gpu>,
        scene: &PreparedScene,
        camera: &Camera,
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<RenderKernel> {
        let suns = Renderer::new(scene, *camera, trace, seed).sun_pixels();
        Self::with_sun_pixels(gpu, scene, camera, trace, seed, &suns)
    }

    /// [`RenderKernel::new`] with sun pixels already found for this scene and camera (a
    /// session keeps them across frames: [`Renderer::sun_pixels`]).
    pub fn with_sun_pixels(
        gpu: Arc<Gpu>,
        scene: &PreparedScene,
        camera: &Camera,
        trace: &TraceSettings,
        seed: u32,
        suns: &[SunPixel],
    ) -> Result<RenderKernel> {
        let (w, h) = (camera.width, camera.height);
        if (w * h) as u64 >= u32::MAX as u64 {
            return Err(Error::invalid(format!("picture {w}×{h}: too many pixels for the GPU engine")));
        }
        let rec: SceneRecords = scene::build(scene, trace, seed)?;
        let g = &*gpu;
        let module = shader_module(g, Stage::Render, &Stage::Render.source())?;

        let params = uniform(g, "GPU parameters", std::mem::size_of::<scene::Params>() as u64)?;
        g.queue.write_buffer(&params, 0, bytemuck::bytes_of(&rec.params));
        let nodes = g.storage("the BVH nodes", bytemuck::cast_slice(&rec.nodes))?;
        let tris = g.storage("the triangles", bytemuck::cast_slice(&rec.tris))?;
        let instances = g.storage("the instances", bytemuck::cast_slice(&rec.instances))?;
        let meshes = g.storage("the meshes", bytemuck::cast_slice(&rec.meshes))?;
        let materials = g.storage("the materials", bytemuck::cast_slice(&rec.materials))?;
        let tables = g.storage("the source tables", bytemuck::cast_slice(&rec.tables))?;

        let (sun_words, n_sun_pixels, record_off, dir_off) = sun_table(suns);
        let sun_buf = g.storage("the sun pixels", bytemuck::cast_slice(&sun_words))?;
        let f = &camera.frame;
        let vp = scene.accel.to_frame(f.view.vp);
        let cam = CameraRecord {
            vp: [vp.x, vp.y, vp.z, f.view.vo as f32],
            vdir: [f.vdir.x as f32, f.vdir.y as f32, f.vdir.z as f32, f.view.vh as f32],
            hvec: [f.hvec.x as f32, f.hvec.y as f32, f.hvec.z as f32, f.view.vv as f32],
            vvec: [f.vvec.x as f32, f.vvec.y as f32, f.vvec.z as f32, f.hn2 as f32],
            shift: [f.view.vs as f32, f.view.vl as f32, f.vn2 as f32, 0.0],
            size: [w as u32, h as u32, view_type_code(f.view.kind), suns.is_empty() as u32],
            suns: [n_sun_pixels, record_off, dir_off, 0],
        };
        let camera_buf = uniform(g, "the camera", std::mem::size_of::<CameraRecord>() as u64)?;
        g.queue.write_buffer(&camera_buf, 0, bytemuck::bytes_of(&cam));
        let tile = uniform(g, "the tile", std::mem::size_of::<TileRecord>() as u64)?;

        let device_buffer = |what: &str, size: u64, usage: wgpu::BufferUsages| {
            g.check_buffer(what, size)?;
            g.scoped(what, || {
                g.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(what),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            })
        };
        let pixels = (w * h) as u64;
        let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let pass_rgb = device_buffer("the pass image", pixels * 16, rw)?;
        let sums = device_buffer("the per-pixel sums", pixels * 32, rw)?;
        let overflows = device_buffer("the overflow count", 16, rw)?;

        // Explicit layouts, one per entry point, each within WebGPU's default of 8 storage
        // buffers per stage (all of render.wgsl's bindings together are 10).
        use Binding::*;
        let scene_bindings = [
            (0, Uniform, &params),
            (1, Read, &nodes),
            (2, Read, &tris),
            (3, Read, &instances),
            (4, Read, &meshes),
            (5, Read, &materials),
            (6, Read, &tables),
        ];
        let bound = |entry_point: &str, list: &[(u32, Binding, &wgpu::Buffer)]| -> Result<Bound> {
            g.scoped(&format!("GPU stage {entry_point}'s bindings"), || {
                let entries: Vec<_> = list.iter().map(|&(b, k, _)| layout_entry(b, k)).collect();
                let layout = g.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(entry_point),
                    entries: &entries,
                });
                let pl = g.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(entry_point),
                    bind_group_layouts: &[Some(&layout)],
                    immediate_size: 0,
                });
                let bind_group = g.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(entry_point),
                    layout: &layout,
                    entries: &list.iter().map(|&(b, _, buf)| entry(b, buf)).collect::<Vec<_>>(),
                });
                (pl, bind_group)
            })
            .and_then(|(pl, bind_group)| {
                Ok(Bound { pipeline: entry_pipeline(g, &module, entry_point, Some(&pl))?, bind_group })
            })
        };
        let mut list = scene_bindings.to_vec();
        list.extend([(7, Uniform, &camera_buf), (8, Uniform, &tile), (9, ReadWrite, &pass_rgb)]);
        let sample = bound(Stage::Render.entry_point(), &list)?;
        let suns_bound = if n_sun_pixels > 0 {
            list.push((11, Read, &sun_buf));
            Some(bound(RENDER_SUNS, &list)?)
        } else {
            None
        };
        let accumulate = bound(
            RENDER_ACCUMULATE,
            &[
                (7, Uniform, &camera_buf),
                (8, Uniform, &tile),
                (9, ReadWrite, &pass_rgb),
                (10, ReadWrite, &sums),
                (12, ReadWrite, &overflows),
            ],
        )?;
        let kernel = RenderKernel {
            gpu: gpu.clone(),
            camera: *camera,
            sample,
            suns: suns_bound,
            n_sun_pixels,
            accumulate,
            tile,
            pass_rgb,
            sums,
            overflows,
            passes: 0,
        };
        kernel.clear()?;
        Ok(kernel)
    }

    /// The device this kernel runs on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Passes accumulated since the start (or the last [`RenderKernel::clear`]).
    pub fn passes(&self) -> u32 {
        self.passes
    }

    /// Forget all passes (after a view or scene change the caller makes a new kernel).
    pub fn clear_passes(&mut self) -> Result<()> {
        self.passes = 0;
        self.clear()
    }

    fn clear(&self) -> Result<()> {
        let g = &*self.gpu;
        g.scoped("clearing the render's sums", || {
            let mut enc = g.device.create_command_encoder(&Default::default());
            enc.clear_buffer(&self.sums, 0, None);
            enc.clear_buffer(&self.overflows, 0, None);
            g.queue.submit([enc.finish()]);
        })
    }

    /// The tiles of the picture: (first column, first row, end column, end row).
    fn tiles(&self) -> Vec<[u32; 4]> {
        let (w, h) = (self.camera.width, self.camera.height);
        let mut out = Vec::new();
        for y0 in (0..h).step_by(TILE) {
            for x0 in (0..w).step_by(TILE) {
                out.push([x0 as u32, y0 as u32, (x0 + TILE).min(w) as u32, (y0 + TILE).min(h) as u32]);
            }
        }
        out
    }

    /// One dispatch of `bound` per tile (or one of `groups` workgroups when `groups` is given),
    /// each in its own submission so that no dispatch runs longer than one tile's paths.
    fn dispatch(&self, bound: &Bound, pass: u32, groups: Option<u32>) {
        let g = &*self.gpu;
        let areas = match groups {
            Some(_) => vec![[0, 0, 0, 0]],
            None => self.tiles(),
        };
        for area in areas {
            let rec = TileRecord { area, pass_no: [pass, 0, 0, 0] };
            g.queue.write_buffer(&self.tile, 0, bytemuck::bytes_of(&rec));
            let mut enc = g.device.create_command_encoder(&Default::default());
            {
                let mut cp = enc.begin_compute_pass(&Default::default());
                cp.set_pipeline(&bound.pipeline);
                cp.set_bind_group(0, &bound.bind_group, &[]);
                match groups {
                    Some(n) => cp.dispatch_workgroups(n, 1, 1),
                    None => cp.dispatch_workgroups((area[2] - area[0]).div_ceil(8), (area[3] - area[1]).div_ceil(8), 1),
                }
            }
            g.queue.submit([enc.finish()]);
        }
    }

    /// Trace pass number `pass` into the device's pass image (samples and sun pixels).
    fn trace(&self, pass: u32) {
        self.dispatch(&self.sample, pass, None);
        if let Some(suns) = &self.suns {
            self.dispatch(suns, pass, Some(self.n_sun_pixels.div_ceil(64)));
        }
    }

    /// Wait for the device to finish what was submitted.
    fn wait(&self, what: &str) -> Result<()> {
        let g = &*self.gpu;
        g.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::gpu(format!("{what}: waiting for the GPU failed on {}: {e}", g.describe())))?;
        g.check(what)
    }

    /// Trace the next pass (number [`RenderKernel::passes`]) and add it to the sums on the
    /// device; returns when the device has finished it (so that time budgets hold).
    pub fn pass(&mut self) -> Result<()> {
        let pass = self.passes;
        self.gpu.scoped("the render kernel", || {
            self.trace(pass);
            self.dispatch(&self.accumulate, pass, None);
        })?;
        self.wait("the render kernel")?;
        self.passes += 1;
        Ok(())
    }

    /// Trace pass number `pass` alone and read it back: one radiance sample (W/sr/m² RGB) per
    /// pixel, rows from the top, as [`Renderer::pass`] returns it. Nothing is accumulated (for
    /// a caller that accumulates on the host, as a session does today).
    pub fn pass_image(&self, pass: u32) -> Result<Vec<[f32; 3]>> {
        self.gpu.scoped("the render kernel", || self.trace(pass))?;
        let px = self.read("the render kernel's pass image", &self.pass_rgb, (self.pixels() * 16) as u64)?;
        if px.iter().any(|p| p[3] != 0.0) {
            return Err(self.overflow_error());
        }
        Ok(px.iter().map(|p| [p[0], p[1], p[2]]).collect())
    }

    fn pixels(&self) -> usize {
        self.camera.width * self.camera.height
    }

    fn overflow_error(&self) -> Error {
        Error::gpu(format!(
            "the render kernel: a BVH traversal stack overflowed on {} (the tree is deeper than the kernel's stack)",
            self.gpu.describe()
        ))
    }

    /// Copy `bytes` of `buffer` to a mappable buffer and read them as vec4s.
    fn read(&self, what: &str, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<[f32; 4]>> {
        let g = &*self.gpu;
        let readback = g.scoped(what, || {
            let rb = g.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(what),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut enc = g.device.create_command_encoder(&Default::default());
            enc.copy_buffer_to_buffer(buffer, 0, &rb, 0, bytes);
            g.queue.submit([enc.finish()]);
            rb
        })?;
        read_back(g, &readback, bytes, what)
    }

    /// The passes so far as an [`Accumulation`] (one read-back of the per-pixel sums).
    pub fn accumulation(&self) -> Result<Accumulation> {
        let what = "the render kernel's sums";
        let overflow = self.read(what, &self.overflows, 16)?;
        if overflow[0][0].to_bits() != 0 {
            return Err(self.overflow_error());
        }
        let v = self.read(what, &self.sums, (self.pixels() * 32) as u64)?;
        // Kahan sums: the value is the sum less its compensation.
        let exact = |s: f32, c: f32| s as f64 - c as f64;
        let sum: Vec<[f64; 3]> =
            v.chunks(2).map(|p| [exact(p[0][0], p[1][0]), exact(p[0][1], p[1][1]), exact(p[0][2], p[1][2])]).collect();
        let sum_lum_sq: Vec<f64> = v.chunks(2).map(|p| exact(p[0][3], p[1][3])).collect();
        Ok(Accumulation::from_sums(self.camera.width, self.camera.height, self.passes, sum, sum_lum_sq))
    }
}
