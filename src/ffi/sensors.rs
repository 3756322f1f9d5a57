//! `sol_sensors_compute`: rtrace -I style illuminance at sensor points (path traced on either
//! engine, or through an irradiance cache); `sol_rays_luminance`: luminance along rays (rtrace -ov).

use super::cache::{SolCache, cache_arg};
use super::guard;
use super::scene::SolScene;
use super::status::{FfiError, SolStatus};
use crate::cache::fingerprint::scene_fingerprint;
use crate::cache::sensors::{cached_sensor_values, compute_sensors_cached};
use crate::trace::sensors::{Sensor, SensorOptions, SensorResult, compute_luminance, compute_sensors};
use glam::DVec3;
use std::time::Duration;

/// Options for `sol_sensors_compute`. Always initialise with `sol_sensor_options_default`, then
/// change fields: a zeroed struct means 0 diffuse bounces and no portals.
/// The struct grows by appending fields; `size` tells the library which version the caller has.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolSensorOptions {
    /// `sizeof(SolSensorOptions)` as the caller compiled it (set by `sol_sensor_options_default`).
    /// Sizes smaller than the first version's (48 bytes) are rejected; larger ones are accepted
    /// and the unknown trailing fields ignored.
    pub size: u32,
    /// Seed of the random sequence; the same seed gives the same result on any thread count.
    pub seed: u32,
    /// Relative standard error to reach per sensor (0.03 = 3 %); 0 = default (0.03).
    pub target_error: f64,
    /// Absolute standard error in lux that is always good enough (dark sensors); 0 = default (0.5).
    pub absolute_error_lux: f64,
    /// Wall-clock budget in seconds after which refinement stops (results are still returned);
    /// 0 = no budget. Must be finite and >= 0.
    pub time_budget_s: f64,
    /// Maximum number of diffuse bounces (RADIANCE -ab); `0xFFFFFFFF` = unlimited (the default).
    pub max_diffuse_bounces: u32,
    /// Samples per sensor before convergence is tested; 0 = default (128).
    pub min_samples: u32,
    /// Hard cap on samples per sensor; 0 = default (1048576).
    pub max_samples: u32,
    /// 1 = sample glazing as portals for sky light (the default), 0 = do not. Other values are
    /// rejected.
    pub use_portals: u8,
    /// Must be zero (room for future flags).
    pub reserved: [u8; 3],
    /// Which engine traces: `SOL_ENGINE_CPU` (the default), `SOL_ENGINE_GPU` (fails with
    /// `SOL_STATUS_GPU_ERROR` naming what is missing when there is no GPU adapter; a CPU
    /// adapter such as lavapipe counts) or `SOL_ENGINE_AUTO` (a discrete or integrated GPU if
    /// there is one, else the CPU engine). Same seeds and options on either engine. Added in
    /// ABI 1.4; callers with the 48-byte struct get the CPU engine.
    pub engine: u32,
    /// With a cache: how many sensors (drawn at random with `seed`) `sol_sensors_compute_with_bias`
    /// traces again without the cache to state the cache's bias; 0 = default (24). ABI 1.5.
    pub cache_validation_sensors: u32,
    /// An irradiance cache (`sol_cache_build`/`sol_cache_load`) for this scene to read the
    /// indirect light from, or NULL for unbiased path tracing (the default). Added in ABI 1.5;
    /// callers compiled against an older header pass a smaller struct and get path tracing.
    /// Cached sensors are traced on the CPU engine.
    pub cache: *const SolCache,
}

/// The CPU engine (multi-core path tracer).
pub const SOL_ENGINE_CPU: u32 = 0;
/// The GPU engine (wgpu compute on Vulkan, Metal or DX12; lavapipe included).
pub const SOL_ENGINE_GPU: u32 = 1;
/// A discrete or integrated GPU when there is one, else the CPU engine.
pub const SOL_ENGINE_AUTO: u32 = 2;

/// The size of the first version of `SolSensorOptions`, the smallest accepted.
const SENSOR_OPTIONS_V1_SIZE: usize = 48;
const _: () = assert!(std::mem::size_of::<SolSensorOptions>() == 64);
const _: () = assert!(std::mem::offset_of!(SolSensorOptions, engine) == SENSOR_OPTIONS_V1_SIZE);

