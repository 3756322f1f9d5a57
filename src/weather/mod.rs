//! Weather input for annual daylight: hourly records from EnergyPlus `.epw`
//! and RADIANCE/DAYSIM `.wea` files, in one in-memory form, plus the NREL
//! solar position algorithm.
//!
//! * [`epw`]: the EPW reader (EnergyPlus "Auxiliary Programs", weather format).
//! * [`wea`]: the `.wea` reader (as `epw2wea` writes and `gendaymtx` reads).
//! * [`spa`]: NREL SPA (Reda & Andreas), for accurate sun positions.
//!
//! # Conventions (both readers convert to these)
//!
//! * Latitude in degrees **north**; longitude in degrees **east** of Greenwich;
//!   time zone in hours **east** of GMT (standard time, never daylight saving).
//!   This is EPW's convention (Boston: −71.06°, −5 h). `.wea` files and
//!   RADIANCE's tools use the opposite signs and a meridian in degrees
//!   (Boston: `longitude 71.06`, `time_zone 75`); [`wea`] converts on reading,
//!   and [`Location::radiance_site`] converts back for [`crate::sky::solar`].
//! * Irradiance in W/m² (EPW's Wh/m² summed over an hour is the hour's mean
//!   W/m²), illuminance in lux, luminance in cd/m².
//! * A missing value (EPW's 9999, 999999, … codes; an empty EPW field) is
//!   `None`, never a number.
//! * Each record covers the hour *ending* at [`HourRecord::hour_ending`]
//!   (1..=24, local standard time). [`HourRecord::standard_time`] is the
//!   decimal hour at which `gendaymtx` places the sun for that record: the
//!   middle of the hour (`hour_ending − 0.5`) for EPW input, and the file's own
//!   hour column (which `epw2wea` writes as that same mid-hour) for `.wea`.

pub mod epw;
pub mod spa;
pub mod wea;

pub use epw::{parse_epw, read_epw};
pub use spa::{DEFAULT_DELTA_T, Observer, SunPosition, julian_day, sun_position};
pub use wea::{WeaUnits, parse_wea, read_wea};

use crate::error::{Error, Result};
use crate::sky::solar::{self, Site};
use std::path::Path;

/// Where the weather was recorded, in this module's east-positive convention.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Location {
    /// City or station name (EPW field "city"; the part of a `.wea` `place`
    /// before its last `_`).
    pub name: String,
    /// State or province (EPW only; empty for `.wea`).
    pub state: String,
    /// Country (EPW field; the part of a `.wea` `place` after its last `_`).
    pub country: String,
    /// Data source, e.g. "TMY3" (EPW only).
    pub source: String,
    /// WMO station number as written (EPW only; it may hold letters).
    pub wmo: String,
    /// Degrees north, −90..=90.
    pub latitude: f64,
    /// Degrees **east** of Greenwich, −180..=180.
    pub longitude: f64,
    /// Standard time zone in hours **east** of GMT, −14..=14 (−5 for US Eastern).
    pub time_zone: f64,
    /// Metres above sea level.
    pub elevation: f64,
}

impl Location {
    /// The site in RADIANCE's convention (radians; longitude and standard
    /// meridian positive **west**), exactly as gendaymtx derives it.
    pub fn radiance_site(&self) -> Site {
        Site {
            latitude: self.latitude.to_radians(),
            longitude: (-self.longitude).to_radians(),
            meridian: (-15.0 * self.time_zone).to_radians(),
        }
    }

    /// An SPA observer at this site with SPA's default atmosphere and ΔT.
    pub fn observer(&self) -> Observer {
        Observer::new(self.latitude, self.longitude, self.elevation)
    }
}

/// One hour of weather. Optional quantities are `None` where the file says
/// "missing" (or, for `.wea`, where the format has no such column).
#[derive(Clone, Debug, PartialEq)]
pub struct HourRecord {
    /// Calendar year as written (EPW; typical-year files mix years). `None` for `.wea`.
    pub year: Option<i32>,
    /// 1..=12.
    pub month: u8,
    /// 1..=31 (Feb 29 allowed whatever the year).
    pub day: u8,
    /// The record covers the hour ending at this local standard time, 1..=24.
    pub hour_ending: u8,
    /// EPW minute field as written (0 or 60 in hourly files); 0 for `.wea`.
    pub minute: u8,
    /// Decimal local standard hour that gendaymtx uses; see [`Self::standard_time`].
    time: f64,
    /// Dry-bulb temperature, °C.
    pub dry_bulb: Option<f64>,
    /// Dew-point temperature, °C (gendaymtx uses it for precipitable water).
    pub dew_point: Option<f64>,
    /// Relative humidity, %.
    pub relative_humidity: Option<f64>,
    /// Station pressure, Pa.
    pub pressure: Option<f64>,
    /// Global horizontal irradiance, W/m² (EPW field 14).
    pub global_horizontal: Option<f64>,
    /// Direct normal irradiance, W/m² (EPW field 15).
    pub direct_normal: Option<f64>,
    /// Diffuse horizontal irradiance, W/m² (EPW field 16).
    pub diffuse_horizontal: Option<f64>,
    /// Global horizontal illuminance, lux (EPW field 17).
    pub global_horizontal_illuminance: Option<f64>,
    /// Direct normal illuminance, lux (EPW field 18).
    pub direct_normal_illuminance: Option<f64>,
    /// Diffuse horizontal illuminance, lux (EPW field 19).
    pub diffuse_horizontal_illuminance: Option<f64>,
    /// Zenith luminance, cd/m² (EPW field 20).
    pub zenith_luminance: Option<f64>,
    /// Total sky cover, tenths (0..=10).
    pub total_sky_cover: Option<f64>,
    /// Opaque sky cover, tenths (0..=10).
    pub opaque_sky_cover: Option<f64>,
    /// Precipitable water, mm.
    pub precipitable_water: Option<f64>,
    /// Aerosol optical depth as written (EPW calls the unit "thousandths",
    /// but files hold broadband values such as 0.12).
    pub aerosol_optical_depth: Option<f64>,
    /// Ground albedo, fraction.
    pub albedo: Option<f64>,
}

