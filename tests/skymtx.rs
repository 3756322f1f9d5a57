//! `solstice skymtx` and `solstice::annual::skymtx` against RADIANCE 6.0a's gendaymtx.
//!
//! Tolerance everywhere: 1% per nonzero value (each channel of each patch and time step), and the
//! zero pattern (night columns, `-d`, `-s`) must match exactly. The first tests use the committed
//! references in tests/data/skymtx (see its README for the commands); the others run gendaymtx
//! and skip unless SOLSTICE_RADIANCE names the pyradiance directory (bin/, lib/), failing instead
//! when SOLSTICE_REQUIRE_RADIANCE=1, as test.sh sets them. `cargo test --test integration skymtx:: --
//! --nocapture` prints the measured errors.

use solstice::annual::skymtx::{
    Output, PatchBasis, SkyMatrix, SkyMatrixOptions, TimeStep, sky_matrix, time_steps, write_gendaymtx_ascii,
};
use solstice::weather::WeatherData;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const TOLERANCE: f64 = 0.01;

fn epw() -> PathBuf {
    Path::new(ROOT).join("samples/office/weather/USA_NC_Greensboro.723170_TMY3.epw")
}
fn wea() -> PathBuf {
    Path::new(ROOT).join("tests/data/weather/greensboro.wea")
}
fn data(name: &str) -> PathBuf {
    Path::new(ROOT).join("tests/data/skymtx").join(name)
}

/// A matrix as gendaymtx writes it: header lines and patch-major RGB values.
struct Matrix {
    header: Vec<String>,
    rows: usize,
    cols: usize,
    values: Vec<f32>,
}

impl Matrix {
    fn parse(bytes: &[u8]) -> Matrix {
        let split = bytes.windows(2).position(|w| w == b"\n\n").expect("a header ending in a blank line");
        let header: Vec<String> = String::from_utf8_lossy(&bytes[..split]).lines().map(str::to_string).collect();
        let key =
            |k: &str| -> Option<String> { header.iter().find_map(|l| l.strip_prefix(k).map(|v| v.trim().to_string())) };
        let rows: usize = key("NROWS=").expect("NROWS").parse().unwrap();
        let cols: usize = key("NCOLS=").expect("NCOLS").parse().unwrap();
        let body = &bytes[split + 2..];
        let values: Vec<f32> = match key("FORMAT=").as_deref() {
            Some("float") => {
                assert_eq!(key("BigEndian=").as_deref(), Some("0"), "little-endian float data");
                body.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
            }
            Some("ascii") => std::str::from_utf8(body)
                .unwrap()
                .split_ascii_whitespace()
                .map(|v| v.parse::<f32>().unwrap_or_else(|_| panic!("bad number '{v}'")))
                .collect(),
            other => panic!("unexpected FORMAT {other:?}"),
        };
        assert_eq!(values.len(), rows * cols * 3, "NROWS × NCOLS × 3 values");
        Matrix { header, rows, cols, values }
    }

    /// The columns-side-by-side layout of tests/data/skymtx/epw_*column*.txt.
    fn parse_columns(text: &str, rows: usize) -> Matrix {
        let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
        assert_eq!(lines.len(), rows);
        let values: Vec<f32> =
            lines.iter().flat_map(|l| l.split_whitespace().map(|v| v.parse::<f32>().unwrap())).collect();
        Matrix { header: Vec::new(), rows, cols: values.len() / rows / 3, values }
    }
}

/// Compare our values with a reference; panics on a zero-pattern mismatch or a relative error
/// over `tol`. Returns the largest and mean relative errors over nonzero values.
fn compare(what: &str, ours: impl Iterator<Item = [f32; 3]>, reference: &[f32], tol: f64) -> (f64, f64) {
    let (mut max, mut sum, mut n, mut count) = (0f64, 0f64, 0usize, 0usize);
    let mut worst = (0, 0.0, 0.0);
    for (i, v) in ours.enumerate() {
        for k in 0..3 {
            let (a, b) = (f64::from(v[k]), f64::from(reference[3 * i + k]));
            count += 1;
            assert_eq!(a == 0.0, b == 0.0, "{what}: value {} channel {k}: ours {a}, gendaymtx {b} (zero pattern)", i);
            if b != 0.0 {
                let rel = (a - b).abs() / b.abs();
                if rel > max {
                    max = rel;
                    worst = (i, a, b);
                }
                sum += rel;
                n += 1;
            }
        }
    }
    assert_eq!(count, reference.len(), "{what}: number of values");
    let mean = if n > 0 { sum / n as f64 } else { 0.0 };
    eprintln!("{what}: {n} nonzero values, relative error max {max:.2e}, mean {mean:.2e}");
    assert!(max <= tol, "{what}: value {} is {} but gendaymtx has {} (rel error {max})", worst.0, worst.1, worst.2);
    (max, mean)
}

