//! gensky (RADIANCE src/gen/gensky.c): CIE clear, intermediate, overcast and
//! uniform skies, with an optional sun, described for skybright.cal.
//!
//! Usage: `gensky month day hour [options]` or `gensky -ang altitude azimuth [options]`.
//! The hour may be decimal (`10.5`), `hh:mm`, prefixed with `+` for solar
//! time, and suffixed with a time-zone name (`10:30EDT`), which then sets the
//! standard meridian and overrides `-m`.

use std::f64::consts::PI;

use super::cli::{Args, command_line, parse_int};
use super::format::c_fixed;
use super::solar::{Site, solar_position, sun_direction};
use super::{SkyFunction, SkyOutput, SunOutput};

/// Luminous efficacies gensky assumes (lm/W): color.h's SKYEFFICACY (D65) and SUNEFFICACY.
const SKY_EFFICACY: f64 = 203.0;
const SUN_EFFICACY: f64 = 208.0;

/// skybright.cal sky types (its first argument).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SkyType {
    Clear = 1,
    Overcast = 2,
    Uniform = 3,
    Intermediate = 4,
}

impl SkyType {
    /// Overcast and uniform skies have no sun and need no sun direction.
    fn is_cloudy(self) -> bool {
        matches!(self, SkyType::Overcast | SkyType::Uniform)
    }
}

/// How a brightness was given: computed (0), as radiance (`-b`, `-r`) or
/// as horizontal irradiance (`-B`, `-R`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Given {
    Computed,
    Radiance(f64),
    Irradiance(f64),
}

/// Time-zone names gensky knows, with standard meridians in degrees west.
/// Order matters: AST, ADT and NDT appear twice and the first entry wins.
const TIME_ZONES: &[(&str, f64)] = &[
    ("YST", 135.0),
    ("YDT", 120.0),
    ("PST", 120.0),
    ("PDT", 105.0),
    ("MST", 105.0),
    ("MDT", 90.0),
    ("CST", 90.0),
    ("CDT", 75.0),
    ("EST", 75.0),
    ("EDT", 60.0),
    ("AST", 60.0),
    ("ADT", 45.0),
    ("NST", 52.5),
    ("NDT", 37.5),
    ("GMT", 0.0),
    ("BST", -15.0),
    ("CET", -15.0),
    ("CEST", -30.0),
    ("EET", -30.0),
    ("EEST", -45.0),
    ("AST", -45.0),
    ("ADT", -60.0),
    ("GST", -60.0),
    ("GDT", -75.0),
    ("IST", -82.5),
    ("IDT", -97.5),
    ("JST", -135.0),
    ("NDT", -150.0),
    ("NZST", -180.0),
    ("NZDT", -195.0),
];

/// A parsed hour argument.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hour {
    pub hour: f64,
    /// `+` prefix: the hour is local solar time.
    pub solar: bool,
    /// Standard meridian (radians west) implied by a time-zone suffix.
    pub meridian: Option<f64>,
}

/// Parse gensky's hour: `[+]H[.frac|:MM][ZONE]`.
pub fn parse_hour(s: &str) -> Result<Hour, String> {
    let bad = || format!("gensky: bad time format: '{s}' (expected e.g. 10, 10.5, 10:30, +12 or 10:30EDT)");
    let (solar, body) = match s.strip_prefix('+') {
        Some(rest) => (true, rest),
        None => (false, s),
    };
    let digits_end = |t: &str| t.find(|c: char| !c.is_ascii_digit()).unwrap_or(t.len());
    let int_end = digits_end(body);
    let int_part = &body[..int_end];
    let mut rest = &body[int_end..];
    let hour = if let Some(after) = rest.strip_prefix(':') {
        let n = digits_end(after);
        let minutes = if n == 0 { 0.0 } else { f64::from(parse_int(&after[..n]).ok_or_else(bad)?) };
        rest = &after[n..];
        let h = if int_part.is_empty() { 0.0 } else { f64::from(parse_int(int_part).ok_or_else(bad)?) };
        h + minutes / 60.0
    } else {
        let mut end = int_end;
        if let Some(after) = rest.strip_prefix('.') {
            end += 1 + digits_end(after);
        }
        rest = &body[end..];
        let num = &body[..end];
        if num.is_empty() || num == "." {
            return Err(bad());
        }
        num.parse::<f64>().map_err(|_| bad())?
    };
    if rest.is_empty() {
        return Ok(Hour { hour, solar, meridian: None });
    }
    if solar || !rest.starts_with(|c: char| c.is_ascii_alphabetic()) {
        return Err(bad());
    }
    let zone = rest.to_ascii_uppercase();
    match TIME_ZONES.iter().find(|(name, _)| *name == zone) {
        Some(&(_, mer)) => Ok(Hour { hour, solar, meridian: Some(mer * (PI / 180.0)) }),
        None => {
            let known: Vec<&str> = TIME_ZONES.iter().map(|(n, _)| *n).collect();
            Err(format!("gensky: unknown time zone: {rest} (known time zones: {})", known.join(" ")))
        }
    }
}

