//! Solar position as RADIANCE computes it (src/gen/sun.c).
//!
//! Angles are radians. Longitudes and meridians follow RADIANCE's convention:
//! positive **west** of Greenwich. Azimuth is measured from south, positive
//! toward west. Two algorithms exist: the simple IES-handbook formulas (the
//! default) and Michalsky's almanac algorithm, which gensky/gendaylit use only
//! when a year is given with `-y`.

use glam::DVec3;
use std::f64::consts::PI;

/// Observer site: latitude (north positive), longitude and standard meridian
/// (both west positive), all in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    pub latitude: f64,
    pub longitude: f64,
    pub meridian: f64,
}

impl Default for Site {
    /// RADIANCE's built-in site (San Francisco area).
    fn default() -> Self {
        Site { latitude: 0.66, longitude: 2.13, meridian: 120.0 * (PI / 180.0) }
    }
}

/// Day of the year from month (1..=12) and day, ignoring leap years.
pub fn jdate(month: i32, day: i32) -> i32 {
    const MONTH_START: [i32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    let m = (month.clamp(1, 12) - 1) as usize;
    MONTH_START[m] + day
}

/// Hours to add to standard time to get solar time (equation of time plus
/// the meridian/longitude offset).
pub fn stadj(site: &Site, jd: i32) -> f64 {
    let jd = f64::from(jd);
    0.170 * ((4.0 * PI / 373.0) * (jd - 80.0)).sin() - 0.129 * ((2.0 * PI / 355.0) * (jd - 8.0)).sin()
        + (12.0 / PI) * (site.meridian - site.longitude)
}

/// Solar declination (radians) from the day of the year.
pub fn sdec(jd: i32) -> f64 {
    0.4093 * ((2.0 * PI / 365.0) * (f64::from(jd) - 81.0)).sin()
}

/// Solar altitude from declination and solar time (hours).
pub fn salt(site: &Site, sd: f64, st: f64) -> f64 {
    (site.latitude.sin() * sd.sin() - site.latitude.cos() * sd.cos() * (st * (PI / 12.0)).cos()).asin()
}

/// Solar azimuth (from south, positive west) from declination and solar time.
pub fn sazi(site: &Site, sd: f64, st: f64) -> f64 {
    let h = st * (PI / 12.0);
    -(sd.cos() * h.sin()).atan2(-site.latitude.cos() * sd.sin() - site.latitude.sin() * sd.cos() * h.cos())
}

/// Wrap `r` into [0, p) by repeated addition/subtraction, as sun.c does (so
/// rounding matches); absurdly large inputs fall back to `rem_euclid`.
fn norm_cir(mut r: f64, p: f64) -> f64 {
    if !r.is_finite() {
        return r;
    }
    if r.abs() > 1e6 * p {
        r = r.rem_euclid(p);
    }
    while r < 0.0 {
        r += p;
    }
    while r >= p {
        r -= p;
    }
    r
}

/// Almanac day number relative to 2000-01-01 12:00 UT (fractional days);
/// `hour` is standard time at the site's meridian.
pub fn mjdate(site: &Site, year: i32, month: i32, day: i32, hour: f64) -> f64 {
    let mut jd = jdate(month, day);
    if month > 2 && year & 3 == 0 {
        jd += 1;
    }
    jd += (year - 1949) * 365 + (year - 1949) / 4;
    let hour = hour + site.meridian * (12.0 / PI);
    f64::from(jd) + hour * (1.0 / 24.0) + (2432916.5 - 2451545.0)
}

/// Michalsky: solar declination and local solar time (hours) from the
/// almanac day number.
pub fn msdec(site: &Site, mjd: f64) -> (f64, f64) {
    let deg = PI / 180.0;
    let l_mean = norm_cir(280.460 * deg + 0.9856474 * deg * mjd, 2.0 * PI);
    let g = norm_cir(357.528 * deg + 0.9856003 * deg * mjd, 2.0 * PI);
    let l = l_mean + 1.915 * deg * g.sin() + 0.020 * deg * (2.0 * g).sin();
    let ep = 23.439 * deg - 4e-7 * deg * mjd;
    let sin_l = l.sin();
    let ra = (sin_l * ep.cos()).atan2(l.cos());
    let utime = 24.0 * (mjd - mjd.floor()) + 12.0;
    let gmst = 6.697375 + 0.0657098242 * mjd + utime;
    let lmst = gmst - site.longitude * (12.0 / PI);
    let st = norm_cir(lmst - ra * (12.0 / PI) + 12.0, 24.0);
    ((ep.sin() * sin_l).asin(), st)
}

/// Where the sun is for a date and time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolarPosition {
    /// Local solar time, hours.
    pub solar_time: f64,
    /// Declination, radians.
    pub declination: f64,
    /// Altitude above the horizon, radians.
    pub altitude: f64,
    /// Azimuth from south, positive west, radians.
    pub azimuth: f64,
}

/// Solar position as gensky/gendaylit compute it. `year == 0` selects the
/// simple IES algorithm (as RADIANCE does when `-y` is absent);
/// `hour_is_solar` means `hour` is already solar time (a `+` prefix).
pub fn solar_position(site: &Site, year: i32, month: i32, day: i32, hour: f64, hour_is_solar: bool) -> SolarPosition {
    let (sd, st) = if year != 0 {
        let (sd, st) = msdec(site, mjdate(site, year, month, day, hour));
        (sd, if hour_is_solar { hour } else { st })
    } else {
        let jd = jdate(month, day);
        (sdec(jd), if hour_is_solar { hour } else { hour + stadj(site, jd) })
    };
    SolarPosition { solar_time: st, declination: sd, altitude: salt(site, sd, st), azimuth: sazi(site, sd, st) }
}

/// Unit vector toward the sun in RADIANCE's frame (+X east, +Y north, +Z up).
pub fn sun_direction(altitude: f64, azimuth: f64) -> DVec3 {
    DVec3::new(-azimuth.sin() * altitude.cos(), -azimuth.cos() * altitude.cos(), altitude.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boston() -> Site {
        let d = PI / 180.0;
        Site { latitude: 42.36 * d, longitude: 71.06 * d, meridian: 75.0 * d }
    }

    #[test]
    fn julian_day() {
        assert_eq!(jdate(1, 1), 1);
        assert_eq!(jdate(3, 21), 80);
        assert_eq!(jdate(12, 31), 365);
    }

    #[test]
    fn simple_algorithm_matches_gensky() {
        // gensky 3 21 10 -a 42.36 -o 71.06 -m 75: solar time 10.14, alt 40.4, azi -37.9
        let p = solar_position(&boston(), 0, 3, 21, 10.0, false);
        assert!((p.solar_time - 10.14).abs() < 0.005);
        assert!((p.altitude.to_degrees() - 40.4).abs() < 0.05);
        assert!((p.azimuth.to_degrees() + 37.9).abs() < 0.05);
        let d = sun_direction(p.altitude, p.azimuth);
        assert!((d - DVec3::new(0.468082, -0.600602, 0.648210)).length() < 2e-6);
    }

    #[test]
    fn michalsky_is_close_to_simple() {
        let p = solar_position(&boston(), 2024, 3, 21, 10.0, false);
        let q = solar_position(&boston(), 0, 3, 21, 10.0, false);
        assert!((p.altitude - q.altitude).abs() < 1.0f64.to_radians());
    }

    #[test]
    fn solar_time_given() {
        let p = solar_position(&boston(), 0, 6, 21, 12.0, true);
        assert_eq!(p.solar_time, 12.0);
        assert!(p.azimuth.abs() < 1e-9);
    }
}
