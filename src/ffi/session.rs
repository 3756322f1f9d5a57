//! `SolSession`: a progressive render of one view of a scene, stepped by the host or run in the
//! background, with images and glare metrics (and their standard errors) after every frame.

use super::handles::{self, Kind};
use super::scene::{SolScene, scene_arg, str_arg, write_out};
use super::status::{FfiError, SOL_STATUS_BUFFER_TOO_SMALL, SolStatus};
use super::{boundary, guard};
use crate::image::display::FalseColorScale;
use crate::image::{View, ViewType};
use crate::metrics::Region;
use crate::session::{Session, SessionOptions, SessionRegion, StopMetric, StopRule};
use crate::trace::integrator::TraceSettings;
use glam::DVec3;
use std::ffi::c_char;
use std::time::Duration;

/// `-vtv` perspective.
pub const SOL_VIEW_PERSPECTIVE: u32 = 0;
/// `-vtl` parallel; `vh`/`vv` are world sizes in metres.
pub const SOL_VIEW_PARALLEL: u32 = 1;
/// `-vta` angular (equidistant) fisheye, the usual glare view.
pub const SOL_VIEW_ANGULAR: u32 = 2;
/// `-vth` hemispherical fisheye.
pub const SOL_VIEW_HEMISPHERICAL: u32 = 3;
/// `-vts` planisphere (stereographic) fisheye.
pub const SOL_VIEW_PLANISPHERE: u32 = 4;
/// `-vtc` cylindrical panorama.
pub const SOL_VIEW_CYLINDRICAL: u32 = 5;

/// A RADIANCE view (`-vt? -vp -vd -vu -vh -vv -vs -vl -vo -va`). Initialise with
/// `sol_view_default` or `sol_view_parse`. Grows by appending fields.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolView {
    /// `sizeof(SolView)` as the caller compiled it.
    pub size: u32,
    /// One of the `SOL_VIEW_*` values.
    pub kind: u32,
    pub vp: [f64; 3],
    pub vd: [f64; 3],
    pub vu: [f64; 3],
    pub vh: f64,
    pub vv: f64,
    pub vs: f64,
    pub vl: f64,
    pub vo: f64,
    pub va: f64,
}

pub(crate) const VIEW_V1_SIZE: usize = 128;
const _: () = assert!(std::mem::size_of::<SolView>() == VIEW_V1_SIZE);

const VIEW_KINDS: [ViewType; 6] = [
    ViewType::Perspective,
    ViewType::Parallel,
    ViewType::Angular,
    ViewType::Hemispherical,
    ViewType::Planisphere,
    ViewType::Cylindrical,
];

impl SolView {
    fn from_view(v: &View) -> SolView {
        SolView {
            size: VIEW_V1_SIZE as u32,
            kind: VIEW_KINDS.iter().position(|k| *k == v.kind).unwrap_or(0) as u32,
            vp: v.vp.to_array(),
            vd: v.vd.to_array(),
            vu: v.vu.to_array(),
            vh: v.vh,
            vv: v.vv,
            vs: v.vs,
            vl: v.vl,
            vo: v.vo,
            va: v.va,
        }
    }

    pub(crate) fn to_view(self, f: &str) -> Result<View, FfiError> {
        let kind = *VIEW_KINDS.get(self.kind as usize).ok_or_else(|| {
            FfiError::invalid(f, format!("view->kind is {}: expected a SOL_VIEW_* value, 0 to 5", self.kind))
        })?;
        let all = [self.vh, self.vv, self.vs, self.vl, self.vo, self.va];
        if self.vp.iter().chain(&self.vd).chain(&self.vu).chain(&all).any(|v| !v.is_finite()) {
            return Err(FfiError::invalid(f, "view has a non-finite value"));
        }
        let v = View {
            kind,
            vp: DVec3::from_array(self.vp),
            vd: DVec3::from_array(self.vd),
            vu: DVec3::from_array(self.vu),
            vh: self.vh,
            vv: self.vv,
            vo: self.vo,
            va: self.va,
            vs: self.vs,
            vl: self.vl,
        };
        v.validate().map_err(|e| FfiError::invalid(f, format!("view: {}", e.message)))?;
        Ok(v)
    }
}

/// Read a caller struct whose first field is its `size`, refusing sizes below `min`.
unsafe fn read_sized<T: Copy>(f: &str, arg: &str, p: *const T, min: usize, init: &str) -> Result<T, FfiError> {
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    // SAFETY: non-NULL; every version of the struct starts with a u32 `size`.
    let size = unsafe { std::ptr::read_unaligned(p.cast::<u32>()) } as usize;
    if size < min {
        return Err(FfiError::invalid(
            f,
            format!("{arg}->size is {size} but the struct is at least {min} bytes (initialise it with {init})"),
        ));
    }
    // SAFETY: at least `min` = size_of::<T>() bytes are readable.
    Ok(unsafe { std::ptr::read_unaligned(p) })
}

/// Read a struct that grows by appending fields: the caller's `size` bytes of it (at least
/// `min`), the fields it does not have zeroed. Returns the struct and the caller's size.
///
/// # Safety
/// `p` NULL or valid for reads of its `size` field's bytes.
pub(crate) unsafe fn read_versioned<T: Copy>(
    f: &str,
    arg: &str,
    p: *const T,
    min: usize,
    init: &str,
) -> Result<(T, usize), FfiError> {
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    // SAFETY: non-NULL; every version of the struct starts with a u32 `size`.
    let size = unsafe { std::ptr::read_unaligned(p.cast::<u32>()) } as usize;
    if size < min {
        return Err(FfiError::invalid(
            f,
            format!("{arg}->size is {size} but the struct is at least {min} bytes (initialise it with {init})"),
        ));
    }
    let mut v = std::mem::MaybeUninit::<T>::zeroed();
    let n = size.min(std::mem::size_of::<T>());
    // SAFETY: `n` bytes are readable by contract; every T here is plain data, valid when zeroed.
    unsafe {
        std::ptr::copy_nonoverlapping(p.cast::<u8>(), v.as_mut_ptr().cast::<u8>(), n);
        Ok((v.assume_init(), size))
    }
}

