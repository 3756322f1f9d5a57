//! The render kernel's driver (`shaders/render.wgsl`): passes of one sample per pixel, traced
//! and accumulated on the device, read back once when the caller asks for the image.
//!
//! What each pass computes is the CPU renderer's [`Renderer::pass`] (src/render/renderer.rs):
//! the same sampler keys (seed, pixel index, pass), the same jittered point per pixel, RADIANCE's
//! `viewray` for every view type (-vtv, -vtl, -vth, -vta, -vts, -vtc), the sensor kernel's path
//! integrator for the radiance along the ray (`radiance_sample` in integrator.wgsl), and the
//! sun pixels' exact sun term, straight through glass and as the sun's image in a plane mirror
//! (found by the CPU renderer's scan, once per camera, then traced on the device every pass with
//! the CPU's choice of sub-pixel directions). Per-pixel sums of radiance and of luminance² stay
//! on the device, so the image's per-pixel variance (for the glare standard errors) costs no
//! read-back per pass. [`RenderKernel::preview_image`] is
//! [`Renderer::pass_in_blocks`] with direct light only (a session's frame 0).
//!
//! Three lifetimes, so that a session's edit costs an upload and never a shader compile:
//! - [`RenderPipelines`]: the shader module's pipelines and layouts, compiled once per device
//!   (kept in the [`Gpu`]; seconds on a GPU driver, tens of seconds on lavapipe);
//! - [`GpuScene`]: one scene snapshot's records on the device (one per edit);
//! - [`RenderKernel`]: one camera of a scene: camera, sun pixels, pass image, sums, bind groups.
//!
//! Each pass's sunlit patch draws from the CPU renderer's set of sun landings for that pass,
//! traced on the host ([`crate::render::renderer::pass_landings`]) and uploaded (binding 13),
//! so both engines trace the same paths.
//!
//! What the CPU renderer does that this kernel does not (yet):
//! - scenes the GPU engine refuses as a whole (patterns it lacks: see
//!   src/gpu/scene.rs): [`RenderKernel::new`] fails
//!   with a GPU or unsupported error, on which `--engine auto` renders on the CPU engine instead.

use super::context::Gpu;
use super::display::{DisplayKernel, DisplayMap};
use super::scene::{self, SceneRecords};
use super::sensors::{entry, entry_pipeline, read_back, shader_module, uniform};
use super::shaders::{RENDER_ACCUMULATE, RENDER_PREVIEW, RENDER_SAMPLE, RENDER_SUNS, Specialization, Stage};
use crate::error::{Error, Result};
use crate::image::ViewType;
use crate::render::renderer::{SUN_LANDINGS_PER_PASS, SunPixel};
use crate::render::{Accumulation, Camera, Renderer};
use crate::trace::PreparedScene;
use crate::trace::integrator::{SunLandings, TraceSettings};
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

