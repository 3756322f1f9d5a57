//! solstice::weather: the EPW and .wea readers against the sample EPW and
//! RADIANCE's epw2wea output of it, and NREL SPA against pvlib.
//!
//! tests/data/weather/greensboro.wea was written by epw2wea
//! (make_greensboro_wea.sh); spa_reference.csv by make_spa_reference.py.
//! These tests only read them.

use solstice::ErrorKind;
use solstice::sky::solar;
use solstice::weather::{
    Observer, WeaUnits, WeatherData, WeatherFormat, parse_epw, parse_wea, read_epw, read_wea, sun_position,
};

const SAMPLE_EPW: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw");
const SAMPLE_WEA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/weather/greensboro.wea");
const SPA_REFERENCE: &str = include_str!("data/weather/spa_reference.csv");

fn sample_text() -> String {
    std::fs::read_to_string(SAMPLE_EPW).unwrap()
}

/// The sample with 1-based `line`'s 1-based `field` replaced by `value`.
fn with_field(line: usize, field: usize, value: &str) -> String {
    let text = sample_text();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<&str> = lines[line - 1].split(',').collect();
    fields[field - 1] = value;
    lines[line - 1] = fields.join(",");
    lines.join("\n") + "\n"
}

/// Parse `text` as "t.epw" and return the error message, which must start
/// with `t.epw:<line>: ` and contain every one of `words`.
fn epw_error(text: &str, line: usize, words: &[&str]) -> String {
    let e = parse_epw(text, "t.epw").expect_err("bad input was accepted");
    assert_eq!(e.kind, ErrorKind::Parse, "{e}");
    let prefix = format!("t.epw:{line}: ");
    assert!(e.message.starts_with(&prefix), "expected '{prefix}…', got '{e}'");
    for w in words {
        assert!(e.message.contains(w), "'{e}' does not mention '{w}'");
    }
    e.message
}

#[test]
fn sample_epw_reads_every_hour() {
    let w = read_epw(SAMPLE_EPW).unwrap();
    assert_eq!(w.format, WeatherFormat::Epw);
    assert_eq!(w.records.len(), 8760);

    let text = sample_text();
    let loc: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let l = &w.location;
    assert_eq!([&l.name, &l.state, &l.country, &l.source, &l.wmo], [loc[1], loc[2], loc[3], loc[4], loc[5]]);
    let num = |s: &str| s.parse::<f64>().unwrap();
    assert_eq!(
        (l.latitude, l.longitude, l.time_zone, l.elevation),
        (num(loc[6]), num(loc[7]), num(loc[8]), num(loc[9]))
    );
    assert_eq!((l.latitude, l.longitude, l.time_zone, l.elevation), (36.10, -79.95, -5.0, 273.0));

    // Every record against the raw text, field numbers as in the EPW definition.
    for (r, line) in w.records.iter().zip(text.lines().skip(8)) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(
            (r.year, r.month, r.day, r.hour_ending, r.minute),
            (
                Some(f[0].parse().unwrap()),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap()
            )
        );
        assert_eq!(r.standard_time(), f64::from(r.hour_ending) - 0.5);
        assert_eq!(r.dry_bulb, Some(num(f[6])));
        assert_eq!(r.dew_point, Some(num(f[7])));
        assert_eq!(r.global_horizontal, Some(num(f[13])));
        assert_eq!(r.direct_normal, Some(num(f[14])));
        assert_eq!(r.diffuse_horizontal, Some(num(f[15])));
        assert_eq!(r.global_horizontal_illuminance, Some(num(f[16])));
        assert_eq!(r.direct_normal_illuminance, Some(num(f[17])));
        assert_eq!(r.diffuse_horizontal_illuminance, Some(num(f[18])));
        assert_eq!(r.zenith_luminance, Some(num(f[19])));
        // The sample's AOD (.999) and albedo (999) are missing codes.
        assert_eq!((r.aerosol_optical_depth, r.albedo), (None, None));
    }
    let (first, last) = (&w.records[0], &w.records[8759]);
    assert_eq!((first.month, first.day, first.hour_ending, first.standard_time()), (1, 1, 1, 0.5));
    assert_eq!((last.month, last.day, last.hour_ending, last.standard_time()), (12, 31, 24, 23.5));
    let days = w.gendaymtx_day_numbers();
    assert_eq!((days[0], days[8759]), (1, 365));
}