/// Write the first `size` bytes (at most the whole struct) of `v` to the caller's `p`.
///
/// # Safety
/// `p` valid for writes of `size.min(size_of::<T>())` bytes.
unsafe fn write_versioned<T: Copy>(p: *mut T, v: &T, size: usize) {
    let n = size.min(std::mem::size_of::<T>());
    // SAFETY: forwarded from the caller's contract.
    unsafe { std::ptr::copy_nonoverlapping((v as *const T).cast::<u8>(), p.cast::<u8>(), n) };
}

/// Fills `*out` with RADIANCE's default view (`-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 45
/// -vv 45`). NULL is ignored.
///
/// # Safety
/// `out` NULL or a writable `SolView`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_view_default(out: *mut SolView) {
    boundary("sol_view_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract.
            unsafe { out.write(SolView::from_view(&View::default())) };
        }
    })
}

/// Parses RADIANCE view options (`"-vta -vp 1 2 1.2 -vd 0 -1 0 -vh 180 -vv 180"`, the contents
/// of a `.vf` file, or a `VIEW=` line) on top of the default view into `*out`.
///
/// # Safety
/// `options` NULL or NUL-terminated; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_view_parse(options: *const c_char, out: *mut SolView) -> SolStatus {
    const F: &str = "sol_view_parse";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let text = unsafe { str_arg(F, "options", options) }?;
        let mut v = View::default();
        let words: Vec<String> = text
            .split_whitespace()
            .filter(|w| !matches!(*w, "VIEW=" | "rvu" | "rpict" | "rview"))
            .map(|w| w.strip_prefix("VIEW=").unwrap_or(w).to_string())
            .filter(|w| !w.is_empty())
            .collect();
        let n = v.apply_args(&words).map_err(|e| FfiError::from_error(F, e))?;
        if n != words.len() {
            return Err(FfiError::invalid(F, format!("'{}' is not a view option", words[n])));
        }
        v.validate().map_err(|e| FfiError::from_error(F, e))?;
        unsafe { write_out(F, "out", out, SolView::from_view(&v)) }
    })
}

/// `SolFrameInfo.cache_state`: no cache, path tracing.
pub const SOL_CACHE_STATE_NONE: u32 = 0;
/// Cached frames are shown. After an edit they read a cache the session derived for the edited
/// scene from the one it was given (records the edit can change re-sampled or dropped).
pub const SOL_CACHE_STATE_CACHED: u32 = 1;
/// The session left the cache: unbiased frames are shown.
pub const SOL_CACHE_STATE_REFINED: u32 = 2;
/// No cache fits the scene (the given one was built for another scene and no scene it fits was
/// seen): path tracing.
pub const SOL_CACHE_STATE_STALE: u32 = 3;

/// No stop rule: refine until stopped.
pub const SOL_METRIC_NONE: u32 = 0;
/// Stop when DGP's standard error is at most `stop_target`.
pub const SOL_METRIC_DGP: u32 = 1;
/// Stop when Ev's standard error (lux) is at most `stop_target`.
pub const SOL_METRIC_EV: u32 = 2;
/// Stop when UGR's standard error is at most `stop_target`.
pub const SOL_METRIC_UGR: u32 = 3;

/// Session options. Initialise with `sol_session_options_default`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolSessionOptions {
    /// `sizeof(SolSessionOptions)` as the caller compiled it.
    pub size: u32,
    /// Requested picture size (default 512 × 512); reduced to square pixels as rpict does, so
    /// read the actual size with `sol_session_size`.
    pub width: u32,
    pub height: u32,
    /// Seed of the random sequences: the same seed gives the same frames.
    pub seed: u32,
    /// RADIANCE -ab; `0xFFFFFFFF` = unlimited (the default, Russian roulette ends paths).
    pub max_diffuse_bounces: u32,
    /// Stop refining after this many frames (frame 0 included); 0 = no limit.
    pub max_frames: u32,
    /// `SOL_METRIC_*`: the metric whose standard error ends refinement.
    pub stop_metric: u32,
    /// 1 = logarithmic false-colour scale (the default), 0 = linear.
    pub falsecolor_log: u8,
    /// 1 = sample glazing as portals (the default), 0 = not.
    pub use_portals: u8,
    /// 0 = the session's path settings (the default: deeper bounces continued at half the rate,
    /// 25–30 % less time per frame for the same converged image); 1 = `solstice render`'s
    /// (RADIANCE's defaults), so that the image after frame N + 1 is the one
    /// `solstice render --passes N` gives with the same seed, pixel for pixel: for a host's final
    /// render that must equal the command line's. (ABI 1.2; a reserved byte before.)
    pub render_paths: u8,
    pub reserved: [u8; 1],
    /// Standard error at which `stop_metric` stops refinement (DGP units, lux or UGR units).
    pub stop_target: f64,
    /// False-colour legend range, cd/m² (default 10 to 10,000).
    pub falsecolor_min: f64,
    pub falsecolor_max: f64,
    /// RADIANCE -lw: path weight below which Russian roulette applies (default 0.1).
    pub min_weight: f64,
    /// Cache mode (ABI 1.6): an irradiance cache (`sol_cache_build`/`sol_cache_load`) that the
    /// session's frames read at their primary surfaces while the scene is the one the cache was
    /// built for; NULL (the default) = unbiased path tracing. The session keeps its own
    /// reference: the cache may be freed after `sol_session_new`. Cached frames' glare figures
    /// state the cache's error in Ev and DGP (`SolGlare.cached` and the `*_cache_bias` fields);
    /// once more cached frames would not make the image more accurate, the session refines with
    /// unbiased frames and shows them when their error is the smaller (`SolFrameInfo.cache_state`).
    pub cache: *const super::cache::SolCache,
    /// Which engine renders frames (ABI 1.7): `SOL_ENGINE_CPU` (the default), `SOL_ENGINE_GPU`
    /// (`sol_session_new` fails with `SOL_STATUS_GPU_ERROR` naming what is missing when there
    /// is no GPU adapter; a CPU adapter such as lavapipe counts) or `SOL_ENGINE_AUTO` (a
    /// discrete or integrated GPU if there is one, else the CPU engine). On either GPU choice a
    /// GPU error at a frame moves the session to the CPU engine (`SolFrameInfo.engine` then
    /// reads CPU); cached frames (cache mode) render on the CPU. Callers with the 72-byte
    /// struct (ABI ≤ 1.6) get the CPU engine.
    pub engine: u32,
    /// Must be zero (keeps the ABI 1.7 struct a multiple of 8 bytes).
    pub reserved_tail: u32,
    /// The display filter (ABI 1.8): 1 (the default) = `sol_session_read_rgba8` shows the mean
    /// radiance through the variance-guided display filter (specks of few frames smoothed, what
    /// is certain left as it is); 0 = the unfiltered mean. The radiance, pictures and glare
    /// figures are never filtered. Callers with the 72- or 80-byte struct (ABI ≤ 1.7) get the
    /// filter on. One read can skip it with `SOL_DISPLAY_UNFILTERED`.
    pub display_filter: u32,
    /// Must be zero (keeps the struct a multiple of 8 bytes).
    pub reserved_tail2: u32,
}