/// One dispatch's tile and pass (`render.wgsl`'s `Tile`): pass number, pixels per invocation
/// along each side, whether the pass has a set of sun landings (1) or traces them per vertex (0).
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
/// records), then per record (first direction, directions, mirror plane + 1 or 0 for the sun seen
/// straight through glass, the sun's distant-source index) and radiance × coverage, then the
/// directions. `sun_sources`: each sun's distant-source index, in `Environment::suns` order.
/// Returns (buffer words, pixel count, record offset, direction offset).
fn sun_table(suns: &[SunPixel], sun_sources: &[u32]) -> (Vec<[u32; 4]>, u32, u32, u32) {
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
        let (plane, sun) = match sp.mirror {
            Some(m) => (m.plane as u32 + 1, sun_sources[m.sun]),
            None => (0, 0),
        };
        records.push([dirs.len() as u32, sp.dirs.len() as u32, plane, sun]);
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

/// The render stage compiled for one device, once per [`Gpu`] ([`Gpu::compiled`]): the shader
/// module's pipelines and their bind-group layouts. Explicit layouts, one per binding set, each
/// within WebGPU's default of 8 storage buffers per stage (all of render.wgsl's bindings
/// together are 10); `render_sample` and `render_preview` share one.
pub struct RenderPipelines {
    /// Bindings 0–9 and 13: the scene, the camera, the tile, the pass image, the sun landings.
    sample_layout: wgpu::BindGroupLayout,
    /// Bindings 0–9 and 11 (the sun pixels).
    suns_layout: wgpu::BindGroupLayout,
    /// Bindings 7–10 and 12: camera, tile, pass image, sums, overflow count.
    accumulate_layout: wgpu::BindGroupLayout,
    sample: wgpu::ComputePipeline,
    preview: wgpu::ComputePipeline,
    suns: wgpu::ComputePipeline,
    accumulate: wgpu::ComputePipeline,
}

use Binding::*;
const SCENE_BINDINGS: [(u32, Binding); 7] =
    [(0, Uniform), (1, Read), (2, Read), (3, Read), (4, Read), (5, Read), (6, Read)];
const FRAME_BINDINGS: [(u32, Binding); 3] = [(7, Uniform), (8, Uniform), (9, ReadWrite)];
const SUN_BINDING: (u32, Binding) = (11, Read);
/// The pass's sun landings: `render_sample` and `render_preview` only (with the sun pixels
/// `render_suns` would exceed the 8 storage buffers).
const LANDING_BINDING: (u32, Binding) = (13, Read);
const ACCUMULATE_BINDINGS: [(u32, Binding); 5] =
    [(7, Uniform), (8, Uniform), (9, ReadWrite), (10, ReadWrite), (12, ReadWrite)];

impl RenderPipelines {
    /// The render stage of `gpu` specialized as `spec`, compiled on the first call on this device
    /// and shared after it.
    pub fn of(gpu: &Gpu, spec: Specialization) -> Result<Arc<RenderPipelines>> {
        let key = if spec.cal_patterns { "render (.cal patterns)" } else { "render" };
        gpu.compiled(key, |g| RenderPipelines::compile(g, spec))
    }

    /// Compile the render stage for `g` (what [`RenderPipelines::of`] does once per device).
    pub fn compile(g: &Gpu, spec: Specialization) -> Result<RenderPipelines> {
        let constants = spec.constants();
        let module = shader_module(g, Stage::Render, &Stage::Render.source())?;
        let layout = |name: &str, list: &[(u32, Binding)]| {
            g.scoped(&format!("GPU stage {name}'s bindings"), || {
                let entries: Vec<_> = list.iter().map(|&(b, k)| layout_entry(b, k)).collect();
                let bgl = g.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(name),
                    entries: &entries,
                });
                let pl = g.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(name),
                    bind_group_layouts: &[Some(&bgl)],
                    immediate_size: 0,
                });
                (bgl, pl)
            })
        };
        let frame_list: Vec<_> = SCENE_BINDINGS.iter().chain(&FRAME_BINDINGS).copied().collect();
        let mut sample_list = frame_list.clone();
        sample_list.push(LANDING_BINDING);
        let mut suns_list = frame_list;
        suns_list.push(SUN_BINDING);
        let (sample_layout, sample_pl) = layout(RENDER_SAMPLE, &sample_list)?;
        let (suns_layout, suns_pl) = layout(RENDER_SUNS, &suns_list)?;
        let (accumulate_layout, accumulate_pl) = layout(RENDER_ACCUMULATE, &ACCUMULATE_BINDINGS)?;
        Ok(RenderPipelines {
            sample: entry_pipeline(g, &module, RENDER_SAMPLE, Some(&sample_pl), constants)?,
            preview: entry_pipeline(g, &module, RENDER_PREVIEW, Some(&sample_pl), constants)?,
            suns: entry_pipeline(g, &module, RENDER_SUNS, Some(&suns_pl), constants)?,
            accumulate: entry_pipeline(g, &module, RENDER_ACCUMULATE, Some(&accumulate_pl), constants)?,
            sample_layout,
            suns_layout,
            accumulate_layout,
        })
    }
}

