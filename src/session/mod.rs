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
//! - Frames render on the CPU or the GPU engine (`SessionOptions::engine`, see [`engine`]): the
//!   same frames, accumulated here or, for an image on the GPU, in the device's sums (what the
//!   host reads is then made on the device: [`engine::DeviceImage`]).

pub mod cached;
pub mod engine;
pub mod glare;
pub mod live;

pub use glare::{GlareEstimate, RegionEstimate, SessionRegion};
pub use live::{LiveScene, Snapshot};

use crate::cache::fingerprint::{SceneKeys, WorldBox};
use crate::cache::update::{UpdateStats, update_cache};
use crate::cache::{CacheLookup, CacheOptions, IrradianceCache};
use crate::error::{Error, Result};
use crate::gpu::Engine;
use crate::gpu::display::DisplayMap;
use crate::image::denoise::filter_display;
use crate::image::display::{FalseColorScale, falsecolor_rgba8, luminance, tonemap_rgba8};
use crate::image::{Picture, View};
use crate::metrics::{GlareOptions, PixelGeometry};
use crate::render::accumulation::Accumulation;
use crate::render::renderer::{Camera, Renderer, SunPixel};
use crate::trace::integrator::TraceSettings;
use cached::{CacheError, CachedImage};
use engine::{DeviceImage, GpuFrame, SessionEngine};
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
    /// Cache mode: frames read this irradiance cache at their primary surfaces while the
    /// scene is the one it was built for (see [`cached`]); None = unbiased path tracing.
    pub cache: Option<Arc<IrradianceCache>>,
    /// Pixels the cache's error in the view is measured on.
    pub cache_validation_pixels: u32,
    /// The engine that renders frames (see [`engine`]): `Gpu` fails at [`Session::new`]
    /// without a GPU adapter; `Auto` renders on the CPU without a discrete or integrated GPU;
    /// cached frames render on the CPU.
    pub engine: Engine,
    /// `rgba8` shows the mean radiance through the display filter ([`crate::image::denoise`]);
    /// the radiance, picture and glare figures are never filtered.
    pub display_filter: bool,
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
            cache: None,
            cache_validation_pixels: cached::DEFAULT_VALIDATION_PIXELS,
            engine: Engine::Cpu,
            display_filter: true,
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
#[derive(Clone, Debug, Default, PartialEq)]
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
    pub cache_state: CacheState,
    /// Cached frames in the current image (cache mode; 0 otherwise).
    pub cached_frames: u32,
    /// The engine that rendered the current image's latest frame (`Cpu` or `Gpu`; before any
    /// frame, the one the session renders on).
    pub engine: Engine,
    /// Why the session renders on the CPU engine although `Gpu` or `Auto` was asked for (no
    /// hardware GPU under `Auto`, or the GPU failed at a frame), if it does.
    pub fallback: Option<String>,
}

/// What a session's current image is made of, with respect to its cache.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CacheState {
    /// No cache: unbiased path tracing.
    #[default]
    None = 0,
    /// Cached frames are shown (and unbiased ones may be accumulating behind them).
    Cached = 1,
    /// The session left the cache: unbiased frames are shown.
    Refined = 2,
    /// The scene is not the one the cache was built for (after an edit): unbiased path tracing.
    Stale = 3,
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
    /// Cache mode: the frames in `acc` are cached ones (see [`cached`]). None with a session
    /// cache means the cache does not fit this scene version.
    cached: Option<CachedImage>,
    /// The engine that rendered the latest frame.
    engine: Engine,
    /// The image kept on the device (GPU engine, no cache): its frames are in the kernel's sums,
    /// and `preview` and `acc` stay empty.
    device: Option<DeviceImage>,
}

/// A session image as the host reads it: the mean radiance (frame 0's preview before frame 1)
/// and, as asked ([`Wanted`]), the per-pixel variance of its mean luminance (0 for a preview)
/// and the mean luminance, rows from the top.
struct ShownImage {
    width: usize,
    height: usize,
    rgb: Vec<[f32; 3]>,
    /// The mean luminance (cd/m²), for [`Wanted::Glare`] (else empty).
    luminance: Vec<f32>,
    /// For [`Wanted::Variance`] and [`Wanted::Glare`] (else empty).
    variance: Vec<f32>,
    passes: u32,
    frames: u32,
    version: u64,
}

