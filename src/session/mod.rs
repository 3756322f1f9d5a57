//! Progressive sessions (Accelerad thesis ch. 7): a view of a live scene rendered frame after
//! frame, with glare metrics and their standard errors every frame.
//!
//! - Frame 0 traces direct and specular light only (sources sampled at the first diffuse
//!   surface, no diffuse path continues): a first image at once.
//! - Every later frame traces one full path sample per pixel; the image is the mean of those
//!   frames (thesis eq. 7.1) in f64 sums that stay exact over 10,000 frames. Frame 0's biased
//!   preview is shown only until frame 1 exists.
//! - A frame uses one scene snapshot; when the scene version or the view changes, accumulation
//!   restarts at the next frame, and a frame rendered from an older snapshot is dropped, so no
//!   image ever mixes two scene versions.
//! - Frames run on the caller's thread within a time budget (`step`), or on a library thread in
//!   the background (`start`/`stop`) while the host edits the scene.
//! - A stop rule ends refinement when a chosen metric's standard error is below a target.

pub mod glare;
pub mod live;

pub use glare::{GlareEstimate, RegionEstimate, SessionRegion};
pub use live::{LiveScene, Snapshot};

use crate::error::{Error, Result};
use crate::image::display::{FalseColorScale, falsecolor_rgba8, tonemap_rgba8};
use crate::image::{Picture, View};
use crate::metrics::{GlareOptions, PixelGeometry};
use crate::render::accumulation::Accumulation;
use crate::render::renderer::{Camera, Renderer, SunPixel};
use crate::trace::integrator::TraceSettings;
use parking_lot::Mutex;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The metric a stop rule watches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopMetric {
    Dgp,
    Ev,
    Ugr,
}

/// Stop refining when `metric`'s standard error is at most `target` (DGP units, lux or UGR
/// units), after at least `min_frames` frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopRule {
    pub metric: StopMetric,
    pub target: f64,
    pub min_frames: u32,
}

#[derive(Clone, Debug)]
pub struct SessionOptions {
    /// Requested picture size; reduced to square pixels as rpict does.
    pub width: usize,
    pub height: usize,
    pub seed: u32,
    pub trace: TraceSettings,
    pub glare: GlareOptions,
    /// Range and mapping of the false-colour image.
    pub falsecolor: FalseColorScale,
    pub stop: Option<StopRule>,
    /// Stop after this many frames (frame 0 included); 0 = no limit.
    pub max_frames: u32,
}

impl Default for SessionOptions {
    fn default() -> Self {
        SessionOptions {
            width: 512,
            height: 512,
            seed: 1,
            trace: session_trace(),
            glare: GlareOptions::default(),
            falsecolor: FalseColorScale::default(),
            stop: None,
            max_frames: 0,
        }
    }
}

/// The path settings of a session: RADIANCE's defaults, with deeper bounces (from the second on)
/// continued at half the rate (unbiased roulette: the deep, smooth part of interreflection gets
/// fewer, heavier samples) and the sunlit-patch strategy on the first two vertices only. On the
/// sample office this costs 25–30 % less per frame for the same converged image.
pub fn session_trace() -> TraceSettings {
    TraceSettings { deep_bounces: 1, deep_survival: 0.5, sunlit_patch_depth: 1, ..TraceSettings::default() }
}

/// What a call to `step` did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameInfo {
    /// Frames rendered by this call.
    pub frames_rendered: u32,
    /// Frames in the current image (frame 0 included).
    pub frames_total: u32,
    pub elapsed_ms: f64,
    /// Scene version of the current image.
    pub scene_version: u64,
    /// Refinement has stopped (stop rule met or frame limit reached).
    pub converged: bool,
}

/// The image of one scene version and one view.
struct Image {
    generation: u64,
    version: u64,
    camera: Camera,
    suns: Arc<Vec<SunPixel>>,
    /// Frame 0 (direct and specular only).
    preview: Vec<[f32; 3]>,
    /// Frames 1…n.
    acc: Accumulation,
    /// Frames done, frame 0 included.
    frames: u32,
    glare: Option<GlareEstimate>,
    converged: bool,
}

/// Sun pixels of a view: the view generation, the suns (direction, radiance) they were found
/// for, and the pixels.
type ViewSuns = (u64, Vec<[f32; 6]>, Arc<Vec<SunPixel>>);

