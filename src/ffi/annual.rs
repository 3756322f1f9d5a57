//! Annual daylight through the ABI: weather files, daylight-coefficient and sky matrices, and the
//! climate-based metrics of a sensor grid (`sol_weather_*`, `sol_annual_*`, `sol_matrix_*`).

use super::handles::{self, Kind};
use super::scene::{SolScene, scene_arg, slice_arg, str_arg, write_out};
use super::status::{FfiError, SOL_STATUS_BUFFER_TOO_SMALL, SolStatus};
use super::{boundary, guard};
use crate::annual::coefficients::daylight_coefficients;
use crate::annual::matrix::{Matrix, MatrixFormat};
use crate::annual::pipeline::{AnnualOptions, Stage, annual};
use crate::trace::sensors::Sensor;
use crate::weather::WeatherData;
use glam::DVec3;
use std::ffi::{c_char, c_void};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// An opaque weather file (EPW or RADIANCE `.wea`): site and hourly irradiances.
pub struct SolWeather {
    weather: WeatherData,
}

/// The weather data behind a live handle, or an error naming the argument.
///
/// # Safety
/// `weather` NULL or a pointer that may be a handle from `sol_weather_load`.
pub(crate) unsafe fn weather_arg<'a>(f: &str, weather: *const SolWeather) -> Result<&'a WeatherData, FfiError> {
    // SAFETY: forwarded from the caller's contract.
    Ok(&unsafe { handles::get(f, "weather", Kind::Weather, weather) }?.weather)
}

/// An opaque matrix: rows × columns × components (1 or 3) of single-precision values.
pub struct SolMatrix {
    matrix: Matrix,
}

/// Progress callback: `fraction` of the current stage done (0 to 1) and the caller's `user`
/// pointer. Called on the thread that made the call (never on a worker thread), between chunks
/// of work.
pub type SolProgressFn = Option<unsafe extern "C" fn(fraction: f64, user: *mut c_void)>;

/// Reads an EPW or `.wea` weather file into `*out`. Errors name the file and line.
///
/// # Safety
/// `path` NULL or NUL-terminated; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_weather_load(path: *const c_char, out: *mut *mut SolWeather) -> SolStatus {
    const F: &str = "sol_weather_load";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let path = unsafe { str_arg(F, "path", path) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let weather = WeatherData::read(path).map_err(|e| FfiError::from_error(F, e))?;
        let h = Box::into_raw(Box::new(SolWeather { weather }));
        handles::register(Kind::Weather, h as *const ());
        // SAFETY: checked non-NULL.
        unsafe { out.write(h) };
        Ok(())
    })
}

/// Frees a weather handle. NULL, or a handle already freed, is a no-op.
///
/// # Safety
/// `weather` NULL or a handle from `sol_weather_load`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_weather_free(weather: *mut SolWeather) {
    boundary("sol_weather_free", (), || {
        if !weather.is_null() && handles::unregister(Kind::Weather, weather as *const ()) {
            // SAFETY: registered, so live and from `sol_weather_load`.
            drop(unsafe { Box::from_raw(weather) });
        }
    })
}

/// Options of the annual functions. Initialise with `sol_annual_options_default`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolAnnualOptions {
    /// `sizeof(SolAnnualOptions)` as the caller compiled it.
    pub size: u32,
    /// Reinhart subdivision of the sky patches (gendaymtx `-m`): 1 = 145 patches + ground.
    pub mf: u32,
    /// Paths per sensor for the daylight coefficients (default 4096).
    pub samples: u32,
    /// Shadow rays per sensor and hour over the sun disc (default 8).
    pub sun_rays: u32,
    pub seed: u32,
    /// RADIANCE -ab; `0xFFFFFFFF` = unlimited (the default).
    pub max_diffuse_bounces: u32,
    /// ASE: a sensor counts with at least this many hours (default 250).
    pub ase_hours: u32,
    pub reserved: u32,
    /// DA and cDA threshold, lux (default 300).
    pub da_threshold: f64,
    /// ASE: direct-sun illuminance above this, lux (default 1000).
    pub ase_threshold: f64,
    /// UDI band, lux, both ends inclusive in the useful band (default 100 to 3000).
    pub udi_low: f64,
    pub udi_high: f64,
    /// sDA: a sensor counts with DA at least this, percent (default 50).
    pub sda_percent: f64,
    /// Ground reflectance of the sky (default 0.2).
    pub ground_reflectance: f64,
    /// Which engine traces the daylight coefficients (ABI 1.8): `SOL_ENGINE_CPU` (the default),
    /// `SOL_ENGINE_GPU` (fails with `SOL_STATUS_GPU_ERROR` naming what is missing when there is
    /// no GPU adapter) or `SOL_ENGINE_AUTO` (a discrete or integrated GPU if there is one, else
    /// the CPU engine). Same seeds, same paths on either. The direct sun is traced on the CPU.
    /// Callers with the 80-byte struct (ABI ≤ 1.7) get the CPU engine.
    pub engine: u32,
    /// Must be zero (keeps the struct a multiple of 8 bytes; room for a later field).
    pub reserved2: u32,
}

