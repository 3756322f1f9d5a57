//! Rendering a view by path tracing, one sample per pixel per pass.
//!
//! Each pass traces one primary ray through a uniformly jittered point of every pixel (a box
//! filter, as rpict's -pj 1 would) with the tracer that computes sensors, so a pixel's mean
//! converges to the pixel-averaged radiance. Samples depend only on (seed, pixel, pass), not
//! on the thread count. Pixels whose jittered point falls outside a fisheye's circle add 0,
//! so edge pixels average their covered part. Suns seen straight through glass are added
//! exactly, by the part of each pixel their disc covers (see [`Renderer`]).

use super::accumulation::Accumulation;
use crate::error::{Error, Result};
use crate::image::{View, ViewFrame};
use crate::trace::integrator::{PreparedScene, TraceSettings, Tracer};
use crate::trace::rng::Sampler;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Largest accepted picture side.
pub const MAX_SIDE: usize = 16384;

/// What a picture is taken of: view and resolution.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub frame: ViewFrame,
    pub width: usize,
    pub height: usize,
}

impl Camera {
    /// A camera for `view` at a requested `width × height`, reduced to square pixels as rpict
    /// does (-pa 1).
    pub fn new(view: &View, width: usize, height: usize) -> Result<Camera> {
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(Error::invalid(format!(
                "picture size -x {width} -y {height}: each must be 1…{MAX_SIDE}"
            )));
        }
        let frame = view.frame()?;
        let (width, height) = frame.fit_resolution(width, height);
        Ok(Camera { frame, width, height })
    }

    /// Image coordinates (x right, y up, both in [0, 1]) of a point in pixel (i, j), j from
    /// the top row, at offsets (u, v) ∈ [0, 1)² within the pixel.
    #[inline]
    pub fn image_point(&self, i: usize, j: usize, u: f32, v: f32) -> (f64, f64) {
        let x = (i as f64 + u as f64) / self.width as f64;
        let y = ((self.height - 1 - j) as f64 + (1.0 - v as f64)) / self.height as f64;
        (x, y)
    }
}

/// Sun landings traced per pass and sun for the sunlit-patch strategy of all its pixels (see
/// `trace::integrator::SunLandings`): 1/16 of a 512² pass's pixels, about 2 % of its rays.
/// Fewer make the pixels of a pass share more of their error: at 8192 the frame-to-frame
/// variance of Ev on the sample office was still that of independent pixels (17.3 ± 3.6
/// against 16.8 lx²), so this leaves a factor of two to spare; 131072 cost 15 % more time.
const SUN_LANDINGS_PER_PASS: usize = 16384;

/// Sub-pixel grid side for measuring how much of a pixel a sun covers.
const COVERAGE_GRID: usize = 128;
/// Directions traced per pass and sun pixel for its transmittance (glazing bars, mullions).
const SUN_RAYS_PER_PASS: usize = 4;

/// A pixel that sees part of a sun's disc: the sun's radiance there, the covered fraction of
/// the pixel, and the covered sub-pixel directions (for the transmittance).
#[derive(Clone, Debug)]
pub struct SunPixel {
    pixel: usize,
    radiance: Vec3,
    coverage: f32,
    dirs: Vec<Vec3>,
}

/// Renders passes of one camera in one prepared scene.
pub struct Renderer<'a> {
    scene: &'a PreparedScene,
    camera: Camera,
    trace: TraceSettings,
    seed: u32,
    /// Pixels that see a sun: their sun term is computed exactly (coverage × transmittance)
    /// instead of by jittered rays, which find a sun of a few pixels too rarely.
    suns: Arc<Vec<SunPixel>>,
    /// Trace a set of sun landings per pass for the sunlit-patch strategy (on by default).
    landings: bool,
}

impl<'a> Renderer<'a> {
    pub fn new(scene: &'a PreparedScene, camera: Camera, trace: &TraceSettings, seed: u32) -> Renderer<'a> {
        let suns = Arc::new(sun_pixels(scene, &camera));
        Renderer { scene, camera, trace: trace.clone(), seed, suns, landings: true }
    }

    /// Whether passes trace one shared set of sun landings for the sunlit-patch strategy (the
    /// default) or let each pixel trace its own (for comparisons).
    pub fn with_sun_landings(mut self, on: bool) -> Renderer<'a> {
        self.landings = on;
        self
    }