/// What [`Inner::shown_image`] reads beside the mean radiance.
#[derive(Clone, Copy, PartialEq)]
enum Wanted {
    Radiance,
    /// The display filter's input.
    Variance,
    /// The glare estimate's input: luminance and variance.
    Glare,
}

/// How a frame's pixels came back from [`Inner::render_frame`].
enum FramePixels {
    /// Pixels for the host's preview or accumulation.
    Host(Vec<[f32; 3]>),
    /// The frame is in the image's sums on the device; a preview comes with the new image's kernel.
    Device(Option<DeviceImage>),
    /// The GPU failed on an image kept on the device, whose sums cannot be trusted: the image
    /// restarts at frame 0 (on the CPU engine).
    Restart,
}

impl Image {
    /// The accumulation the session shows and measures.
    fn shown(&self) -> &Accumulation {
        match &self.cached {
            Some(CachedImage { refine: Some(r), showing_refine: true, .. }) => r,
            _ => &self.acc,
        }
    }

    /// `session_has_cache`: the session was given a cache.
    fn cache_state(&self, session_has_cache: bool) -> CacheState {
        match &self.cached {
            Some(c) if c.showing_refine => CacheState::Refined,
            Some(_) => CacheState::Cached,
            None if session_has_cache => CacheState::Stale,
            None => CacheState::None,
        }
    }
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
    /// The engine frames render on and why it is the CPU if it is (a copy of the
    /// [`SessionEngine`]'s, readable while a frame renders).
    engine: (Engine, Option<String>),
}

/// The caches of a cache-mode session: the one it was given and those derived from it for edited
/// scenes ([`crate::cache::update`]), and the one that fits the scene version frames now read.
#[derive(Default)]
struct CacheSlot {
    /// The given cache first (once a scene it fits was seen), then derived ones, oldest first.
    entries: Vec<CacheEntry>,
    /// A scene version and the cache that fits it (None: none does).
    resolved: Option<(u64, Option<Arc<IrradianceCache>>)>,
    last_update: Option<UpdateStats>,
    /// The caches' errors measured in views (view generation, the cache): a shade toggled back
    /// reads its cache again, and its view's error is known (0.3 s less to the cached frame).
    view_errors: Vec<(u64, Arc<IrradianceCache>, CacheError)>,
}

/// View errors kept (a few caches, one view each).
const MAX_VIEW_ERRORS: usize = 8;

/// A cache with the scene parts it was made for and the scene-frame origin of its records.
struct CacheEntry {
    cache: Arc<IrradianceCache>,
    keys: SceneKeys,
    center: glam::DVec3,
}

/// Caches a session keeps (toggling a shade back and forth re-samples once per state).
const MAX_CACHES: usize = 4;

/// The entry closest to a scene with parts `keys` — fewest changed meshes, a sky change last,
/// the most recent of equals — and what changed from it.
fn nearest_entry<'a>(entries: &'a [CacheEntry], keys: &SceneKeys) -> Option<(&'a CacheEntry, Option<Vec<WorldBox>>)> {
    entries
        .iter()
        .map(|e| (e, e.keys.changed_boxes(keys)))
        .enumerate()
        .min_by_key(|(i, (_, c))| (c.as_ref().map_or(usize::MAX, |b| b.len()), usize::MAX - i))
        .map(|(_, x)| x)
}

struct Inner {
    live: Arc<LiveScene>,
    options: SessionOptions,
    state: Mutex<State>,
    /// Locked apart from `state`: deriving a cache after an edit takes a while.
    cache_slot: Mutex<CacheSlot>,
    /// Locked for the whole of a frame's render (frames render one at a time).
    engine: Mutex<SessionEngine>,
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
        let engine = SessionEngine::new(options.engine)?;
        let state = State {
            view,
            generation: 1,
            geometry: Some((1, Arc::new(geometry))),
            regions: Vec::new(),
            image: None,
            last_frame: Duration::ZERO,
            suns: None,
            engine: (engine.current(), engine.fallback().map(String::from)),
        };
        // The given cache is taken as the base now if it fits the scene as it is: a host that edits
        // before the first cached frame must still find the scene it was built for.
        let mut slot = CacheSlot::default();
        if let Some(given) = &options.cache {
            let snap = live.snapshot();
            let scene = live.read();
            if scene.version == snap.version
                && crate::cache::fingerprint::scene_fingerprint(&scene) == given.scene_fingerprint
            {
                let keys = SceneKeys::of(&scene);
                slot.entries.push(CacheEntry { cache: given.clone(), keys, center: snap.prepared.accel.center });
            }
        }
        let inner =
            Inner { live, options, state: Mutex::new(state), cache_slot: Mutex::new(slot), engine: Mutex::new(engine) };
        Ok(Session { inner: Arc::new(inner), worker: Mutex::new(None) })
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