const SESSION_OPTIONS_V1_SIZE: usize = 64;
/// The struct of ABI 1.7 (`engine` and `reserved_tail` added), the last without `display_filter`.
const SESSION_OPTIONS_V1_7_SIZE: usize = 80;
const _: () = assert!(std::mem::offset_of!(SolSessionOptions, cache) == SESSION_OPTIONS_V1_SIZE);
const _: () = assert!(std::mem::offset_of!(SolSessionOptions, engine) == 72);
const _: () = assert!(std::mem::offset_of!(SolSessionOptions, display_filter) == SESSION_OPTIONS_V1_7_SIZE);
const _: () = assert!(std::mem::size_of::<SolSessionOptions>() == 88);

impl Default for SolSessionOptions {
    fn default() -> Self {
        let d = SessionOptions::default();
        SolSessionOptions {
            size: std::mem::size_of::<SolSessionOptions>() as u32,
            width: d.width as u32,
            height: d.height as u32,
            seed: d.seed,
            max_diffuse_bounces: d.trace.max_diffuse_bounces,
            max_frames: 0,
            stop_metric: SOL_METRIC_NONE,
            falsecolor_log: d.falsecolor.log as u8,
            use_portals: 1,
            render_paths: 0,
            reserved: [0; 1],
            stop_target: 0.0,
            falsecolor_min: d.falsecolor.min,
            falsecolor_max: d.falsecolor.max,
            min_weight: d.trace.min_weight as f64,
            cache: std::ptr::null(),
            engine: super::sensors::SOL_ENGINE_CPU,
            reserved_tail: 0,
            display_filter: d.display_filter as u32,
            reserved_tail2: 0,
        }
    }
}

impl SolSessionOptions {
    fn to_options(self, f: &str) -> Result<SessionOptions, FfiError> {
        let bad = |field: &str, why: &str, v: &dyn std::fmt::Display| {
            FfiError::invalid(f, format!("options->{field} is {v}: {why}"))
        };
        let mut o = SessionOptions::default();
        if self.width == 0 || self.height == 0 || self.width > 16384 || self.height > 16384 {
            return Err(bad("width/height", "each must be 1 to 16384", &format!("{}x{}", self.width, self.height)));
        }
        o.width = self.width as usize;
        o.height = self.height as usize;
        o.seed = self.seed;
        o.trace = match self.render_paths {
            0 => o.trace,
            1 => TraceSettings::default(),
            v => return Err(bad("render_paths", "must be 0 or 1", &v)),
        };
        o.trace.max_diffuse_bounces = self.max_diffuse_bounces;
        o.max_frames = self.max_frames;
        if !(self.min_weight.is_finite() && self.min_weight > 0.0 && self.min_weight < 1.0) {
            return Err(bad("min_weight", "must be > 0 and < 1", &self.min_weight));
        }
        o.trace.min_weight = self.min_weight as f32;
        o.trace.use_portals = match self.use_portals {
            0 => false,
            1 => true,
            v => return Err(bad("use_portals", "must be 0 or 1", &v)),
        };
        let log = match self.falsecolor_log {
            0 => false,
            1 => true,
            v => return Err(bad("falsecolor_log", "must be 0 or 1", &v)),
        };
        o.falsecolor = FalseColorScale { min: self.falsecolor_min, max: self.falsecolor_max, log };
        o.falsecolor
            .validate()
            .map_err(|e| FfiError::invalid(f, format!("options->falsecolor_min/max: {}", e.message)))?;
        let metric = match self.stop_metric {
            SOL_METRIC_NONE => None,
            SOL_METRIC_DGP => Some(StopMetric::Dgp),
            SOL_METRIC_EV => Some(StopMetric::Ev),
            SOL_METRIC_UGR => Some(StopMetric::Ugr),
            v => return Err(bad("stop_metric", "expected a SOL_METRIC_* value, 0 to 3", &v)),
        };
        if let Some(metric) = metric {
            if !(self.stop_target.is_finite() && self.stop_target > 0.0) {
                return Err(bad("stop_target", "must be finite and > 0 with a stop_metric", &self.stop_target));
            }
            o.stop = Some(StopRule { metric, target: self.stop_target, min_frames: 3 });
        }
        if self.reserved != [0; 1] {
            return Err(bad("reserved", "must be zero", &format!("{:?}", self.reserved)));
        }
        if self.reserved_tail != 0 {
            return Err(bad("reserved_tail", "must be zero", &self.reserved_tail));
        }
        if self.reserved_tail2 != 0 {
            return Err(bad("reserved_tail2", "must be zero", &self.reserved_tail2));
        }
        o.display_filter = match self.display_filter {
            0 => false,
            1 => true,
            v => return Err(bad("display_filter", "must be 0 (off) or 1 (on)", &v)),
        };
        // A caller of ABI ≤ 1.6 has no `engine` field: read as 0, the CPU engine.
        o.engine = crate::gpu::Engine::from_u32(self.engine).ok_or_else(|| {
            bad("engine", "must be SOL_ENGINE_CPU (0), SOL_ENGINE_GPU (1) or SOL_ENGINE_AUTO (2)", &self.engine)
        })?;
        Ok(o)
    }
}

