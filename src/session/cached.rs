//! A session's cache mode (issue 16): frames that read an irradiance cache at the primary
//! surfaces, the cache's error measured for the session's view, and the rule by which the session
//! leaves the cache for unbiased refinement.
//!
//! **Cached frames.** Every pixel's primary surface (through glass and specular events) takes its
//! direct light, sampled as in any frame, plus ρ/π × the cache's indirect irradiance there
//! ([`crate::trace::Tracer::with_cache_at_primary`]): one primary ray, its shadow rays and one
//! look-up instead of a path. The indirect light is smooth from the first frame. Surfaces that
//! are not plain diffuse reflectors and cache misses trace full paths.
//!
//! **The cache's error for the view** ([`view_cache_error`]). A cached frame's mean converges to
//! the image whose indirect part is the cache's; its frame-to-frame standard error does not see
//! that difference. So `m` pixels are drawn with probability ∝ their weight in Ev (cos θ · ω) and,
//! at each one's primary surface, the cached indirect irradiance is compared with an unbiased
//! path-traced estimate of it (`samples` cosine-distributed gather paths, the cache build's own
//! deepest-level estimator). With d_p the luminance difference this makes in the pixel
//! (ρ/π × ΔE, 0 where the pixel does not read the cache) and W = Σ cos θ·ω over the view,
//! ΔEv = W · mean(d_p) with standard error W · sd(d_p)/√m (importance sampling, unbiased for the
//! view's Ev difference). DGP's bias is ∂DGP/∂Ev × ΔEv with the glare sources held fixed (they are
//! windows and the sun, which the cache does not touch); its standard error likewise.
//!
//! **Leaving the cache** ([`CachedImage`]): the cached image's total error in the watched metric
//! is √(SE² + bias² + SE(bias)²). Cached frames continue while their own SE is above half the
//! cache's stated error √(bias² + SE(bias)²) (more of them still help); after that every frame is
//! an unbiased one, accumulated apart, and the session shows (and measures) the unbiased image
//! as soon as its SE is at most the cached image's total error.

use crate::cache::{CacheLookup, IrradianceCache};
use crate::image::display::luminance;
use crate::metrics::PixelGeometry;
use crate::metrics::uncertainty::ev_weight;
use crate::render::accumulation::Accumulation;
use crate::render::renderer::Camera;
use crate::trace::integrator::{PreparedScene, TraceSettings, Tracer};
use crate::trace::rng::{Pcg32, Sampler, hash_combine};
use glam::Vec3;
use rayon::prelude::*;

/// Pixels and gather paths per pixel of the view validation (default).
pub const DEFAULT_VALIDATION_PIXELS: u32 = 1024;
pub const VALIDATION_SAMPLES: u32 = 64;

const VALIDATION_KEY: u32 = 0x5e55_ca1e;

/// The cache's error in a view's Ev (lux; positive = the cached image reads high).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CacheError {
    pub ev_bias: f64,
    pub ev_bias_std_error: f64,
    /// Pixels drawn, and how many of them read the cache.
    pub pixels: usize,
    pub pixels_cached: usize,
}

impl CacheError {
    /// √(bias² + SE(bias)²): the error a cached Ev is stated to have, noise aside.
    pub fn ev_error(&self) -> f64 {
        self.ev_bias.hypot(self.ev_bias_std_error)
    }
}

/// Ev weight of each pixel: cos θ · ω for valid pixels in front of the eye, 0 otherwise.
fn ev_weights(geom: &PixelGeometry) -> Vec<f64> {
    let w = geom.width();
    (0..w * geom.height())
        .map(|k| {
            let (x, row) = (k % w, k / w);
            if geom.is_valid(x, row) { ev_weight(geom, x, row) } else { 0.0 }
        })
        .collect()
}