    /// The current image's radiance (W/sr/m² RGB), rows from the top; None before frame 0 (and
    /// when an image on the GPU cannot be read).
    pub fn radiance(&self) -> Option<(usize, usize, Vec<[f32; 3]>)> {
        let img = self.inner.shown_image(Wanted::Radiance).ok()??;
        Some((img.width, img.height, img.rgb))
    }

    /// Tone-mapped (`false_colour` false) or false-colour RGBA8 of the current image, through
    /// the display filter unless the options turn it off.
    pub fn rgba8(&self, false_colour: bool) -> Option<(usize, usize, Vec<u8>)> {
        self.rgba8_with_filter(false_colour, self.inner.options.display_filter)
    }

    /// [`Session::rgba8`] with the display filter on or off for this call, whatever the
    /// options say (the C ABI's `SOL_DISPLAY_UNFILTERED`). Frame 0's preview, which has no
    /// variance, is shown as it is. An image on the GPU is displayed there (the same functions,
    /// src/gpu/display.rs), and only its bytes are read back.
    pub fn rgba8_with_filter(&self, false_colour: bool, filter: bool) -> Option<(usize, usize, Vec<u8>)> {
        let scale = self.inner.options.falsecolor;
        let device = {
            let st = self.inner.state.lock();
            let img = st.image.as_ref()?;
            img.device.clone().map(|d| (d, img.camera.width, img.camera.height))
        };
        if let Some((d, w, h)) = device {
            let map = if false_colour { DisplayMap::FalseColour(scale) } else { DisplayMap::Tonemap };
            return d.lock().display_rgba8(map, filter).ok().map(|bytes| (w, h, bytes));
        }
        let wanted = if filter { Wanted::Variance } else { Wanted::Radiance };
        let img = self.inner.shown_image(wanted).ok()??;
        let rgb = if filter && img.passes > 0 {
            filter_display(img.width, img.height, &img.rgb, &img.variance, img.passes)
        } else {
            img.rgb
        };
        let bytes = if false_colour {
            let lum: Vec<f32> = rgb.iter().map(|&c| luminance(c)).collect();
            falsecolor_rgba8(&lum, None, &scale)
        } else {
            tonemap_rgba8(&rgb)
        };
        Some((img.width, img.height, bytes))
    }

    /// Make the next frame of an image kept on the GPU fail as a lost device would; false when
    /// the current image is not on the device. For tests of the fallback (the session's device
    /// is the process's, so they cannot destroy it).
    #[doc(hidden)]
    pub fn simulate_gpu_failure(&self) -> bool {
        let device = self.inner.state.lock().image.as_ref().and_then(|i| i.device.clone());
        match device {
            Some(d) => {
                d.lock().fail_next_pass();
                true
            }
            None => false,
        }
    }

    /// What the last derivation of the cache for an edited scene did (cache mode).
    pub fn cache_update(&self) -> Option<UpdateStats> {
        self.inner.cache_slot.lock().last_update
    }

    /// Glare figures of the current image (computed once per frame, on demand).
    pub fn glare(&self) -> Result<GlareEstimate> {
        self.inner.glare()
    }