/// Fills `*out` with the default session options (`size` set). NULL is ignored.
///
/// # Safety
/// `out` NULL or a writable `SolSessionOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_options_default(out: *mut SolSessionOptions) {
    boundary("sol_session_options_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract.
            unsafe { out.write(SolSessionOptions::default()) };
        }
    })
}

/// Fills the first `size` bytes of `*out` with the default session options and sets
/// `out->size` to `size` (ABI 1.7). Pass `sizeof(SolSessionOptions)` as the caller was compiled:
/// unlike `sol_session_options_default`, which writes this library's whole struct (too many bytes
/// for a caller built against an older header), it never writes past the caller's struct.
/// Returns SOL_STATUS_NULL_ARGUMENT for NULL and SOL_STATUS_INVALID_ARGUMENT when `size` is below
/// the ABI 1.0 struct (64 bytes).
///
/// # Safety
/// `out` NULL or writable for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_options_init(out: *mut SolSessionOptions, size: usize) -> SolStatus {
    const F: &str = "sol_session_options_init";
    guard(F, || {
        let v = |size| SolSessionOptions { size, ..SolSessionOptions::default() };
        // SAFETY: forwarded from the caller's contract.
        unsafe { init_versioned(F, "SolSessionOptions", out, size, SESSION_OPTIONS_V1_SIZE, v) }
    })
}

/// The body of the `sol_*_options_init` functions: `default(size)` (the defaults with `size`
/// set) written over the caller's first `size` bytes of `out`, after checking `out` and that
/// `size` is at least the struct's first version (`min`).
///
/// # Safety
/// `out` NULL or writable for `size` bytes.
pub(crate) unsafe fn init_versioned<T: Copy>(
    f: &str,
    name: &str,
    out: *mut T,
    size: usize,
    min: usize,
    default: impl FnOnce(u32) -> T,
) -> Result<(), FfiError> {
    if out.is_null() {
        return Err(FfiError::null(f, "out"));
    }
    if size < min || size > u32::MAX as usize {
        return Err(FfiError::invalid(f, format!("size {size}: {name} is at least {min} bytes")));
    }
    // SAFETY: `out` is writable for `size` bytes by contract.
    unsafe { write_versioned(out, &default(size as u32), size) };
    Ok(())
}

/// What `sol_session_step` did, or (`sol_session_info`) the state of the current image.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolFrameInfo {
    /// `sizeof(SolFrameInfo)` as the caller compiled it (set it before the call).
    pub size: u32,
    /// Frames rendered by this call.
    pub frames_rendered: u32,
    /// Frames in the current image (frame 0, the direct-only preview, included).
    pub frames_total: u32,
    /// 1 when refinement has stopped (stop rule met or `max_frames` reached), else 0.
    pub converged: u8,
    /// `SOL_CACHE_STATE_*` (ABI 1.6; 0 before): what the current image is made of: NONE 0
    /// (no cache: path tracing), CACHED 1 (cached frames are shown), REFINED 2 (the session left
    /// the cache: unbiased frames are shown), STALE 3 (no cache fits the scene: the given one was
    /// built for another scene; path tracing). After an edit of a scene the cache fits, the
    /// session derives a cache for the edited scene at its first cached frame and stays CACHED.
    pub cache_state: u8,
    /// `SOL_ENGINE_CPU` 0 or `SOL_ENGINE_GPU` 1 (ABI 1.7; 0 before): the engine that rendered
    /// the current image's latest frame (before any frame, the one the session renders on).
    pub engine: u8,
    pub reserved: [u8; 1],
    /// Wall-clock time of the call, milliseconds.
    pub elapsed_ms: f64,
    /// The scene version the current image was rendered from (`sol_scene_version`).
    pub scene_version: u64,
}

const FRAME_INFO_V1_SIZE: usize = 32;
const _: () = assert!(std::mem::size_of::<SolFrameInfo>() == FRAME_INFO_V1_SIZE);

/// An opaque progressive session. Create with `sol_session_new`, free with `sol_session_free`.
pub struct SolSession {
    session: Session,
}

unsafe fn session_arg<'a>(f: &str, s: *const SolSession) -> Result<&'a Session, FfiError> {
    // SAFETY: forwarded from the caller's contract.
    unsafe { handles::get(f, "session", Kind::Session, s) }.map(|s| &s.session)
}