/// Validation sensors a cached computation uses by default.
pub const DEFAULT_CACHE_VALIDATION_SENSORS: u32 = 24;

impl Default for SolSensorOptions {
    fn default() -> Self {
        let d = SensorOptions::default();
        SolSensorOptions {
            size: std::mem::size_of::<SolSensorOptions>() as u32,
            seed: d.seed,
            target_error: d.target_error,
            absolute_error_lux: d.absolute_error_lux,
            time_budget_s: d.time_budget.map_or(0.0, |t| t.as_secs_f64()),
            max_diffuse_bounces: d.trace.max_diffuse_bounces,
            min_samples: d.min_samples,
            max_samples: d.max_samples,
            use_portals: d.trace.use_portals as u8,
            reserved: [0; 3],
            engine: d.engine as u32,
            cache_validation_sensors: DEFAULT_CACHE_VALIDATION_SENSORS,
            cache: std::ptr::null(),
        }
    }
}

impl SolSensorOptions {
    /// Validate and convert to the library's options.
    fn to_options(self, f: &str) -> Result<SensorOptions, FfiError> {
        let mut o = SensorOptions::default();
        if (self.size as usize) < SENSOR_OPTIONS_V1_SIZE {
            return Err(FfiError::invalid(
                f,
                format!(
                    "options->size is {} but SolSensorOptions is at least {SENSOR_OPTIONS_V1_SIZE} bytes \
                     (initialise it with sol_sensor_options_default)",
                    self.size
                ),
            ));
        }
        let bad = |field: &str, why: &str, value: &dyn std::fmt::Display| {
            FfiError::invalid(f, format!("options->{field} is {value}: {why}"))
        };
        o.seed = self.seed;
        // A positive finite value overrides the default; 0 keeps it.
        let positive_or_default = |field: &str, value: f64, into: &mut f64| -> Result<(), FfiError> {
            if value != 0.0 {
                if !(value.is_finite() && value > 0.0) {
                    return Err(bad(field, "must be > 0 and finite (0 = default)", &value));
                }
                *into = value;
            }
            Ok(())
        };
        positive_or_default("target_error", self.target_error, &mut o.target_error)?;
        positive_or_default("absolute_error_lux", self.absolute_error_lux, &mut o.absolute_error_lux)?;
        if !(self.time_budget_s.is_finite() && self.time_budget_s >= 0.0) {
            return Err(bad("time_budget_s", "must be >= 0 and finite (0 = no budget)", &self.time_budget_s));
        }
        if self.time_budget_s > 0.0 {
            o.time_budget = Duration::try_from_secs_f64(self.time_budget_s).ok();
        }
        o.trace.max_diffuse_bounces = self.max_diffuse_bounces;
        if self.min_samples != 0 {
            o.min_samples = self.min_samples;
        }
        if self.max_samples != 0 {
            o.max_samples = self.max_samples;
        }
        if o.min_samples > o.max_samples {
            return Err(FfiError::invalid(
                f,
                format!(
                    "options->min_samples ({}) is larger than options->max_samples ({})",
                    o.min_samples, o.max_samples
                ),
            ));
        }
        o.trace.use_portals = match self.use_portals {
            0 => false,
            1 => true,
            v => return Err(bad("use_portals", "must be 0 or 1", &v)),
        };
        if self.reserved != [0; 3] {
            return Err(bad("reserved", "must be zero", &format!("{:?}", self.reserved)));
        }
        // An older caller's struct was read over our defaults (`options_arg`): its engine is the CPU.
        o.engine = crate::gpu::Engine::from_u32(self.engine).ok_or_else(|| {
            bad("engine", "must be SOL_ENGINE_CPU (0), SOL_ENGINE_GPU (1) or SOL_ENGINE_AUTO (2)", &self.engine)
        })?;
        Ok(o)
    }
}

/// Fills `*out` with the default options, `size` included. NULL is ignored.
///
/// # Safety
/// `out` must be NULL or point to a writable `SolSensorOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sensor_options_default(out: *mut SolSensorOptions) {
    super::boundary("sol_sensor_options_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract; `write` does not read the old value.
            unsafe { out.write(SolSensorOptions::default()) };
        }
    })
}