#[test]
fn epw2wea_output_matches_the_epw() {
    let epw = read_epw(SAMPLE_EPW).unwrap();
    let wea = read_wea(SAMPLE_WEA).unwrap();
    assert_eq!(wea.format, WeatherFormat::Wea(WeaUnits::DirectNormalIrradiance));
    let (a, b) = (&epw.location, &wea.location);
    assert_eq!((b.name.as_str(), b.country.as_str()), (a.name.as_str(), a.country.as_str()));
    assert_eq!(
        (b.latitude, b.longitude, b.time_zone, b.elevation),
        (a.latitude, a.longitude, a.time_zone, a.elevation)
    );
    assert_eq!(a.radiance_site(), b.radiance_site());

    assert_eq!(wea.records.len(), epw.records.len());
    for (e, w) in epw.records.iter().zip(&wea.records) {
        assert_eq!((w.month, w.day, w.hour_ending), (e.month, e.day, e.hour_ending));
        assert_eq!(w.standard_time(), e.standard_time(), "{}/{} hour {}", e.month, e.day, e.hour_ending);
        // epw2wea prints %.0f; the sample's irradiances are whole numbers.
        assert_eq!((w.direct_normal, w.diffuse_horizontal), (e.direct_normal, e.diffuse_horizontal));
        assert_eq!((w.year, w.global_horizontal, w.dew_point), (None, None, None));
    }
    // Both files through the format-sniffing entry point.
    assert_eq!(WeatherData::read(SAMPLE_EPW).unwrap(), epw);
    assert_eq!(WeatherData::read(SAMPLE_WEA).unwrap(), wea);
}

#[test]
fn missing_codes_are_none() {
    // Line 20 is 1/1 hour 12; put every missing code of the definition on it.
    let mut text = with_field(20, 7, "99.9");
    for (field, code) in [
        (8, "99.9"),
        (9, "999"),
        (10, "999999"),
        (14, "9999"),
        (15, "9999"),
        (16, "9999"),
        (17, "999999"),
        (18, "999900"),
        (19, "999999"),
        (20, "9999"),
        (23, "99"),
        (24, "99"),
        (29, "999"),
    ] {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut f: Vec<&str> = lines[19].split(',').collect();
        f[field - 1] = code;
        lines[19] = f.join(",");
        text = lines.join("\n") + "\n";
    }
    let w = parse_epw(&text, "t.epw").unwrap();
    let r = &w.records[11];
    assert_eq!((r.month, r.day, r.hour_ending), (1, 1, 12));
    let all = [
        r.dry_bulb,
        r.dew_point,
        r.relative_humidity,
        r.pressure,
        r.global_horizontal,
        r.direct_normal,
        r.diffuse_horizontal,
        r.global_horizontal_illuminance,
        r.direct_normal_illuminance,
        r.diffuse_horizontal_illuminance,
        r.zenith_luminance,
        r.total_sky_cover,
        r.opaque_sky_cover,
        r.precipitable_water,
        r.aerosol_optical_depth,
        r.albedo,
    ];
    assert!(all.iter().all(Option::is_none), "{r:?}");
    // An empty field is missing too.
    let w = parse_epw(&with_field(20, 15, ""), "t.epw").unwrap();
    assert_eq!(w.records[11].direct_normal, None);
    assert!(w.records[11].diffuse_horizontal.is_some());

    // .wea: epw2wea copies 9999 through; it must not become a number.
    let wea = "place X_Y\nlatitude 0\nlongitude 0\ntime_zone 0\nsite_elevation 0\nweather_data_file_units 1\n1 1 12.5 9999 80\n";
    let r = &parse_wea(wea, "t.wea").unwrap().records[0];
    assert_eq!((r.direct_normal, r.diffuse_horizontal), (None, Some(80.0)));
}