/// Creates a progressive session of `view` in `scene` and stores it in `*out`. `options` may be
/// NULL for the defaults. Nothing is rendered until `sol_session_step` or `sol_session_start`.
///
/// How frames work: frame 0 traces direct and specular light only (a first image at once); each
/// later frame adds one full path sample per pixel and the image is their mean. After any edit
/// of the scene (a new `sol_scene_version`) or a new view, accumulation restarts at the next
/// frame; no image mixes two scene versions. After an edit the previous image stays readable
/// (with its own `scene_version` in `SolFrameInfo`) until frame 0 of the new version is done;
/// after a view change there is no image until then.
///
/// # Safety
/// `scene` a scene handle; `view` NULL or a `SolView`; `options` NULL or a `SolSessionOptions`
/// of at least its `size`; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_new(
    scene: *mut SolScene,
    view: *const SolView,
    options: *const SolSessionOptions,
    out: *mut *mut SolSession,
) -> SolStatus {
    const F: &str = "sol_session_new";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let view = unsafe { read_sized(F, "view", view, VIEW_V1_SIZE, "sol_view_default") }?.to_view(F)?;
        let options = if options.is_null() {
            SessionOptions::default()
        } else {
            // A caller of ABI ≤ 1.5 has no `cache` field: read as NULL.
            let (mut raw, size) = unsafe {
                read_versioned(F, "options", options, SESSION_OPTIONS_V1_SIZE, "sol_session_options_default")
            }?;
            // A caller of ABI ≤ 1.7 has no `display_filter` field: the filter is on, as it was.
            if size < SESSION_OPTIONS_V1_7_SIZE + std::mem::size_of::<u32>() {
                raw.display_filter = 1;
            }
            let mut o = raw.to_options(F)?;
            if !raw.cache.is_null() {
                // SAFETY: a cache handle by the caller's contract (checked against the registry).
                let c = unsafe { super::cache::cache_arg(F, "options->cache", raw.cache) }?;
                o.cache = Some(c.cache.clone());
            }
            o
        };
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let session = Session::new(scene.live.clone(), view, options).map_err(|e| FfiError::from_error(F, e))?;
        let handle = Box::into_raw(Box::new(SolSession { session }));
        handles::register(Kind::Session, handle as *const ());
        // SAFETY: checked non-NULL, writable by contract.
        unsafe { out.write(handle) };
        Ok(())
    })
}

/// Frees a session (stopping its background thread first). NULL, or a handle already freed,
/// is a no-op.
///
/// # Safety
/// `session` NULL or a handle from `sol_session_new`, not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_free(session: *mut SolSession) {
    boundary("sol_session_free", (), || {
        if !session.is_null() && handles::unregister(Kind::Session, session as *const ()) {
            // SAFETY: registered, so a live handle from `sol_session_new`, freed once.
            drop(unsafe { Box::from_raw(session) });
        }
    })
}

/// Changes the view; accumulation restarts at the next frame. The picture size stays the
/// requested one (refitted to square pixels: check `sol_session_size`).
///
/// # Safety
/// `session` a session handle; `view` NULL or a `SolView`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_set_view(session: *mut SolSession, view: *const SolView) -> SolStatus {
    const F: &str = "sol_session_set_view";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        let view = unsafe { read_sized(F, "view", view, VIEW_V1_SIZE, "sol_view_default") }?.to_view(F)?;
        s.set_view(view).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Stores the picture size (after the square-pixel fit) in `*width`, `*height`.
///
/// # Safety
/// `session` a session handle; `width`, `height` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_size(session: *const SolSession, width: *mut u32, height: *mut u32) -> SolStatus {
    const F: &str = "sol_session_size";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        if width.is_null() {
            return Err(FfiError::null(F, "width"));
        }
        if height.is_null() {
            return Err(FfiError::null(F, "height"));
        }
        let (w, h) = s.size();
        unsafe { write_out(F, "width", width, w as u32) }?;
        unsafe { write_out(F, "height", height, h as u32) }
    })
}

unsafe fn write_info(f: &str, out: *mut SolFrameInfo, info: crate::session::FrameInfo) -> Result<(), FfiError> {
    if out.is_null() {
        return Ok(());
    }
    // SAFETY: non-NULL; the caller set `size`.
    let size = unsafe { std::ptr::read_unaligned(out.cast::<u32>()) } as usize;
    if size < FRAME_INFO_V1_SIZE {
        return Err(FfiError::invalid(
            f,
            format!(
                "info->size is {size} but SolFrameInfo is at least {FRAME_INFO_V1_SIZE} bytes (set it to sizeof(SolFrameInfo))"
            ),
        ));
    }
    let v = SolFrameInfo {
        size: size.min(u32::MAX as usize) as u32,
        frames_rendered: info.frames_rendered,
        frames_total: info.frames_total,
        converged: info.converged as u8,
        cache_state: info.cache_state as u8,
        engine: info.engine as u8,
        reserved: [0; 1],
        elapsed_ms: info.elapsed_ms,
        scene_version: info.scene_version,
    };
    // SAFETY: at least the v1 size is writable.
    unsafe { std::ptr::write_unaligned(out, v) };
    Ok(())
}

/// Renders whole frames on the calling thread (using the library's worker threads) until the
/// next frame would exceed `budget_ms` — at least one frame, unless refinement has stopped —
/// and describes what it did in `*info` (may be NULL; set `info->size` first). Returns
/// `SOL_STATUS_INVALID_ARGUMENT` while the session runs in the background.
///
/// # Safety
/// `session` a session handle; `info` NULL or a writable `SolFrameInfo` with `size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_step(
    session: *mut SolSession,
    budget_ms: f64,
    info: *mut SolFrameInfo,
) -> SolStatus {
    const F: &str = "sol_session_step";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        if !(budget_ms.is_finite() && budget_ms >= 0.0) {
            return Err(FfiError::invalid(F, format!("argument 'budget_ms' is {budget_ms}: must be finite and >= 0")));
        }
        if !info.is_null() {
            // Check the struct before spending the budget.
            unsafe { write_info(F, info, s.info()) }?;
        }
        let r = s.step(Duration::from_secs_f64(budget_ms / 1e3)).map_err(|e| FfiError::from_error(F, e))?;
        unsafe { write_info(F, info, r) }
    })
}

/// Describes the current image in `*info` without rendering (for hosts polling a session that
/// runs in the background).
///
/// # Safety
/// `session` a session handle; `info` NULL or a writable `SolFrameInfo` with `size` set.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_info(session: *const SolSession, info: *mut SolFrameInfo) -> SolStatus {
    const F: &str = "sol_session_info";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        if info.is_null() {
            return Err(FfiError::null(F, "info"));
        }
        unsafe { write_info(F, info, s.info()) }
    })
}