/// One scene snapshot on the device: its records uploaded once, shared by every camera and
/// frame of that snapshot (an edit makes a new one: an upload, no shader compile). Two
/// parameter blocks: the trace settings as given, and the same with direct light only (a
/// session's frame-0 preview).
pub struct GpuScene {
    gpu: Arc<Gpu>,
    params: wgpu::Buffer,
    params_direct: wgpu::Buffer,
    /// BVH nodes, triangles, instances, meshes, materials, source tables (bindings 1–6).
    buffers: [wgpu::Buffer; 6],
    /// World position of the scene frame's origin (`Accel::to_frame`): cameras are placed in
    /// the scene frame.
    center: glam::DVec3,
    /// Each sun's distant-source index, in `Environment::suns` order (a sun pixel's mirror
    /// image names its sun in that order).
    sun_sources: Vec<u32>,
    /// The render stage's variant for this scene.
    pub specialization: Specialization,
}

impl GpuScene {
    /// Flatten `scene` with `trace`'s settings and the sampler seed `seed` and upload it to `gpu`.
    /// Errors: a scene the GPU engine refuses (Unsupported or Gpu), buffers over the adapter's
    /// limits, GPU validation or out-of-memory errors.
    pub fn upload(gpu: Arc<Gpu>, scene: &PreparedScene, trace: &TraceSettings, seed: u32) -> Result<Arc<GpuScene>> {
        let rec: SceneRecords = scene::build(scene, trace, seed)?;
        let g = &*gpu;
        let params_size = std::mem::size_of::<scene::Params>() as u64;
        let params = uniform(g, "GPU parameters", params_size)?;
        g.queue.write_buffer(&params, 0, bytemuck::bytes_of(&rec.params));
        let direct = scene::Params { flags: rec.params.flags | scene::FLAG_DIRECT_ONLY, ..rec.params };
        let params_direct = uniform(g, "GPU parameters (direct only)", params_size)?;
        g.queue.write_buffer(&params_direct, 0, bytemuck::bytes_of(&direct));
        let buffers = rec.upload_buffers(g)?;
        let sun_sources = scene.env.sun_indices().map(|i| i as u32).collect();
        Ok(Arc::new(GpuScene {
            gpu,
            params,
            params_direct,
            buffers,
            center: scene.accel.center,
            sun_sources,
            specialization: rec.specialization(),
        }))
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Bindings 0–6 with the full (`direct_only` false) or the direct-only parameters.
    fn bindings(&self, direct_only: bool) -> Vec<(u32, &wgpu::Buffer)> {
        let params = if direct_only { &self.params_direct } else { &self.params };
        let mut v = vec![(0, params)];
        v.extend(self.buffers.iter().enumerate().map(|(k, b)| (k as u32 + 1, b)));
        v
    }
}

/// A camera's render on the device: the scene, the sun pixels and the per-pixel sums.
pub struct RenderKernel {
    scene: Arc<GpuScene>,
    pipelines: Arc<RenderPipelines>,
    camera: Camera,
    /// Bindings for `render_sample` and `render_suns` with the full parameters, and for
    /// `render_preview` with the direct-only ones.
    sample: wgpu::BindGroup,
    preview: wgpu::BindGroup,
    suns: Option<wgpu::BindGroup>,
    n_sun_pixels: u32,
    accumulate: wgpu::BindGroup,
    tile: wgpu::Buffer,
    pass_rgb: wgpu::Buffer,
    sums: wgpu::Buffer,
    overflows: wgpu::Buffer,
    /// A pass's sun landings (`SunLandings::gpu_records`), room for every sun's full set.
    landings: wgpu::Buffer,
    passes: u32,
    /// The display made from the sums (made at the first display call).
    display: parking_lot::Mutex<Option<Arc<DisplayKernel>>>,
    /// Set by [`RenderKernel::fail_next_pass`] (tests of what a GPU failure mid-image does).
    fail_next: std::sync::atomic::AtomicBool,
}

impl RenderKernel {
    /// Upload `scene` and `camera`'s sun pixels (scanned here, as [`Renderer::new`] does) and
    /// compile the stage (once per device). The sample sequences are the CPU renderer's for `seed`.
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