#[test]
fn bad_epw_input_names_line_and_field() {
    let sample = sample_text();
    let lines: Vec<&str> = sample.lines().collect();

    // Truncated: header only, a cut header, a file cut between rows, a row cut short.
    epw_error(&(lines[..8].join("\n") + "\n"), 9, &["truncated", "no data records"]);
    epw_error(&(lines[..5].join("\n") + "\n"), 6, &["truncated", "COMMENTS 1"]);
    epw_error(
        &(lines[..8750].join("\n") + "\n"),
        8750,
        &["truncated", "data end at 12/31 hour 6", "ends on 12/31 (hour 24)"],
    );
    let mut cut = lines[..8768].join("\n");
    cut.truncate(cut.len() - 40);
    epw_error(&cut, 8768, &["fields", "expected 35"]);

    // Wrong field count.
    epw_error(&with_field(100, 35, "1,2"), 100, &["36 comma-separated fields"]);
    // Non-numeric values.
    epw_error(&with_field(20, 15, "abc"), 20, &["direct normal irradiance (field 15)", "'abc'"]);
    epw_error(&with_field(20, 4, "x"), 20, &["hour (field 4)", "not a whole number"]);
    // Out of range.
    epw_error(&with_field(20, 16, "-1"), 20, &["diffuse horizontal irradiance (field 16)", "-1", "9999 for missing"]);
    epw_error(&with_field(20, 17, "-3"), 20, &["global horizontal illuminance (field 17)"]);
    epw_error(&with_field(20, 2, "13"), 20, &["month (field 2)", "13"]);
    epw_error(&with_field(20, 3, "32"), 20, &["day (field 3)", "32"]);
    epw_error(&with_field(20, 4, "0"), 20, &["hour (field 4)", "is 0"]);
    epw_error(&with_field(20, 4, "25"), 20, &["hour (field 4)", "is 25"]);
    epw_error(&with_field(20, 23, "11"), 20, &["total sky cover (field 23)"]);
    epw_error(&with_field(1, 7, "91"), 1, &["latitude 91"]);
    epw_error(&with_field(1, 8, "-181"), 1, &["longitude -181"]);
    epw_error(&with_field(1, 9, "-14.5"), 1, &["time zone -14.5"]);
    epw_error(&with_field(1, 9, "EST"), 1, &["time zone (field 9)", "'EST'"]);
    // Time zones up to ±14 h are legal (Kiribati), although loadEPW stops at ±12.
    assert_eq!(parse_epw(&with_field(1, 9, "14"), "t.epw").unwrap().location.time_zone, 14.0);
    // A missing or repeated hour.
    let mut gap: Vec<&str> = lines.clone();
    gap.remove(1000);
    epw_error(&(gap.join("\n") + "\n"), 1001, &["does not follow", "hours are missing"]);
    epw_error(&with_field(20, 4, "11"), 20, &["does not follow"]);
    // Header keywords.
    let bad_header = sample.replacen("GROUND TEMPERATURES", "GROUND TEMPS", 1);
    epw_error(&bad_header, 4, &["GROUND TEMPERATURES"]);
    // Sub-hourly data are refused as unsupported, not misread.
    let sub = sample.replacen("DATA PERIODS,1,1,", "DATA PERIODS,1,4,", 1);
    let e = parse_epw(&sub, "t.epw").unwrap_err();
    assert_eq!(e.kind, ErrorKind::Unsupported);
    assert!(e.message.starts_with("t.epw:8: DATA PERIODS records per hour (field 3) is 4"), "{e}");
}

#[test]
fn bad_wea_input_names_the_line() {
    let head =
        "place X_Y\nlatitude 36.1\nlongitude 79.95\ntime_zone 75\nsite_elevation 273\nweather_data_file_units 1\n";
    let err = |text: &str| parse_wea(text, "t.wea").unwrap_err().message;
    assert!(err(&format!("{head}1 1 0.5 0 0\n1 1 25 0 0\n")).starts_with("t.wea:8: hour (column 3) is 25"));
    assert!(err(&format!("{head}1 1 12.5 -2 0\n")).starts_with("t.wea:7: value 1 (column 4) is -2"));
    assert!(err(&format!("{head}1 1 12.5 0\n")).starts_with("t.wea:7: expected 'month day hour"));
    assert!(err(&format!("{head}1 x 12.5 0 0\n")).starts_with("t.wea:7: day (column 2) 'x'"));
    assert!(err(head).starts_with("t.wea:7: truncated"));
    assert!(err("place X_Y\nlatitude 36.1\n").starts_with("t.wea:3: truncated"));
    assert!(err(&head.replace("latitude 36.1", "latitude 95")).starts_with("t.wea:2: latitude 95"));
    assert!(err(&head.replace("units 1", "units 4")).starts_with("t.wea:6: weather_data_file_units '4'"));
}

#[test]
fn wea_leap_day_and_time_stamps() {
    let text = "place Boston_USA\nlatitude 42.36\nlongitude 71.06\ntime_zone 75\nsite_elevation 5\nweather_data_file_units 1\n2 28 23.5 0 0\n2 29 12.5 800 100\n3 1 12.5 700 90\n12 31 24 0 0\n";
    let w = parse_wea(text, "b.wea").unwrap();
    assert_eq!(w.gendaymtx_day_numbers(), vec![59, 60, 61, 366]);
    let noon = &w.records[1];
    assert_eq!((noon.hour_ending, noon.standard_time()), (13, 12.5));
    // 12:30 EST is 17:30 UTC.
    assert_eq!(noon.utc_hour(&w.location), 17.5);
    assert_eq!(noon.julian_day_utc(&w.location, 2024), solstice::weather::julian_day(2024, 2, 29, 17.5));
}