/// The size of the first version of `SolAnnualOptions`, the smallest accepted.
const ANNUAL_OPTIONS_V1_SIZE: usize = 80;
const _: () = assert!(std::mem::size_of::<SolAnnualOptions>() == 88);
const _: () = assert!(std::mem::offset_of!(SolAnnualOptions, engine) == ANNUAL_OPTIONS_V1_SIZE);

impl Default for SolAnnualOptions {
    fn default() -> Self {
        let d = AnnualOptions::default();
        SolAnnualOptions {
            size: std::mem::size_of::<SolAnnualOptions>() as u32,
            mf: d.dc.mf,
            samples: d.dc.samples,
            sun_rays: d.sun.rays,
            seed: d.dc.seed,
            max_diffuse_bounces: d.dc.trace.max_diffuse_bounces,
            ase_hours: d.metrics.ase_hours,
            reserved: 0,
            da_threshold: d.metrics.da_threshold as f64,
            ase_threshold: d.metrics.ase_threshold as f64,
            udi_low: d.metrics.udi_low as f64,
            udi_high: d.metrics.udi_high as f64,
            sda_percent: d.metrics.sda_percent,
            ground_reflectance: d.ground_reflectance as f64,
            engine: d.dc.engine as u32,
            reserved2: 0,
        }
    }
}

impl SolAnnualOptions {
    fn to_options(self, f: &str) -> Result<AnnualOptions, FfiError> {
        let bad = |field: &str, why: &str, v: &dyn std::fmt::Display| {
            FfiError::invalid(f, format!("options->{field} is {v}: {why}"))
        };
        let mut o = AnnualOptions::default();
        if !(1..=32).contains(&self.mf) {
            return Err(bad("mf", "must be 1 to 32", &self.mf));
        }
        if self.samples == 0 || self.sun_rays == 0 {
            return Err(bad("samples/sun_rays", "must be at least 1", &format!("{}/{}", self.samples, self.sun_rays)));
        }
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(v) } else { Err(bad(field, "must be finite and > 0", &v)) }
        };
        o.dc.mf = self.mf;
        o.dc.samples = self.samples;
        o.dc.seed = self.seed;
        o.sun.seed = self.seed;
        o.sun.rays = self.sun_rays;
        o.dc.trace.max_diffuse_bounces = self.max_diffuse_bounces;
        o.metrics.ase_hours = self.ase_hours;
        o.metrics.da_threshold = positive("da_threshold", self.da_threshold)? as f32;
        o.metrics.ase_threshold = positive("ase_threshold", self.ase_threshold)? as f32;
        o.metrics.udi_low = positive("udi_low", self.udi_low)? as f32;
        o.metrics.udi_high = positive("udi_high", self.udi_high)? as f32;
        if self.udi_low > self.udi_high {
            return Err(bad("udi_low", "must not exceed udi_high", &self.udi_low));
        }
        if !(self.sda_percent.is_finite() && (0.0..=100.0).contains(&self.sda_percent)) {
            return Err(bad("sda_percent", "must be 0 to 100", &self.sda_percent));
        }
        o.metrics.sda_percent = self.sda_percent;
        if !(self.ground_reflectance.is_finite() && (0.0..=1.0).contains(&self.ground_reflectance)) {
            return Err(bad("ground_reflectance", "must be 0 to 1", &self.ground_reflectance));
        }
        o.ground_reflectance = self.ground_reflectance as f32;
        if self.reserved != 0 {
            return Err(bad("reserved", "must be zero", &self.reserved));
        }
        if self.reserved2 != 0 {
            return Err(bad("reserved2", "must be zero", &self.reserved2));
        }
        // An older caller's struct was read over zeros (`read_options`): its engine is the CPU.
        o.dc.engine = crate::gpu::Engine::from_u32(self.engine).ok_or_else(|| {
            bad("engine", "must be SOL_ENGINE_CPU (0), SOL_ENGINE_GPU (1) or SOL_ENGINE_AUTO (2)", &self.engine)
        })?;
        Ok(o)
    }
}