struct State {
    view: View,
    /// Bumped by a view change or a reset: frames rendered for an older one are dropped.
    generation: u64,
    geometry: Option<(u64, Arc<PixelGeometry>)>,
    regions: Vec<SessionRegion>,
    image: Option<Image>,
    /// Duration of the last full frame (to keep `step` within its budget).
    last_frame: Duration,
    /// Sun pixels of the view (generation) and the suns (direction, radiance) they were found for.
    suns: Option<ViewSuns>,
}

struct Inner {
    live: Arc<LiveScene>,
    options: SessionOptions,
    state: Mutex<State>,
}

struct Worker {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<()>,
}

/// A progressive session: one view of a live scene.
pub struct Session {
    inner: Arc<Inner>,
    worker: Mutex<Option<Worker>>,
}

/// Sampler pass index of frame 0 (kept apart from the full frames' 0, 1, 2, …).
const PREVIEW_PASS: u32 = 0x8000_0000;
/// Frame 0 traces one path per 2×2 pixels (a preview that is replaced by frame 1).
const PREVIEW_BLOCK: usize = 2;

impl Session {
    pub fn new(live: Arc<LiveScene>, view: View, options: SessionOptions) -> Result<Session> {
        view.validate()?;
        // Reject impossible sizes and views now rather than at the first frame.
        let camera = Camera::new(&view, options.width, options.height)?;
        if let Some(s) = &options.stop
            && !(s.target.is_finite() && s.target > 0.0)
        {
            return Err(Error::invalid(format!("stop target {} must be finite and > 0", s.target)));
        }
        options.falsecolor.validate()?;
        let geometry = PixelGeometry::new(&camera.frame, camera.width, camera.height)?;
        let state = State {
            view,
            generation: 1,
            geometry: Some((1, Arc::new(geometry))),
            regions: Vec::new(),
            image: None,
            last_frame: Duration::ZERO,
            suns: None,
        };
        Ok(Session { inner: Arc::new(Inner { live, options, state: Mutex::new(state) }), worker: Mutex::new(None) })
    }

    pub fn options(&self) -> &SessionOptions {
        &self.inner.options
    }

    /// Picture size after the square-pixel fit.
    pub fn size(&self) -> (usize, usize) {
        let st = self.inner.state.lock();
        match &st.geometry {
            Some((_, g)) => (g.width(), g.height()),
            None => (0, 0),
        }
    }

    /// Change the view; accumulation restarts at the next frame.
    pub fn set_view(&self, view: View) -> Result<()> {
        view.validate()?;
        let o = &self.inner.options;
        let camera = Camera::new(&view, o.width, o.height)?;
        let geometry = Arc::new(PixelGeometry::new(&camera.frame, camera.width, camera.height)?);
        let mut st = self.inner.state.lock();
        st.view = view;
        st.generation += 1;
        st.geometry = Some((st.generation, geometry));
        st.image = None;
        Ok(())
    }

    /// Register a region for TAL and contrast; returns its index.
    pub fn add_region(&self, region: SessionRegion) -> Result<usize> {
        region.region.check()?;
        if let Some(s) = &region.surround {
            s.check()?;
        }
        let mut st = self.inner.state.lock();
        st.regions.push(region);
        if let Some(img) = st.image.as_mut() {
            img.glare = None;
        }
        Ok(st.regions.len() - 1)
    }

    pub fn is_running(&self) -> bool {
        self.worker.lock().is_some()
    }

    /// Render whole frames on this thread until `budget` would be exceeded (at least one frame,
    /// unless refinement has stopped).
    pub fn step(&self, budget: Duration) -> Result<FrameInfo> {
        if self.is_running() {
            return Err(Error::invalid("the session is rendering in the background; stop it before stepping"));
        }
        let start = Instant::now();
        let mut rendered = 0;
        loop {
            if self.inner.converged_for_current() {
                break;
            }
            if self.inner.frame()? {
                rendered += 1;
            }
            let elapsed = start.elapsed();
            let next = self.inner.state.lock().last_frame;
            if elapsed + next > budget {
                break;
            }
        }
        Ok(self.inner.info(rendered, start.elapsed()))
    }