    /// [`RenderKernel::new`] with sun pixels already found for this scene and camera
    /// ([`Renderer::sun_pixels`]).
    pub fn with_sun_pixels(
        gpu: Arc<Gpu>,
        scene: &PreparedScene,
        camera: &Camera,
        trace: &TraceSettings,
        seed: u32,
        suns: &[SunPixel],
    ) -> Result<RenderKernel> {
        Self::for_scene(GpuScene::upload(gpu, scene, trace, seed)?, camera, suns)
    }

    /// A render of `camera` of a scene already on the device (a session keeps one [`GpuScene`]
    /// per snapshot and makes a kernel per view): buffers for the camera, the sun pixels and
    /// the per-pixel sums, and their bind groups. Compiles nothing after the device's first.
    pub fn for_scene(scene: Arc<GpuScene>, camera: &Camera, suns: &[SunPixel]) -> Result<RenderKernel> {
        let (w, h) = (camera.width, camera.height);
        if (w * h) as u64 >= u32::MAX as u64 {
            return Err(Error::invalid(format!("picture {w}×{h}: too many pixels for the GPU engine")));
        }
        let g = &*scene.gpu.clone();
        let pipelines = RenderPipelines::of(g, scene.specialization)?;
        let (sun_words, n_sun_pixels, record_off, dir_off) = sun_table(suns, &scene.sun_sources);
        let sun_buf = g.storage("the sun pixels", bytemuck::cast_slice(&sun_words))?;
        let f = &camera.frame;
        let vp = (f.view.vp - scene.center).as_vec3();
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

        let device_buffer = |what: &str, size: u64, usage: wgpu::BufferUsages| g.buffer(what, size, usage);
        let pixels = (w * h) as u64;
        let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let pass_rgb = device_buffer("the pass image", pixels * 16, rw)?;
        let sums = device_buffer("the per-pixel sums", pixels * 32, rw)?;
        let overflows = device_buffer("the overflow count", 16, rw)?;
        let suns_n = scene.sun_sources.len() as u64;
        let landing_bytes = 16 * (suns_n + 4 * suns_n * SUN_LANDINGS_PER_PASS as u64).max(1);
        let landings = device_buffer(
            "the sun landings",
            landing_bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        )?;

        let group = |name: &str, layout: &wgpu::BindGroupLayout, list: &[(u32, &wgpu::Buffer)]| {
            g.scoped(&format!("GPU stage {name}'s bindings"), || {
                g.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(name),
                    layout,
                    entries: &list.iter().map(|&(b, buf)| entry(b, buf)).collect::<Vec<_>>(),
                })
            })
        };
        let frame = [(7, &camera_buf), (8, &tile), (9, &pass_rgb)];
        let with_frame = |direct_only: bool| {
            let mut list = scene.bindings(direct_only);
            list.extend(frame);
            list
        };
        let with_landings = |direct_only: bool| {
            let mut list = with_frame(direct_only);
            list.push((13, &landings));
            list
        };
        let sample = group(RENDER_SAMPLE, &pipelines.sample_layout, &with_landings(false))?;
        let preview = group(RENDER_PREVIEW, &pipelines.sample_layout, &with_landings(true))?;
        let suns_group = if n_sun_pixels > 0 {
            let mut list = with_frame(false);
            list.push((11, &sun_buf));
            Some(group(RENDER_SUNS, &pipelines.suns_layout, &list)?)
        } else {
            None
        };
        let accumulate = group(
            RENDER_ACCUMULATE,
            &pipelines.accumulate_layout,
            &[(7, &camera_buf), (8, &tile), (9, &pass_rgb), (10, &sums), (12, &overflows)],
        )?;
        let kernel = RenderKernel {
            scene,
            pipelines,
            camera: *camera,
            sample,
            preview,
            suns: suns_group,
            n_sun_pixels,
            accumulate,
            tile,
            pass_rgb,
            sums,
            overflows,
            landings,
            passes: 0,
            display: parking_lot::Mutex::new(None),
            fail_next: std::sync::atomic::AtomicBool::new(false),
        };
        kernel.clear()?;
        Ok(kernel)
    }

    /// The device this kernel runs on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.scene.gpu
    }

    /// The scene snapshot this kernel renders.
    pub fn scene(&self) -> &Arc<GpuScene> {
        &self.scene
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
        let g = &*self.scene.gpu;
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

    /// One dispatch of `pipeline` with `group` per tile (or one of `groups` workgroups when
    /// `groups` is given), each in its own submission so that no dispatch runs longer than one
    /// tile's paths. `per_invocation`: pixels per invocation along each axis (the preview's
    /// block side; 1 otherwise). `landings`: the pass has a set of sun landings uploaded.
    fn dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        group: &wgpu::BindGroup,
        pass: u32,
        groups: Option<u32>,
        per_invocation: u32,
        landings: bool,
    ) {
        let g = &*self.scene.gpu;
        let areas = match groups {
            Some(_) => vec![[0, 0, 0, 0]],
            None => self.tiles(),
        };
        let side = 8 * per_invocation;
        for area in areas {
            let rec = TileRecord { area, pass_no: [pass, per_invocation, landings as u32, 0] };
            g.queue.write_buffer(&self.tile, 0, bytemuck::bytes_of(&rec));
            let mut enc = g.device.create_command_encoder(&Default::default());
            {
                let mut cp = enc.begin_compute_pass(&Default::default());
                cp.set_pipeline(pipeline);
                cp.set_bind_group(0, group, &[]);
                match groups {
                    Some(n) => cp.dispatch_workgroups(n, 1, 1),
                    None => cp.dispatch_workgroups(
                        (area[2] - area[0]).div_ceil(side),
                        (area[3] - area[1]).div_ceil(side),
                        1,
                    ),
                }
            }
            g.queue.submit([enc.finish()]);
        }
    }

    /// Trace pass number `pass` into the device's pass image (samples and sun pixels), its
    /// sunlit patch drawing from `landings` (the CPU renderer's set for this pass,
    /// [`crate::render::renderer::pass_landings`]) or, without a set, tracing a landing per vertex.
    fn trace(&self, pass: u32, landings: Option<&SunLandings>) {
        let records = landings.map(SunLandings::gpu_records).filter(|r| !r.is_empty());
        if let Some(r) = &records {
            self.scene.gpu.queue.write_buffer(&self.landings, 0, bytemuck::cast_slice(r));
        }
        self.dispatch(&self.pipelines.sample, &self.sample, pass, None, 1, records.is_some());
        self.trace_suns(pass);
    }

    fn trace_suns(&self, pass: u32) {
        if let Some(suns) = &self.suns {
            self.dispatch(&self.pipelines.suns, suns, pass, Some(self.n_sun_pixels.div_ceil(64)), 1, false);
        }
    }

    /// Wait for the device to finish what was submitted.
    fn wait(&self, what: &str) -> Result<()> {
        let g = &*self.scene.gpu;
        g.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::gpu(format!("{what}: waiting for the GPU failed on {}: {e}", g.describe())))?;
        g.check(what)
    }

    /// Trace the next pass (number [`RenderKernel::passes`], its sun landings `landings`) and
    /// add it to the sums on the device; returns when the device has finished it (so that time
    /// budgets hold).
    pub fn pass(&mut self, landings: Option<&SunLandings>) -> Result<()> {
        self.accumulate_pass(self.passes, landings)
    }

    /// [`RenderKernel::pass`] with the sampler's pass number `pass` given (a session's frame
    /// n ≥ 1 is pass n − 1; a session's frames are the CPU renderer's passes of those numbers).
    pub fn accumulate_pass(&mut self, pass: u32, landings: Option<&SunLandings>) -> Result<()> {
        if self.fail_next.swap(false, std::sync::atomic::Ordering::Relaxed) {
            return Err(Error::gpu(format!("the render kernel: a simulated GPU failure on {}", self.gpu().describe())));
        }
        self.gpu().scoped("the render kernel", || {
            self.trace(pass, landings);
            self.dispatch(&self.pipelines.accumulate, &self.accumulate, pass, None, 1, false);
        })?;
        self.wait("the render kernel")?;
        self.passes += 1;
        Ok(())
    }

    /// Make the next [`RenderKernel::accumulate_pass`] fail as a lost device would (for tests of
    /// what callers do then; sharing the process's device, they cannot destroy it).
    #[doc(hidden)]
    pub fn fail_next_pass(&self) {
        self.fail_next.store(true, std::sync::atomic::Ordering::Relaxed);
    }

    /// The kernel's display (made on the first call: its working images and bind group).
    fn display(&self) -> Result<Arc<DisplayKernel>> {
        let mut slot = self.display.lock();
        if let Some(d) = &*slot {
            return Ok(d.clone());
        }
        let (w, h) = (self.camera.width, self.camera.height);
        let d = Arc::new(DisplayKernel::new(self.gpu().clone(), w, h, &self.sums, &self.pass_rgb, &self.overflows)?);
        *slot = Some(d.clone());
        Ok(d)
    }

    /// The display bytes (RGBA8, rows from the top) of the passes so far, or with none of the
    /// pass image (a preview traced by [`RenderKernel::preview`]), mapped by `map`, through the
    /// display filter if `filter`: [`crate::session::Session::rgba8`] made on the device.
    pub fn display_rgba8(&self, map: DisplayMap, filter: bool) -> Result<Vec<u8>> {
        self.display()?.rgba8(self.passes, map, filter)
    }

    /// The mean radiance of the passes so far (with none, the pass image) and the per-pixel
    /// variance of its mean luminance, made on the device ([`DisplayKernel::mean_and_variance`]).
    pub fn mean_and_variance(&self) -> Result<(Vec<[f32; 3]>, Vec<f32>)> {
        self.display()?.mean_and_variance(self.passes)
    }

    /// Trace pass number `pass` alone and read it back: one radiance sample (W/sr/m² RGB) per
    /// pixel, rows from the top, as [`Renderer::pass`] returns it (the same sampler keys).
    /// Nothing is accumulated (for a caller that accumulates on the host, as a session does).
    pub fn pass_image(&self, pass: u32, landings: Option<&SunLandings>) -> Result<Vec<[f32; 3]>> {
        self.gpu().scoped("the render kernel", || self.trace(pass, landings))?;
        self.read_pass("the render kernel's pass image")
    }

    /// [`Renderer::pass_in_blocks`] traced with direct light only (the trace settings'
    /// `direct_only`, whatever the kernel's scene was uploaded with): one sample per `block ×
    /// block` pixels through a jittered point of the block (keyed by its first pixel), copied to
    /// its pixels, sun pixels exact per pixel. A session's frame-0 preview. `block` must divide
    /// the tile side ([`TILE`]) so that no block straddles two dispatches.
    pub fn preview_image(&self, pass: u32, block: usize) -> Result<Vec<[f32; 3]>> {
        self.preview(pass, block)?;
        self.read_pass("the render kernel's preview image")
    }

    /// [`RenderKernel::preview_image`] left on the device, in the pass image (for
    /// [`RenderKernel::display_rgba8`] and [`RenderKernel::mean_and_variance`] before any pass).
    pub fn preview(&self, pass: u32, block: usize) -> Result<()> {
        if block == 0 || !TILE.is_multiple_of(block) {
            return Err(Error::invalid(format!("preview block {block}: must divide the GPU tile side {TILE}")));
        }
        self.gpu().scoped("the render kernel's preview", || {
            self.dispatch(&self.pipelines.preview, &self.preview, pass, None, block as u32, false);
            self.trace_suns(pass);
        })?;
        self.wait("the render kernel's preview")
    }

    fn read_pass(&self, what: &str) -> Result<Vec<[f32; 3]>> {
        let px = self.read(what, &self.pass_rgb, (self.pixels() * 16) as u64)?;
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
            self.gpu().describe()
        ))
    }

    /// Copy `bytes` of `buffer` to a mappable buffer and read them as vec4s.
    fn read(&self, what: &str, buffer: &wgpu::Buffer, bytes: u64) -> Result<Vec<[f32; 4]>> {
        let g = &*self.scene.gpu;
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