/// Fills `*out` with the default annual options (`size` set). NULL is ignored.
///
/// # Safety
/// `out` NULL or a writable `SolAnnualOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_annual_options_default(out: *mut SolAnnualOptions) {
    boundary("sol_annual_options_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract.
            unsafe { out.write(SolAnnualOptions::default()) };
        }
    })
}

unsafe fn read_options(f: &str, p: *const SolAnnualOptions) -> Result<AnnualOptions, FfiError> {
    if p.is_null() {
        return Ok(AnnualOptions::default());
    }
    // SAFETY: non-NULL; the caller's `size` bytes are readable by contract. Fields past them
    // read as zero (engine: the CPU).
    let (o, _) = unsafe {
        super::session::read_versioned(f, "options", p, ANNUAL_OPTIONS_V1_SIZE, "sol_annual_options_default")
    }?;
    o.to_options(f)
}

/// Sensors from `n × 6` doubles (`x y z dx dy dz`), checked.
unsafe fn sensors_arg(f: &str, rays: *const f64, n: usize) -> Result<Vec<Sensor>, FfiError> {
    if n == 0 {
        return Err(FfiError::invalid(f, "argument 'n_sensors' is 0"));
    }
    let n_values = n.checked_mul(6).ok_or_else(|| FfiError::invalid(f, "argument 'n_sensors' is too large"))?;
    // SAFETY: forwarded from the caller's contract.
    let values = unsafe { slice_arg(f, "rays", rays, n_values) }?;
    let mut out = Vec::with_capacity(n);
    for (i, r) in values.chunks_exact(6).enumerate() {
        if let Some(k) = r.iter().position(|v| !v.is_finite()) {
            return Err(FfiError::invalid(
                f,
                format!("rays[{}] (sensor {i}) is {}: values must be finite", i * 6 + k, r[k]),
            ));
        }
        let direction = DVec3::new(r[3], r[4], r[5]);
        if direction.length_squared() == 0.0 {
            return Err(FfiError::invalid(
                f,
                format!("rays[{}..{}] (direction of sensor {i}) is zero", i * 6 + 3, i * 6 + 6),
            ));
        }
        out.push(Sensor { position: DVec3::new(r[0], r[1], r[2]), direction });
    }
    Ok(out)
}

/// One monotone fraction for the host's progress bar over the two stages of an annual run:
/// the coefficients take about three quarters of its time (BENCHMARKS.md §8, scale run).
fn overall_fraction(stage: Stage, f: f64) -> f64 {
    let f = f.clamp(0.0, 1.0);
    match stage {
        Stage::Coefficients => 0.75 * f,
        Stage::SunAndProduct => 0.75 + 0.25 * f,
    }
}

/// The host's progress callback and cancel byte, polled between chunks of work.
pub(crate) struct HostProgress {
    pub(crate) callback: SolProgressFn,
    pub(crate) user: *mut c_void,
    pub(crate) cancel_byte: *const u8,
    pub(crate) cancel: AtomicBool,
}

