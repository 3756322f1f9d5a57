//! Skies: `sol_sky_set` replaces a scene's sky by a CIE, Perez or uniform sky for a site, date and
//! time; `sol_sky_rad` writes that sky as RADIANCE text; `sol_weather_sky` takes one from a weather
//! file's hour.

use super::annual::{SolWeather, weather_arg};
use super::scene::{SolScene, scene_arg};
use super::status::SOL_STATUS_BUFFER_TOO_SMALL;
use super::status::{FfiError, SolStatus};
use super::{copy_message, guard};
use std::ffi::c_char;

/// CIE clear sky with sun (gensky `+s`).
pub const SOL_SKY_CIE_CLEAR_SUN: u32 = 0;
/// CIE clear sky without sun (gensky `-s`).
pub const SOL_SKY_CIE_CLEAR: u32 = 1;
/// CIE intermediate sky with sun (gensky `+i`).
pub const SOL_SKY_CIE_INTERMEDIATE_SUN: u32 = 2;
/// CIE intermediate sky without sun (gensky `-i`).
pub const SOL_SKY_CIE_INTERMEDIATE: u32 = 3;
/// CIE overcast sky (gensky `-c`).
pub const SOL_SKY_CIE_OVERCAST: u32 = 4;
/// Uniform sky of radiance `zenith_radiance` (gensky `-u -b`).
pub const SOL_SKY_UNIFORM: u32 = 5;
/// Perez all-weather sky from direct-normal and diffuse-horizontal irradiance (gendaylit `-W`).
pub const SOL_SKY_PEREZ: u32 = 6;

/// A sky. Initialise with `sol_sky_default`, then set fields. Grows by appending fields.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolSky {
    /// `sizeof(SolSky)` as the caller compiled it.
    pub size: u32,
    /// One of the `SOL_SKY_*` values.
    pub kind: u32,
    /// Site latitude, degrees north.
    pub latitude: f64,
    /// Site longitude, degrees **east** (Boston is −71.06; RADIANCE's `-o` is west-positive).
    pub longitude: f64,
    /// Time zone of the clock time, hours east of UTC (EST is −5).
    pub utc_offset_hours: f64,
    /// Month 1–12, day 1–31, local standard time in decimal hours (0–24).
    pub month: u32,
    pub day: u32,
    pub hour: f64,
    /// `SOL_SKY_PEREZ`: direct-normal and diffuse-horizontal irradiance, W/m² (≥ 0).
    /// CIE kinds: a diffuse-horizontal irradiance > 0 sets the sky's brightness (gensky `-B`);
    /// 0 keeps gensky's default.
    pub direct_normal_irradiance: f64,
    pub diffuse_horizontal_irradiance: f64,
    /// `SOL_SKY_UNIFORM`: sky radiance, W/sr/m² (> 0).
    pub zenith_radiance: f64,
    /// Ground reflectance 0–1 (gensky `-g`, default 0.2).
    pub ground_reflectance: f64,
}

const SKY_V1_SIZE: usize = 80;
const _: () = assert!(std::mem::size_of::<SolSky>() == SKY_V1_SIZE);

impl Default for SolSky {
    fn default() -> Self {
        SolSky {
            size: std::mem::size_of::<SolSky>() as u32,
            kind: SOL_SKY_CIE_CLEAR_SUN,
            latitude: 42.36,
            longitude: -71.06,
            utc_offset_hours: -5.0,
            month: 3,
            day: 21,
            hour: 12.0,
            direct_normal_irradiance: 0.0,
            diffuse_horizontal_irradiance: 0.0,
            zenith_radiance: 10.0,
            ground_reflectance: 0.2,
        }
    }
}

/// The glow sources that make gensky/gendaylit's sky function visible (as the RADIANCE manual's
/// standard sky file does).
const SKY_GLOWS: &str = "
skyfunc glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
skyfunc glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
";