impl HourRecord {
    /// An hourly record with every quantity missing; its time stamp is the
    /// middle of the hour, as for EPW input.
    pub fn new(month: u8, day: u8, hour_ending: u8) -> Self {
        HourRecord {
            year: None,
            month,
            day,
            hour_ending,
            minute: 0,
            time: f64::from(hour_ending) - 0.5,
            dry_bulb: None,
            dew_point: None,
            relative_humidity: None,
            pressure: None,
            global_horizontal: None,
            direct_normal: None,
            diffuse_horizontal: None,
            global_horizontal_illuminance: None,
            direct_normal_illuminance: None,
            diffuse_horizontal_illuminance: None,
            zenith_luminance: None,
            total_sky_cover: None,
            opaque_sky_cover: None,
            precipitable_water: None,
            aerosol_optical_depth: None,
            albedo: None,
        }
    }

    /// The decimal hour of the day (local standard time, 0..=24) at which
    /// gendaymtx evaluates the sun for this record: `hour_ending − 0.5`, the
    /// middle of the hour the irradiances were summed over, for EPW input
    /// (loadEPW.c with one record per hour); the file's hour column for
    /// `.wea` input, which epw2wea writes as that same mid-hour (12.5 for the
    /// EPW record of hour 13). Add [`solar::stadj`] for RADIANCE's solar time.
    pub fn standard_time(&self) -> f64 {
        self.time
    }

    /// [`Self::standard_time`] in hours of UTC on the same calendar day (may
    /// be negative or exceed 24).
    pub fn utc_hour(&self, location: &Location) -> f64 {
        self.time - location.time_zone
    }

    /// Julian day (UT) of [`Self::standard_time`] in `year`, for
    /// [`sun_position`]. The year is a parameter because typical-year files
    /// mix years (or, for `.wea`, have none); pass [`Self::year`] for real
    /// (AMY) data.
    pub fn julian_day_utc(&self, location: &Location, year: i32) -> f64 {
        julian_day(year, u32::from(self.month), u32::from(self.day), self.utc_hour(location))
    }
}

/// Which file a [`WeatherData`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeatherFormat {
    Epw,
    Wea(WeaUnits),
}

/// A weather file read into memory: the site and its hourly records, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct WeatherData {
    pub location: Location,
    pub records: Vec<HourRecord>,
    pub format: WeatherFormat,
}

impl WeatherData {
    /// Read an EPW or `.wea` file, told apart as loadEPW does: by a first line
    /// starting `LOCATION,` (EPW) or `place ` (WEA).
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        Self::parse(&read_text(path)?, &path.display().to_string())
    }

    /// [`Self::read`] on text already in memory; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let first = text.lines().next().unwrap_or("").trim_start_matches('\u{feff}');
        let starts = |p: &str| first.get(..p.len()).is_some_and(|s| s.eq_ignore_ascii_case(p));
        if starts("LOCATION,") {
            parse_epw(text, source)
        } else if starts("place ") {
            parse_wea(text, source)
        } else {
            Err(Error::parse("not an EPW file (no 'LOCATION,' line) or a WEA file (no 'place' line)")
                .at(&format!("{source}:1")))
        }
    }

    /// The day numbers gendaymtx feeds its solar formulas, one per record:
    /// RADIANCE's [`solar::jdate`] (leap years ignored), except that Feb 29
    /// is day 60 and every record after the first Feb 29 in the file is one
    /// day later (gendaymtx's sticky `leap_day`).
    pub fn gendaymtx_day_numbers(&self) -> Vec<i32> {
        let mut leap = 0;
        self.records
            .iter()
            .map(|r| {
                if r.month == 2 && r.day == 29 {
                    leap = 1;
                    60
                } else {
                    solar::jdate(i32::from(r.month), i32::from(r.day)) + leap
                }
            })
            .collect()
    }
}

/// Read a file as text; bytes that are not UTF-8 (Latin-1 city names are
/// common in EPW files) become U+FFFD rather than an error.
fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Days in `month` (1..=12), allowing Feb 29 whatever the year: typical-year
/// files mix years, and gendaymtx accepts Feb 29 the same way.
fn days_in_month(month: u8) -> u8 {
    const DAYS: [u8; 12] = [31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    DAYS[usize::from(month.clamp(1, 12) - 1)]
}

/// Shared range checks for a site, with the ranges named in the message.
fn check_location(loc: &Location) -> std::result::Result<(), String> {
    let checks = [
        ("latitude", loc.latitude, -90.0, 90.0, "degrees"),
        ("longitude", loc.longitude, -180.0, 180.0, "degrees"),
        ("time zone", loc.time_zone, -14.0, 14.0, "hours"),
        ("elevation", loc.elevation, -1000.0, 9999.9, "m"),
    ];
    for (name, v, lo, hi, unit) in checks {
        if !(lo..=hi).contains(&v) {
            return Err(format!("{name} {v} is outside {lo}..={hi} {unit}"));
        }
    }
    Ok(())
}
