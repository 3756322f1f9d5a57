//! EnergyPlus weather (EPW) reader, after the "Auxiliary Programs" EPW
//! definition: eight header lines (LOCATION … DATA PERIODS), then one
//! comma-separated record per hour.
//!
//! Checked: the header keywords, LOCATION ranges (latitude ±90°, longitude
//! ±180°, time zone ±14 h, elevation −1000..9999.9 m), one data period of one
//! record per hour, each record's field count (35, or 32–34 when the trailing
//! albedo / liquid-precipitation fields are left off, as loadEPW allows), date
//! and time ranges, numbers in the fields kept, non-negative radiometric and
//! photometric values, and that records follow hour by hour from the data
//! period's first day to hour 24 of its last (so a truncated file is an
//! error). Any whole number of hours is accepted, so leap years (8784 records)
//! and files that skip Feb 29 both read. Temperatures, humidity and pressure
//! are only checked to be numbers: EnergyPlus itself only warns about them.
//!
//! Missing values become `None`: an empty field, or the definition's codes —
//! 99.9 for temperatures, 999 humidity, 999999 pressure, 9999 irradiance,
//! ≥ 999900 illuminance, ≥ 9999 zenith luminance, 99 sky cover, 999
//! precipitable water and albedo, .999 aerosol optical depth.

use super::{HourRecord, Location, WeatherData, WeatherFormat, check_location, days_in_month, read_text};
use crate::error::{Error, ErrorKind, Result};
use std::path::Path;

/// Header line keywords, in the order the definition requires.
const HEADER: [&str; 8] = [
    "LOCATION",
    "DESIGN CONDITIONS",
    "TYPICAL/EXTREME PERIODS",
    "GROUND TEMPERATURES",
    "HOLIDAYS/DAYLIGHT SAVINGS",
    "COMMENTS 1",
    "COMMENTS 2",
    "DATA PERIODS",
];

/// Fields in a full record, and the fewest loadEPW accepts (through "days since last snowfall").
const FIELDS: usize = 35;
const MIN_FIELDS: usize = 32;

/// Read an EPW file; errors name `path:line` and the field.
pub fn read_epw(path: impl AsRef<Path>) -> Result<WeatherData> {
    let path = path.as_ref();
    parse_epw(&read_text(path)?, &path.display().to_string())
}

/// Parse EPW text; `source` names it in messages (a path, or "standard input").
pub fn parse_epw(text: &str, source: &str) -> Result<WeatherData> {
    let at = |line: usize| format!("{source}:{line}");
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));

    let mut header = Vec::with_capacity(HEADER.len());
    for keyword in HEADER {
        let Some((n, line)) = lines.next() else {
            return Err(Error::parse(format!(
                "truncated EPW file: the header ends before its '{keyword}' line (8 header lines expected)"
            ))
            .at(&at(header.len() + 1)));
        };
        let line = if n == 1 { line.trim_start_matches('\u{feff}') } else { line };
        let starts = line.get(..keyword.len()).is_some_and(|s| s.eq_ignore_ascii_case(keyword))
            && line.as_bytes().get(keyword.len()) == Some(&b',');
        if !starts {
            return Err(Error::parse(format!("expected the EPW header line '{keyword},…'")).at(&at(n)));
        }
        header.push(line);
    }
    let location = parse_location(header[0]).map_err(|e| e.at(&at(1)))?;
    let period = parse_data_period(header[7]).map_err(|e| e.at(&at(8)))?;

    let mut records: Vec<HourRecord> = Vec::with_capacity(8784);
    let mut last_line = 8;
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let record = parse_record(line).map_err(|e| e.at(&at(n)))?;
        match records.last() {
            None if (record.month, record.day, record.hour_ending) != (period.start.0, period.start.1, 1) => {
                return Err(Error::parse(format!(
                    "the first record is {}/{} hour {}, but DATA PERIODS starts on {}/{} (hour 1)",
                    record.month, record.day, record.hour_ending, period.start.0, period.start.1
                ))
                .at(&at(n)));
            }
            Some(prev) if !follows(prev, &record) => {
                return Err(Error::parse(format!(
                    "record for {}/{} hour {} does not follow {}/{} hour {}: hours are missing or out of order",
                    record.month, record.day, record.hour_ending, prev.month, prev.day, prev.hour_ending
                ))
                .at(&at(n)));
            }
            _ => {}
        }
        records.push(record);
        last_line = n;
    }
    let Some(last) = records.last() else {
        return Err(Error::parse("truncated EPW file: no data records after the header").at(&at(9)));
    };
    if (last.month, last.day, last.hour_ending) != (period.end.0, period.end.1, 24) {
        return Err(Error::parse(format!(
            "truncated EPW file: the data end at {}/{} hour {}, but DATA PERIODS ends on {}/{} (hour 24)",
            last.month, last.day, last.hour_ending, period.end.0, period.end.1
        ))
        .at(&at(last_line)));
    }
    Ok(WeatherData { location, records, format: WeatherFormat::Epw })
}