impl HostProgress {
    /// A cancel request that came with the last report, after the last check inside the run:
    /// the result is dropped all the same, as the host asked.
    pub(crate) fn check_cancelled(&self, f: &str) -> Result<(), FfiError> {
        if self.cancel.load(Ordering::Relaxed) {
            Err(FfiError::new(super::status::SOL_STATUS_CANCELLED, format!("{f}: cancelled by the caller")))
        } else {
            Ok(())
        }
    }

    pub(crate) fn report(&self, fraction: f64) {
        if let Some(cb) = self.callback {
            // SAFETY: the host's function, called on this (the calling) thread as documented.
            unsafe { cb(fraction, self.user) };
        }
        if !self.cancel_byte.is_null() {
            // SAFETY: the host promises a live byte for the call; read atomically since another
            // host thread may set it.
            let b = unsafe { AtomicU8::from_ptr(self.cancel_byte as *mut u8) }.load(Ordering::Relaxed);
            if b != 0 {
                self.cancel.store(true, Ordering::Relaxed);
            }
        }
    }
}

unsafe fn new_matrix(f: &str, out: *mut *mut SolMatrix, matrix: Matrix) -> Result<(), FfiError> {
    let h = Box::into_raw(Box::new(SolMatrix { matrix }));
    handles::register(Kind::Matrix, h as *const ());
    // SAFETY: the caller checked `out`.
    unsafe { write_out(f, "out", out, h) }
}

/// Computes daylight coefficients of `n_sensors` sensors (`rays`: `x y z dx dy dz` each) in
/// `scene` with rcontrib `-I+` semantics: irradiance (W/m² RGB) per unit radiance of each
/// Reinhart patch, ground patch first (gendaymtx's row order), by path tracing. `*out` gets a
/// `n_sensors × patches × 3` matrix (`sol_matrix_*`). The scene's own sky is ignored.
///
/// `progress` (may be NULL) is called on this thread with the fraction done; setting
/// `*cancel` (may be NULL) to non-zero from another thread stops the run at the next chunk with
/// `SOL_STATUS_CANCELLED`.
///
/// # Safety
/// `scene` a scene handle; `rays` `n_sensors × 6` doubles; `options` NULL or a valid struct;
/// `cancel` NULL or a byte alive for the call; `out` writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn sol_annual_daylight_coefficients(
    scene: *mut SolScene,
    rays: *const f64,
    n_sensors: usize,
    options: *const SolAnnualOptions,
    progress: SolProgressFn,
    user: *mut c_void,
    cancel: *const u8,
    out: *mut *mut SolMatrix,
) -> SolStatus {
    const F: &str = "sol_annual_daylight_coefficients";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let sensors = unsafe { sensors_arg(F, rays, n_sensors) }?;
        let opts = unsafe { read_options(F, options) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let host = HostProgress { callback: progress, user, cancel_byte: cancel, cancel: AtomicBool::new(false) };
        let prepared = scene.prepared();
        let dc = daylight_coefficients(&prepared, &sensors, &opts.dc, &mut |f| host.report(f), &host.cancel)
            .map_err(|e| FfiError::from_error(F, e))?;
        host.check_cancelled(F)?;
        let m = Matrix::from_rgb(dc.sensors, dc.patches, &dc.total).map_err(|e| FfiError::from_error(F, e))?;
        unsafe { new_matrix(F, out, m) }
    })
}

/// Grid-wide annual metrics; all percentages (of sensors).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolAnnualMetrics {
    /// `sizeof(SolAnnualMetrics)` as the caller compiled it (set before the call).
    pub size: u32,
    pub occupied_hours: u32,
    /// sDA₃₀₀/₅₀%: sensors with DA ≥ `sda_percent`.
    pub sda: f64,
    /// ASE₁₀₀₀,₂₅₀: sensors with at least `ase_hours` hours of direct sun above `ase_threshold`.
    pub ase: f64,
    /// Mean DA and cDA over the sensors.
    pub da_mean: f64,
    pub cda_mean: f64,
    /// Mean UDI below, within and above the band.
    pub udi_low: f64,
    pub udi_mid: f64,
    pub udi_up: f64,
}

const METRICS_V1_SIZE: usize = 64;
const _: () = assert!(std::mem::size_of::<SolAnnualMetrics>() == METRICS_V1_SIZE);