fn matrix_values(m: &SkyMatrix) -> impl Iterator<Item = [f32; 3]> + '_ {
    m.data.iter().copied()
}

/// Our matrix restricted to some columns, in the side-by-side layout.
fn columns<'a>(m: &'a SkyMatrix, cols: &'a [usize]) -> impl Iterator<Item = [f32; 3]> + 'a {
    (0..m.patches).flat_map(move |p| cols.iter().map(move |&t| m.get(p, t)))
}

fn solstice(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_solstice")).args(args).output().expect("run solstice")
}

fn options(mf: u32, output: Output) -> SkyMatrixOptions {
    SkyMatrixOptions { basis: PatchBasis::new(mf).unwrap(), output, ..SkyMatrixOptions::default() }
}

// ----- committed references ---------------------------------------------------------------

#[test]
fn sample_wea_matches_committed_gendaymtx() {
    let weather = WeatherData::read(data("sample.wea")).unwrap();
    let cases = [
        ("sample_m1.mtx", options(1, Output::Visible)),
        (
            "sample_m1_solar_sky.mtx",
            SkyMatrixOptions {
                rotation: 30.0,
                ground_reflectance: [0.1, 0.2, 0.3],
                sky_color: [1.0; 3],
                ..options(1, Output::Solar)
            }
            .sky_only(),
        ),
        ("sample_m1_sun.mtx", options(1, Output::Visible).sun_only()),
    ];
    for (file, opts) in cases {
        let reference = Matrix::parse(&std::fs::read(data(file)).unwrap());
        let m = sky_matrix(&weather, &opts).unwrap();
        assert_eq!((m.patches, m.hours), (reference.rows, reference.cols));
        compare(file, matrix_values(&m), &reference.values, TOLERANCE);
        // the first column is night, the Feb 29 record is day 60 and shifts the later ones
        assert!(m.steps[0].night && m.column(0).iter().all(|v| *v == [0.0; 3]));
        assert_eq!(m.steps.iter().map(|s| s.julian_day).collect::<Vec<_>>(), [1, 8, 10, 60, 81, 173, 197, 255]);
    }
    // gendaymtx's two "unusually bright" warnings (direct light with the sun down)
    let m = sky_matrix(&weather, &SkyMatrixOptions::default()).unwrap();
    assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
    assert!(m.warnings[0].contains("7.5 on 1-10") && m.warnings[1].contains("18.5 on 9-11"));

    // the command line tool writes the same numbers under the same header keys
    let out = solstice(&["skymtx", "-m", "1", data("sample.wea").to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stderr).matches("unusually bright").count(), 2);
    let ours = Matrix::parse(&out.stdout);
    let reference = Matrix::parse(&std::fs::read(data("sample_m1.mtx")).unwrap());
    assert_eq!(ours.header.len(), reference.header.len());
    for (a, b) in ours.header.iter().zip(&reference.header) {
        if b.starts_with("gendaymtx") {
            assert!(a.starts_with("solstice skymtx -m 1 "), "{a}");
        } else {
            assert_eq!(a, b);
        }
    }
    let ours_rgb = ours.values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]);
    compare("solstice skymtx -m 1 sample.wea", ours_rgb, &reference.values, TOLERANCE);
    // and gendaymtx's layout to the byte: %.3g triples, a blank line after each patch row
    let text = String::from_utf8(out.stdout).unwrap();
    let reference_text = std::fs::read_to_string(data("sample_m1.mtx")).unwrap();
    let body = |t: &str| t.split_once("\n\n").unwrap().1.to_string();
    assert_eq!(body(&text), body(&reference_text));
}

