//! What a session shows, made on the device (`shaders/display.wgsl`) from a render kernel's
//! per-pixel sums, so that a frame costs no read-back of its pass and the display no host pass
//! over the picture: the mean and the per-pixel variance of the mean luminance, the display
//! filter ([`crate::image::denoise`]), tone mapping or false colour ([`crate::image::display`]),
//! read back as RGBA8 (4 bytes a pixel against the pass's 16), or the mean and variance alone
//! (for glare, the radiance and pictures).
//!
//! The CPU's functions are the specification and the tests compare the two
//! (tests/gpu_display.rs). Where the device's figures differ, and why:
//! - the variance of the mean comes from the device's Kahan-compensated f32 sums in
//!   double-single arithmetic; a sample's L² is rounded in f32 when it is added, so passes that
//!   agree leave a variance of the order of 1e−7·L² where the CPU's f64 sums leave 0;
//! - the filter's sums over 25 and 9 pixels are f32 (the CPU's f64), and its edge weights use
//!   the device's exp2 (the CPU's polynomial is within 0.03 % of it);
//! - tone mapping's log average is an f32 sum of per-workgroup f32 sums; its 99.5th percentile
//!   is exact (the k-th smallest lit luminance by two 16-bit histograms of its bits, as
//!   `select_nth_unstable` finds it).
//!
//! One [`DisplayPipelines`] per device (a small module: well under a second to compile on
//! lavapipe); one [`DisplayKernel`] per render kernel, made at its first display.

use super::context::Gpu;
use super::sensors::{entry, entry_pipeline, read_back_bytes, shader_module, uniform};
use super::shaders::Stage;
use crate::error::{Error, Result};
use crate::image::display::FalseColorScale;
use std::sync::Arc;

/// How the display maps radiance to bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DisplayMap {
    /// [`crate::image::display::tonemap_rgba8`].
    Tonemap,
    /// [`crate::image::display::falsecolor_rgba8`] with this scale.
    FalseColour(FalseColorScale),
}

/// `display.wgsl`'s `Display`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct DisplayRecord {
    size: [u32; 4],
    scale: [f32; 4],
    linear: [u32; 4],
}

/// Histogram words before the control words and the per-workgroup partials (`display.wgsl`).
const HIST_WORDS: u64 = 2 * 65536 + 16;
/// Byte offset of the control words from C_OVERFLOW on (the preview's overflow count).
const PREVIEW_OVERFLOW_AT: u64 = 4 * (2 * 65536 + 8);
/// The à-trous passes ([`crate::image::denoise::LEVELS`]), each with its `Level` record at a
/// dynamic offset of `LEVEL_STRIDE` bytes; record [`LEVELS`] (all zero) serves every other
/// dispatch.
const LEVELS: usize = crate::image::denoise::LEVELS;
const LEVEL_STRIDE: u64 = 256;
/// Pixels per workgroup of the linear dispatches (display_lit, display_low).
const LINEAR: u32 = 256;
/// Workgroups along x of a linear dispatch (WebGPU's per-dimension minimum limit).
const MAX_ROW: u32 = 65535;

/// The display stage compiled for one device: one layout, one pipeline per entry point.
pub struct DisplayPipelines {
    layout: wgpu::BindGroupLayout,
    moments: wgpu::ComputePipeline,
    guide: wgpu::ComputePipeline,
    clamp: wgpu::ComputePipeline,
    atrous: wgpu::ComputePipeline,
    limit: wgpu::ComputePipeline,
    copy: wgpu::ComputePipeline,
    lit: wgpu::ComputePipeline,
    select_high: wgpu::ComputePipeline,
    low: wgpu::ComputePipeline,
    select_low: wgpu::ComputePipeline,
    map: wgpu::ComputePipeline,
}

impl DisplayPipelines {
    /// The display stage of `gpu`, compiled on the first call on this device.
    pub fn of(gpu: &Gpu) -> Result<Arc<DisplayPipelines>> {
        gpu.compiled("display", DisplayPipelines::compile)
    }

    /// Compile the display stage for `g` (what [`DisplayPipelines::of`] does once per device).
    pub fn compile(g: &Gpu) -> Result<DisplayPipelines> {
        let module = shader_module(g, Stage::Display, &Stage::Display.source())?;
        let buffer = |binding: u32, ty: wgpu::BufferBindingType, dynamic: bool| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: dynamic, min_binding_size: None },
            count: None,
        };
        let storage = |read_only| wgpu::BufferBindingType::Storage { read_only };
        let mut entries = vec![buffer(0, wgpu::BufferBindingType::Uniform, false)];
        entries.extend((1..=8).map(|b| buffer(b, storage(b <= 2), false)));
        entries.push(buffer(9, wgpu::BufferBindingType::Uniform, true));
        let (layout, pipeline_layout) = g.scoped("GPU stage display's bindings", || {
            let bgl = g.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("display"),
                entries: &entries,
            });
            let pl = g.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("display"),
                bind_group_layouts: &[Some(&bgl)],
                immediate_size: 0,
            });
            (bgl, pl)
        })?;
        let p = |name: &str| entry_pipeline(g, &module, name, Some(&pipeline_layout), &[]);
        Ok(DisplayPipelines {
            moments: p("display_moments")?,
            guide: p("display_guide")?,
            clamp: p("display_clamp")?,
            atrous: p("display_atrous")?,
            limit: p("display_limit")?,
            copy: p("display_copy")?,
            lit: p("display_lit")?,
            select_high: p("display_select_high")?,
            low: p("display_low")?,
            select_low: p("display_select_low")?,
            map: p("display_map")?,
            layout,
        })
    }
}

