//! Rendering a view by path tracing, one sample per pixel per pass.
//!
//! Each pass traces one primary ray through a uniformly jittered point of every pixel (a box
//! filter, as rpict's -pj 1 would) with the tracer that computes sensors, so a pixel's mean
//! converges to the pixel-averaged radiance. Samples depend only on (seed, pixel, pass), not
//! on the thread count. Pixels whose jittered point falls outside a fisheye's circle add 0,
//! so edge pixels average their covered part. Suns seen straight through glass, and their images
//! in plane mirrors (through glass only, one reflection), are added exactly, by the part of each
//! pixel their disc covers (see [`Renderer`]).

use super::accumulation::Accumulation;
use crate::error::{Error, Result};
use crate::image::{View, ViewFrame};
use crate::trace::integrator::{IndirectLookup, PreparedScene, SunLandings, TraceSettings, Tracer};
use crate::trace::rng::Sampler;
use crate::trace::sources::Distant;
use glam::{DVec3, Vec3};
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
            return Err(Error::invalid(format!("picture size -x {width} -y {height}: each must be 1…{MAX_SIDE}")));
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
pub const SUN_LANDINGS_PER_PASS: usize = 16384;

/// The sun landings that pass `pass` of a render of `scene` traces for the sunlit-patch
/// strategy (None when the strategy cannot run or there is no sun). The GPU engine's renders
/// draw from the same set, so that both engines trace the same paths.
pub fn pass_landings(scene: &PreparedScene, trace: &TraceSettings, seed: u32, pass: u32) -> Option<SunLandings> {
    Tracer::new(scene, trace).trace_sun_landings(SUN_LANDINGS_PER_PASS, seed, pass)
}

/// Sub-pixel grid side for measuring how much of a pixel a sun covers.
const COVERAGE_GRID: usize = 128;
/// Directions traced per pass and sun pixel for its transmittance (glazing bars, mullions).
pub(crate) const SUN_RAYS_PER_PASS: usize = 4;

/// A pixel that sees part of a sun's disc: the sun's radiance there, the covered fraction of
/// the pixel, and the covered sub-pixel directions (for the transmittance).
#[derive(Clone, Debug)]
pub struct SunPixel {
    pub(crate) pixel: usize,
    pub(crate) radiance: Vec3,
    pub(crate) coverage: f32,
    pub(crate) dirs: Vec<Vec3>,
    /// None for the sun itself (seen straight through glass); for its image in a plane mirror,
    /// which one.
    pub(crate) mirror: Option<MirrorImage>,
}

/// A sun's image in a plane mirror (a virtual sun at the sun's reflected direction).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MirrorImage {
    /// The sun, in `Environment::suns` order.
    pub(crate) sun: usize,
    /// The mirror plane, an index into `PreparedScene::mirrors`.
    pub(crate) plane: usize,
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
    /// An irradiance cache read at the primary surfaces (cached frames), if any.
    cache: Option<&'a dyn IndirectLookup>,
}