    /// The current image as a RADIANCE picture with its view and frame count.
    pub fn picture(&self) -> Result<Picture> {
        let view = self.inner.state.lock().view.to_options_string();
        let Some(img) = self.inner.shown_image(Wanted::Radiance)? else {
            return Err(Error::invalid("no frame has been rendered yet"));
        };
        let mut pic = Picture::new(img.width, img.height);
        pic.pixels = img.rgb;
        pic.view = Some(view);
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
    let acc = img.shown();
    if acc.passes == 0 { img.preview.clone() } else { (0..acc.width * acc.height).map(|i| acc.mean(i)).collect() }
}

/// Sampler pass index of the unbiased frames a cache-mode image refines with (apart from the
/// cached frames' 0, 1, 2, …).
const REFINE_PASS: u32 = 0x4000_0000;

/// What one frame renders.
#[derive(Clone, Copy, PartialEq)]
enum FrameKind {
    Preview,
    /// A path-traced frame; in cache mode, an unbiased refinement frame.
    Full(u32),
    Cached(u32),
}

impl Inner {
    /// The current image as the host reads it (None before frame 0), with what is `wanted`. An
    /// image on the device is read from it outside the state lock (its kernel's lock waits for a
    /// frame in progress).
    fn shown_image(&self, wanted: Wanted) -> Result<Option<ShownImage>> {
        let device = {
            let st = self.state.lock();
            let Some(img) = st.image.as_ref() else { return Ok(None) };
            let (width, height) = (img.camera.width, img.camera.height);
            match &img.device {
                Some(d) => (d.clone(), width, height, img.frames, img.version),
                None => {
                    let acc = img.shown();
                    let rgb = image_radiance(img);
                    let variance = match (wanted, acc.passes) {
                        (Wanted::Radiance, _) => Vec::new(),
                        (_, 0) => vec![0.0; width * height],
                        _ => acc.variance_image(),
                    };
                    let luminance = match (wanted, acc.passes) {
                        (Wanted::Glare, 0) => rgb.iter().map(|&c| luminance(c)).collect(),
                        (Wanted::Glare, _) => acc.luminance_image(),
                        _ => Vec::new(),
                    };
                    return Ok(Some(ShownImage {
                        width,
                        height,
                        rgb,
                        luminance,
                        variance,
                        passes: acc.passes,
                        frames: img.frames,
                        version: img.version,
                    }));
                }
            }
        };
        let (d, width, height, frames, version) = device;
        let kernel = d.lock();
        let (rgb, variance) = kernel.mean_and_variance()?;
        let (luminance, variance) = match wanted {
            Wanted::Radiance => (Vec::new(), Vec::new()),
            Wanted::Variance => (Vec::new(), variance),
            Wanted::Glare => (rgb.iter().map(|&c| luminance(c)).collect(), variance),
        };
        Ok(Some(ShownImage { width, height, rgb, luminance, variance, passes: kernel.passes(), frames, version }))
    }

    fn converged_for_current(&self) -> bool {
        let st = self.state.lock();
        match &st.image {
            Some(img) => img.converged && img.version == self.live.version() && img.generation == st.generation,
            None => false,
        }
    }

    fn info(&self, rendered: u32, elapsed: Duration) -> FrameInfo {
        let st = self.state.lock();
        let (frames_total, scene_version, converged, cache_state, cached_frames, engine) =
            st.image.as_ref().map_or((0, 0, false, CacheState::None, 0, st.engine.0), |i| {
                (
                    i.frames,
                    i.version,
                    i.converged,
                    i.cache_state(self.options.cache.is_some()),
                    if i.cached.is_some() { i.acc.passes } else { 0 },
                    i.engine,
                )
            });
        FrameInfo {
            frames_rendered: rendered,
            frames_total,
            elapsed_ms: elapsed.as_secs_f64() * 1e3,
            scene_version,
            converged,
            cache_state,
            cached_frames,
            engine,
            fallback: st.engine.1.clone(),
        }
    }