/// Fills the first `size` bytes of `*out` with the default sensor options and sets `out->size`
/// to `size` (ABI 1.7). Pass `sizeof(SolSensorOptions)` as the caller was compiled: unlike
/// `sol_sensor_options_default`, which writes this library's whole struct (too many bytes for a
/// caller built against an older header), it never writes past the caller's struct. Returns
/// SOL_STATUS_NULL_ARGUMENT for NULL and SOL_STATUS_INVALID_ARGUMENT when `size` is below the
/// ABI 1.0 struct (48 bytes).
///
/// # Safety
/// `out` NULL or writable for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sensor_options_init(out: *mut SolSensorOptions, size: usize) -> SolStatus {
    const F: &str = "sol_sensor_options_init";
    super::guard(F, || {
        let v = |size| SolSensorOptions { size, ..SolSensorOptions::default() };
        // SAFETY: forwarded from the caller's contract.
        unsafe { super::session::init_versioned(F, "SolSensorOptions", out, size, SENSOR_OPTIONS_V1_SIZE, v) }
    })
}

/// Check that a pointer to `n` doubles is non-NULL (when `n > 0`), aligned, and that `n` doubles
/// fit in the address space.
fn check_doubles(f: &str, name: &str, p: *const f64, n: usize) -> Result<(), FfiError> {
    if n == 0 {
        return Ok(());
    }
    if p.is_null() {
        return Err(FfiError::null(f, name));
    }
    if !(p as usize).is_multiple_of(std::mem::align_of::<f64>()) {
        return Err(FfiError::invalid(f, format!("argument '{name}' is not aligned for double")));
    }
    if n.checked_mul(std::mem::size_of::<f64>()).is_none_or(|b| b > isize::MAX as usize) {
        return Err(FfiError::invalid(f, format!("argument '{name}' has too many elements ({n})")));
    }
    Ok(())
}

/// Computes illuminance (lux) at `n_sensors` sensor points, each refined until its standard error
/// meets the options' target (or the time budget is spent).
///
/// - `rays`: `n_sensors × 6` doubles, `x y z dx dy dz` per sensor (position in metres and the
///   direction the measuring surface faces; it need not be normalised). All values must be
///   finite and each direction non-zero.
/// - `options`: NULL for the defaults, else initialised with `sol_sensor_options_default`.
/// - `lux_out`: `n_sensors` doubles receiving the illuminance in lux.
/// - `std_error_out`: NULL, or `n_sensors` doubles receiving each result's standard error in lux.
///
/// Outputs are written only on success. `n_sensors` = 0 succeeds at once and may pass NULL
/// arrays. The first call after a load prepares the scene (builds its BVH); later calls reuse it.
/// Returns `SOL_STATUS_NULL_ARGUMENT`, `SOL_STATUS_INVALID_ARGUMENT` (NaN/infinite values, zero
/// directions, bad options; the message names the sensor and field), `SOL_STATUS_CANCELLED`.
///
/// # Safety
/// `scene` must be NULL or a live handle; each array must be NULL or valid for its length;
/// `options` NULL or a valid struct of at least `options->size` bytes. The arrays may not be
/// modified by another thread during the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sensors_compute(
    scene: *mut SolScene,
    rays: *const f64,
    n_sensors: usize,
    options: *const SolSensorOptions,
    lux_out: *mut f64,
    std_error_out: *mut f64,
) -> SolStatus {
    const F: &str = "sol_sensors_compute";
    let null = std::ptr::null_mut();
    // SAFETY: forwarded from the caller's contract.
    let call = RayCall { function: F, quantity: Quantity::Illuminance };
    guard(F, || unsafe { compute(call, scene, rays, n_sensors, options, [lux_out, std_error_out, null, null]) })
}