/// Starts rendering frames in the background on a library thread (until `sol_session_stop` or
/// `sol_session_free`). Starting a running session does nothing. No host callback is ever made
/// from that thread; poll with `sol_session_info`, `sol_session_read_*` and `sol_session_glare`.
///
/// # Safety
/// `session` a session handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_start(session: *mut SolSession) -> SolStatus {
    const F: &str = "sol_session_start";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        s.start().map_err(|e| FfiError::from_error(F, e))
    })
}

/// Stops background rendering, waiting for the frame in progress. Stopping a stopped session
/// does nothing.
///
/// # Safety
/// `session` a session handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_stop(session: *mut SolSession) -> SolStatus {
    const F: &str = "sol_session_stop";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        s.stop();
        Ok(())
    })
}

/// Tone-mapped display image (Reinhard et al.'s global photographic operator, sRGB).
pub const SOL_DISPLAY_TONEMAP: u32 = 0;
/// False colour of luminance over the options' legend range (falsecolor's "spec" palette).
pub const SOL_DISPLAY_FALSECOLOR: u32 = 1;
/// A flag OR-ed into `sol_session_read_rgba8`'s mode (ABI 1.8): this read shows the unfiltered
/// mean radiance whatever `SolSessionOptions.display_filter` says (a host's "final" view, or a
/// frame it filters itself). The display modes are the values below it; flags are the bits
/// from it up.
pub const SOL_DISPLAY_UNFILTERED: u32 = 0x100;
/// The bits of `sol_session_read_rgba8`'s mode below the flags: which display mode.
const DISPLAY_MODE_MASK: u32 = SOL_DISPLAY_UNFILTERED - 1;

fn no_frame(f: &str) -> FfiError {
    FfiError::invalid(f, "no frame has been rendered yet (call sol_session_step or sol_session_start first)")
}

fn too_small(f: &str, arg: &str, need: usize, got: usize, unit: &str) -> FfiError {
    FfiError::new(
        SOL_STATUS_BUFFER_TOO_SMALL,
        format!("{f}: argument '{arg}' holds {got} {unit}, the image needs {need}"),
    )
}

/// Copies the current image as RGBA8 (4 bytes per pixel, rows from the top, alpha 255) into
/// `buf` of `len` bytes; `mode` is `SOL_DISPLAY_TONEMAP` or `SOL_DISPLAY_FALSECOLOR`, optionally
/// OR-ed with `SOL_DISPLAY_UNFILTERED` (ABI 1.8: this read skips the display filter). Other
/// values are `SOL_STATUS_INVALID_ARGUMENT`. `len` must be at least width × height × 4
/// (`sol_session_size`), else `SOL_STATUS_BUFFER_TOO_SMALL`.
///
/// # Safety
/// `session` a session handle; `buf` NULL or `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_read_rgba8(
    session: *const SolSession,
    mode: u32,
    buf: *mut u8,
    len: usize,
) -> SolStatus {
    const F: &str = "sol_session_read_rgba8";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        let bad_mode = || {
            FfiError::invalid(
                F,
                format!(
                    "argument 'mode' is {mode} ({mode:#x}): expected SOL_DISPLAY_TONEMAP (0) or SOL_DISPLAY_FALSECOLOR (1), \
                     optionally | SOL_DISPLAY_UNFILTERED (0x100)"
                ),
            )
        };
        if mode & !(DISPLAY_MODE_MASK | SOL_DISPLAY_UNFILTERED) != 0 {
            return Err(bad_mode());
        }
        let false_colour = match mode & DISPLAY_MODE_MASK {
            SOL_DISPLAY_TONEMAP => false,
            SOL_DISPLAY_FALSECOLOR => true,
            _ => return Err(bad_mode()),
        };
        let filter = mode & SOL_DISPLAY_UNFILTERED == 0 && s.options().display_filter;
        if buf.is_null() {
            return Err(FfiError::null(F, "buf"));
        }
        let (w, h) = s.size();
        if len < w * h * 4 {
            return Err(too_small(F, "buf", w * h * 4, len, "bytes"));
        }
        let (_, _, bytes) = s.rgba8_with_filter(false_colour, filter).ok_or_else(|| no_frame(F))?;
        // SAFETY: `len` ≥ bytes.len() writable bytes by contract.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf, bytes.len()) };
        Ok(())
    })
}

/// Copies the current image's radiance (W/sr/m², 3 floats per pixel, rows from the top) into
/// `rgb` of `len` floats (at least width × height × 3, else `SOL_STATUS_BUFFER_TOO_SMALL`).
/// Luminance is 179 × (0.265 R + 0.670 G + 0.065 B) cd/m².
///
/// # Safety
/// `session` a session handle; `rgb` NULL or `len` writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_read_radiance(session: *const SolSession, rgb: *mut f32, len: usize) -> SolStatus {
    const F: &str = "sol_session_read_radiance";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        if rgb.is_null() {
            return Err(FfiError::null(F, "rgb"));
        }
        if !(rgb as usize).is_multiple_of(std::mem::align_of::<f32>()) {
            return Err(FfiError::invalid(F, "argument 'rgb' is not aligned for float"));
        }
        let (w, h) = s.size();
        if len < w * h * 3 {
            return Err(too_small(F, "rgb", w * h * 3, len, "floats"));
        }
        let (_, _, px) = s.radiance().ok_or_else(|| no_frame(F))?;
        // SAFETY: `len` ≥ 3 × pixels writable floats by contract.
        unsafe { std::ptr::copy_nonoverlapping(px.as_ptr().cast::<f32>(), rgb, px.len() * 3) };
        Ok(())
    })
}

/// A rectangle of pixels: columns `x0 ≤ x < x1`, rows `y0 ≤ y < y1` counted from the top.
pub const SOL_REGION_RECT: u32 = 0;
/// The pixels within `half_angle_deg` of `direction`.
pub const SOL_REGION_CONE: u32 = 1;

