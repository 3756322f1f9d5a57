//! RADIANCE/DAYSIM `.wea` reader, as `epw2wea` writes and gendaymtx
//! (loadEPW.c) reads it:
//!
//! ```text
//! place Greensboro Piedmont Triad Int_USA
//! latitude 36.10
//! longitude 79.950000
//! time_zone 75
//! site_elevation 273.0
//! weather_data_file_units 1
//! 1 1 0.500 0 0
//! ```
//!
//! The six header lines come in this order (loadEPW requires it). **Signs:**
//! `longitude` is degrees **west** and `time_zone` is the standard meridian in
//! degrees **west** (75 = UTC−5); they are converted to this module's
//! east-positive degrees and hours east of GMT (−79.95, −5). Data lines are
//! `month day hour v1 v2`, optionally followed by aerosol optical depth and
//! sky-cover fraction (`epw2wea -a`). `hour` is decimal local standard time,
//! 0..=24, used as is as the record's [`HourRecord::standard_time`]; epw2wea
//! writes the middle of the EPW hour (12.5 for the hour ending at 13), so
//! [`HourRecord::hour_ending`] is `hour` rounded up (at least 1).
//!
//! `v1 v2` depend on `weather_data_file_units` ([`WeaUnits`]). Values of 9999
//! or more (999900 lux for illuminance), which epw2wea copies from EPW missing
//! codes, become `None`; negative values are errors.

use super::{HourRecord, Location, WeatherData, WeatherFormat, check_location, days_in_month, read_text};
use crate::error::{Error, Result};
use std::path::Path;

/// What a `.wea` file's two data columns hold (`weather_data_file_units`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeaUnits {
    /// 1: direct normal and diffuse horizontal irradiance, W/m².
    DirectNormalIrradiance,
    /// 2: direct horizontal and diffuse horizontal irradiance, W/m² (kept as
    /// global = direct + diffuse horizontal, and diffuse, as loadEPW does).
    DirectHorizontalIrradiance,
    /// 3: direct normal and diffuse horizontal illuminance, lux.
    DirectNormalIlluminance,
}

/// Read a `.wea` file; errors name `path:line`.
pub fn read_wea(path: impl AsRef<Path>) -> Result<WeatherData> {
    let path = path.as_ref();
    parse_wea(&read_text(path)?, &path.display().to_string())
}

/// Parse `.wea` text; `source` names it in messages.
pub fn parse_wea(text: &str, source: &str) -> Result<WeatherData> {
    let at = |line: usize| format!("{source}:{line}");
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));

    let mut header = |keyword: &str, what: &str| -> Result<String> {
        let Some((n, line)) = lines.next() else {
            return Err(Error::parse(format!(
                "truncated WEA file: the header ends before its '{keyword} {what}' line"
            )));
        };
        let line = if n == 1 { line.trim_start_matches('\u{feff}') } else { line };
        let mut words = line.trim().splitn(2, char::is_whitespace);
        match (words.next(), words.next()) {
            (Some(k), Some(v)) if k == keyword && !v.trim().is_empty() => Ok(v.trim().to_string()),
            _ => Err(Error::parse(format!("expected the WEA header line '{keyword} {what}'"))),
        }
    };
    let number = |s: &str, n: usize, keyword: &str| -> Result<f64> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::parse(format!("{keyword} '{s}' is not a number")).at(&at(n)))
    };
    let place = header("place", "<city>_<country>").map_err(|e| e.at(&at(1)))?;
    let latitude = header("latitude", "<degrees north>").map_err(|e| e.at(&at(2)))?;
    let longitude = header("longitude", "<degrees west>").map_err(|e| e.at(&at(3)))?;
    let meridian = header("time_zone", "<meridian, degrees west>").map_err(|e| e.at(&at(4)))?;
    let elevation = header("site_elevation", "<m>").map_err(|e| e.at(&at(5)))?;
    let units = header("weather_data_file_units", "1|2|3").map_err(|e| e.at(&at(6)))?;

    // loadEPW splits at the first '_'; the last keeps city names with '_' whole.
    let (name, country) = place.rsplit_once('_').unwrap_or((&place, ""));
    let location = Location {
        name: name.to_string(),
        country: country.to_string(),
        latitude: number(&latitude, 2, "latitude")?,
        longitude: -number(&longitude, 3, "longitude")?,
        time_zone: -number(&meridian, 4, "time_zone")? / 15.0,
        elevation: number(&elevation, 5, "site_elevation")?,
        ..Location::default()
    };
    check_location(&location).map_err(|m| {
        let (line, note) = match m.split(' ').next() {
            Some("latitude") => (2, ""),
            Some("longitude") => (3, " (WEA's west-positive value, negated)"),
            Some("time") => (4, " (WEA's meridian in degrees west, as -meridian/15)"),
            _ => (5, ""),
        };
        Error::parse(format!("{m}{note}")).at(&at(line))
    })?;
    let units = match units.as_str() {
        "1" => WeaUnits::DirectNormalIrradiance,
        "2" => WeaUnits::DirectHorizontalIrradiance,
        "3" => WeaUnits::DirectNormalIlluminance,
        _ => {
            return Err(Error::parse(format!("weather_data_file_units '{units}' is not 1, 2 or 3")).at(&at(6)));
        }
    };

    let mut records = Vec::with_capacity(8760);
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        records.push(parse_record(line, units).map_err(|e| e.at(&at(n)))?);
    }
    if records.is_empty() {
        return Err(Error::parse("truncated WEA file: no data lines after the header").at(&at(7)));
    }
    Ok(WeatherData { location, records, format: WeatherFormat::Wea(units) })
}

