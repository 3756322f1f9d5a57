//! `sol_cache_*`: irradiance caches (issue 16) — build for sensors and views, save, load (refused
//! for another scene), info, free. A cache is used by setting `SolSensorOptions.cache`.

use super::annual::{HostProgress, SolProgressFn};
use super::handles::{self, Kind};
use super::scene::{SolScene, scene_arg, slice_arg, str_arg, write_out};
use super::sensors::sensors_arg;
use super::session::{SolView, VIEW_V1_SIZE};
use super::status::{FfiError, SolStatus};
use super::{boundary, guard};
use crate::cache::fingerprint::scene_fingerprint;
use crate::cache::placement::view_rays;
use crate::cache::{CacheOptions, IrradianceCache, build_cache, file};
use std::ffi::{c_char, c_void};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// An irradiance cache built for one scene (opaque; `sol_cache_free`).
pub struct SolCache {
    /// Shared: a session made with this cache keeps it after `sol_cache_free`.
    pub(crate) cache: std::sync::Arc<IrradianceCache>,
}

/// Options for `sol_cache_build`. Initialise with `sol_cache_options_default`, then change
/// fields. The struct grows by appending fields; `size` tells the library which version the
/// caller has.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolCacheOptions {
    /// `sizeof(SolCacheOptions)` as the caller compiled it (at least 56).
    pub size: u32,
    /// Seed; the same seed gives the same cache on any thread count.
    pub seed: u32,
    /// Levels of records (cached bounces), 1 to 32; light beyond them is path-traced.
    pub bounces: u32,
    /// Hemisphere samples of a level-1 record (RADIANCE -ad); level n takes 0.5^(n-1) of them.
    pub gather_samples: u32,
    /// Fewest hemisphere samples of any record (>= 4).
    pub min_gather_samples: u32,
    /// Rays per sensor, view pixel and record for placing records and sizing their radii (>= 4).
    pub placement_rays: u32,
    /// Pixels per axis of each view that place records (>= 1).
    pub view_resolution: u32,
    /// Maximum number of diffuse bounces of the path tracing inside the build (RADIANCE -ab);
    /// `0xFFFFFFFF` = unlimited (the default).
    pub max_diffuse_bounces: u32,
    /// Interpolation accuracy (RADIANCE -aa), in (0, 1]: a record is valid within accuracy × radius.
    pub accuracy: f64,
    /// Radius resolution (RADIANCE -ar), >= 1: r_min = scene size / resolution.
    pub resolution: f64,
    /// 1 = sample glazing as portals (the default), 0 = do not.
    pub use_portals: u8,
    /// Must be zero.
    pub reserved: [u8; 7],
}

const CACHE_OPTIONS_V1_SIZE: usize = 56;
const _: () = assert!(std::mem::size_of::<SolCacheOptions>() == CACHE_OPTIONS_V1_SIZE);

impl Default for SolCacheOptions {
    fn default() -> Self {
        let d = CacheOptions::default();
        SolCacheOptions {
            size: CACHE_OPTIONS_V1_SIZE as u32,
            seed: d.seed,
            bounces: d.bounces,
            gather_samples: d.gather_samples,
            min_gather_samples: d.min_gather_samples,
            placement_rays: d.placement_rays,
            view_resolution: d.view_resolution,
            max_diffuse_bounces: d.trace.max_diffuse_bounces,
            accuracy: d.accuracy as f64,
            resolution: d.resolution as f64,
            use_portals: d.trace.use_portals as u8,
            reserved: [0; 7],
        }
    }
}

impl SolCacheOptions {
    fn to_options(self, f: &str) -> Result<CacheOptions, FfiError> {
        let mut o = CacheOptions {
            seed: self.seed,
            bounces: self.bounces,
            gather_samples: self.gather_samples,
            min_gather_samples: self.min_gather_samples,
            placement_rays: self.placement_rays,
            view_resolution: self.view_resolution,
            accuracy: self.accuracy as f32,
            resolution: self.resolution as f32,
            ..CacheOptions::default()
        };
        o.trace.max_diffuse_bounces = self.max_diffuse_bounces;
        o.trace.use_portals = match self.use_portals {
            0 => false,
            1 => true,
            v => return Err(FfiError::invalid(f, format!("options->use_portals is {v}: must be 0 or 1"))),
        };
        if self.reserved != [0; 7] {
            return Err(FfiError::invalid(f, "options->reserved must be zero"));
        }
        o.validate().map_err(|e| {
            FfiError::invalid(f, format!("options->{}", e.message.trim_start_matches("cache options: ")))
        })?;
        Ok(o)
    }
}

