//! `sol_sky_set`: replace a scene's sky by a CIE, Perez or uniform sky for a site, date and time.

use super::guard;
use super::scene::{SolScene, scene_arg};
use super::status::{FfiError, SolStatus};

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
                format!("sky->size is {} but SolSky is at least {SKY_V1_SIZE} bytes (initialise it with sol_sky_default)", self.size),
            ));
        }
        let bad = |field: &str, why: &str, v: &dyn std::fmt::Display| FfiError::invalid(f, format!("sky->{field} is {v}: {why}"));
        let finite_in = |field: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi { Ok(v) } else { Err(bad(field, &format!("must be finite, {lo} to {hi}"), &v)) }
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
        if sky.is_null() {
            return Err(FfiError::null(F, "sky"));
        }
        // Read `size` first: a caller's older, shorter struct must not be over-read.
        // SAFETY: non-NULL; every version starts with `size`.
        let size = unsafe { std::ptr::read_unaligned(sky.cast::<u32>()) } as usize;
        if size < SKY_V1_SIZE {
            return Err(FfiError::invalid(F, format!("sky->size is {size} but SolSky is at least {SKY_V1_SIZE} bytes (initialise it with sol_sky_default)")));
        }
        // SAFETY: at least the v1 size is readable.
        let sky = unsafe { std::ptr::read_unaligned(sky) };
        let (program, args) = sky.command(F)?;
        let out = crate::sky::run_sky_command(program, &args).map_err(|e| FfiError::invalid(F, format!("{program}: {e}")))?;
        let text = out.to_rad() + SKY_GLOWS;
        scene.live.edit(|s| s.set_sky_text(&text)).map_err(|e| FfiError::from_error(F, e))
    })
}