/// Computes the luminance (cd/m²) seen along `n_rays` rays, as `rtrace -ov` without `-I` does:
/// a point luminance meter at `x y z` looking along `dx dy dz` (surfaces, the sky through glass,
/// the sun disc when the ray meets it). For luminance contrasts (CRv) and monitor checks.
///
/// - `rays`: `n_rays × 6` doubles, as for `sol_sensors_compute` (origin and view direction).
/// - `options`: NULL or initialised with `sol_sensor_options_default`; `target_error` is relative,
///   `absolute_error_lux` is read as the absolute target in cd/m². `engine` GPU and a `cache`
///   are refused (the GPU engine and the cache serve irradiance only); AUTO runs on the CPU.
/// - `cd_out`: `n_rays` doubles receiving the luminance in cd/m².
/// - `std_error_out`: NULL, or `n_rays` doubles receiving each result's standard error in cd/m².
///
/// Outputs are written only on success; statuses as for `sol_sensors_compute`. Since ABI 1.3.
///
/// # Safety
/// As `sol_sensors_compute`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_rays_luminance(
    scene: *mut SolScene,
    rays: *const f64,
    n_rays: usize,
    options: *const SolSensorOptions,
    cd_out: *mut f64,
    std_error_out: *mut f64,
) -> SolStatus {
    const F: &str = "sol_rays_luminance";
    let null = std::ptr::null_mut();
    let call = RayCall { function: F, quantity: Quantity::Luminance };
    // SAFETY: forwarded from the caller's contract.
    guard(F, || unsafe { compute(call, scene, rays, n_rays, options, [cd_out, std_error_out, null, null]) })
}

/// `sol_sensors_compute` with the cache's error stated: with `options->cache` set, also traces
/// `options->cache_validation_sensors` randomly drawn sensors without the cache and writes each
/// sensor's expected cache error (`cache_bias_out`, lux, positive = reads high) and its standard
/// uncertainty (`cache_bias_std_error_out`, lux); how they are formed is in the docs of
/// `cache::sensors` (BENCHMARKS.md §9). Without a cache both are 0 (path tracing has no cache
/// bias). Either output may be NULL. Returns as `sol_sensors_compute`, and
/// `SOL_STATUS_SCENE_MISMATCH` for a cache of another scene.
///
/// # Safety
/// As `sol_sensors_compute`; the two extra arrays NULL or valid for `n_sensors` doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sensors_compute_with_bias(
    scene: *mut SolScene,
    rays: *const f64,
    n_sensors: usize,
    options: *const SolSensorOptions,
    lux_out: *mut f64,
    std_error_out: *mut f64,
    cache_bias_out: *mut f64,
    cache_bias_std_error_out: *mut f64,
) -> SolStatus {
    const F: &str = "sol_sensors_compute_with_bias";
    let outs = [lux_out, std_error_out, cache_bias_out, cache_bias_std_error_out];
    let call = RayCall { function: F, quantity: Quantity::Illuminance };
    // SAFETY: forwarded from the caller's contract.
    guard(F, || unsafe { compute(call, scene, rays, n_sensors, options, outs) })
}

/// Sensor rays (`x y z dx dy dz` each) as sensors, every value checked.
///
/// # Safety
/// `rays` NULL or valid for `n_sensors × 6` doubles.
pub(crate) unsafe fn sensors_arg(f: &str, rays: *const f64, n_sensors: usize) -> Result<Vec<Sensor>, FfiError> {
    const NAMES: [&str; 6] = ["x", "y", "z", "dx", "dy", "dz"];
    let n_values = n_sensors
        .checked_mul(6)
        .ok_or_else(|| FfiError::invalid(f, format!("the count ({n_sensors}) is too large")))?;
    check_doubles(f, "rays", rays, n_values)?;
    if n_sensors == 0 {
        return Ok(Vec::new());
    }
    // SAFETY: checked non-NULL, aligned and sized above; valid for reads by contract.
    let values = unsafe { std::slice::from_raw_parts(rays, n_values) };
    let mut sensors = Vec::with_capacity(n_sensors);
    for (i, r) in values.chunks_exact(6).enumerate() {
        if let Some(k) = r.iter().position(|v| !v.is_finite()) {
            return Err(FfiError::invalid(
                f,
                format!("rays[{}] ({} of sensor {i}) is {}: values must be finite", i * 6 + k, NAMES[k], r[k]),
            ));
        }
        let direction = DVec3::new(r[3], r[4], r[5]);
        if direction.length_squared() == 0.0 || !direction.length().is_finite() {
            return Err(FfiError::invalid(
                f,
                format!("rays[{}..{}] (direction of sensor {i}) is zero or unusable", i * 6 + 3, i * 6 + 6),
            ));
        }
        sensors.push(Sensor { position: DVec3::new(r[0], r[1], r[2]), direction });
    }
    Ok(sensors)
}