/// Figures about a cache (`sol_cache_info`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolCacheInfo {
    /// `sizeof(SolCacheInfo)` as the caller compiled it: set it before the call (at least 40).
    pub size: u32,
    /// Levels of records.
    pub bounces: u32,
    /// Number of records.
    pub records: u64,
    /// Wall-clock seconds the build took.
    pub build_time_s: f64,
    /// Bytes the cache holds in memory.
    pub memory_bytes: u64,
    /// The scene version (content fingerprint) the cache was built for; a cache loads only into
    /// a scene with the same fingerprint.
    pub scene_version: u64,
}

const CACHE_INFO_V1_SIZE: usize = 40;
const _: () = assert!(std::mem::size_of::<SolCacheInfo>() == CACHE_INFO_V1_SIZE);

/// A live cache handle argument.
///
/// # Safety
/// `p` NULL or a pointer this library returned (checked against the live handles).
pub(crate) unsafe fn cache_arg<'a>(f: &str, arg: &str, p: *const SolCache) -> Result<&'a SolCache, FfiError> {
    // SAFETY: forwarded.
    unsafe { handles::get(f, arg, Kind::Cache, p) }
}

unsafe fn new_cache(f: &str, out: *mut *mut SolCache, cache: IrradianceCache) -> Result<(), FfiError> {
    let h = Box::into_raw(Box::new(SolCache { cache: std::sync::Arc::new(cache) }));
    handles::register(Kind::Cache, h as *const ());
    // SAFETY: the caller checked `out`.
    unsafe { write_out(f, "out", out, h) }
}

/// Fills `*out` with the default cache options, `size` included. NULL is ignored.
///
/// # Safety
/// `out` NULL or a writable `SolCacheOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_cache_options_default(out: *mut SolCacheOptions) {
    boundary("sol_cache_options_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract.
            unsafe { out.write(SolCacheOptions::default()) };
        }
    })
}

/// Builds an irradiance cache of `scene` for the sensors (`sensor_rays`: `n_sensors × 6` doubles,
/// `x y z dx dy dz`) and views (`n_views` `SolView`s, array stride `sizeof(SolView)`) that will
/// read it: records at what they see and down the bounce tree, irradiance in reverse bounce
/// order. At least one sensor or view. `options` NULL for the defaults. `progress` (may be
/// NULL) is called on this thread between stages; setting `*cancel` (may be NULL) to non-zero
/// from another thread stops the build at the next stage with `SOL_STATUS_CANCELLED`. `*out`
/// gets the cache (free with `sol_cache_free`).
///
/// # Safety
/// `scene` a scene handle; arrays valid for their lengths; `options` NULL or a valid struct;
/// `cancel` NULL or a byte alive for the call; `out` writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn sol_cache_build(
    scene: *mut SolScene,
    sensor_rays: *const f64,
    n_sensors: usize,
    views: *const SolView,
    n_views: usize,
    options: *const SolCacheOptions,
    progress: SolProgressFn,
    user: *mut c_void,
    cancel: *const u8,
    out: *mut *mut SolCache,
) -> SolStatus {
    const F: &str = "sol_cache_build";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let opts = if options.is_null() {
            SolCacheOptions::default()
        } else {
            // SAFETY: non-NULL by the check; valid for its size by contract.
            let size = unsafe { std::ptr::read_unaligned(options.cast::<u32>()) } as usize;
            if size < CACHE_OPTIONS_V1_SIZE {
                return Err(FfiError::invalid(
                    F,
                    format!(
                        "options->size is {size} but SolCacheOptions is at least {CACHE_OPTIONS_V1_SIZE} bytes \
                         (initialise it with sol_cache_options_default)"
                    ),
                ));
            }
            // SAFETY: at least our size is readable.
            unsafe { std::ptr::read_unaligned(options) }
        };
        let o = opts.to_options(F)?;
        // SAFETY: forwarded.
        let sensors = unsafe { sensors_arg(F, sensor_rays, n_sensors) }?;
        // SAFETY: forwarded.
        let views = unsafe { slice_arg(F, "views", views, n_views) }?;
        let mut rays = Vec::new();
        for (i, v) in views.iter().enumerate() {
            if (v.size as usize) < VIEW_V1_SIZE {
                return Err(FfiError::invalid(
                    F,
                    format!("views[{i}].size is {}: initialise with sol_view_default", v.size),
                ));
            }
            let view = v.to_view(&format!("{F}: views[{i}]"))?;
            rays.extend(
                view_rays(&view, o.view_resolution)
                    .map_err(|e| FfiError::from_error(F, e.at(&format!("views[{i}]"))))?,
            );
        }
        if sensors.is_empty() && rays.is_empty() {
            return Err(FfiError::invalid(F, "no sensors and no views: a cache is built for what will read it"));
        }
        let fp = scene_fingerprint(&scene.read());
        let prepared = scene.prepared();
        let host = HostProgress { callback: progress, user, cancel_byte: cancel, cancel: AtomicBool::new(false) };
        let cache = build_cache(&prepared, fp, &sensors, &rays, &o, &mut |f| host.report(f), &host.cancel)
            .map_err(|e| FfiError::from_error(F, e))?;
        host.check_cancelled(F)?;
        // SAFETY: `out` checked.
        unsafe { new_cache(F, out, cache) }
    })
}