    /// A renderer reusing the sun pixels found by another one for the same scene and camera
    /// (finding them scans every pixel).
    pub fn with_sun_pixels(
        scene: &'a PreparedScene,
        camera: Camera,
        trace: &TraceSettings,
        seed: u32,
        suns: Arc<Vec<SunPixel>>,
    ) -> Renderer<'a> {
        Renderer { scene, camera, trace: trace.clone(), seed, suns, landings: true }
    }

    pub fn sun_pixels(&self) -> Arc<Vec<SunPixel>> {
        self.suns.clone()
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Trace pass number `pass`: one radiance sample (W/sr/m² RGB) per pixel, rows from the
    /// top. Non-finite samples (never expected) count as black rather than poisoning the mean.
    pub fn pass(&self, pass: u32) -> Vec<[f32; 3]> {
        self.pass_in_blocks(pass, 1)
    }

    /// Like [`Renderer::pass`] with one sample per `block × block` pixels, through a jittered
    /// point of the whole block, copied to its pixels (a quick preview; suns stay exact per
    /// pixel).
    pub fn pass_in_blocks(&self, pass: u32, block: usize) -> Vec<[f32; 3]> {
        let block = block.max(1);
        let tracer = Tracer::new(self.scene, &self.trace);
        let landings = self.landings.then(|| tracer.trace_sun_landings(SUN_LANDINGS_PER_PASS, self.seed, pass)).flatten();
        let tracer = tracer.with_sun_landings(landings.as_ref());
        let camera = &self.camera;
        let (w, h) = (camera.width, camera.height);
        let eye = |x: f64, y: f64| {
            camera.frame.ray(x, y).map(|(o, d)| (self.scene.accel.to_frame(o), d.normalize().as_vec3()))
        };
        let mut out = vec![[0.0f32; 3]; w * h];
        out.par_chunks_mut(w * block).enumerate().for_each(|(bj, rows)| {
            let rows_here = rows.len() / w;
            for bi in 0..w.div_ceil(block) {
                let (i0, j0) = (bi * block, bj * block);
                let key = (j0 * w + i0) as u32;
                let mut sampler = Sampler::new(self.seed, key, pass);
                let (u, v) = sampler.next_2d();
                let cols = block.min(w - i0);
                // A jittered point of the block (of the pixel when block = 1).
                let (x, y) = camera.image_point(i0, j0, u * cols as f32, v * rows_here as f32);
                let Some((o, d)) = eye(x, y) else { continue };
                let l = if self.suns.is_empty() {
                    tracer.radiance_sample(o, d, &mut sampler)
                } else {
                    tracer.radiance_sample_without_visible_suns(o, d, &mut sampler)
                };
                if l.is_finite() {
                    for r in 0..rows_here {
                        for px in &mut rows[r * w + i0..r * w + i0 + cols] {
                            *px = l.to_array();
                        }
                    }
                }
            }
        });
        // The suns' straight-through part, exactly: coverage × mean transmittance over covered
        // sub-pixel directions (a stratified subset each pass).
        let origin = self.scene.accel.to_frame(camera.frame.view.vp);
        for sp in self.suns.iter() {
            let n = sp.dirs.len();
            let mut t = Vec3::ZERO;
            for k in 0..SUN_RAYS_PER_PASS {
                let idx = ((pass as usize * SUN_RAYS_PER_PASS + k) * 7919 + sp.pixel) % n;
                t += tracer.glass_transmittance(origin, sp.dirs[idx]);
            }
            let add = sp.radiance * sp.coverage * t / SUN_RAYS_PER_PASS as f32;
            let px = &mut out[sp.pixel];
            for c in 0..3 {
                px[c] += add[c];
            }
        }
        out
    }
}