    /// Render in the background on a library thread until `stop`.
    pub fn start(&self) -> Result<()> {
        let mut worker = self.worker.lock();
        if worker.is_some() {
            return Ok(());
        }
        let stop = Arc::new(AtomicBool::new(false));
        let (inner, flag) = (self.inner.clone(), stop.clone());
        let handle = std::thread::Builder::new()
            .name("solstice-session".into())
            .spawn(move || {
                while !flag.load(Ordering::Relaxed) {
                    if inner.converged_for_current() {
                        // Idle until an edit or a view change makes a new image.
                        std::thread::sleep(Duration::from_millis(5));
                        continue;
                    }
                    // A frame that fails (a scene that cannot be traced) is retried after the next edit.
                    if inner.frame().is_err() {
                        std::thread::sleep(Duration::from_millis(20));
                    }
                }
            })
            .map_err(|e| Error::new(crate::ErrorKind::Io, format!("cannot start a session thread: {e}")))?;
        *worker = Some(Worker { stop, handle });
        Ok(())
    }

    /// Stop background rendering (waits for the frame in progress).
    pub fn stop(&self) {
        if let Some(w) = self.worker.lock().take() {
            w.stop.store(true, Ordering::Relaxed);
            let _ = w.handle.join();
        }
    }

    /// State of the current image.
    pub fn info(&self) -> FrameInfo {
        self.inner.info(0, Duration::ZERO)
    }

    /// The current image's radiance (W/sr/m² RGB), rows from the top; None before frame 0.
    pub fn radiance(&self) -> Option<(usize, usize, Vec<[f32; 3]>)> {
        let st = self.inner.state.lock();
        let img = st.image.as_ref()?;
        Some((img.camera.width, img.camera.height, image_radiance(img)))
    }

    /// Tone-mapped (`false_colour` false) or false-colour RGBA8 of the current image.
    pub fn rgba8(&self, false_colour: bool) -> Option<(usize, usize, Vec<u8>)> {
        let (w, h, rgb) = self.radiance()?;
        let bytes = if false_colour {
            let lum: Vec<f32> = rgb.iter().map(|&c| crate::image::display::luminance(c)).collect();
            falsecolor_rgba8(&lum, None, &self.inner.options.falsecolor)
        } else {
            tonemap_rgba8(&rgb)
        };
        Some((w, h, bytes))
    }

    /// Glare figures of the current image (computed once per frame, on demand).
    pub fn glare(&self) -> Result<GlareEstimate> {
        self.inner.glare()
    }

    /// The current image as a RADIANCE picture with its view and frame count.
    pub fn picture(&self) -> Result<Picture> {
        let st = self.inner.state.lock();
        let Some(img) = st.image.as_ref() else {
            return Err(Error::invalid("no frame has been rendered yet"));
        };
        let mut pic = Picture::new(img.camera.width, img.camera.height);
        pic.pixels = image_radiance(img);
        pic.view = Some(st.view.to_options_string());
        pic.header = vec![format!("FRAMES={}", img.frames), format!("SCENE_VERSION={}", img.version)];
        Ok(pic)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.stop();
    }
}

fn image_radiance(img: &Image) -> Vec<[f32; 3]> {
    if img.acc.passes == 0 {
        img.preview.clone()
    } else {
        (0..img.acc.width * img.acc.height).map(|i| img.acc.mean(i)).collect()
    }
}

impl Inner {
    fn converged_for_current(&self) -> bool {
        let st = self.state.lock();
        match &st.image {
            Some(img) => img.converged && img.version == self.live.version() && img.generation == st.generation,
            None => false,
        }
    }

    fn info(&self, rendered: u32, elapsed: Duration) -> FrameInfo {
        let st = self.state.lock();
        let (frames_total, scene_version, converged) =
            st.image.as_ref().map_or((0, 0, false), |i| (i.frames, i.version, i.converged));
        FrameInfo {
            frames_rendered: rendered,
            frames_total,
            elapsed_ms: elapsed.as_secs_f64() * 1e3,
            scene_version,
            converged,
        }
    }