impl SolSky {
    /// The gensky/gendaylit command for this sky (validated).
    pub(crate) fn command(&self, f: &str) -> Result<(&'static str, Vec<String>), FfiError> {
        if (self.size as usize) < SKY_V1_SIZE {
            return Err(FfiError::invalid(
                f,
                format!(
                    "sky->size is {} but SolSky is at least {SKY_V1_SIZE} bytes (initialise it with sol_sky_default)",
                    self.size
                ),
            ));
        }
        let bad = |field: &str, why: &str, v: &dyn std::fmt::Display| {
            FfiError::invalid(f, format!("sky->{field} is {v}: {why}"))
        };
        let finite_in = |field: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(v)
            } else {
                Err(bad(field, &format!("must be finite, {lo} to {hi}"), &v))
            }
        };
        finite_in("latitude", self.latitude, -90.0, 90.0)?;
        finite_in("longitude", self.longitude, -180.0, 180.0)?;
        finite_in("utc_offset_hours", self.utc_offset_hours, -14.0, 14.0)?;
        finite_in("hour", self.hour, 0.0, 24.0)?;
        finite_in("ground_reflectance", self.ground_reflectance, 0.0, 1.0)?;
        if !(1..=12).contains(&self.month) {
            return Err(bad("month", "must be 1 to 12", &self.month));
        }
        if !(1..=31).contains(&self.day) {
            return Err(bad("day", "must be 1 to 31", &self.day));
        }
        let mut args = vec![self.month.to_string(), self.day.to_string(), format!("{}", self.hour)];
        let site = [
            "-a".to_string(),
            format!("{}", self.latitude),
            "-o".to_string(),
            format!("{}", -self.longitude),
            "-m".to_string(),
            format!("{}", -15.0 * self.utc_offset_hours),
            "-g".to_string(),
            format!("{}", self.ground_reflectance),
        ];
        let program = match self.kind {
            SOL_SKY_PEREZ => {
                finite_in("direct_normal_irradiance", self.direct_normal_irradiance, 0.0, 1500.0)?;
                finite_in("diffuse_horizontal_irradiance", self.diffuse_horizontal_irradiance, 0.0, 1000.0)?;
                args.extend(site);
                args.extend([
                    "-W".to_string(),
                    format!("{}", self.direct_normal_irradiance),
                    format!("{}", self.diffuse_horizontal_irradiance),
                ]);
                "gendaylit"
            }
            SOL_SKY_UNIFORM => {
                if !(self.zenith_radiance.is_finite() && self.zenith_radiance > 0.0) {
                    return Err(bad("zenith_radiance", "must be finite and > 0", &self.zenith_radiance));
                }
                args.push("-u".into());
                args.extend(site);
                args.extend(["-b".to_string(), format!("{}", self.zenith_radiance)]);
                "gensky"
            }
            k @ SOL_SKY_CIE_CLEAR_SUN..=SOL_SKY_CIE_OVERCAST => {
                args.push(["+s", "-s", "+i", "-i", "-c"][k as usize].into());
                args.extend(site);
                let dh = finite_in("diffuse_horizontal_irradiance", self.diffuse_horizontal_irradiance, 0.0, 1000.0)?;
                if dh > 0.0 {
                    args.extend(["-B".to_string(), format!("{dh}")]);
                }
                "gensky"
            }
            k => return Err(bad("kind", "unknown sky kind (expected a SOL_SKY_* value, 0 to 6)", &k)),
        };
        Ok((program, args))
    }
}

/// Fills `*out` with the defaults (`size` set; a CIE clear sky with sun in Boston, March 21,
/// noon EST). NULL is ignored.
///
/// # Safety
/// `out` must be NULL or point to a writable `SolSky`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sky_default(out: *mut SolSky) {
    super::boundary("sol_sky_default", (), || {
        if !out.is_null() {
            // SAFETY: non-NULL and writable by contract.
            unsafe { out.write(SolSky::default()) };
        }
    })
}