impl<'a> Renderer<'a> {
    pub fn new(scene: &'a PreparedScene, camera: Camera, trace: &TraceSettings, seed: u32) -> Renderer<'a> {
        let suns = Arc::new(sun_pixels(scene, &camera));
        Renderer { scene, camera, trace: trace.clone(), seed, suns, landings: true, cache: None }
    }

    /// Whether passes trace one shared set of sun landings for the sunlit-patch strategy (the
    /// default) or let each pixel trace its own (for comparisons).
    /// Cached frames: every pixel's primary surface takes its direct light plus `cache`'s
    /// indirect irradiance (see [`Tracer::with_cache_at_primary`]); a miss path-traces as usual.
    pub fn with_cache(mut self, cache: Option<&'a dyn IndirectLookup>) -> Renderer<'a> {
        self.cache = cache;
        self
    }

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
        Renderer { scene, camera, trace: trace.clone(), seed, suns, landings: true, cache: None }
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
        let landings = self.landings.then(|| pass_landings(self.scene, &self.trace, self.seed, pass)).flatten();
        let tracer = tracer.with_sun_landings(landings.as_ref());
        let tracer = tracer.with_cache_at_primary(self.cache);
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
        // The suns' straight-through part and their images in plane mirrors, exactly: coverage ×
        // mean transmittance over covered sub-pixel directions (a stratified subset each pass).
        let origin = self.scene.accel.to_frame(camera.frame.view.vp);
        let discs: Vec<&Distant> = self.scene.env.suns().map(|(d, _)| d).collect();
        for sp in self.suns.iter() {
            let n = sp.dirs.len();
            let mut t = Vec3::ZERO;
            for k in 0..SUN_RAYS_PER_PASS {
                let idx = ((pass as usize * SUN_RAYS_PER_PASS + k) * 7919 + sp.pixel) % n;
                t += match sp.mirror {
                    None => tracer.glass_transmittance(origin, sp.dirs[idx]),
                    Some(m) => tracer.mirror_sun_transmittance(origin, sp.dirs[idx], discs[m.sun], m.plane),
                };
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

/// A disc the scan looks for: a sun, or a sun's image in a plane mirror.
struct ScanDisc {
    /// Toward the disc's centre (the sun's direction reflected in the plane for an image).
    dir: Vec3,
    /// Cosine of the disc's half-angle.
    cos_half: f64,
    radiance: Vec3,
    mirror: Option<MirrorImage>,
}

/// A pixel (column `i`, row `j` from the top) that may see part of `disc`.
struct SunCandidate<'d> {
    i: usize,
    j: usize,
    disc: &'d ScanDisc,
}

/// Side in pixels of the blocks that the scan for sun pixels rules out as a whole.
const SCAN_BLOCK: usize = 8;

/// Angle between unit vectors, in radians.
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

/// Per block of SCAN_BLOCK² pixels (rows of blocks from the top): whether a pixel of it may see
/// part of a sun (`suns`: direction, cosine of the disc's half-angle, radiance). The block's
/// reach r (largest angle from its centre ray to its corner rays) bounds the angle from its
/// centre to any pixel's centre (r) and each pixel's own reach (2r), so a block whose centre is
/// more than half-angle + 3r from every sun holds no pixel that the per-pixel test keeps.
fn sun_blocks(camera: &Camera, suns: &[ScanDisc]) -> Vec<bool> {
    let (w, h) = (camera.width, camera.height);
    let (bw, bh) = (w.div_ceil(SCAN_BLOCK), h.div_ceil(SCAN_BLOCK));
    let ray = |x: f64, y: f64| camera.frame.ray(x, y).map(|(_, d)| d.normalize());
    (0..bw * bh)
        .into_par_iter()
        .map(|k| {
            let (bi, bj) = (k % bw, k / bw);
            let (i0, j0) = (bi * SCAN_BLOCK, bj * SCAN_BLOCK);
            let (i1, j1) = ((i0 + SCAN_BLOCK).min(w) - 1, (j0 + SCAN_BLOCK).min(h) - 1);
            // Image coordinates of the block's corners and centre (x right, y up): the far
            // corners of its first and last pixels.
            let (x0, y1) = camera.image_point(i0, j0, 0.0, 0.0);
            let (x1, y0) = camera.image_point(i1, j1, 1.0, 1.0);
            let Some(c) = ray(0.5 * (x0 + x1), 0.5 * (y0 + y1)) else { return true };
            let mut reach = 0.0f64;
            for (x, y) in [(x0, y0), (x1, y0), (x0, y1), (x1, y1)] {
                match ray(x, y) {
                    Some(d) => reach = reach.max(angle(c, d)),
                    None => return true, // part outside the view: leave it to the pixels
                }
            }
            suns.iter().any(|s| angle(c, s.dir.as_dvec3()) <= s.cos_half.clamp(-1.0, 1.0).acos() + 3.1 * reach + 1e-6)
        })
        .collect()
}

/// The pixels of `camera` that see part of a distant `light` source or of its image in a plane
/// mirror, with their coverage.
fn sun_pixels(scene: &PreparedScene, camera: &Camera) -> Vec<SunPixel> {
    scan_sun_pixels(scene, camera, true)
}

/// [`sun_pixels`], ruling out blocks first (`by_blocks`) or testing every pixel.
fn scan_sun_pixels(scene: &PreparedScene, camera: &Camera, by_blocks: bool) -> Vec<SunPixel> {
    // The disc's edge from its solid angle in f64 (the f32 cosine of a 0.27° half-angle is
    // off by up to 0.5 % in 1 − cos).
    let mut suns: Vec<ScanDisc> = scene
        .env
        .suns()
        .map(|(d, radiance)| ScanDisc {
            dir: d.dir,
            cos_half: 1.0 - d.solid_angle as f64 / (2.0 * std::f64::consts::PI),
            radiance,
            mirror: None,
        })
        .collect();
    if suns.is_empty() || camera.frame.view.kind == crate::image::ViewType::Parallel {
        return Vec::new();
    }
    // Each sun's image in each mirror plane whose front the eye is on: a superset (the sun a
    // little behind the plane, a plane the eye cannot see), since the transmittance decides.
    let eye = scene.accel.to_frame(camera.frame.view.vp);
    let images: Vec<ScanDisc> = scene
        .mirrors
        .iter()
        .enumerate()
        .filter(|(_, plane)| plane.normal.dot(eye) > plane.offset - 1e-3 * (1.0 + plane.offset.abs()))
        .flat_map(|(k, plane)| {
            suns.iter().enumerate().filter(move |(_, s)| s.dir.dot(plane.normal) > -0.01).map(move |(sun, s)| {
                ScanDisc {
                    dir: (s.dir - plane.normal * (2.0 * s.dir.dot(plane.normal))).normalize(),
                    cos_half: s.cos_half,
                    radiance: s.radiance,
                    mirror: Some(MirrorImage { sun, plane: k }),
                }
            })
        })
        .collect();
    suns.extend(images);
    let (w, h) = (camera.width, camera.height);
    // A pixel's corners are looked at only when its centre is within GATE of a sun's edge: no
    // pixel of an image at least MIN_GATED pixels across reaches that far from its centre, and
    // the test on the centre alone makes the scan of a 512² frame ~5× cheaper (it runs before
    // every first frame of a view).
    const GATE: f64 = 0.087; // 5°
    const MIN_GATED: usize = 64;
    let gated = w.min(h) >= MIN_GATED;
    // First the (pixel, sun) pairs whose pixel may see part of the disc, then each pair's
    // sub-pixel grid.
    let near_block =
        if by_blocks { sun_blocks(camera, &suns) } else { vec![true; w.div_ceil(SCAN_BLOCK) * h.div_ceil(SCAN_BLOCK)] };
    let blocks_across = w.div_ceil(SCAN_BLOCK);
    let rows: Vec<Vec<SunCandidate>> = (0..h)
        .into_par_iter()
        .map(|j| {
            let mut found = Vec::new();
            for i in 0..w {
                if !near_block[(j / SCAN_BLOCK) * blocks_across + i / SCAN_BLOCK] {
                    continue;
                }
                let centre = camera.image_point(i, j, 0.5, 0.5);
                let Some((_, c)) = camera.frame.ray(centre.0, centre.1) else { continue };
                let c = c.normalize();
                let near: Vec<&ScanDisc> = suns
                    .iter()
                    .filter(|s| {
                        !gated
                            || c.dot(s.dir.as_dvec3())
                                >= (s.cos_half.clamp(-1.0, 1.0).acos() + GATE).min(std::f64::consts::PI).cos()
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
                        Some((_, d)) => reach = reach.max(angle(d.normalize(), c)),
                        None => reach = reach.max(std::f64::consts::PI),
                    }
                }
                debug_assert!(!gated || reach < GATE, "pixel reach {reach} beyond the gate");
                for &disc in &near {
                    let half = disc.cos_half.clamp(-1.0, 1.0).acos();
                    if angle(c, disc.dir.as_dvec3()) > half + reach * 1.01 + 1e-9 {
                        continue;
                    }
                    found.push(SunCandidate { i, j, disc });
                }
            }
            found
        })
        .collect();
    let g = COVERAGE_GRID;
    rows.into_iter()
        .flatten()
        .filter_map(|SunCandidate { i, j, disc }| {
            let (sd, cos_half) = (disc.dir.as_dvec3(), disc.cos_half);
            let dirs: Vec<Vec3> = (0..g)
                .into_par_iter()
                .flat_map_iter(|a| {
                    (0..g).filter_map(move |b| {
                        let u = (a as f32 + 0.5) / g as f32;
                        let v = (b as f32 + 0.5) / g as f32;
                        let p = camera.image_point(i, j, u, v);
                        let (_, d) = camera.frame.ray(p.0, p.1)?;
                        let d = d.normalize();
                        (d.dot(sd) >= cos_half).then(|| d.as_vec3())
                    })
                })
                .collect();
            let coverage = dirs.len() as f32 / (g * g) as f32;
            (!dirs.is_empty()).then(|| SunPixel {
                pixel: j * w + i,
                radiance: disc.radiance,
                coverage,
                dirs,
                mirror: disc.mirror,
            })
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::View;
    use crate::scene::Scene;
    use std::path::Path;

    #[test]
    fn ruling_out_blocks_keeps_every_sun_pixel() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/office");
        let mut scene = Scene::new();
        for f in ["materials.rad", "office.rad", "sky_clear.rad"] {
            scene.load(&dir.join(f)).expect("sample office");
        }
        let prepared = PreparedScene::new(&scene);
        let mut views = Vec::new();
        for vf in ["fisheye.vf", "sunlit.vf"] {
            let mut v = View::default();
            v.apply_view_file(&dir.join("views").join(vf).display().to_string()).unwrap();
            views.push((v, 512));
            views.push((v, 70)); // coarse pixels: blocks of 8 reach far
        }
        let mut found = 0;
        for (view, side) in views {
            let camera = Camera::new(&view, side, side).unwrap();
            let fast = scan_sun_pixels(&prepared, &camera, true);
            let all = scan_sun_pixels(&prepared, &camera, false);
            let key = |p: &SunPixel| (p.pixel, p.coverage.to_bits(), p.dirs.len());
            assert_eq!(fast.iter().map(key).collect::<Vec<_>>(), all.iter().map(key).collect::<Vec<_>>(), "{side}²");
            found += all.len();
        }
        // The sun is in both views (seen through the window).
        assert!(found >= 4, "{found} sun pixels");
    }
}