/// A render kernel's display: the working images on the device and their bind group.
pub struct DisplayKernel {
    gpu: Arc<Gpu>,
    pipelines: Arc<DisplayPipelines>,
    width: u32,
    height: u32,
    params: wgpu::Buffer,
    image: wgpu::Buffer,
    hist: wgpu::Buffer,
    rgba: wgpu::Buffer,
    /// The render kernel's count of samples whose traversal overflowed (read with every result).
    overflows: wgpu::Buffer,
    group: wgpu::BindGroup,
    /// Workgroups of a linear dispatch, and its (x, y) grid.
    linear_groups: u32,
    linear_grid: (u32, u32),
}

impl DisplayKernel {
    /// The display of a `width`×`height` render whose per-pixel sums (2 vec4 a pixel) and pass
    /// image (1 vec4 a pixel) are `sums` and `pass_rgb` (render.wgsl's bindings 10 and 9), its
    /// overflow count `overflows` (binding 12).
    pub fn new(
        gpu: Arc<Gpu>,
        width: usize,
        height: usize,
        sums: &wgpu::Buffer,
        pass_rgb: &wgpu::Buffer,
        overflows: &wgpu::Buffer,
    ) -> Result<DisplayKernel> {
        let g = &*gpu;
        let pipelines = DisplayPipelines::of(g)?;
        let pixels = (width * height) as u64;
        let linear_groups = pixels.div_ceil(LINEAR as u64) as u32;
        let linear_grid = (linear_groups.min(MAX_ROW), linear_groups.div_ceil(MAX_ROW));
        let buffer = |what: &str, size: u64, usage: wgpu::BufferUsages| g.buffer(what, size, usage);
        let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let image = buffer("the display's mean image", pixels * 16, rw)?;
        let aux = buffer("the display filter's guide", pixels * 16, rw)?;
        let plane_a = buffer("the display filter's plane A", pixels * 16, rw)?;
        let plane_b = buffer("the display filter's plane B", pixels * 16, rw)?;
        let hist = buffer("the tone map's histograms", 4 * (HIST_WORDS + 2 * linear_groups as u64), rw)?;
        let rgba = buffer("the display bytes", (pixels * 4).max(16), rw)?;
        let params = uniform(g, "the display's parameters", std::mem::size_of::<DisplayRecord>() as u64)?;
        let levels = uniform(g, "the à-trous levels", LEVEL_STRIDE * (LEVELS as u64 + 1))?;
        let mut level_bytes = vec![0u8; (LEVEL_STRIDE as usize) * (LEVELS + 1)];
        for k in 0..LEVELS {
            let rec: [u32; 4] = [1 << k, (k % 2) as u32, 0, 0];
            level_bytes[k * LEVEL_STRIDE as usize..][..16].copy_from_slice(bytemuck::bytes_of(&rec));
        }
        g.queue.write_buffer(&levels, 0, &level_bytes);
        let group = g.scoped("GPU stage display's bindings", || {
            let list = [(0, &params), (1, sums), (2, pass_rgb), (3, &image), (4, &aux), (5, &plane_a), (6, &plane_b)];
            let mut entries: Vec<_> = list.iter().map(|&(b, buf)| entry(b, buf)).collect();
            entries.push(entry(7, &hist));
            entries.push(entry(8, &rgba));
            entries.push(wgpu::BindGroupEntry {
                binding: 9,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &levels,
                    offset: 0,
                    size: wgpu::BufferSize::new(16),
                }),
            });
            g.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("display"),
                layout: &pipelines.layout,
                entries: &entries,
            })
        })?;
        Ok(DisplayKernel {
            gpu,
            pipelines,
            width: width as u32,
            height: height as u32,
            params,
            image,
            hist,
            rgba,
            overflows: overflows.clone(),
            group,
            linear_groups,
            linear_grid,
        })
    }

    fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    fn set_params(&self, passes: u32, false_colour: Option<FalseColorScale>) {
        let (flag, scale) = match false_colour {
            Some(s) => (1, [s.min as f32, s.max as f32, s.log as u32 as f32, 0.0]),
            None => (0, [0.0; 4]),
        };
        let rec = DisplayRecord {
            size: [self.width, self.height, passes, flag],
            scale,
            linear: [self.linear_groups, 0, 0, 0],
        };
        self.gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&rec));
    }

    /// One dispatch of `pipeline` over the picture's 8×8 tiles, with à-trous level record
    /// `level` ([`LEVELS`]: the zero record).
    fn over_tiles(&self, cp: &mut wgpu::ComputePass<'_>, pipeline: &wgpu::ComputePipeline, level: usize) {
        cp.set_pipeline(pipeline);
        cp.set_bind_group(0, &self.group, &[(level as u64 * LEVEL_STRIDE) as u32]);
        cp.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
    }

    /// Record the moments (and, if `filter`, the display filter; else a copy) into `cp`.
    fn record_image(&self, cp: &mut wgpu::ComputePass<'_>, passes: u32, filter: bool) {
        let p = &self.pipelines;
        self.over_tiles(cp, &p.moments, LEVELS);
        if filter && passes > 0 {
            self.over_tiles(cp, &p.guide, LEVELS);
            self.over_tiles(cp, &p.clamp, LEVELS);
            for k in 0..LEVELS {
                self.over_tiles(cp, &p.atrous, k);
            }
            self.over_tiles(cp, &p.limit, LEVELS);
        } else {
            self.over_tiles(cp, &p.copy, LEVELS);
        }
    }

    /// The display bytes (RGBA8, rows from the top) of the image averaged over `passes` passes
    /// (0: the pass image as it is, a session's preview), through the display filter if
    /// `filter` (never for a preview, which has no variance).
    pub fn rgba8(&self, passes: u32, map: DisplayMap, filter: bool) -> Result<Vec<u8>> {
        let false_colour = match map {
            DisplayMap::FalseColour(s) => Some(s),
            DisplayMap::Tonemap => None,
        };
        let bytes = self.pixels() * 4;
        self.run("the display kernel", passes, false_colour, &self.rgba, bytes, |cp| {
            self.record_image(cp, passes, filter);
            let p = &self.pipelines;
            if false_colour.is_none() {
                cp.set_bind_group(0, &self.group, &[(LEVELS as u64 * LEVEL_STRIDE) as u32]);
                for (pipeline, grid) in [
                    (&p.lit, self.linear_grid),
                    (&p.select_high, (1, 1)),
                    (&p.low, self.linear_grid),
                    (&p.select_low, (1, 1)),
                ] {
                    cp.set_pipeline(pipeline);
                    cp.dispatch_workgroups(grid.0, grid.1, 1);
                }
            }
            self.over_tiles(cp, &p.map, LEVELS);
        })
    }

    /// The mean radiance (W/sr/m² RGB) of each pixel over `passes` passes (0: the pass image)
    /// and the variance of its mean luminance ((cd/m²)², 0 with fewer than 2 passes), rows from
    /// the top: [`crate::render::Accumulation::mean`] and `variance_image` on the device.
    pub fn mean_and_variance(&self, passes: u32) -> Result<(Vec<[f32; 3]>, Vec<f32>)> {
        let what = "the display kernel's mean image";
        let raw = self.run(what, passes, None, &self.image, self.pixels() * 16, |cp| {
            self.over_tiles(cp, &self.pipelines.moments, LEVELS);
        })?;
        let values: &[[f32; 4]] = bytemuck::cast_slice(&raw);
        if values.iter().any(|v| !v[3].is_finite()) {
            return Err(Error::gpu(format!("{what}: a variance that is not finite on {}", self.gpu.describe())));
        }
        Ok((values.iter().map(|v| [v[0], v[1], v[2]]).collect(), values.iter().map(|v| v[3]).collect()))
    }

    /// Set the parameters, clear the histograms and control words, run what `record` records in
    /// one compute pass, and read back the first `bytes` of `out` with the passes' and the
    /// preview's overflow counts: an error when a traversal overflowed its stack.
    fn run(
        &self,
        what: &str,
        passes: u32,
        false_colour: Option<FalseColorScale>,
        out: &wgpu::Buffer,
        bytes: u64,
        record: impl FnOnce(&mut wgpu::ComputePass<'_>),
    ) -> Result<Vec<u8>> {
        let g = &*self.gpu;
        let readback = g.scoped(what, || {
            self.set_params(passes, false_colour);
            let mut enc = g.device.create_command_encoder(&Default::default());
            enc.clear_buffer(&self.hist, 0, Some(4 * HIST_WORDS));
            record(&mut enc.begin_compute_pass(&Default::default()));
            let rb = g.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(what),
                size: bytes + 32,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            enc.copy_buffer_to_buffer(out, 0, &rb, 0, bytes);
            enc.copy_buffer_to_buffer(&self.overflows, 0, &rb, bytes, 16);
            enc.copy_buffer_to_buffer(&self.hist, PREVIEW_OVERFLOW_AT, &rb, bytes + 16, 16);
            g.queue.submit([enc.finish()]);
            rb
        })?;
        let mut raw = read_back_bytes(g, &readback, bytes + 32, what)?;
        let word = |at: usize| u32::from_le_bytes(raw[bytes as usize + at..][..4].try_into().expect("4 bytes"));
        let count = word(0) + word(16);
        if count != 0 {
            return Err(Error::gpu(format!(
                "{what}: a BVH traversal stack overflowed in {count} samples on {} (the tree is deeper than the kernel's stack)",
                g.describe()
            )));
        }
        raw.truncate(bytes as usize);
        Ok(raw)
    }
}