/// `LOCATION,city,state,country,source,WMO,latitude,longitude,time zone,elevation`.
fn parse_location(line: &str) -> Result<Location> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    if f.len() != 10 {
        return Err(Error::parse(format!(
            "LOCATION has {} fields, expected 10 (LOCATION, city, state, country, source, WMO, latitude, longitude, time zone, elevation)",
            f.len()
        )));
    }
    let number = |i: usize, name: &str| {
        f[i].parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::parse(format!("LOCATION {name} (field {}) '{}' is not a number", i + 1, f[i])))
    };
    let loc = Location {
        name: f[1].to_string(),
        state: f[2].to_string(),
        country: f[3].to_string(),
        source: f[4].to_string(),
        wmo: f[5].to_string(),
        latitude: number(6, "latitude")?,
        longitude: number(7, "longitude")?,
        time_zone: number(8, "time zone")?,
        elevation: number(9, "elevation")?,
    };
    check_location(&loc).map_err(|m| Error::parse(format!("LOCATION {m}")))?;
    Ok(loc)
}

/// The first (only supported) data period: start and end as (month, day).
struct DataPeriod {
    start: (u8, u8),
    end: (u8, u8),
}

/// `DATA PERIODS,count,records per hour,name,start weekday,start date,end date`.
fn parse_data_period(line: &str) -> Result<DataPeriod> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    if f.len() < 7 {
        return Err(Error::parse(format!(
            "DATA PERIODS has {} fields, expected 7 (DATA PERIODS, count, records per hour, name, start day of week, start date, end date)",
            f.len()
        )));
    }
    let count: u32 = f[1]
        .parse()
        .map_err(|_| Error::parse(format!("DATA PERIODS count (field 2) '{}' is not a whole number", f[1])))?;
    let per_hour: u32 = f[2].parse().map_err(|_| {
        Error::parse(format!("DATA PERIODS records per hour (field 3) '{}' is not a whole number", f[2]))
    })?;
    if count != 1 {
        return Err(Error::new(
            ErrorKind::Unsupported,
            format!("DATA PERIODS count (field 2) is {count}; only one data period is supported"),
        ));
    }
    if per_hour != 1 {
        return Err(Error::new(
            ErrorKind::Unsupported,
            format!("DATA PERIODS records per hour (field 3) is {per_hour}; only hourly data are supported"),
        ));
    }
    let start = parse_period_date(f[5])
        .ok_or_else(|| Error::parse(format!("DATA PERIODS start date (field 6) '{}' is not month/day", f[5])))?;
    let end = parse_period_date(f[6])
        .ok_or_else(|| Error::parse(format!("DATA PERIODS end date (field 7) '{}' is not month/day", f[6])))?;
    Ok(DataPeriod { start, end })
}

/// `m/d`, `m/d/yyyy` (spaces allowed, e.g. ` 1/ 1`) or a day of the year.
fn parse_period_date(s: &str) -> Option<(u8, u8)> {
    let parts: Vec<&str> = s.split('/').map(str::trim).collect();
    let (month, day) = match parts.as_slice() {
        [doy] => {
            let mut doy: u16 = doy.parse().ok()?;
            let mut month = 1u8;
            // Day-of-year dates count a 365-day year, as loadEPW does.
            while month <= 12 {
                let len = if month == 2 { 28 } else { u16::from(days_in_month(month)) };
                if doy <= len {
                    break;
                }
                doy -= len;
                month += 1;
            }
            (month, u8::try_from(doy).ok()?)
        }
        [m, d] | [m, d, _] => (m.parse().ok()?, d.parse().ok()?),
        _ => return None,
    };
    ((1..=12).contains(&month) && (1..=days_in_month(month)).contains(&day)).then_some((month, day))
}