/// The caller's options, copied up to its `size` (an older, shorter struct keeps our defaults
/// for the fields it lacks), or the defaults for NULL.
///
/// # Safety
/// `options` NULL or valid for reads of its `size` bytes.
unsafe fn options_arg(f: &str, options: *const SolSensorOptions) -> Result<SolSensorOptions, FfiError> {
    if options.is_null() {
        return Ok(SolSensorOptions::default());
    }
    if !(options as usize).is_multiple_of(std::mem::align_of::<SolSensorOptions>()) {
        return Err(FfiError::invalid(f, "argument 'options' is not aligned"));
    }
    // Read the `size` field alone first: a caller's older struct may be shorter than ours.
    // SAFETY: non-NULL, aligned, and every version starts with `uint32_t size`.
    let size = unsafe { options.cast::<u32>().read() };
    if (size as usize) < SENSOR_OPTIONS_V1_SIZE {
        return Err(FfiError::invalid(
            f,
            format!(
                "options->size is {size} but SolSensorOptions is at least {SENSOR_OPTIONS_V1_SIZE} \
                 bytes (initialise it with sol_sensor_options_default)"
            ),
        ));
    }
    let mut o = SolSensorOptions::default();
    let n = (size as usize).min(std::mem::size_of::<SolSensorOptions>());
    // SAFETY: the caller's struct holds `size` >= n bytes; ours holds n; they do not overlap.
    unsafe { std::ptr::copy_nonoverlapping(options.cast::<u8>(), (&mut o as *mut SolSensorOptions).cast::<u8>(), n) };
    Ok(o)
}

/// What a ray function computes.
#[derive(Clone, Copy, PartialEq)]
enum Quantity {
    Illuminance,
    Luminance,
}

/// The C function being served, for messages and argument names.
struct RayCall {
    function: &'static str,
    quantity: Quantity,
}