/// Runs the whole annual simulation of `n_sensors` sensors in `scene` under `weather`:
/// daylight coefficients (sky and ground patches, and the sun's light after a bounce through the
/// patches it is spread over, as gendaymtx spreads it) plus the direct sun at each hour's true
/// position, streamed hour block by hour block into the metrics (IES LM-83: occupied 8:00–18:00
/// standard time). Writes the grid figures to `*metrics`, and, where the pointers are not NULL,
/// per-sensor DA (%) into `sensor_da` and ASE hours into `sensor_ase_hours` (`n_sensors` each),
/// and the hourly illuminance (sensors × hours, lux) as a new matrix in `*hourly`. `progress`
/// gets one fraction for the whole run, never decreasing, 1 at the end.
///
/// # Safety
/// As `sol_annual_daylight_coefficients`; `weather` a weather handle; `metrics` a writable
/// `SolAnnualMetrics` with `size` set; `sensor_da`, `sensor_ase_hours` NULL or `n_sensors`
/// writable elements; `hourly` NULL or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn sol_annual_metrics(
    scene: *mut SolScene,
    rays: *const f64,
    n_sensors: usize,
    weather: *const SolWeather,
    options: *const SolAnnualOptions,
    progress: SolProgressFn,
    user: *mut c_void,
    cancel: *const u8,
    metrics: *mut SolAnnualMetrics,
    sensor_da: *mut f64,
    sensor_ase_hours: *mut u32,
    hourly: *mut *mut SolMatrix,
) -> SolStatus {
    const F: &str = "sol_annual_metrics";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let weather = unsafe { weather_arg(F, weather) }?;
        let sensors = unsafe { sensors_arg(F, rays, n_sensors) }?;
        let mut opts = unsafe { read_options(F, options) }?;
        if metrics.is_null() {
            return Err(FfiError::null(F, "metrics"));
        }
        // SAFETY: non-NULL; the caller set `size`.
        let size = unsafe { std::ptr::read_unaligned(metrics.cast::<u32>()) } as usize;
        if size < METRICS_V1_SIZE {
            return Err(FfiError::invalid(
                F,
                format!("metrics->size is {size} but SolAnnualMetrics is at least {METRICS_V1_SIZE} bytes"),
            ));
        }
        opts.hourly = !hourly.is_null();
        let host = HostProgress { callback: progress, user, cancel_byte: cancel, cancel: AtomicBool::new(false) };
        let prepared = scene.prepared();
        let r = annual(
            &prepared,
            &sensors,
            weather,
            &opts,
            &mut |stage, f| host.report(overall_fraction(stage, f)),
            &host.cancel,
        )
        .map_err(|e| FfiError::from_error(F, e))?;
        host.check_cancelled(F)?;
        let s = r.metrics.spatial(None).map_err(|e| FfiError::from_error(F, e))?;
        let v = SolAnnualMetrics {
            size: size.min(u32::MAX as usize) as u32,
            occupied_hours: r.metrics.occupied_hours,
            sda: s.sda,
            ase: s.ase.unwrap_or(0.0),
            da_mean: s.da_mean,
            cda_mean: s.cda_mean,
            udi_low: s.udi[0],
            udi_mid: s.udi[1],
            udi_up: s.udi[2],
        };
        for (i, m) in r.metrics.sensors.iter().enumerate() {
            if !sensor_da.is_null() {
                // SAFETY: `n_sensors` writable elements by contract.
                unsafe { sensor_da.add(i).write_unaligned(m.da) };
            }
            if !sensor_ase_hours.is_null() {
                // SAFETY: as above.
                unsafe { sensor_ase_hours.add(i).write_unaligned(m.ase_hours.unwrap_or(0)) };
            }
        }
        // SAFETY: at least the v1 size is writable.
        unsafe { std::ptr::write_unaligned(metrics, v) };
        if let Some(h) = r.hourly {
            unsafe { new_matrix(F, hourly, h) }?;
        }
        Ok(())
    })
}