#[test]
fn epw_columns_match_committed_gendaymtx() {
    let weather = WeatherData::read(epw()).unwrap();
    let m = sky_matrix(&weather, &options(1, Output::Solar)).unwrap();
    assert_eq!((m.patches, m.hours), (146, 8760));
    let cols = [179, 1908, 4117, 4696, 6090, 8508];
    let reference = Matrix::parse_columns(&std::fs::read_to_string(data("epw_m1_solar_columns.txt")).unwrap(), 146);
    compare("EPW -m 1 -O1, 6 columns", columns(&m, &cols), &reference.values, TOLERANCE);
    // the 3-hour dew point reaches the sky through the precipitable water
    let s = &m.steps[1908];
    assert!((s.dew_point - m.steps[1907].dew_point).abs() < 5.0 && s.dew_point != 11.0);

    // column 1908 alone: its dew point averages it with the two records before, so those suffice
    let mut excerpt = weather.clone();
    excerpt.records = weather.records[1906..=1908].to_vec();
    let m = sky_matrix(&excerpt, &options(4, Output::Visible)).unwrap();
    assert_eq!(m.patches, 2306);
    let reference = Matrix::parse_columns(&std::fs::read_to_string(data("epw_m4_column.txt")).unwrap(), 2306);
    compare("EPW -m 4, column 1908", columns(&m, &[2]), &reference.values, TOLERANCE);
}

#[test]
fn writer_round_trips_through_the_parser() {
    let weather = WeatherData::read(data("sample.wea")).unwrap();
    let m = sky_matrix(&weather, &options(2, Output::Visible)).unwrap();
    let mut out = Vec::new();
    write_gendaymtx_ascii(&m, Some("test"), &mut out).unwrap();
    let parsed = Matrix::parse(&out);
    assert_eq!((parsed.rows, parsed.cols), (578, 8));
    // %.3g keeps each value within half a unit of its third digit
    compare("written -m 2", matrix_values(&m), &parsed.values, 0.005);
}