    /// The cache that fits the scene of `snap` (cache mode): the given one, one derived for an
    /// earlier edit, or one derived now from the latest ([`update_cache`]: records the edit can
    /// change dropped or re-sampled). None without a cache, or when the given cache fits no
    /// scene this session has seen (it was built for another scene).
    fn cache_for(&self, snap: &Snapshot) -> Option<Arc<IrradianceCache>> {
        let given = self.options.cache.as_ref()?;
        let mut slot = self.cache_slot.lock();
        if let Some((v, c)) = &slot.resolved
            && *v == snap.version
        {
            return c.clone();
        }
        let (fp, keys) = {
            let scene = self.live.read();
            if scene.version != snap.version {
                return None; // edited meanwhile: this frame is dropped
            }
            (crate::cache::fingerprint::scene_fingerprint(&scene), SceneKeys::of(&scene))
        };
        let center = snap.prepared.accel.center;
        let found = if let Some(e) = slot.entries.iter().find(|e| e.cache.scene_fingerprint == fp) {
            Some(e.cache.clone())
        } else if let Some((base, changed)) = nearest_entry(&slot.entries, &keys) {
            let options =
                CacheOptions { seed: self.options.seed, trace: self.options.trace.clone(), ..CacheOptions::default() };
            let (cache, stats) =
                update_cache(&base.cache, base.center, changed.as_deref(), &snap.prepared, fp, &options);
            let cache = Arc::new(cache);
            slot.last_update = Some(stats);
            if slot.entries.len() >= MAX_CACHES {
                slot.entries.remove(1); // the given cache stays
            }
            slot.entries.push(CacheEntry { cache: cache.clone(), keys, center });
            Some(cache)
        } else if given.scene_fingerprint == fp {
            // (Not taken at creation: the scene was edited meanwhile, and this edit went back.)
            slot.entries.push(CacheEntry { cache: given.clone(), keys, center });
            Some(given.clone())
        } else {
            None
        };
        slot.resolved = Some((snap.version, found.clone()));
        found
    }