/// Reads a RADIANCE matrix file (`#?RADIANCE` header with NROWS/NCOLS/NCOMP/FORMAT=ascii,
/// float or double) into `*out`.
///
/// # Safety
/// `path` NULL or NUL-terminated; `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_matrix_load(path: *const c_char, out: *mut *mut SolMatrix) -> SolStatus {
    const F: &str = "sol_matrix_load";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let path = unsafe { str_arg(F, "path", path) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let m = Matrix::read(path).map_err(|e| FfiError::from_error(F, e))?;
        unsafe { new_matrix(F, out, m) }
    })
}

/// Stores a matrix's rows, columns and components (1 or 3) in the out-parameters.
///
/// # Safety
/// `matrix` a matrix handle; the out-parameters NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_matrix_shape(
    matrix: *const SolMatrix,
    rows: *mut usize,
    cols: *mut usize,
    ncomp: *mut usize,
) -> SolStatus {
    const F: &str = "sol_matrix_shape";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let m = unsafe { handles::get(F, "matrix", Kind::Matrix, matrix) }?;
        for (p, name) in [(rows, "rows"), (cols, "cols"), (ncomp, "ncomp")] {
            if p.is_null() {
                return Err(FfiError::null(F, name));
            }
        }
        let (r, c, n) = m.matrix.shape();
        unsafe { write_out(F, "rows", rows, r) }?;
        unsafe { write_out(F, "cols", cols, c) }?;
        unsafe { write_out(F, "ncomp", ncomp, n) }
    })
}

/// Copies the values (row-major, components innermost: `(row·cols + col)·ncomp + comp`) into
/// `buf` of `len` floats (at least rows × cols × ncomp, else `SOL_STATUS_BUFFER_TOO_SMALL`).
///
/// # Safety
/// `matrix` a matrix handle; `buf` NULL or `len` writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_matrix_read(matrix: *const SolMatrix, buf: *mut f32, len: usize) -> SolStatus {
    const F: &str = "sol_matrix_read";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let m = unsafe { handles::get(F, "matrix", Kind::Matrix, matrix) }?;
        if buf.is_null() {
            return Err(FfiError::null(F, "buf"));
        }
        let data = m.matrix.data();
        if len < data.len() {
            return Err(FfiError::new(
                SOL_STATUS_BUFFER_TOO_SMALL,
                format!("{F}: argument 'buf' holds {len} floats, the matrix has {}", data.len()),
            ));
        }
        // SAFETY: `len` ≥ data.len() writable floats by contract.
        unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), buf, data.len()) };
        Ok(())
    })
}

/// Matrix file formats for `sol_matrix_save`.
pub const SOL_MATRIX_ASCII: u32 = 0;
pub const SOL_MATRIX_FLOAT: u32 = 1;
pub const SOL_MATRIX_DOUBLE: u32 = 2;

/// Writes a matrix as a RADIANCE matrix file (header + data) in `format` (`SOL_MATRIX_*`).
///
/// # Safety
/// `matrix` a matrix handle; `path` NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_matrix_save(matrix: *const SolMatrix, path: *const c_char, format: u32) -> SolStatus {
    const F: &str = "sol_matrix_save";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let m = unsafe { handles::get(F, "matrix", Kind::Matrix, matrix) }?;
        let path = unsafe { str_arg(F, "path", path) }?;
        let format = match format {
            SOL_MATRIX_ASCII => MatrixFormat::Ascii,
            SOL_MATRIX_FLOAT => MatrixFormat::Float,
            SOL_MATRIX_DOUBLE => MatrixFormat::Double,
            v => {
                return Err(FfiError::invalid(
                    F,
                    format!("argument 'format' is {v}: expected SOL_MATRIX_ASCII, _FLOAT or _DOUBLE (0 to 2)"),
                ));
            }
        };
        m.matrix.save(path, format).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Frees a matrix. NULL, or a handle already freed, is a no-op.
///
/// # Safety
/// `matrix` NULL or a matrix handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_matrix_free(matrix: *mut SolMatrix) {
    boundary("sol_matrix_free", (), || {
        if !matrix.is_null() && handles::unregister(Kind::Matrix, matrix as *const ()) {
            // SAFETY: registered, so live.
            drop(unsafe { Box::from_raw(matrix) });
        }
    })
}