/// Everything gensky reads from its command line.
#[derive(Clone, Debug)]
struct Options {
    /// 0 with `-ang`.
    month: i32,
    day: i32,
    hour: f64,
    solar_time: bool,
    altitude: f64,
    azimuth: f64,
    year: i32,
    sky: SkyType,
    sun: bool,
    zenith: Given,
    solar: Given,
    turbidity: f64,
    ground_refl: f64,
    site: Site,
}

fn parse(args: &[String]) -> Result<Options, String> {
    const USAGE: &str = "usage: gensky month day hour [options] | gensky -ang altitude azimuth [options]";
    if args.len() == 1 && args[0] == "-defaults" {
        return Err("gensky: -defaults only lists option defaults and produces no sky".into());
    }
    if args.len() < 3 {
        return Err(format!("gensky: arg count: expected at least 3 arguments, got {} ({USAGE})", args.len()));
    }
    let mut o = Options {
        month: 0,
        day: 0,
        hour: 0.0,
        solar_time: false,
        altitude: 0.0,
        azimuth: 0.0,
        year: 0,
        sky: SkyType::Clear,
        sun: true,
        zenith: Given::Computed,
        solar: Given::Computed,
        turbidity: 2.45,
        ground_refl: 0.2,
        site: Site::default(),
    };
    let mut a = Args::new("gensky", args);
    let mut got_meridian = false;
    if args[0] == "-ang" {
        a.pos = 1;
        o.altitude = a.real("-ang", "a solar altitude in degrees")? * (PI / 180.0);
        o.azimuth = a.real("-ang", "a solar azimuth in degrees west of south")? * (PI / 180.0);
    } else {
        o.month = parse_int(&args[0])
            .filter(|m| (1..=12).contains(m))
            .ok_or_else(|| format!("gensky: bad month '{}' (expected 1 to 12)", args[0]))?;
        o.day = parse_int(&args[1])
            .filter(|d| (1..=31).contains(d))
            .ok_or_else(|| format!("gensky: bad day '{}' (expected 1 to 31)", args[1]))?;
        let h = parse_hour(&args[2])?;
        o.hour = h.hour;
        o.solar_time = h.solar;
        if let Some(m) = h.meridian {
            o.site.meridian = m;
            got_meridian = true;
        }
        a.pos = 3;
    }
    while let Some(opt) = a.next() {
        let mut chars = opt.chars();
        let sign = chars.next();
        if !matches!(sign, Some('-' | '+')) {
            return Err(format!("gensky: bad option '{opt}' (options start with - or +)"));
        }
        let plus = sign == Some('+');
        // Like gensky, only the letter after the sign selects the option.
        match chars.next() {
            Some('s') => {
                o.sky = SkyType::Clear;
                o.sun = plus;
            }
            Some('i') => {
                o.sky = SkyType::Intermediate;
                o.sun = plus;
            }
            Some('c') => o.sky = SkyType::Overcast,
            Some('u') => o.sky = SkyType::Uniform,
            Some('y') => o.year = a.int(opt, "a year")?,
            Some('r') => o.solar = Given::Radiance(a.real(opt, "a solar radiance in W/sr/m2")?),
            Some('R') => o.solar = Given::Irradiance(a.real(opt, "a horizontal direct irradiance in W/m2")?),
            Some('b') => o.zenith = Given::Radiance(a.real(opt, "a zenith radiance in W/sr/m2")?),
            Some('B') => o.zenith = Given::Irradiance(a.real(opt, "a horizontal diffuse irradiance in W/m2")?),
            Some('t') => o.turbidity = a.real(opt, "a turbidity")?,
            Some('g') => o.ground_refl = a.real(opt, "a ground reflectance")?,
            Some('a') => o.site.latitude = a.real(opt, "a latitude in degrees")? * (PI / 180.0),
            Some('o') => o.site.longitude = a.real(opt, "a longitude in degrees (west positive)")? * (PI / 180.0),
            Some('m') => {
                let m = a.real(opt, "a standard meridian in degrees (west positive)")?;
                // A time-zone suffix on the hour takes precedence.
                if !got_meridian {
                    o.site.meridian = m * (PI / 180.0);
                }
            }
            _ => return Err(format!("gensky: unknown option: {opt}")),
        }
    }
    Ok(o)
}