/// `month day hour v1 v2 [aerosol-optical-depth [sky-cover-fraction]]`.
fn parse_record(line: &str, units: WeaUnits) -> Result<HourRecord> {
    let f: Vec<&str> = line.split_whitespace().collect();
    if !(5..=7).contains(&f.len()) {
        return Err(Error::parse(format!(
            "expected 'month day hour value1 value2' (and optionally 2 more), got {} values",
            f.len()
        )));
    }
    const NAMES: [&str; 7] = ["month", "day", "hour", "value 1", "value 2", "aerosol optical depth", "sky cover"];
    let num = |i: usize| -> Result<f64> {
        f[i].parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::parse(format!("{} (column {}) '{}' is not a number", NAMES[i], i + 1, f[i])))
    };
    let whole = |i: usize, hi: u8| -> Result<u8> {
        let v: u8 = f[i]
            .parse()
            .map_err(|_| Error::parse(format!("{} (column {}) '{}' is not a whole number", NAMES[i], i + 1, f[i])))?;
        if !(1..=hi).contains(&v) {
            return Err(Error::parse(format!("{} (column {}) is {v}, outside 1..={hi}", NAMES[i], i + 1)));
        }
        Ok(v)
    };
    let month = whole(0, 12)?;
    let day = whole(1, days_in_month(month))?;
    let hour = num(2)?;
    if !(0.0..=24.0).contains(&hour) {
        return Err(Error::parse(format!("hour (column 3) is {hour}, outside 0..=24")));
    }
    let (missing, unit) = match units {
        WeaUnits::DirectNormalIlluminance => (999_900.0, "lux"),
        _ => (9999.0, "W/m²"),
    };
    let value = |i: usize| -> Result<Option<f64>> {
        let v = num(i)?;
        if v >= missing {
            Ok(None)
        } else if v < 0.0 {
            Err(Error::parse(format!(
                "{} (column {}) is {v} {unit}; it must be >= 0, or {missing} for missing",
                NAMES[i],
                i + 1
            )))
        } else {
            Ok(Some(v))
        }
    };
    let (v1, v2) = (value(3)?, value(4)?);

    let mut r = HourRecord::new(month, day, (hour.ceil() as u8).max(1));
    r.time = hour;
    match units {
        WeaUnits::DirectNormalIrradiance => (r.direct_normal, r.diffuse_horizontal) = (v1, v2),
        WeaUnits::DirectHorizontalIrradiance => {
            r.global_horizontal = v1.zip(v2).map(|(b, d)| b + d);
            r.diffuse_horizontal = v2;
        }
        WeaUnits::DirectNormalIlluminance => {
            (r.direct_normal_illuminance, r.diffuse_horizontal_illuminance) = (v1, v2);
        }
    }
    // epw2wea -a copies EPW's .999 AOD code and writes sky cover tenths / 10 (99 → 9.9).
    if f.len() > 5 {
        r.aerosol_optical_depth = Some(num(5)?).filter(|&v| v < 0.999);
    }
    if f.len() > 6 {
        r.total_sky_cover = Some(num(6)?).filter(|&v| v < 9.9).map(|v| v * 10.0);
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOSTON: &str = "place Boston_USA
latitude 42.36
longitude 71.06
time_zone 75
site_elevation 5.0
weather_data_file_units 1
6 21 12.5 850 120
6 21 23.5 0 0
";

    #[test]
    fn converts_west_positive_to_east_positive() {
        let w = parse_wea(BOSTON, "b.wea").unwrap();
        assert_eq!(w.location.name, "Boston");
        assert_eq!(w.location.country, "USA");
        assert_eq!(w.location.longitude, -71.06);
        assert_eq!(w.location.time_zone, -5.0);
        let site = w.location.radiance_site();
        assert!((site.longitude - 71.06f64.to_radians()).abs() < 1e-12);
        assert!((site.meridian - 75f64.to_radians()).abs() < 1e-12);
        let r = &w.records[0];
        assert_eq!((r.hour_ending, r.standard_time()), (13, 12.5));
        assert_eq!((r.direct_normal, r.diffuse_horizontal), (Some(850.0), Some(120.0)));
        assert_eq!(w.records[1].hour_ending, 24);
    }

    #[test]
    fn direct_horizontal_units() {
        let text = BOSTON.replace("units 1", "units 2");
        let r = &parse_wea(&text, "b.wea").unwrap().records[0];
        assert_eq!((r.global_horizontal, r.diffuse_horizontal, r.direct_normal), (Some(970.0), Some(120.0), None));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_wea(&BOSTON.replace("6 21 23.5", "13 21 23.5"), "b.wea").unwrap_err();
        assert!(e.message.starts_with("b.wea:8: month (column 1) is 13"), "{e}");
        let e = parse_wea(&BOSTON.replace("time_zone 75", "time_zone -225"), "b.wea").unwrap_err();
        assert!(e.message.starts_with("b.wea:4: time zone 15"), "{e}");
        let e = parse_wea(&BOSTON.replace("longitude 71.06\n", ""), "b.wea").unwrap_err();
        assert!(e.message.starts_with("b.wea:3: expected the WEA header line 'longitude"), "{e}");
    }
}