/// The cache's error in the Ev of `camera`'s view, from `pixels` pixels (see the module docs).
pub fn view_cache_error(
    scene: &PreparedScene,
    cache: &IrradianceCache,
    camera: &Camera,
    geom: &PixelGeometry,
    trace: &TraceSettings,
    seed: u32,
    pixels: u32,
) -> CacheError {
    let weights = ev_weights(geom);
    let total: f64 = weights.iter().sum();
    if total <= 0.0 || pixels == 0 {
        return CacheError::default();
    }
    // Draw pixels ∝ weight (inverse CDF over the cumulative weights).
    let mut cdf = Vec::with_capacity(weights.len());
    let mut acc = 0.0;
    for w in &weights {
        acc += w;
        cdf.push(acc);
    }
    let mut rng = Pcg32::new(seed as u64, VALIDATION_KEY as u64);
    let drawn: Vec<usize> = (0..pixels)
        .map(|_| {
            let u = (rng.next_u32() as f64 + 0.5) / 4_294_967_296.0 * total;
            cdf.partition_point(|&c| c < u).min(weights.len() - 1)
        })
        .collect();
    let unbiased = Tracer::new(scene, trace);
    let lookup = CacheLookup { cache, accel: &scene.accel };
    let with_cache = Tracer::new(scene, trace).with_cache_at_primary(Some(&lookup));
    let w = camera.width;
    let diffs: Vec<Option<f64>> = drawn
        .par_iter()
        .enumerate()
        .map(|(n, &k)| {
            let (i, j) = (k % w, k / w);
            let mut s = Sampler::new(seed, hash_combine(VALIDATION_KEY, n as u32), 0);
            let (x, y) = camera.image_point(i, j, 0.5, 0.5);
            let (o, d) = camera.frame.ray(x, y)?;
            let (o, d) = (scene.accel.to_frame(o), d.normalize().as_vec3());
            // Pixels whose primary surface does not read the cache differ only by noise.
            let (_, g) = with_cache.gather_first(o, d, &mut s);
            if !g.is_some_and(|g| g.reads_cache_at_primary()) {
                return None;
            }
            let mut diff = Vec3::ZERO;
            for k in 0..VALIDATION_SAMPLES {
                // One jittered ray through the pixel for both estimates; the sun seen straight
                // through glass is left out of both (frames add it exactly, the same for both).
                let key = hash_combine(VALIDATION_KEY ^ 1, n as u32);
                let (mut s, mut s2) = (Sampler::new(seed, key, k), Sampler::new(seed, key, k));
                let (u, v) = s.next_2d();
                let _ = s2.next_2d();
                let (x, y) = camera.image_point(i, j, u, v);
                let Some((o, d)) = camera.frame.ray(x, y) else { continue };
                let (o, d) = (scene.accel.to_frame(o), d.normalize().as_vec3());
                let c = with_cache.radiance_sample_without_visible_suns(o, d, &mut s);
                let u = unbiased.radiance_sample_without_visible_suns(o, d, &mut s2);
                if c.is_finite() && u.is_finite() {
                    diff += c - u;
                }
            }
            Some(luminance((diff / VALIDATION_SAMPLES as f32).to_array()) as f64)
        })
        .collect();
    let m = diffs.len() as f64;
    let values: Vec<f64> = diffs.iter().map(|d| d.unwrap_or(0.0)).collect();
    let mean = values.iter().sum::<f64>() / m;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1.0).max(1.0);
    CacheError {
        ev_bias: total * mean,
        ev_bias_std_error: total * (var / m).sqrt(),
        pixels: diffs.len(),
        pixels_cached: diffs.iter().filter(|d| d.is_some()).count(),
    }
}

/// What a cache-mode image holds besides its cached frames.
pub struct CachedImage {
    pub error: CacheError,
    /// Unbiased frames after the session left the cache (none before).
    pub refine: Option<Accumulation>,
    /// The unbiased frames are what the session shows and measures.
    pub showing_refine: bool,
}

impl CachedImage {
    /// Whether the next frame should still be a cached one: while the cached image's own
    /// standard error in Ev (None before two cached frames: one has no variance of its own) is
    /// above half the cache's stated error.
    pub fn wants_cached_frame(&self, cached_ev_se: Option<f64>) -> bool {
        self.refine.is_none() && cached_ev_se.is_none_or(|se| se > 0.5 * self.error.ev_error())
    }
}