/// Whether `next` is the hour after `prev`; Feb 28 may be followed by Feb 29 or Mar 1.
fn follows(prev: &HourRecord, next: &HourRecord) -> bool {
    if prev.hour_ending < 24 {
        return (next.month, next.day, next.hour_ending) == (prev.month, prev.day, prev.hour_ending + 1);
    }
    if next.hour_ending != 1 {
        return false;
    }
    let next_month = prev.month % 12 + 1;
    match (prev.month, prev.day) {
        (2, 28) => (next.month, next.day) == (2, 29) || (next.month, next.day) == (3, 1),
        (m, d) if d >= days_in_month(m) => (next.month, next.day) == (next_month, 1),
        (m, d) => (next.month, next.day) == (m, d + 1),
    }
}

/// How a kept data field is read: its 1-based EPW field number, name, unit,
/// the value at or above which it is "missing", and its legal range.
struct Field {
    number: usize,
    name: &'static str,
    unit: &'static str,
    missing: f64,
    range: (f64, f64),
}

const fn field(number: usize, name: &'static str, unit: &'static str, missing: f64, range: (f64, f64)) -> Field {
    Field { number, name, unit, missing, range }
}

/// Legal ranges: any number (EnergyPlus only warns), non-negative, 0..=10 tenths.
const ANY: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);
const NON_NEG: (f64, f64) = (0.0, f64::INFINITY);
const TENTHS: (f64, f64) = (0.0, 10.0);

/// The kept fields, one line each (kept unwrapped so the table reads as one).
#[rustfmt::skip]
mod spec {
    use super::{field, Field, ANY, NON_NEG, TENTHS};
    pub(super) const DRY_BULB: Field = field(7, "dry-bulb temperature", "°C", 99.9, ANY);
    pub(super) const DEW_POINT: Field = field(8, "dew-point temperature", "°C", 99.9, ANY);
    pub(super) const HUMIDITY: Field = field(9, "relative humidity", "%", 999.0, ANY);
    pub(super) const PRESSURE: Field = field(10, "station pressure", "Pa", 999_999.0, ANY);
    pub(super) const GLO_IRR: Field = field(14, "global horizontal irradiance", "Wh/m²", 9999.0, NON_NEG);
    pub(super) const DIR_IRR: Field = field(15, "direct normal irradiance", "Wh/m²", 9999.0, NON_NEG);
    pub(super) const DIF_IRR: Field = field(16, "diffuse horizontal irradiance", "Wh/m²", 9999.0, NON_NEG);
    pub(super) const GLO_ILL: Field = field(17, "global horizontal illuminance", "lux", 999_900.0, NON_NEG);
    pub(super) const DIR_ILL: Field = field(18, "direct normal illuminance", "lux", 999_900.0, NON_NEG);
    pub(super) const DIF_ILL: Field = field(19, "diffuse horizontal illuminance", "lux", 999_900.0, NON_NEG);
    pub(super) const ZENITH_LUM: Field = field(20, "zenith luminance", "cd/m²", 9999.0, NON_NEG);
    pub(super) const TOTAL_COVER: Field = field(23, "total sky cover", "tenths", 99.0, TENTHS);
    pub(super) const OPAQUE_COVER: Field = field(24, "opaque sky cover", "tenths", 99.0, TENTHS);
    pub(super) const PRECIP_WATER: Field = field(29, "precipitable water", "mm", 999.0, ANY);
    pub(super) const AOD: Field = field(30, "aerosol optical depth", "", 0.999, ANY);
    pub(super) const ALBEDO: Field = field(33, "albedo", "", 999.0, ANY);
}
use spec::*;