/// The pixels of `camera` that see part of a distant `light` source, with their coverage.
fn sun_pixels(scene: &PreparedScene, camera: &Camera) -> Vec<SunPixel> {
    // The disc's edge from its solid angle in f64 (the f32 cosine of a 0.27° half-angle is
    // off by up to 0.5 % in 1 − cos).
    let suns: Vec<_> = scene
        .env
        .suns()
        .map(|(d, radiance)| (d.dir, 1.0 - d.solid_angle as f64 / (2.0 * std::f64::consts::PI), radiance))
        .collect();
    if suns.is_empty() || camera.frame.view.kind == crate::image::ViewType::Parallel {
        return Vec::new();
    }
    let (w, h) = (camera.width, camera.height);
    // A pixel's corners are looked at only when its centre is within GATE of a sun's edge: no
    // pixel of an image at least MIN_GATED pixels across reaches that far from its centre, and
    // the test on the centre alone makes the scan of a 512² frame ~5× cheaper (it runs before
    // every first frame of a view).
    const GATE: f64 = 0.087; // 5°
    const MIN_GATED: usize = 64;
    let gated = w.min(h) >= MIN_GATED;
    let rows: Vec<Vec<SunPixel>> = (0..h)
        .into_par_iter()
        .map(|j| {
            let mut found = Vec::new();
            for i in 0..w {
                let centre = camera.image_point(i, j, 0.5, 0.5);
                let Some((_, c)) = camera.frame.ray(centre.0, centre.1) else { continue };
                let c = c.normalize();
                let near: Vec<_> = suns
                    .iter()
                    .filter(|&&(sdir, cos_half, _)| {
                        !gated || c.dot(sdir.as_dvec3()) >= (cos_half.clamp(-1.0, 1.0).acos() + GATE).min(std::f64::consts::PI).cos()
                    })
                    .collect();
                if near.is_empty() {
                    continue;
                }
                // Pixel centre and corners: the pixel's angular reach around its centre.
                let mut reach = 0.0f64;
                for (u, v) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
                    let p = camera.image_point(i, j, u, v);
                    match camera.frame.ray(p.0, p.1) {
                        Some((_, d)) => reach = reach.max(d.normalize().dot(c).clamp(-1.0, 1.0).acos()),
                        None => reach = reach.max(std::f64::consts::PI),
                    }
                }
                debug_assert!(!gated || reach < GATE, "pixel reach {reach} beyond the gate");
                for &&(sdir, cos_half, radiance) in &near {
                    let half = cos_half.clamp(-1.0, 1.0).acos();
                    let sd = sdir.as_dvec3();
                    if c.dot(sd).clamp(-1.0, 1.0).acos() > half + reach * 1.01 + 1e-9 {
                        continue;
                    }
                    let mut dirs = Vec::new();
                    let g = COVERAGE_GRID;
                    for a in 0..g {
                        for b in 0..g {
                            let u = (a as f32 + 0.5) / g as f32;
                            let v = (b as f32 + 0.5) / g as f32;
                            let p = camera.image_point(i, j, u, v);
                            if let Some((_, d)) = camera.frame.ray(p.0, p.1) {
                                let d = d.normalize();
                                if d.dot(sd) >= cos_half {
                                    dirs.push(d.as_vec3());
                                }
                            }
                        }
                    }
                    if !dirs.is_empty() {
                        let coverage = dirs.len() as f32 / (g * g) as f32;
                        found.push(SunPixel { pixel: j * w + i, radiance, coverage, dirs });
                    }
                }
            }
            found
        })
        .collect();
    rows.into_iter().flatten().collect()
}

/// When a render stops.
#[derive(Clone, Copy, Debug, Default)]
pub struct Budget {
    /// Stop after this many passes.
    pub passes: Option<u32>,
    /// Stop when this much time has passed (checked after each pass; at least one pass).
    pub time: Option<Duration>,
}

/// Render `camera` until the budget is spent, calling `after_pass` after every pass.
pub fn render(
    scene: &PreparedScene,
    camera: &Camera,
    trace: &TraceSettings,
    seed: u32,
    budget: Budget,
    mut after_pass: impl FnMut(&Accumulation, Duration),
) -> Accumulation {
    let start = Instant::now();
    let renderer = Renderer::new(scene, *camera, trace, seed);
    let mut acc = Accumulation::new(camera.width, camera.height);
    loop {
        let pass = renderer.pass(acc.passes);
        acc.add_pass(&pass);
        let elapsed = start.elapsed();
        after_pass(&acc, elapsed);
        let passes_done = budget.passes.is_some_and(|n| acc.passes >= n);
        let time_done = budget.time.is_some_and(|t| elapsed >= t);
        if passes_done || time_done || (budget.passes.is_none() && budget.time.is_none()) {
            return acc;
        }
    }
}