/// gensky's `normsc`: E0·F2/L0 as a polynomial in the solar altitude.
fn normsc(altitude: f64, intermediate: bool) -> f64 {
    const CLEAR: [f64; 5] = [2.766521, 0.547665, -0.369832, 0.009237, 0.059229];
    const INTER: [f64; 5] = [3.5556, -2.7152, -1.3081, 1.0660, 0.60227];
    let nf = if intermediate { &INTER } else { &CLEAR };
    let x = (altitude - PI / 4.0) / (PI / 4.0);
    nf.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// F2 normalisation for clear (CIE) skies.
pub(crate) fn clear_f2(altitude: f64) -> f64 {
    let sz = altitude.sin();
    0.274 * (0.91 + 10.0 * (-3.0 * (PI / 2.0 - altitude)).exp() + 0.45 * sz * sz)
}

/// F2 normalisation for intermediate skies.
pub(crate) fn intermediate_f2(altitude: f64) -> f64 {
    (2.739 + 0.9891 * (0.3119 + 2.6 * altitude).sin()) * (-(PI / 2.0 - altitude) * (0.4441 + 1.48 * altitude)).exp()
}

/// Ratio of horizontal sky irradiance to π·zenith radiance, per sky type;
/// also returns F2 (0 for cloudy skies, which do not print it).
pub(crate) fn normalisation(altitude: f64, clear: bool, intermediate: bool) -> (f64, f64) {
    if clear {
        let f2 = clear_f2(altitude);
        (normsc(altitude, false) / f2 / PI, f2)
    } else if intermediate {
        let f2 = intermediate_f2(altitude);
        (normsc(altitude, true) / f2 / PI, f2)
    } else {
        (0.777778, 0.0)
    }
}

/// Run gensky with its arguments (without the program name).
pub fn gensky(args: &[String]) -> Result<SkyOutput, String> {
    let o = parse(args)?;
    let mut comments = Vec::new();
    let (mut altitude, azimuth) = if o.month != 0 {
        let p = solar_position(&o.site, o.year, o.month, o.day, o.hour, o.solar_time);
        comments.push(format!("Local solar time: {}", c_fixed(p.solar_time, 2)));
        comments.push(format!(
            "Solar altitude and azimuth: {} {}",
            c_fixed(p.altitude.to_degrees_c(), 1),
            c_fixed(p.azimuth.to_degrees_c(), 1)
        ));
        (p.altitude, p.azimuth)
    } else {
        (o.altitude, o.azimuth)
    };
    let cloudy = o.sky.is_cloudy();
    if !cloudy && altitude > 87.0 * PI / 180.0 {
        comments.push("warning - sun too close to zenith, reducing altitude to 87 degrees".into());
        altitude = 87.0 * PI / 180.0;
    }
    let sundir = sun_direction(altitude, azimuth);

    let (normfactor, f2) = match o.sky {
        SkyType::Uniform => (1.0, 0.0),
        SkyType::Overcast => (0.777778, 0.0),
        SkyType::Clear => normalisation(altitude, true, false),
        SkyType::Intermediate => normalisation(altitude, false, true),
    };

    let zenith = match o.zenith {
        Given::Irradiance(e) => e / (normfactor * PI),
        Given::Radiance(z) => z,
        Given::Computed => {
            // Empirical zenith luminance in kcd/m², converted with the sky efficacy.
            let overcast_zenith = 8.6 * sundir.z + 0.123;
            let mut z = if cloudy { overcast_zenith } else { (1.376 * o.turbidity - 1.81) * altitude.tan() + 0.38 };
            if o.sky == SkyType::Intermediate {
                z = (z + overcast_zenith) / 2.0;
            }
            if z < 0.0 { 0.0 } else { z * (1000.0 / SKY_EFFICACY) }
        }
    };

    let mut ground = zenith * normfactor;
    comments.push(format!("Ground ambient level: {}", c_fixed(ground, 1)));
    let solar_given_positive = match o.solar {
        Given::Computed => true,
        Given::Radiance(v) | Given::Irradiance(v) => v > 0.0,
    };
    let mut dosun = o.sun;
    let mut solar = 0.0;
    if !cloudy && sundir.z > 0.0 && solar_given_positive {
        solar = match o.solar {
            Given::Irradiance(e) => e / (5.98e-5 * sundir.z),
            Given::Radiance(r) => r,
            Given::Computed => {
                let s = 1.5e9 / SUN_EFFICACY * (1.147 - 0.147 / sundir.z.max(0.16));
                // gensky's fudge factor for the intermediate sky's sun
                if o.sky == SkyType::Intermediate { s * 0.15 } else { s }
            }
        };
        ground += 6e-5 / PI * solar * sundir.z;
    } else {
        dosun = false;
    }
    ground *= o.ground_refl;

    let sun = dosun.then_some(SunOutput { radiance: [solar; 3], direction: sundir, angle_deg: 0.5 });
    let ty = f64::from(o.sky as i32);
    let sky_args =
        if cloudy { vec![ty, zenith, ground] } else { vec![ty, zenith, ground, f2, sundir.x, sundir.y, sundir.z] };
    Ok(SkyOutput {
        command: command_line("gensky", args),
        comments,
        sun,
        sky: SkyFunction::SkyBright { args: sky_args },
    })
}

/// Radians to degrees as RADIANCE writes it (`180/PI*x`), which can differ
/// from `to_degrees` in the last bit and so in a printed rounding.
pub(crate) trait ToDegreesC {
    fn to_degrees_c(self) -> f64;
}

impl ToDegreesC for f64 {
    fn to_degrees_c(self) -> f64 {
        180.0 / PI * self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn hour_formats() {
        assert_eq!(parse_hour("10").unwrap().hour, 10.0);
        assert_eq!(parse_hour("10.25").unwrap().hour, 10.25);
        assert_eq!(parse_hour("10:30").unwrap().hour, 10.5);
        let h = parse_hour("+12").unwrap();
        assert!(h.solar && h.hour == 12.0);
        let z = parse_hour("10:30edt").unwrap();
        assert_eq!(z.meridian, Some(60.0 * PI / 180.0));
        assert!(parse_hour("+10EDT").is_err());
        assert!(parse_hour("10XYZ").is_err());
        assert!(parse_hour("abc").is_err());
        assert!(parse_hour("10-3").is_err());
    }

    #[test]
    fn bad_arguments_name_the_option() {
        let e = gensky(&s(&["3", "21", "10", "-a", "abc"])).unwrap_err();
        assert_eq!(e, "gensky: -a expects a latitude in degrees, got 'abc'");
        assert!(gensky(&s(&["13", "21", "10"])).unwrap_err().contains("bad month"));
        assert!(gensky(&s(&["3", "21", "10", "-q"])).unwrap_err().contains("unknown option"));
        assert!(gensky(&s(&["3", "21", "10", "-a"])).unwrap_err().contains("ends"));
        assert!(gensky(&s(&["3", "21"])).is_err());
    }

    #[test]
    fn overcast_has_three_args_and_no_sun() {
        let out = gensky(&s(&["3", "21", "10", "-c"])).unwrap();
        assert!(out.sun.is_none());
        match out.sky {
            SkyFunction::SkyBright { args } => assert_eq!(args.len(), 3),
            _ => panic!("expected skybr"),
        }
    }

    #[test]
    fn clear_sky_text() {
        let out = gensky(&s(&["3", "21", "10", "+s", "-a", "42.36", "-o", "71.06", "-m", "75"])).unwrap();
        let text = out.to_rad();
        assert!(text.contains("3 6.636e+06 6.636e+06 6.636e+06\n"), "{text}");
        assert!(text.contains("7 1 8.419e+00 1.930e+01 5.053e-01 0.468082 -0.600602 0.648210\n"), "{text}");
    }
}
