//! Rendering a view by path tracing, one sample per pixel per pass.
//!
//! Each pass traces one primary ray through a uniformly jittered point of every pixel (a box
//! filter, as rpict's -pj 1 would) with the tracer that computes sensors, so a pixel's mean
//! converges to the pixel-averaged radiance. Samples depend only on (seed, pixel, pass), not
//! on the thread count. Pixels whose jittered point falls outside a fisheye's circle add 0,
//! so edge pixels average their covered part.

use super::accumulation::Accumulation;
use crate::error::{Error, Result};
use crate::image::{View, ViewFrame};
use crate::trace::integrator::{PreparedScene, TraceSettings, Tracer};
use crate::trace::rng::Sampler;
use glam::Vec3;
use rayon::prelude::*;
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

/// Trace one pass: one radiance sample (W/sr/m² RGB) per pixel, rows from the top.
/// Non-finite samples (never expected) are counted as black rather than poisoning the mean.
pub fn render_pass(scene: &PreparedScene, camera: &Camera, trace: &TraceSettings, seed: u32, pass: u32) -> Vec<[f32; 3]> {
    let tracer = Tracer::new(scene, trace);
    let w = camera.width;
    let mut out = vec![[0.0f32; 3]; w * camera.height];
    out.par_chunks_mut(w).enumerate().for_each(|(j, row)| {
        for (i, px) in row.iter_mut().enumerate() {
            let key = (j * w + i) as u32;
            let mut sampler = Sampler::new(seed, key, pass);
            let (u, v) = sampler.next_2d();
            let (x, y) = camera.image_point(i, j, u, v);
            let Some((origin, dir)) = camera.frame.ray(x, y) else { continue };
            let o = scene.accel.to_frame(origin);
            let l: Vec3 = tracer.radiance_sample(o, dir.normalize().as_vec3(), &mut sampler);
            if l.is_finite() {
                *px = l.to_array();
            }
        }
    });
    out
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
    let mut acc = Accumulation::new(camera.width, camera.height);
    loop {
        let pass = render_pass(scene, camera, trace, seed, acc.passes);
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