    /// Render one frame of the current scene version and view. Returns false when the frame
    /// was dropped because the view changed while it rendered.
    fn frame(&self) -> Result<bool> {
        let t0 = Instant::now();
        let snap = self.live.snapshot();
        let o = &self.options;
        // Under the lock: (re)start the image if the scene or the view changed, and take what
        // the frame needs.
        // A new image (after an edit or a view change) is installed only once its frame 0
        // exists, so the previous one stays on show (and readable) until then.
        let (generation, frame_no, camera, suns, fresh) = {
            let mut st = self.state.lock();
            let stale = st.image.as_ref().is_none_or(|i| i.version != snap.version || i.generation != st.generation);
            if stale {
                let camera = Camera::new(&st.view, o.width, o.height)?;
                // Which pixels see a sun depends only on the view and the sun directions: an
                // edit of the geometry keeps them (finding them scans every pixel).
                let sun_key: Vec<[f32; 6]> =
                    snap.prepared.env.suns().map(|(d, r)| [d.dir.x, d.dir.y, d.dir.z, r.x, r.y, r.z]).collect();
                let suns = match &st.suns {
                    Some((g, k, p)) if *g == st.generation && *k == sun_key => p.clone(),
                    _ => {
                        let p = Renderer::new(&snap.prepared, camera, &o.trace, o.seed).sun_pixels();
                        st.suns = Some((st.generation, sun_key, p.clone()));
                        p
                    }
                };
                (st.generation, 0, camera, suns, true)
            } else {
                let img = st.image.as_ref().expect("not stale");
                (img.generation, img.frames, img.camera, img.suns.clone(), false)
            }
        };
        let pixels = if frame_no == 0 {
            let trace = TraceSettings { direct_only: true, ..o.trace.clone() };
            Renderer::with_sun_pixels(&snap.prepared, camera, &trace, o.seed, suns.clone())
                .pass_in_blocks(PREVIEW_PASS, PREVIEW_BLOCK)
        } else {
            Renderer::with_sun_pixels(&snap.prepared, camera, &o.trace, o.seed, suns.clone()).pass(frame_no - 1)
        };
        let mut st = self.state.lock();
        if st.generation != generation {
            return Ok(false);
        }
        if fresh {
            if st.image.as_ref().is_some_and(|old| old.generation == generation && old.version >= snap.version) {
                return Ok(false);
            }
            st.image = Some(Image {
                generation,
                version: snap.version,
                camera,
                suns,
                preview: Vec::new(),
                acc: Accumulation::new(camera.width, camera.height),
                frames: 0,
                glare: None,
                converged: false,
            });
        }
        let Some(img) = st.image.as_mut() else { return Ok(false) };
        if img.generation != generation || img.version != snap.version || img.frames != frame_no {
            return Ok(false);
        }
        if frame_no == 0 {
            img.preview = pixels;
        } else {
            img.acc.add_pass(&pixels);
            img.preview = Vec::new();
        }
        img.frames += 1;
        img.glare = None;
        if o.max_frames > 0 && img.frames >= o.max_frames {
            img.converged = true;
        }
        if frame_no > 0 {
            st.last_frame = t0.elapsed();
        }
        drop(st);
        if let Some(rule) = o.stop {
            let g = self.glare()?;
            let se = match rule.metric {
                StopMetric::Dgp => g.dgp_se,
                StopMetric::Ev => g.ev_se,
                StopMetric::Ugr => g.ugr_se,
            };
            // Frame 0 is biased and has no variance: never stop on it.
            if g.frames >= rule.min_frames.max(3) && se <= rule.target {
                let mut st = self.state.lock();
                if let Some(img) = st.image.as_mut()
                    && img.generation == generation
                {
                    img.converged = true;
                }
            }
        }
        Ok(true)
    }

    fn glare(&self) -> Result<GlareEstimate> {
        let (lum, var, frames, geom, regions) = {
            let st = self.state.lock();
            let Some(img) = st.image.as_ref() else {
                return Err(Error::invalid("no frame has been rendered yet"));
            };
            if let Some(g) = &img.glare {
                return Ok(g.clone());
            }
            let Some((_, geom)) = st.geometry.clone() else { return Err(Error::invalid("no view")) };
            let (lum, var) = if img.acc.passes == 0 {
                (
                    img.preview.iter().map(|&c| crate::image::display::luminance(c)).collect(),
                    vec![0.0; img.preview.len()],
                )
            } else {
                (img.acc.luminance_image(), img.acc.variance_image())
            };
            (lum, var, img.frames, geom, st.regions.clone())
        };
        let est = glare::estimate(&lum, &var, frames.saturating_sub(1).max(1), &geom, &self.options.glare, &regions)?;
        let est = GlareEstimate { frames, ..est };
        let mut st = self.state.lock();
        if let Some(img) = st.image.as_mut()
            && img.frames == frames
        {
            img.glare = Some(est.clone());
        }
        Ok(est)
    }
}