struct SiteRef {
    name: String,
    observer: Observer,
    max_zenith: f64,
    max_azimuth: f64,
    rows: usize,
    below_horizon: usize,
}

#[test]
fn spa_matches_pvlib() {
    let mut sites: Vec<SiteRef> = Vec::new();
    for line in SPA_REFERENCE.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        if f[0] == "site" {
            let mut observer = Observer::new(num(2), num(3), num(4));
            observer.pressure = num(5);
            observer.temperature = num(6);
            observer.delta_t = 69.0;
            sites.push(SiteRef {
                name: f[1].to_string(),
                observer,
                max_zenith: 0.0,
                max_azimuth: 0.0,
                rows: 0,
                below_horizon: 0,
            });
            continue;
        }
        let site = sites.iter_mut().find(|s| s.name == f[0]).expect("data row before its site row");
        let jd =
            solstice::weather::julian_day(f[1].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap(), num(4));
        let p = sun_position(jd, &site.observer).unwrap();
        let dz = (p.zenith - num(5)).abs();
        let da = (p.azimuth - num(6)).rem_euclid(360.0);
        site.max_zenith = site.max_zenith.max(dz);
        site.max_azimuth = site.max_azimuth.max(da.min(360.0 - da));
        site.rows += 1;
        site.below_horizon += usize::from(p.zenith > 90.0);
    }
    assert_eq!(sites.len(), 5);
    for s in &sites {
        println!(
            "{:>10}: {} hours ({} sun down), max |dzenith| {:.2e} deg, max |dazimuth| {:.2e} deg",
            s.name, s.rows, s.below_horizon, s.max_zenith, s.max_azimuth
        );
        assert!(s.rows > 600, "{}", s.name);
        assert!(s.max_zenith <= 0.01 && s.max_azimuth <= 0.01, "{}: SPA differs from pvlib", s.name);
    }
}

/// Polar day and night at Tromsø (69.65 N): the sun stays up at midnight in
/// late June and stays down at noon in mid-December.
#[test]
fn spa_polar_day_and_night() {
    let obs = Observer::new(69.6492, 18.9553, 10.0);
    let at = |m, d, utc_hour| sun_position(solstice::weather::julian_day(2025, m, d, utc_hour), &obs).unwrap();
    assert!(at(6, 21, 23.0).zenith < 90.0);
    assert!(at(12, 15, 11.0).zenith > 90.0);
    // Near local solar noon the sun is due south.
    let noon = at(6, 21, 10.75);
    assert!((noon.azimuth - 180.0).abs() < 2.0, "{noon:?}");
}

/// How far RADIANCE's IES formulas (what gendaymtx uses) are from SPA over
/// the sample year, at the same mid-hour time stamps: the documented reason
/// to keep both.
#[test]
fn radiance_solar_position_vs_spa() {
    let w = read_epw(SAMPLE_EPW).unwrap();
    let site = w.location.radiance_site();
    let obs = w.location.observer();
    let days = w.gendaymtx_day_numbers();
    let (mut max_alt, mut max_az) = (0.0f64, 0.0f64);
    for (r, &jd) in w.records.iter().zip(&days) {
        let st = r.standard_time() + solar::stadj(&site, jd);
        let sd = solar::sdec(jd);
        let alt = solar::salt(&site, sd, st).to_degrees();
        // RADIANCE: from south, positive west; SPA: from north, positive east.
        let az = (solar::sazi(&site, sd, st).to_degrees() + 180.0).rem_euclid(360.0);
        let p = sun_position(r.julian_day_utc(&w.location, 2021), &obs).unwrap();
        let spa_alt = 90.0 - p.zenith;
        if spa_alt > 5.0 {
            max_alt = max_alt.max((alt - spa_alt).abs());
            let d = (az - p.azimuth).rem_euclid(360.0);
            max_az = max_az.max(d.min(360.0 - d));
        }
    }
    println!("IES vs SPA above 5 deg: max |daltitude| {max_alt:.3} deg, max |dazimuth| {max_az:.3} deg");
    assert!(max_alt < 2.0 && max_az < 2.0, "{max_alt} {max_az}");
}