/// The body of the ray functions: `outs` = value (lux or cd/m²), standard error, cache bias, its
/// error.
///
/// # Safety
/// As `sol_sensors_compute_with_bias`.
unsafe fn compute(
    call: RayCall,
    scene: *mut SolScene,
    rays: *const f64,
    n_sensors: usize,
    options: *const SolSensorOptions,
    outs: [*mut f64; 4],
) -> Result<(), FfiError> {
    let f = call.function;
    let luminance = call.quantity == Quantity::Luminance;
    // SAFETY: the caller passes NULL or a live handle.
    let scene = unsafe { super::scene::scene_arg(f, scene) }?;
    check_doubles(f, "rays", rays, n_sensors.saturating_mul(6))?;
    check_doubles(f, if luminance { "cd_out" } else { "lux_out" }, outs[0], n_sensors)?;
    for (k, name) in [(1, "std_error_out"), (2, "cache_bias_out"), (3, "cache_bias_std_error_out")] {
        if !outs[k].is_null() {
            check_doubles(f, name, outs[k], n_sensors)?;
        }
    }
    // SAFETY: forwarded.
    let raw = unsafe { options_arg(f, options) }?;
    let options = raw.to_options(f)?;
    let cache = if raw.cache.is_null() {
        None
    } else if luminance {
        return Err(FfiError::invalid(f, "options->cache must be NULL: a cache holds irradiance, not luminance"));
    } else {
        // SAFETY: a live cache handle by contract (checked against the registry).
        Some(unsafe { cache_arg(f, "options->cache", raw.cache) }?)
    };
    if n_sensors == 0 {
        return Ok(());
    }
    // SAFETY: forwarded.
    let sensors = unsafe { sensors_arg(f, rays, n_sensors) }?;
    let prepared = scene.prepared();
    let want_bias = !outs[2].is_null() || !outs[3].is_null();
    let results: Vec<(SensorResult, f64, f64)> = match cache {
        None if luminance => compute_luminance(&prepared, &sensors, &options)
            .map_err(|e| FfiError::from_error(f, e))?
            .into_iter()
            .map(|r| {
                let v = SensorResult {
                    irradiance: r.radiance,
                    lux: r.luminance,
                    std_error_lux: r.std_error,
                    samples: r.samples,
                };
                (v, 0.0, 0.0)
            })
            .collect(),
        None => compute_sensors(&prepared, &sensors, &options)
            .map_err(|e| FfiError::from_error(f, e))?
            .into_iter()
            .map(|r| (r, 0.0, 0.0))
            .collect(),
        Some(c) => {
            let fp = scene_fingerprint(&scene.read());
            if want_bias {
                let nv = if raw.cache_validation_sensors == 0 {
                    DEFAULT_CACHE_VALIDATION_SENSORS
                } else {
                    raw.cache_validation_sensors
                };
                compute_sensors_cached(&prepared, fp, &c.cache, &sensors, &options, nv as usize)
                    .map_err(|e| FfiError::from_error(f, e))?
                    .0
                    .into_iter()
                    .map(|r| (r.result, r.cache_bias, r.cache_bias_std_error))
                    .collect()
            } else {
                cached_sensor_values(&prepared, fp, &c.cache, &sensors, &options)
                    .map_err(|e| FfiError::from_error(f, e))?
                    .into_iter()
                    .map(|r| (r, 0.0, 0.0))
                    .collect()
            }
        }
    };
    if results.len() != n_sensors {
        return Err(FfiError::new(
            super::status::SOL_STATUS_PANIC,
            format!("{f}: internal error: {} results for {n_sensors} sensors", results.len()),
        ));
    }
    for (i, (r, bias, bias_se)) in results.iter().enumerate() {
        let values = [r.lux, r.std_error_lux, *bias, *bias_se];
        for (out, v) in outs.iter().zip(values) {
            if !out.is_null() {
                // SAFETY: checked non-NULL, aligned and sized; element-wise writes make no
                // reference that could alias `rays` (already copied).
                unsafe { out.add(i).write(v) };
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::status::*;
    use super::super::*;
    use super::*;
    use std::ffi::CString;

    fn last_error() -> String {
        let mut buf = vec![0 as std::ffi::c_char; 1024];
        unsafe { sol_last_error(buf.as_mut_ptr(), buf.len()) };
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    }

    #[test]
    fn options_layout_and_defaults() {
        assert_eq!(std::mem::size_of::<SolSensorOptions>(), 64);
        assert_eq!(std::mem::offset_of!(SolSensorOptions, engine), 48);
        assert_eq!(std::mem::offset_of!(SolSensorOptions, cache_validation_sensors), 52);
        assert_eq!(std::mem::offset_of!(SolSensorOptions, cache), 56);
        assert_eq!(std::mem::offset_of!(SolSensorOptions, target_error), 8);
        assert_eq!(std::mem::offset_of!(SolSensorOptions, use_portals), 44);
        let mut o = std::mem::MaybeUninit::<SolSensorOptions>::uninit();
        unsafe { sol_sensor_options_default(o.as_mut_ptr()) };
        let o = unsafe { o.assume_init() };
        assert_eq!(o.size, 64);
        assert!(o.cache.is_null());
        assert_eq!(o.engine, SOL_ENGINE_CPU);
        assert_eq!(o.max_diffuse_bounces, u32::MAX);
        assert_eq!(o.use_portals, 1);
        assert!(o.to_options("f").is_ok());
        unsafe { sol_sensor_options_default(std::ptr::null_mut()) };
    }

    /// A caller of an older header gets its own struct's bytes and no more.
    #[test]
    fn options_init_writes_only_the_callers_struct() {
        let mut buf = [0xABu8; 80];
        let out = buf.as_mut_ptr().cast::<SolSensorOptions>();
        assert_eq!(unsafe { sol_sensor_options_init(out, 48) }, super::super::status::SOL_OK);
        assert!(buf[48..].iter().all(|&b| b == 0xAB), "wrote past the 1.0 struct");
        assert_eq!(u32::from_ne_bytes(buf[..4].try_into().unwrap()), 48);
        let o = unsafe { std::ptr::read_unaligned(out) };
        assert_eq!((o.max_diffuse_bounces, o.use_portals), (u32::MAX, 1));
        assert_eq!(unsafe { sol_sensor_options_init(out, 40) }, super::super::status::SOL_STATUS_INVALID_ARGUMENT);
        assert!(last_error().contains("at least 48 bytes"), "{}", last_error());
        assert_eq!(
            unsafe { sol_sensor_options_init(std::ptr::null_mut(), 64) },
            super::super::status::SOL_STATUS_NULL_ARGUMENT
        );
        let mut full = std::mem::MaybeUninit::<SolSensorOptions>::uninit();
        let size = std::mem::size_of::<SolSensorOptions>();
        assert_eq!(unsafe { sol_sensor_options_init(full.as_mut_ptr(), size) }, super::super::status::SOL_OK);
        let full = unsafe { full.assume_init() };
        assert!(full.to_options("f").is_ok() && full.cache.is_null());
    }

    #[test]
    fn options_validation() {
        let d = SolSensorOptions::default();
        let cases: Vec<(SolSensorOptions, &str)> = vec![
            (SolSensorOptions { size: 8, ..d }, "options->size is 8"),
            (SolSensorOptions { target_error: f64::NAN, ..d }, "options->target_error"),
            (SolSensorOptions { target_error: -1.0, ..d }, "options->target_error"),
            (SolSensorOptions { time_budget_s: -1.0, ..d }, "options->time_budget_s"),
            (SolSensorOptions { time_budget_s: f64::INFINITY, ..d }, "options->time_budget_s"),
            (SolSensorOptions { use_portals: 2, ..d }, "options->use_portals"),
            (SolSensorOptions { reserved: [0, 1, 0], ..d }, "options->reserved"),
            (SolSensorOptions { min_samples: 10, max_samples: 5, ..d }, "min_samples"),
            (SolSensorOptions { engine: 3, ..d }, "options->engine is 3"),
        ];
        for (o, expect) in cases {
            let e = o.to_options("sol_f").unwrap_err();
            assert_eq!(e.status, SOL_STATUS_INVALID_ARGUMENT);
            assert!(e.message.contains(expect), "{} / {expect}", e.message);
        }
        // Larger sizes (a newer header) are accepted.
        assert!(SolSensorOptions { size: 80, ..d }.to_options("f").is_ok());
        assert!(SolSensorOptions { size: 48, ..d }.to_options("f").is_ok());
        let gpu = SolSensorOptions { engine: SOL_ENGINE_GPU, ..d };
        assert_eq!(gpu.to_options("f").unwrap().engine, crate::gpu::Engine::Gpu);
        let o =
            SolSensorOptions { time_budget_s: 1.5, target_error: 0.01, max_diffuse_bounces: 2, use_portals: 0, ..d }
                .to_options("f")
                .unwrap();
        assert_eq!(o.time_budget, Some(Duration::from_secs_f64(1.5)));
        assert_eq!(o.target_error, 0.01);
        assert_eq!(o.trace.max_diffuse_bounces, 2);
        assert!(!o.trace.use_portals);
    }

    #[test]
    fn compute_validates_arguments() {
        let mut scene: *mut SolScene = std::ptr::null_mut();
        assert_eq!(unsafe { sol_scene_new(&mut scene) }, SOL_OK);
        let rays = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let mut lux = [-1.0];
        let null = std::ptr::null_mut::<f64>();
        unsafe {
            assert_eq!(
                sol_sensors_compute(std::ptr::null_mut(), rays.as_ptr(), 1, std::ptr::null(), lux.as_mut_ptr(), null),
                SOL_STATUS_NULL_ARGUMENT
            );
            assert!(last_error().contains("'scene'"));
            assert_eq!(
                sol_sensors_compute(scene, std::ptr::null(), 1, std::ptr::null(), lux.as_mut_ptr(), null),
                SOL_STATUS_NULL_ARGUMENT
            );
            assert!(last_error().contains("'rays'"));
            assert_eq!(
                sol_sensors_compute(scene, rays.as_ptr(), 1, std::ptr::null(), null, null),
                SOL_STATUS_NULL_ARGUMENT
            );
            assert!(last_error().contains("'lux_out'"));
            // n = 0 with NULL arrays is fine and writes nothing.
            assert_eq!(sol_sensors_compute(scene, std::ptr::null(), 0, std::ptr::null(), null, null), SOL_OK);
            let bad = [0.0, f64::NAN, 0.0, 0.0, 0.0, 1.0];
            assert_eq!(
                sol_sensors_compute(scene, bad.as_ptr(), 1, std::ptr::null(), lux.as_mut_ptr(), null),
                SOL_STATUS_INVALID_ARGUMENT
            );
            assert!(last_error().contains("rays[1] (y of sensor 0)"), "{}", last_error());
            let zero = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0];
            let mut lux2 = [-1.0; 2];
            assert_eq!(
                sol_sensors_compute(scene, zero.as_ptr(), 2, std::ptr::null(), lux2.as_mut_ptr(), null),
                SOL_STATUS_INVALID_ARGUMENT
            );
            assert!(last_error().contains("direction of sensor 1"), "{}", last_error());
            assert_eq!(lux2, [-1.0; 2], "outputs untouched on failure");
            assert_eq!(lux, [-1.0], "outputs untouched on failure");
            // An empty scene is black.
            assert_eq!(sol_sensors_compute(scene, rays.as_ptr(), 1, std::ptr::null(), lux.as_mut_ptr(), null), SOL_OK);
            assert_eq!(lux, [0.0]);
            // Non-UTF-8 and missing paths.
            let p = CString::new(vec![b'a', 0xff, b'.', b'r', b'a', b'd']).unwrap();
            assert_eq!(sol_scene_load(scene, p.as_ptr()), SOL_STATUS_INVALID_ARGUMENT);
            assert!(last_error().contains("UTF-8"));
            let p = CString::new("/nonexistent/solstice/x.rad").unwrap();
            assert_eq!(sol_scene_load(scene, p.as_ptr()), SOL_STATUS_IO_ERROR, "{}", last_error());
            assert_eq!(sol_scene_load(scene, std::ptr::null()), SOL_STATUS_NULL_ARGUMENT);
            assert_eq!(sol_scene_new(std::ptr::null_mut()), SOL_STATUS_NULL_ARGUMENT);
            sol_scene_free(scene);
            sol_scene_free(std::ptr::null_mut());
        }
    }

    #[test]
    fn failed_load_leaves_scene_unchanged_and_cache_rebuilds() {
        let dir = std::env::temp_dir().join(format!("solstice-ffi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let sky = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/office/sky_uniform.rad");
        let bad = dir.join("bad.rad");
        // A valid material followed by a syntax error: nothing of it may stay.
        std::fs::write(&bad, "void plastic grey\n0\n0\n5 .5 .5 .5 0 0\n\ngrey polygon p\n0\n0\n9 0 0 0 1 0\n").unwrap();
        let mut scene: *mut SolScene = std::ptr::null_mut();
        unsafe {
            assert_eq!(sol_scene_new(&mut scene), SOL_OK);
            let rays = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
            let mut lux = [0.0];
            let mut se = [0.0];
            // Empty scene first (caches a prepared empty scene), then the sky: the cache must rebuild.
            assert_eq!(
                sol_sensors_compute(scene, rays.as_ptr(), 1, std::ptr::null(), lux.as_mut_ptr(), se.as_mut_ptr()),
                SOL_OK
            );
            assert_eq!(lux[0], 0.0);
            let before = (*scene).read().version;
            let p = CString::new(bad.to_str().unwrap()).unwrap();
            let s = sol_scene_load(scene, p.as_ptr());
            assert_ne!(s, SOL_OK);
            assert!(last_error().contains("bad.rad"), "{}", last_error());
            {
                let sc = (*scene).read();
                assert_eq!(sc.version, before);
                assert!(sc.modifiers.is_empty() && sc.meshes.is_empty() && sc.materials.is_empty());
            }
            let p = CString::new(sky).unwrap();
            assert_eq!(sol_scene_load(scene, p.as_ptr()), SOL_OK, "{}", last_error());
            assert_eq!(
                sol_sensors_compute(scene, rays.as_ptr(), 1, std::ptr::null(), lux.as_mut_ptr(), se.as_mut_ptr()),
                SOL_OK
            );
            let expect = std::f64::consts::PI * 10.0 * 179.0;
            assert!((lux[0] - expect).abs() < 0.05 * expect, "{} vs {expect}", lux[0]);
            assert!(se[0] > 0.0 && se[0] < 0.05 * expect);
            sol_scene_free(scene);
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