#[test]
fn cli_names_bad_arguments() {
    let sample = data("sample.wea");
    let sample = sample.to_str().unwrap();
    let cases: [(&[&str], &str); 11] = [
        (&["-m", "0", sample], "option -m"),
        (&["-m", "four", sample], "option -m"),
        (&["-g", "0.2", "0.2"], "option -g"),
        (&["-c", "1", "-1", "1", sample], "option -c"),
        (&["-r", "west", sample], "option -r"),
        (&["-5", "0", sample], "option -5"),
        (&["-d", "-s", sample], "-d (sun only) and -s (sky only)"),
        (&["-Q", sample], "unknown option '-Q'"),
        (&["-A", sample], "option -A (gendaymtx's average sky) is not supported"),
        (&["-m", "1"], "no WEATHER file"),
        (&[sample, "extra"], "unexpected argument 'extra'"),
    ];
    for (args, message) in cases {
        let out = solstice(&[&["skymtx"], args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(message), "{args:?}: '{err}' should contain '{message}'");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn weather_errors_name_the_line() {
    let dir = std::env::temp_dir().join(format!("solstice_skymtx_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text =
        std::fs::read_to_string(data("sample.wea")).unwrap().replace("3 21 12.500 984 88", "3 21 12.500 984 -88");
    let bad = dir.join("bad.wea");
    std::fs::write(&bad, text).unwrap();
    let out = solstice(&["skymtx", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("bad.wea:11:") && err.contains("value 2"), "{err}");
    let out = solstice(&["skymtx", dir.join("missing.epw").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.epw"));
    std::fs::remove_dir_all(&dir).ok();
}

// ----- against gendaymtx ------------------------------------------------------------------

/// The pyradiance directory holding RADIANCE 6.0a's bin/ and lib/, or None to skip.
fn radiance() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("SOLSTICE_RADIANCE").map(PathBuf::from)
        && dir.join("bin/gendaymtx").exists()
    {
        return Some(dir);
    }
    if std::env::var("SOLSTICE_REQUIRE_RADIANCE").as_deref() == Ok("1") {
        panic!("gendaymtx not found under SOLSTICE_RADIANCE (SOLSTICE_REQUIRE_RADIANCE=1)");
    }
    eprintln!("skipping: set SOLSTICE_RADIANCE to the pyradiance directory to compare with gendaymtx");
    None
}

fn gendaymtx(rad: &Path, args: &[&str], weather: &Path) -> Vec<u8> {
    let out = Command::new(rad.join("bin/gendaymtx"))
        .args(args)
        .arg(weather)
        .env("RAYPATH", format!(".:{}", rad.join("lib").display()))
        .output()
        .expect("run gendaymtx");
    assert!(out.status.success(), "gendaymtx {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}

/// Full-precision comparison (gendaymtx -of) of the library's matrix for each case.
fn check_cases(rad: &Path, mf: u32, cases: &[(&str, PathBuf, &[&str], SkyMatrixOptions)]) {
    for (name, weather_path, args, opts) in cases {
        let weather = WeatherData::read(weather_path).unwrap();
        let m = sky_matrix(&weather, opts).unwrap();
        let mf = mf.to_string();
        let mut full = vec!["-of", "-m", &mf];
        full.extend_from_slice(args);
        let reference = Matrix::parse(&gendaymtx(rad, &full, weather_path));
        assert_eq!((m.patches, m.hours), (reference.rows, reference.cols), "{name}");
        compare(&format!("{name} {}", full.join(" ")), matrix_values(&m), &reference.values, TOLERANCE);
    }
}

/// EPW and .wea input, visible and solar, then -d and -s.
fn main_cases(mf: u32) -> Vec<(&'static str, PathBuf, &'static [&'static str], SkyMatrixOptions)> {
    vec![
        ("EPW", epw(), &[], options(mf, Output::Visible)),
        ("EPW", epw(), &["-O1"], options(mf, Output::Solar)),
        ("WEA", wea(), &[], options(mf, Output::Visible)),
        ("WEA", wea(), &["-O1"], options(mf, Output::Solar)),
        ("EPW", epw(), &["-d"], options(mf, Output::Visible).sun_only()),
        ("EPW", epw(), &["-s", "-O1"], options(mf, Output::Solar).sky_only()),
    ]
}

#[test]
fn matches_gendaymtx_tregenza() {
    let Some(rad) = radiance() else { return };
    check_cases(&rad, 1, &main_cases(1));
}

#[test]
fn matches_gendaymtx_reinhart_mf4() {
    let Some(rad) = radiance() else { return };
    // (-s is left to -m 1: gendaymtx takes 10 s a run here)
    check_cases(&rad, 4, &main_cases(4)[..5]);
}

#[test]
fn matches_gendaymtx_options() {
    let Some(rad) = radiance() else { return };
    let base = options(2, Output::Solar);
    let cases = [
        (
            "EPW",
            epw(),
            &["-O1", "-r", "37.5", "-g", "0.1", "0.3", "0.5", "-c", "1", "1", "1", "-u"][..],
            SkyMatrixOptions {
                rotation: 37.5,
                ground_reflectance: [0.1, 0.3, 0.5],
                sky_color: [1.0; 3],
                sun_hours_only: true,
                ..base.clone()
            },
        ),
        (
            "EPW",
            epw(),
            &["-O1", "-d", "-5", "0.533"][..],
            SkyMatrixOptions { sun_disc_diameter: Some(0.533), ..base.sun_only() },
        ),
    ];
    check_cases(&rad, 2, &cases);
}

#[test]
fn matches_gendaymtx_wea_units_2_and_3() {
    let Some(rad) = radiance() else { return };
    // units 2 (direct-horizontal W/m²) and 3 (illuminances in lux) made from greensboro.wea's values
    let dir = std::env::temp_dir().join(format!("solstice_skymtx_units_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(wea()).unwrap();
    let units = |u: &str, scale: [f64; 2]| -> PathBuf {
        let mut out = String::new();
        for (i, line) in text.lines().enumerate() {
            if i == 5 {
                out += &format!("weather_data_file_units {u}\n");
            } else if i < 5 {
                out += &format!("{line}\n");
            } else {
                let f: Vec<&str> = line.split_whitespace().collect();
                let v = |k: usize| f[3 + k].parse::<f64>().unwrap() * scale[k];
                out += &format!("{} {} {} {:.0} {:.0}\n", f[0], f[1], f[2], v(0), v(1));
            }
        }
        let path = dir.join(format!("units{u}.wea"));
        std::fs::write(&path, out).unwrap();
        path
    };
    let cases = [
        ("WEA units 2", units("2", [0.6, 1.0]), &[][..], options(1, Output::Visible)),
        ("WEA units 3", units("3", [95.3, 118.7]), &[][..], options(1, Output::Visible)),
        ("WEA units 3", units("3", [95.3, 118.7]), &["-O1"][..], options(1, Output::Solar)),
    ];
    check_cases(&rad, 1, &cases);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_ascii_matches_gendaymtx() {
    let Some(rad) = radiance() else { return };
    let args = ["-m", "2", "-O1", "-r", "30", "-g", "0.1", "0.2", "0.3"];
    let epw = epw();
    let reference = gendaymtx(&rad, &args, &epw);
    let out = solstice(&[&["skymtx"], &args[..], &[epw.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (ours, theirs) = (Matrix::parse(&out.stdout), Matrix::parse(&reference));
    assert_eq!(ours.header.len(), theirs.header.len());
    for (a, b) in ours.header.iter().zip(&theirs.header) {
        if !b.starts_with("gendaymtx ") {
            assert_eq!(a, b);
        }
    }
    let ours_rgb = ours.values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]);
    // both sides rounded to 3 digits: up to 0.5% each, so a flip across a digit can reach 1%
    let (max, _) = compare("solstice skymtx -m 2 -O1 -r 30 -g (ASCII)", ours_rgb, &theirs.values, 2.0 * TOLERANCE);
    eprintln!("ASCII output identical to gendaymtx's: {}", max == 0.0);
}

/// gendaymtx's `solar_minute()`: how `-D` names a sun.
fn solar_minute(s: &TimeStep) -> i64 {
    24 * 60 * i64::from(s.julian_day - 1) + (s.hour * 60.0 + 0.5) as i64
}

#[test]
fn time_steps_match_gendaymtx_suns() {
    let Some(rad) = radiance() else { return };
    for (weather_path, solar) in [(epw(), false), (wea(), true)] {
        let weather = WeatherData::read(&weather_path).unwrap();
        let output = if solar { Output::Solar } else { Output::Visible };
        let steps = time_steps(&weather, &SkyMatrixOptions { output, ..SkyMatrixOptions::default() }).unwrap();
        let mut args = vec!["-n", "-D", "-"];
        if solar {
            args.push("-O1");
        }
        // `void light solarN 0 0 3 r g b` / `solarN source sunN 0 0 4 x y z 0.533` per sun-up step
        let text = String::from_utf8(gendaymtx(&rad, &args, &weather_path)).unwrap();
        let words: Vec<&str> = text.split_whitespace().collect();
        let mut suns = std::collections::HashMap::new();
        for (i, w) in words.iter().enumerate() {
            if *w == "light" {
                let id: i64 = words[i + 1].trim_start_matches("solar").parse().unwrap();
                let radiance: f64 = words[i + 5].parse().unwrap();
                let source = words[i + 6..].iter().position(|w| *w == "source").unwrap() + i + 6;
                let dir: Vec<f64> = words[source + 5..source + 8].iter().map(|v| v.parse().unwrap()).collect();
                suns.insert(id, (radiance, dir));
            }
        }
        let up: Vec<&TimeStep> = steps.iter().filter(|s| s.sun_in_sky).collect();
        assert_eq!(up.len(), suns.len(), "one -D sun per sun-up step");
        let omega = std::f64::consts::PI * (0.533f64 / 2.0).to_radians().powi(2);
        let (mut max_dir, mut max_rel) = (0f64, 0f64);
        for s in up {
            let (radiance, dir) = &suns[&solar_minute(s)];
            for (a, b) in s.sun_direction.to_array().iter().zip(dir) {
                max_dir = max_dir.max((a - b).abs());
            }
            let ours = s.direct_normal / 179.0 / omega;
            assert_eq!(ours == 0.0, *radiance == 0.0, "{}/{} {}", s.month, s.day, s.hour);
            if *radiance > 0.0 {
                max_rel = max_rel.max((ours - radiance).abs() / radiance);
            }
        }
        eprintln!(
            "{}: sun directions within {max_dir:.1e}, sun radiance within {:.3}%",
            weather_path.display(),
            max_rel * 100.0
        );
        assert!(max_dir <= 1e-6, "sun direction differs by {max_dir}");
        // gendaymtx prints the radiance with 4 digits
        assert!(max_rel <= 1e-3, "sun radiance differs by {max_rel}");
    }
}