/// One hourly record line.
fn parse_record(line: &str) -> Result<HourRecord> {
    let f: Vec<&str> = line.split(',').collect();
    if !(MIN_FIELDS..=FIELDS).contains(&f.len()) {
        return Err(Error::parse(format!(
            "record has {} comma-separated fields, expected {FIELDS} ({MIN_FIELDS} at least)",
            f.len()
        )));
    }
    let int = |number: usize, name: &str, lo: i64, hi: i64| -> Result<i64> {
        let s = f[number - 1].trim();
        let v: i64 =
            s.parse().map_err(|_| Error::parse(format!("{name} (field {number}) '{s}' is not a whole number")))?;
        if !(lo..=hi).contains(&v) {
            return Err(Error::parse(format!("{name} (field {number}) is {v}, outside {lo}..={hi}")));
        }
        Ok(v)
    };
    let value = |spec: &Field| -> Result<Option<f64>> {
        let Some(s) = f.get(spec.number - 1).map(|s| s.trim()) else {
            return Ok(None);
        };
        if s.is_empty() {
            return Ok(None);
        }
        let v: f64 = s
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| Error::parse(format!("{} (field {}) '{s}' is not a number", spec.name, spec.number)))?;
        if v >= spec.missing {
            return Ok(None);
        }
        let (min, max) = spec.range;
        if v < min || v > max {
            let range = if max.is_finite() { format!("{min}..={max}") } else { format!(">= {min}") };
            return Err(Error::parse(format!(
                "{} (field {}) is {v} {}; it must be {range}, or {} for missing",
                spec.name, spec.number, spec.unit, spec.missing
            )));
        }
        Ok(Some(v))
    };

    let year = int(1, "year", i64::from(i32::MIN), i64::from(i32::MAX))?;
    let month = int(2, "month", 1, 12)? as u8;
    let day = int(3, "day", 1, i64::from(days_in_month(month)))? as u8;
    let hour = int(4, "hour", 1, 24)? as u8;
    let minute = int(5, "minute", 0, 60)? as u8;
    let mut r = HourRecord::new(month, day, hour);
    r.year = Some(year as i32);
    r.minute = minute;
    r.dry_bulb = value(&DRY_BULB)?;
    r.dew_point = value(&DEW_POINT)?;
    r.relative_humidity = value(&HUMIDITY)?;
    r.pressure = value(&PRESSURE)?;
    r.global_horizontal = value(&GLO_IRR)?;
    r.direct_normal = value(&DIR_IRR)?;
    r.diffuse_horizontal = value(&DIF_IRR)?;
    r.global_horizontal_illuminance = value(&GLO_ILL)?;
    r.direct_normal_illuminance = value(&DIR_ILL)?;
    r.diffuse_horizontal_illuminance = value(&DIF_ILL)?;
    r.zenith_luminance = value(&ZENITH_LUM)?;
    r.total_sky_cover = value(&TOTAL_COVER)?;
    r.opaque_sky_cover = value(&OPAQUE_COVER)?;
    r.precipitable_water = value(&PRECIP_WATER)?;
    r.aerosol_optical_depth = value(&AOD)?;
    r.albedo = value(&ALBEDO)?;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "LOCATION,Test City,ST,CTY,TMY3,123456,36.10,-79.95,-5.0,273.0
DESIGN CONDITIONS,0
TYPICAL/EXTREME PERIODS,0
GROUND TEMPERATURES,0
HOLIDAYS/DAYLIGHT SAVINGS,No,0,0,0
COMMENTS 1,test
COMMENTS 2,test
DATA PERIODS,1,1,Data,Sunday,1/1,1/1
";

    fn row(hour: u8, dni: &str) -> String {
        format!(
            "1999,1,1,{hour},60,?9,10.0,6.1,77,99300,0,0,9999,500,{dni},100,999999,50000,12000,9999,200,6.2,10,10,16.1,1370,9,999999999,15,.999,999,99,999,0.0,1\n"
        )
    }

    fn day(dni: &str) -> String {
        let mut s = HEAD.to_string();
        for h in 1..=24 {
            s += &row(h, if h == 12 { dni } else { "0" });
        }
        s
    }

    #[test]
    fn reads_one_day_with_missing_codes() {
        let w = parse_epw(&day("800"), "t.epw").unwrap();
        assert_eq!(w.records.len(), 24);
        let r = &w.records[11];
        assert_eq!((r.month, r.day, r.hour_ending, r.minute), (1, 1, 12, 60));
        assert_eq!(r.standard_time(), 11.5);
        assert_eq!(r.direct_normal, Some(800.0));
        assert_eq!(r.global_horizontal_illuminance, None);
        assert_eq!(r.direct_normal_illuminance, Some(50000.0));
        assert_eq!(r.zenith_luminance, None);
        assert_eq!(r.aerosol_optical_depth, None);
        assert_eq!(r.albedo, None);
        assert_eq!(r.total_sky_cover, Some(10.0));
        assert_eq!(w.location.time_zone, -5.0);
        assert_eq!(w.location.longitude, -79.95);
    }

    #[test]
    fn rejects_negative_irradiance_with_line_and_field() {
        let e = parse_epw(&day("-5"), "t.epw").unwrap_err();
        assert!(e.message.starts_with("t.epw:20: direct normal irradiance (field 15)"), "{e}");
    }

    #[test]
    fn period_dates() {
        assert_eq!(parse_period_date(" 1/ 1"), Some((1, 1)));
        assert_eq!(parse_period_date("12/31/2020"), Some((12, 31)));
        assert_eq!(parse_period_date("365"), Some((12, 31)));
        assert_eq!(parse_period_date("60"), Some((3, 1)));
        assert_eq!(parse_period_date("2/30"), None);
    }
}