    /// The cache's error in the view of `generation` (measured once per view and cache: the
    /// same cache is read only by scenes of the content it fits).
    fn view_error(
        &self,
        generation: u64,
        cache: &Arc<IrradianceCache>,
        snap: &Snapshot,
        camera: &Camera,
    ) -> Result<CacheError> {
        let known = |slot: &CacheSlot| {
            slot.view_errors.iter().find(|(g, c, _)| *g == generation && Arc::ptr_eq(c, cache)).map(|e| e.2)
        };
        if let Some(e) = known(&self.cache_slot.lock()) {
            return Ok(e);
        }
        let o = &self.options;
        let geom = PixelGeometry::new(&camera.frame, camera.width, camera.height)?;
        let e =
            cached::view_cache_error(&snap.prepared, cache, camera, &geom, &o.trace, o.seed, o.cache_validation_pixels);
        let mut slot = self.cache_slot.lock();
        if slot.view_errors.len() >= MAX_VIEW_ERRORS {
            slot.view_errors.remove(0);
        }
        slot.view_errors.push((generation, cache.clone(), e));
        Ok(e)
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
        let (generation, frame_no, mut kind, camera, suns, fresh, use_cache, device) = {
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
                // Whether a cache fits this version is settled at its first cached frame
                // (deriving one after an edit takes a while; frame 0 does not wait for it).
                let use_cache = o.cache.is_some();
                (st.generation, 0, FrameKind::Preview, camera, suns, true, use_cache, None)
            } else {
                let img = st.image.as_ref().expect("not stale");
                let kind = match &img.cached {
                    None => FrameKind::Full(img.frames - 1),
                    Some(c) => {
                        let se = (img.acc.passes >= 2).then(|| {
                            crate::metrics::uncertainty::ev_std_error(
                                &st.geometry.as_ref().expect("a view").1,
                                &img.acc.variance_image(),
                            )
                        });
                        if c.wants_cached_frame(se) {
                            FrameKind::Cached(img.acc.passes)
                        } else {
                            FrameKind::Full(REFINE_PASS + c.refine.as_ref().map_or(0, |r| r.passes))
                        }
                    }
                };
                let device = img.device.clone();
                (img.generation, img.frames, kind, img.camera, img.suns.clone(), false, img.cached.is_some(), device)
            }
        };
        let cache = if let FrameKind::Cached(pass) = kind {
            let cache = self.cache_for(&snap);
            if cache.is_none() {
                if pass > 0 {
                    return Ok(false); // the scene changed under this image: a new one starts
                }
                // No cache fits this scene: the image path-traces (STALE).
                let mut st = self.state.lock();
                if let Some(img) = st.image.as_mut()
                    && img.generation == generation
                    && img.version == snap.version
                    && img.frames == frame_no
                {
                    img.cached = None;
                }
                kind = FrameKind::Full(frame_no - 1);
            }
            cache
        } else {
            None
        };
        let lookup = cache.as_deref().map(|c| CacheLookup { cache: c, accel: &snap.prepared.accel });
        let (pixels, engine) =
            self.render_frame(kind, &snap, generation, camera, &suns, lookup.as_ref(), !use_cache, device.as_ref());
        // The cache's error in this view, measured once per image with its first cached frame.
        let cache_error = match (kind, &cache) {
            (FrameKind::Cached(0), Some(cache)) => Some(self.view_error(generation, cache, &snap, &camera)?),
            _ => None,
        };
        // Copied before taking the state lock, which never waits for a frame's render.
        let engine_now = {
            let e = self.engine.lock();
            (e.current(), e.fallback().map(String::from))
        };
        let mut st = self.state.lock();
        st.engine = engine_now;
        if st.generation != generation {
            return Ok(false);
        }
        if let FramePixels::Restart = pixels {
            // The image starts again, from frame 0 on the CPU engine, now.
            st.image = None;
            drop(st);
            return self.frame();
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
                cached: use_cache.then(|| CachedImage {
                    error: CacheError::default(),
                    refine: None,
                    showing_refine: false,
                }),
                engine,
                device: None,
            });
        }
        let geometry = st.geometry.as_ref().map(|(_, g)| g.clone());
        let Some(img) = st.image.as_mut() else { return Ok(false) };
        if img.generation != generation || img.version != snap.version || img.frames != frame_no {
            return Ok(false);
        }
        img.engine = engine;
        let pixels = match pixels {
            FramePixels::Host(px) => px,
            FramePixels::Restart => Vec::new(), // (returned above)
            FramePixels::Device(device) => {
                // On the device: frame 0 brings the image's kernel, later frames are in its sums.
                if let Some(d) = device {
                    img.device = Some(d);
                }
                img.preview = Vec::new();
                Vec::new()
            }
        };
        match kind {
            _ if img.device.is_some() => {}
            FrameKind::Preview => img.preview = pixels,
            FrameKind::Cached(_) => {
                img.acc.add_pass(&pixels);
                img.preview = Vec::new();
                if let (Some(c), Some(e)) = (img.cached.as_mut(), cache_error) {
                    c.error = e;
                }
            }
            FrameKind::Full(_) => match img.cached.as_mut() {
                None => {
                    img.acc.add_pass(&pixels);
                    img.preview = Vec::new();
                }
                Some(c) => {
                    let refine = c.refine.get_or_insert_with(|| Accumulation::new(camera.width, camera.height));
                    refine.add_pass(&pixels);
                    // Show the unbiased image once its Ev is as certain as the cached one's total error.
                    if !c.showing_refine
                        && refine.passes >= 2
                        && let Some(geom) = &geometry
                    {
                        let se_refine = crate::metrics::uncertainty::ev_std_error(geom, &refine.variance_image());
                        let se_cached = crate::metrics::uncertainty::ev_std_error(geom, &img.acc.variance_image());
                        c.showing_refine = se_refine <= se_cached.hypot(c.error.ev_error());
                    }
                }
            },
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
            // The stated error: the standard error, and in cached frames the cache's error too.
            let (se, bias, bias_se) = match rule.metric {
                StopMetric::Dgp => (g.dgp_se, g.dgp_cache_bias, g.dgp_cache_bias_std_error),
                StopMetric::Ev => (g.ev_se, g.ev_cache_bias, g.ev_cache_bias_std_error),
                StopMetric::Ugr => (g.ugr_se, 0.0, 0.0),
            };
            let error = se.hypot(bias).hypot(bias_se);
            // Frame 0 is biased and has no variance: never stop on it.
            if g.frames >= rule.min_frames.max(3) && g.passes >= 2 && error <= rule.target {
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

    /// Render `kind` of `snap` (view `generation`) on the session's engine; returns the pixels
    /// and the engine that rendered them. Preview and path-traced frames go to the GPU when the
    /// session is on it: a new image's preview stays there when `resident` (no cache: the image
    /// is kept on the device, [`DeviceImage`]), and a frame of an image kept there (`device`)
    /// adds to its sums. A GPU error moves the session to the CPU engine, which renders this
    /// frame (passes depend only on the seed, so a host image goes on; an image on the device
    /// restarts). Cached frames read the irradiance cache (`lookup`) on the CPU engine.
    #[allow(clippy::too_many_arguments)]
    fn render_frame(
        &self,
        kind: FrameKind,
        snap: &Snapshot,
        generation: u64,
        camera: Camera,
        suns: &Arc<Vec<SunPixel>>,
        lookup: Option<&CacheLookup>,
        resident: bool,
        device: Option<&DeviceImage>,
    ) -> (FramePixels, Engine) {
        let o = &self.options;
        let on_gpu = match kind {
            FrameKind::Preview => Some(GpuFrame::Preview { pass: PREVIEW_PASS, block: PREVIEW_BLOCK }),
            FrameKind::Full(pass) => Some(GpuFrame::Pass(pass)),
            FrameKind::Cached(_) => None,
        };
        if let Some(frame) = on_gpu {
            let mut engine = self.engine.lock();
            if engine.current() == Engine::Gpu {
                let (p, t, seed) = (&snap.prepared, &o.trace, o.seed);
                let done = match (frame, device) {
                    (GpuFrame::Pass(n), Some(d)) => {
                        engine.device_pass(d, n, p, t, seed).map(|_| FramePixels::Device(None))
                    }
                    (GpuFrame::Preview { pass, block }, _) if resident => engine
                        .device_preview(pass, block, snap.version, p, &camera, suns, t, seed)
                        .map(|d| FramePixels::Device(Some(d))),
                    _ => engine
                        .gpu_frame(frame, snap.version, generation, p, &camera, suns, t, seed)
                        .map(FramePixels::Host),
                };
                match done {
                    Ok(px) => return (px, Engine::Gpu),
                    Err(e) => {
                        engine.fall_back(&e.message);
                        if device.is_some() {
                            return (FramePixels::Restart, Engine::Cpu);
                        }
                    }
                }
            } else if device.is_some() {
                return (FramePixels::Restart, Engine::Cpu);
            }
        }
        let renderer =
            |trace: &TraceSettings| Renderer::with_sun_pixels(&snap.prepared, camera, trace, o.seed, suns.clone());
        let pixels = match kind {
            FrameKind::Preview => {
                let trace = TraceSettings { direct_only: true, ..o.trace.clone() };
                renderer(&trace).pass_in_blocks(PREVIEW_PASS, PREVIEW_BLOCK)
            }
            FrameKind::Full(pass) => renderer(&o.trace).pass(pass),
            FrameKind::Cached(pass) => renderer(&o.trace)
                .with_cache(lookup.map(|l| l as &dyn crate::trace::integrator::IndirectLookup))
                .pass(pass),
        };
        (FramePixels::Host(pixels), Engine::Cpu)
    }

    fn glare(&self) -> Result<GlareEstimate> {
        let (cache_error, geom, regions) = {
            let st = self.state.lock();
            let Some(img) = st.image.as_ref() else {
                return Err(Error::invalid("no frame has been rendered yet"));
            };
            if let Some(g) = &img.glare {
                return Ok(g.clone());
            }
            let Some((_, geom)) = st.geometry.clone() else { return Err(Error::invalid("no view")) };
            let shown = img.shown();
            // The cache's error counts while cached frames are shown.
            let cache_error = img.cached.as_ref().filter(|c| !c.showing_refine && shown.passes > 0).map(|c| c.error);
            (cache_error, geom, st.regions.clone())
        };
        let Some(img) = self.shown_image(Wanted::Glare)? else {
            return Err(Error::invalid("no frame has been rendered yet"));
        };
        let (lum, var, passes, frames, version) = (img.luminance, img.variance, img.passes, img.frames, img.version);
        let est = glare::estimate(&lum, &var, passes.max(1), &geom, &self.options.glare, &regions)?;
        let mut est = GlareEstimate { frames, passes, ..est };
        if let Some(e) = cache_error {
            est.cached = true;
            est.ev_cache_bias = e.ev_bias;
            est.ev_cache_bias_std_error = e.ev_bias_std_error;
            est.dgp_cache_bias = est.dgp_d_ev * e.ev_bias;
            est.dgp_cache_bias_std_error = est.dgp_d_ev.abs() * e.ev_bias_std_error;
        }
        let mut st = self.state.lock();
        if let Some(img) = st.image.as_mut()
            && img.frames == frames
            && img.version == version
        {
            img.glare = Some(est.clone());
        }
        Ok(est)
    }
}