/// A region of the view for task-area luminance (TAL) and contrast. Grows by appending fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SolRegion {
    /// `sizeof(SolRegion)` as the caller compiled it.
    pub size: u32,
    /// `SOL_REGION_RECT` or `SOL_REGION_CONE`.
    pub kind: u32,
    /// A name for messages (NUL-terminated UTF-8, copied), or NULL.
    pub name: *const c_char,
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
    /// Cone axis (world direction, any length) and half-angle in degrees.
    pub direction: [f64; 3],
    pub half_angle_deg: f64,
    /// What the contrast divides by: the annulus from the region's edge out to this half-angle
    /// (degrees, cones only) around the same axis; 0 = the rest of the view.
    pub surround_half_angle_deg: f64,
}

const REGION_V1_SIZE: usize = 72;
const _: () = assert!(std::mem::size_of::<SolRegion>() == REGION_V1_SIZE);

/// Registers a region; its TAL and contrast are reported by `sol_session_glare` in the order of
/// registration, starting at `*index`.
///
/// # Safety
/// `session` a session handle; `region` NULL or a `SolRegion` of at least its `size`; `index`
/// NULL (not wanted) or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_add_region(
    session: *mut SolSession,
    region: *const SolRegion,
    index: *mut u32,
) -> SolStatus {
    const F: &str = "sol_session_add_region";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        let r = unsafe { read_sized(F, "region", region, REGION_V1_SIZE, "sizeof(SolRegion)") }?;
        let name =
            if r.name.is_null() { String::new() } else { unsafe { str_arg(F, "region->name", r.name) }?.to_string() };
        let (w, h) = s.size();
        let (region, surround) = match r.kind {
            SOL_REGION_RECT => {
                if r.x0 >= r.x1 || r.y0 >= r.y1 || r.x1 as usize > w || r.y1 as usize > h {
                    return Err(FfiError::invalid(
                        F,
                        format!(
                            "region rectangle [{}, {}) × [{}, {}) is empty or outside the {w}×{h} picture",
                            r.x0, r.x1, r.y0, r.y1
                        ),
                    ));
                }
                (
                    Region::PixelRect {
                        x0: r.x0 as usize,
                        row0: r.y0 as usize,
                        x1: r.x1 as usize,
                        row1: r.y1 as usize,
                    },
                    None,
                )
            }
            SOL_REGION_CONE => {
                let d = DVec3::from_array(r.direction);
                if !d.is_finite() || d.length_squared() == 0.0 {
                    return Err(FfiError::invalid(F, "region->direction must be finite and non-zero"));
                }
                let ok = |a: f64| a.is_finite() && a > 0.0 && a <= 180.0;
                if !ok(r.half_angle_deg) {
                    return Err(FfiError::invalid(
                        F,
                        format!("region->half_angle_deg is {}: must be > 0 and ≤ 180", r.half_angle_deg),
                    ));
                }
                let dir = d.normalize().to_array();
                let cone = Region::Cone { direction: dir, half_angle: r.half_angle_deg.to_radians() };
                let surround = if r.surround_half_angle_deg == 0.0 {
                    None
                } else if ok(r.surround_half_angle_deg) && r.surround_half_angle_deg > r.half_angle_deg {
                    Some(Region::Annulus {
                        direction: dir,
                        inner: r.half_angle_deg.to_radians(),
                        outer: r.surround_half_angle_deg.to_radians(),
                    })
                } else {
                    return Err(FfiError::invalid(
                        F,
                        format!(
                            "region->surround_half_angle_deg is {}: 0, or larger than half_angle_deg and ≤ 180",
                            r.surround_half_angle_deg
                        ),
                    ));
                };
                (cone, surround)
            }
            v => {
                return Err(FfiError::invalid(
                    F,
                    format!("region->kind is {v}: expected SOL_REGION_RECT (0) or SOL_REGION_CONE (1)"),
                ));
            }
        };
        let i = s.add_region(SessionRegion { name, region, surround }).map_err(|e| FfiError::from_error(F, e))?;
        if !index.is_null() {
            unsafe { write_out(F, "index", index, i as u32) }?;
        }
        Ok(())
    })
}

/// One region's figures in `SolGlare`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolRegionResult {
    /// Task-area luminance: the region's solid-angle-weighted mean luminance, cd/m².
    pub tal: f64,
    pub tal_std_error: f64,
    /// L_region / L_surround: the first name of this figure, kept for compatibility (= 1/`crd`).
    pub contrast: f64,
    pub contrast_std_error: f64,
    /// Visual contrast CRv = L_high / L_low of the region and its surround (≥ 1). Since ABI 1.3:
    /// written only for callers whose `SolGlare` has `region_result_size` (see there).
    pub crv: f64,
    pub crv_std_error: f64,
    /// Luminance ratio CRd = L_surround / L_task, the region being the task. Since ABI 1.3.
    pub crd: f64,
    pub crd_std_error: f64,
}

/// `SolRegionResult` of ABI 1.0–1.2 (TAL and contrast only): what callers whose `SolGlare` is
/// the first version's size receive.
const REGION_RESULT_V1_SIZE: usize = 32;
const _: () = assert!(std::mem::offset_of!(SolRegionResult, crv) == REGION_RESULT_V1_SIZE);