/// Saves a cache to `path` (UTF-8; the format is in BENCHMARKS.md §9 and `cache::file`).
///
/// # Safety
/// `cache` a cache handle; `path` a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_cache_save(cache: *const SolCache, path: *const c_char) -> SolStatus {
    const F: &str = "sol_cache_save";
    guard(F, || {
        // SAFETY: forwarded.
        let c = unsafe { cache_arg(F, "cache", cache) }?;
        // SAFETY: forwarded.
        let path = unsafe { str_arg(F, "path", path) }?;
        file::save(&c.cache, Path::new(path)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Loads a cache file for `scene` into `*out`. A file built for another scene (another
/// fingerprint: other geometry, materials or sky) gives `SOL_STATUS_SCENE_MISMATCH`; a truncated,
/// damaged or foreign file `SOL_STATUS_PARSE_ERROR`; an unreadable one `SOL_STATUS_IO_ERROR`; each
/// with a message naming the file and the reason.
///
/// # Safety
/// `scene` a scene handle; `path` a NUL-terminated string; `out` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_cache_load(
    scene: *mut SolScene,
    path: *const c_char,
    out: *mut *mut SolCache,
) -> SolStatus {
    const F: &str = "sol_cache_load";
    guard(F, || {
        // SAFETY: forwarded.
        let scene = unsafe { scene_arg(F, scene) }?;
        // SAFETY: forwarded.
        let path = unsafe { str_arg(F, "path", path) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let fp = scene_fingerprint(&scene.read());
        let cache = file::load(Path::new(path), Some(fp)).map_err(|e| FfiError::from_error(F, e))?;
        // SAFETY: `out` checked.
        unsafe { new_cache(F, out, cache) }
    })
}

/// Writes figures about a cache into `*out`; set `out->size = sizeof(SolCacheInfo)` first.
///
/// # Safety
/// `cache` a cache handle; `out` a writable `SolCacheInfo` of `out->size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_cache_info(cache: *const SolCache, out: *mut SolCacheInfo) -> SolStatus {
    const F: &str = "sol_cache_info";
    guard(F, || {
        // SAFETY: forwarded.
        let c = unsafe { cache_arg(F, "cache", cache) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        // SAFETY: non-NULL; the struct starts with its size.
        let size = unsafe { std::ptr::read_unaligned(out.cast::<u32>()) } as usize;
        if size < CACHE_INFO_V1_SIZE {
            return Err(FfiError::invalid(
                F,
                format!(
                    "out->size is {size} but SolCacheInfo is at least {CACHE_INFO_V1_SIZE} bytes (set it to sizeof(SolCacheInfo))"
                ),
            ));
        }
        let i = c.cache.info();
        let info = SolCacheInfo {
            size: size.min(u32::MAX as usize) as u32,
            bounces: i.bounces,
            records: i.records as u64,
            build_time_s: i.build_time.as_secs_f64(),
            memory_bytes: i.memory_bytes as u64,
            scene_version: i.scene_fingerprint,
        };
        // SAFETY: at least our size is writable.
        unsafe { std::ptr::write_unaligned(out, info) };
        Ok(())
    })
}

/// Frees a cache. NULL is a no-op; a handle that is not live is ignored.
///
/// # Safety
/// `cache` NULL or a handle from `sol_cache_build`/`sol_cache_load` not used by another call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_cache_free(cache: *mut SolCache) {
    boundary("sol_cache_free", (), || {
        if !cache.is_null() && handles::unregister(Kind::Cache, cache as *const ()) {
            // SAFETY: registered by this library and removed from the registry just now.
            drop(unsafe { Box::from_raw(cache) });
        }
    })
}