/// Replaces every distant source of the scene (sun, sky and ground glows from files or earlier
/// calls) by the sky `sky` describes, computed as RADIANCE's gensky or gendaylit would, with the
/// usual sky and ground glows. Returns `SOL_STATUS_INVALID_ARGUMENT` naming the bad field
/// (unknown kind, wrong `size`, out-of-range values).
///
/// # Safety
/// `scene` a scene handle; `sky` NULL or a `SolSky` of at least `sky->size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sky_set(scene: *mut SolScene, sky: *const SolSky) -> SolStatus {
    const F: &str = "sol_sky_set";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        // SAFETY: forwarded from the caller's contract.
        let text = sky_rad_text(F, unsafe { read_sky(F, sky) }?)?;
        scene.live.edit(|s| s.set_sky_text(&text)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Reads a caller's `SolSky`, checking its `size` first so that an older, shorter struct is
/// never over-read.
///
/// # Safety
/// `sky` NULL or a `SolSky` of at least `sky->size` bytes.
unsafe fn read_sky(f: &str, sky: *const SolSky) -> Result<SolSky, FfiError> {
    if sky.is_null() {
        return Err(FfiError::null(f, "sky"));
    }
    // SAFETY: non-NULL; every version starts with `size`.
    let size = unsafe { std::ptr::read_unaligned(sky.cast::<u32>()) } as usize;
    if size < SKY_V1_SIZE {
        return Err(FfiError::invalid(
            f,
            format!(
                "sky->size is {size} but SolSky is at least {SKY_V1_SIZE} bytes (initialise it with sol_sky_default)"
            ),
        ));
    }
    // SAFETY: at least the v1 size is readable.
    Ok(unsafe { std::ptr::read_unaligned(sky) })
}

/// The RADIANCE text `sol_sky_set` loads for `sky`: a comment with the generator's command line,
/// its evaluated output and the sky and ground glows.
fn sky_rad_text(f: &str, sky: SolSky) -> Result<String, FfiError> {
    let (program, args) = sky.command(f)?;
    let out =
        crate::sky::run_sky_command(program, &args).map_err(|e| FfiError::invalid(f, format!("{program}: {e}")))?;
    Ok(out.to_rad() + SKY_GLOWS)
}

/// Writes the sky `sky` describes as RADIANCE text into `buf` (NUL-terminated): exactly what
/// `sol_sky_set` loads for it (gensky's or gendaylit's output as this library evaluates it, with
/// the sky and ground glows), so that an exported scene file gives the same sky in Solstice and
/// in RADIANCE. `*needed` receives the text's length in bytes plus 1 for the NUL, also when the
/// buffer is too small: call with `buf` NULL and `len` 0 to query it, which returns
/// `SOL_STATUS_BUFFER_TOO_SMALL`. Bad fields give `SOL_STATUS_INVALID_ARGUMENT` as in
/// `sol_sky_set`.
///
/// # Safety
/// `sky` NULL or a `SolSky` of at least `sky->size` bytes; `buf` NULL or `len` writable bytes;
/// `needed` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_sky_rad(
    sky: *const SolSky,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> SolStatus {
    const F: &str = "sol_sky_rad";
    guard(F, || {
        if needed.is_null() {
            return Err(FfiError::null(F, "needed"));
        }
        // SAFETY: forwarded from the caller's contract.
        let text = sky_rad_text(F, unsafe { read_sky(F, sky) }?)?;
        // SAFETY: checked non-NULL, writable by contract.
        unsafe { needed.write(text.len() + 1) };
        if buf.is_null() || len < text.len() + 1 {
            return Err(FfiError::new(
                SOL_STATUS_BUFFER_TOO_SMALL,
                format!("{F}: the sky text needs {} bytes but the buffer holds {len}", text.len() + 1),
            ));
        }
        // SAFETY: `buf` holds `len` >= text + NUL bytes by contract.
        unsafe { copy_message(&text, buf, len) };
        Ok(())
    })
}

/// Fills `*out` with the Perez sky (`SOL_SKY_PEREZ`) of hour `hour` (1 to the file's number of
/// records, 8760 for a typical year) of a weather file: the file's site and time zone, the
/// record's month and day, the middle of the hour the irradiances were summed over (hour ending
/// − 0.5, as gendaymtx evaluates it) and its direct-normal and diffuse-horizontal irradiance;
/// ground reflectance 0.2. Pass it to `sol_sky_set` or `sol_sky_rad`. An hour out of range or
/// missing an irradiance gives `SOL_STATUS_INVALID_ARGUMENT` naming the hour.
///
/// # Safety
/// `weather` a handle from `sol_weather_load`; `out` NULL or a writable `SolSky`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_weather_sky(weather: *const SolWeather, hour: u32, out: *mut SolSky) -> SolStatus {
    const F: &str = "sol_weather_sky";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let w = unsafe { weather_arg(F, weather) }?;
        if out.is_null() {
            return Err(FfiError::null(F, "out"));
        }
        let n = w.records.len();
        if hour == 0 || hour as usize > n {
            return Err(FfiError::invalid(F, format!("hour {hour} is out of range (the file has hours 1 to {n})")));
        }
        let r = &w.records[hour as usize - 1];
        let when = format!("hour {hour} ({:02}-{:02} hour ending {})", r.month, r.day, r.hour_ending);
        let need = |v: Option<f64>, what: &str| {
            v.ok_or_else(|| FfiError::invalid(F, format!("{when} has no {what} (missing in the file)")))
        };
        let sky = SolSky {
            kind: SOL_SKY_PEREZ,
            latitude: w.location.latitude,
            longitude: w.location.longitude,
            utc_offset_hours: w.location.time_zone,
            month: r.month.into(),
            day: r.day.into(),
            hour: r.standard_time(),
            direct_normal_irradiance: need(r.direct_normal, "direct normal irradiance")?,
            diffuse_horizontal_irradiance: need(r.diffuse_horizontal, "diffuse horizontal irradiance")?,
            ..SolSky::default()
        };
        // Validate now, so that a file's odd value is reported here, naming the hour.
        sky.command(F).map_err(|e| FfiError::new(e.status, format!("{} ({when})", e.message)))?;
        // SAFETY: checked non-NULL, writable by contract.
        unsafe { out.write(sky) };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::{SOL_OK, sol_last_error};

    fn last_error() -> String {
        let mut buf = vec![0 as c_char; 512];
        unsafe { sol_last_error(buf.as_mut_ptr(), buf.len()) };
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    }

    #[test]
    fn sky_text_is_queried_then_written_whole() {
        let sky = SolSky {
            kind: SOL_SKY_PEREZ,
            direct_normal_irradiance: 500.0,
            diffuse_horizontal_irradiance: 100.0,
            ..SolSky::default()
        };
        let mut needed = 0usize;
        assert_eq!(unsafe { sol_sky_rad(&sky, std::ptr::null_mut(), 0, &mut needed) }, SOL_STATUS_BUFFER_TOO_SMALL);
        assert!(last_error().contains("needs"), "{}", last_error());
        let mut short = vec![0 as c_char; needed - 1];
        assert_eq!(
            unsafe { sol_sky_rad(&sky, short.as_mut_ptr(), short.len(), &mut needed) },
            SOL_STATUS_BUFFER_TOO_SMALL
        );
        let mut buf = vec![0 as c_char; needed];
        assert_eq!(unsafe { sol_sky_rad(&sky, buf.as_mut_ptr(), buf.len(), &mut needed) }, SOL_OK);
        let text = unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string();
        assert_eq!(text.len() + 1, needed);
        assert!(text.starts_with("# gendaylit 3 21 12 -a 42.36 -o 71.06 -m 75 -g 0.2 -W 500 100"), "{text}");
        assert!(text.contains("source sun") && text.ends_with(SKY_GLOWS));
        let bad = SolSky { latitude: 91.0, ..sky };
        assert_eq!(
            unsafe { sol_sky_rad(&bad, buf.as_mut_ptr(), buf.len(), &mut needed) },
            crate::ffi::SOL_STATUS_INVALID_ARGUMENT
        );
        assert!(last_error().contains("sky->latitude is 91"), "{}", last_error());
    }
}