/// Glare figures of the current image, each with its standard error (from the frame-to-frame
/// variance of the pixels; 0 until two full frames exist, i.e. `frames` ≥ 3). Set `size`, and `regions` /
/// `regions_capacity` if regions are registered, before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SolGlare {
    /// `sizeof(SolGlare)` as the caller compiled it.
    pub size: u32,
    /// Frames in the image these figures describe (frame 0 included).
    pub frames: u32,
    /// Glare sources found.
    pub n_sources: u32,
    /// Regions registered (all of them, even if `regions_capacity` is smaller).
    pub n_regions: u32,
    /// Vertical illuminance at the eye, lux.
    pub ev: f64,
    pub ev_std_error: f64,
    /// Daylight glare probability (evalglare 3.06's).
    pub dgp: f64,
    pub dgp_std_error: f64,
    /// Simplified DGP (6.22e-5·Ev + 0.184).
    pub dgps: f64,
    pub dgps_std_error: f64,
    pub ugr: f64,
    pub ugr_std_error: f64,
    /// Caller's array for the regions' figures (NULL if `regions_capacity` is 0).
    pub regions: *mut SolRegionResult,
    /// Elements in `regions`: the first min(n_regions, regions_capacity) are written.
    pub regions_capacity: u32,
    pub reserved: u32,
    /// Output (since ABI 1.3): the size of each `regions` element written, i.e. the
    /// `SolRegionResult` of the caller's version. A caller whose `SolGlare` is this size or larger
    /// gets `sizeof(SolRegionResult)` elements with CRv and CRd; an older, smaller `SolGlare`
    /// gets the 32-byte elements of ABI 1.0–1.2, so old binaries keep working.
    pub region_result_size: u32,
    pub reserved2: u32,
    /// Output (since ABI 1.6): 1 when these are figures of cached frames (cache mode). Their
    /// standard errors do not include the cache's error, which is stated in the fields below
    /// (measured on the view against unbiased path tracing; see `SolSessionOptions.cache`):
    /// the expected error (positive = reads high) and its standard uncertainty, 0 otherwise.
    pub cached: u32,
    pub reserved3: u32,
    pub ev_cache_bias: f64,
    pub ev_cache_bias_std_error: f64,
    pub dgp_cache_bias: f64,
    pub dgp_cache_bias_std_error: f64,
}

const GLARE_V1_SIZE: usize = 96;
const _: () = assert!(std::mem::offset_of!(SolGlare, region_result_size) == GLARE_V1_SIZE);
/// ABI 1.3–1.5's `SolGlare` (up to `reserved2`).
const GLARE_V2_SIZE: usize = 104;
const _: () = assert!(std::mem::offset_of!(SolGlare, cached) == GLARE_V2_SIZE);

/// Computes the glare figures of the current image into `*out` (once per frame; later calls
/// for the same frame are free).
///
/// Early frames: evalglare's source detection would count noise pixels of an unconverged image
/// as glare sources and over-predict DGP. Solstice decides *which* pixels are sources on a
/// box-filtered luminance (5×5 for frames 1–2, 3×3 for frames 3–15, unfiltered from frame 16,
/// where the figures are evalglare's own), then computes every figure from the unfiltered mean
/// image with Ev from the whole image, so Ev, DGPs and source luminances stay unbiased.
///
/// # Safety
/// `session` a session handle; `out` NULL or a writable `SolGlare` of at least its `size`, with
/// `regions` valid for `regions_capacity` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_glare(session: *const SolSession, out: *mut SolGlare) -> SolStatus {
    const F: &str = "sol_session_glare";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        let (g, size) = unsafe { read_versioned(F, "out", out, GLARE_V1_SIZE, "sizeof(SolGlare)") }?;
        // The caller's SolGlare version decides its regions' element layout (see the field).
        let element =
            if size >= GLARE_V2_SIZE { std::mem::size_of::<SolRegionResult>() } else { REGION_RESULT_V1_SIZE };
        if g.regions_capacity > 0 && g.regions.is_null() {
            return Err(FfiError::null(F, "out->regions"));
        }
        if s.info().frames_total == 0 {
            return Err(no_frame(F));
        }
        let e = s.glare().map_err(|e| FfiError::from_error(F, e))?;
        let n = e.regions.len().min(g.regions_capacity as usize);
        for (k, r) in e.regions.iter().take(n).enumerate() {
            let v = SolRegionResult {
                tal: r.tal,
                tal_std_error: r.tal_se,
                contrast: r.contrast,
                contrast_std_error: r.contrast_se,
                crv: r.crv,
                crv_std_error: r.crv_se,
                crd: r.crd,
                crd_std_error: r.crd_se,
            };
            // SAFETY: `regions` holds `regions_capacity` ≥ n elements of `element` bytes (the
            // caller's version) by contract; only that many bytes of `v` are copied.
            unsafe {
                let dst = g.regions.cast::<u8>().add(k * element);
                std::ptr::copy_nonoverlapping((&v as *const SolRegionResult).cast::<u8>(), dst, element);
            }
        }
        let v = SolGlare {
            size: g.size,
            frames: e.frames,
            n_sources: e.sources as u32,
            n_regions: e.regions.len() as u32,
            ev: e.ev,
            ev_std_error: e.ev_se,
            dgp: e.dgp,
            dgp_std_error: e.dgp_se,
            dgps: e.dgps,
            dgps_std_error: e.dgps_se,
            ugr: e.ugr,
            ugr_std_error: e.ugr_se,
            regions: g.regions,
            regions_capacity: g.regions_capacity,
            reserved: 0,
            region_result_size: element as u32,
            reserved2: 0,
            cached: e.cached as u32,
            reserved3: 0,
            ev_cache_bias: e.ev_cache_bias,
            ev_cache_bias_std_error: e.ev_cache_bias_std_error,
            dgp_cache_bias: e.dgp_cache_bias,
            dgp_cache_bias_std_error: e.dgp_cache_bias_std_error,
        };
        // SAFETY: the caller's `size` (≥ the v1 size) bytes are writable; no more are written.
        unsafe { write_versioned(out, &v, size) };
        Ok(())
    })
}

/// Writes the current image to `path` as a RADIANCE picture (`.hdr`/`.pic`, RGBE with its VIEW=
/// line) or OpenEXR (`.exr`). Errors name the path.
///
/// # Safety
/// `session` a session handle; `path` NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_session_save_hdr(session: *const SolSession, path: *const c_char) -> SolStatus {
    const F: &str = "sol_session_save_hdr";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let s = unsafe { session_arg(F, session) }?;
        let path = unsafe { str_arg(F, "path", path) }?;
        let pic = s.picture().map_err(|e| FfiError::from_error(F, e))?;
        crate::image::write_picture(path, &pic).map_err(|e| FfiError::from_error(F, e))
    })
}
