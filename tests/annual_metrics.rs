//! Annual daylight: RADIANCE matrix files, the DC · sky product (whole, streamed, against a naive
//! reference and against RADIANCE's dctimestep), and the climate-based metrics on hand-computable
//! illuminance series.
//!
//! The dctimestep comparison needs RADIANCE 6.0a from pyradiance (`SOLSTICE_RADIANCE`, or the
//! project's `.venv`); it skips without it, and fails instead when SOLSTICE_REQUIRE_RADIANCE=1.

use solstice::annual::matrix::{Matrix, MatrixFormat, ReadOptions, WriteOptions};
use solstice::annual::metrics::{
    AnnualGlareOptions, GlareAccumulator, MetricsAccumulator, MetricsOptions, Occupancy, dgps,
};
use solstice::annual::product::{self, PHOTOPIC_WEIGHTS, PhotopicSky};
use std::path::{Path, PathBuf};
use std::process::Command;

/// xorshift64: fixed-seed pseudo-random values in [0, 1).
fn random(n: usize, seed: u64) -> Vec<f32> {
    let mut x = seed.max(1);
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 40) as f32 / (1u64 << 24) as f32
        })
        .collect()
}

/// A random sky, patches × hours × 3, with every `night`-th run of hours dark (zero columns).
fn random_sky(patches: usize, hours: usize, seed: u64) -> Matrix {
    let mut s = random(patches * hours * 3, seed);
    for h in (0..hours).filter(|h| (h / 5) % 2 == 1) {
        for p in 0..patches {
            s[(p * hours + h) * 3..][..3].fill(0.0);
        }
    }
    Matrix::from_vec(patches, hours, 3, s).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("solstice_annual_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Σ_p DC[s,p,c]·S[p,h,c] in f64 and the sum of |terms| (for a rounding bound).
fn naive(dc: &Matrix, sky: &Matrix, s: usize, h: usize, c: usize) -> (f64, f64) {
    let (mut sum, mut abs) = (0.0, 0.0);
    for p in 0..dc.cols() {
        let t = f64::from(dc.get(s, p)[c.min(dc.ncomp() - 1)]) * f64::from(sky.get(p, h)[c.min(sky.ncomp() - 1)]);
        sum += t;
        abs += t.abs();
    }
    (sum, abs)
}

// ---------------------------------------------------------------------------------------------
// Matrix files
// ---------------------------------------------------------------------------------------------

#[test]
fn matrix_files_round_trip_in_every_format() {
    let dir = temp_dir("roundtrip");
    for ncomp in [1, 3] {
        let mut data = random(4 * 5 * ncomp, 3 + ncomp as u64);
        data[0] = 0.0;
        data[1] = -1.25e-30;
        data[2] = 3.0e30;
        let mut m = Matrix::from_vec(4, 5, ncomp, data).unwrap();
        m.info.push("rcontrib -I+ -ab 2 -ad 5000 -lw 2e-05".into());
        for format in [MatrixFormat::Ascii, MatrixFormat::Float, MatrixFormat::Double] {
            for big_endian in [false, true] {
                let path = dir.join(format!("m{ncomp}_{}_{big_endian}.mtx", format.name()));
                let options = WriteOptions { format, header: true, big_endian };
                m.save_with(&path, &options).unwrap();
                let back = Matrix::read(&path).unwrap();
                assert_eq!(back, m, "{} ncomp {ncomp} big-endian {big_endian}", format.name());
                // Headerless, with the dimensions given.
                let options = WriteOptions { header: false, ..options };
                m.save_with(&path, &options).unwrap();
                let dims = ReadOptions { rows: Some(4), cols: Some(5), ncomp: Some(ncomp), format: Some(format) };
                if big_endian == cfg!(target_endian = "big") || format == MatrixFormat::Ascii {
                    let back = Matrix::read_with(&path, &dims).unwrap();
                    assert_eq!(back.data(), m.data(), "headerless {} ncomp {ncomp}", format.name());
                }
                // The row count may be left out: it follows from the length.
                let back = Matrix::read_with(&path, &ReadOptions { rows: None, ..dims }).unwrap();
                assert_eq!(back.shape(), (4, 5, ncomp));
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn truncated_and_miscounted_files_are_errors() {
    let dir = temp_dir("truncated");
    let m = Matrix::from_vec(3, 4, 3, random(36, 11)).unwrap();
    for format in [MatrixFormat::Float, MatrixFormat::Double] {
        let path = dir.join(format!("t.{}", format.name()));
        m.save(&path, format).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 5]).unwrap();
        let err = Matrix::read(&path).unwrap_err();
        assert!(err.message.contains("truncated") && err.message.contains("byte offset"), "{err}");
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0; 4]);
        std::fs::write(&path, &longer).unwrap();
        let err = Matrix::read(&path).unwrap_err();
        assert!(err.message.contains("4 bytes after"), "{err}");
    }
    let path = dir.join("t.mtx");
    m.save(&path, MatrixFormat::Ascii).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let cut = text.trim_end().rsplit_once('\t').unwrap().0.to_string();
    std::fs::write(&path, &cut).unwrap();
    let err = Matrix::read(&path).unwrap_err();
    let name = path.display().to_string();
    // Header: 4 key lines + magic + blank = 6 lines; data rows 7..9.
    assert!(err.message.starts_with(&format!("{name}:9: truncated: expected 36 values, found 33")), "{err}");
    // A header that disagrees with what the caller expects.
    let err = Matrix::read_with(&path, &ReadOptions { cols: Some(5), ..Default::default() }).unwrap_err();
    assert!(err.message.contains("NCOLS=4, expected 5"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// The product
// ---------------------------------------------------------------------------------------------

#[test]
fn product_matches_a_naive_reference() {
    let sky = random_sky(146, 61, 5);
    for ncomp in [3, 1] {
        let dc = Matrix::from_vec(37, 146, ncomp, random(37 * 146 * ncomp, 17 + ncomp as u64)).unwrap();
        let lux = product::illuminance(&dc, &sky).unwrap();
        assert_eq!(lux.shape(), (37, 61, 1));
        let rgb = product::multiply(&dc, &sky).unwrap();
        assert_eq!(rgb.shape(), (37, 61, 3));
        for s in 0..37 {
            for h in 0..61 {
                let mut e = 0.0;
                let mut e_abs = 0.0;
                for (c, &w) in PHOTOPIC_WEIGHTS.iter().enumerate() {
                    let (v, a) = naive(&dc, &sky, s, h, c);
                    let got = f64::from(rgb.get(s, h)[c]);
                    assert!((got - v).abs() <= 1e-6 * a + 1e-30, "rgb {s},{h},{c}: {got} vs {v}");
                    e += f64::from(w) * v;
                    e_abs += f64::from(w) * a;
                }
                let got = f64::from(lux.get(s, h)[0]);
                assert!((got - e).abs() <= 1e-6 * e_abs + 1e-30, "lux {s},{h} (ncomp {ncomp}): {got} vs {e}");
                if (h / 5) % 2 == 1 {
                    assert_eq!(got, 0.0, "night hour {h} is exactly dark");
                }
            }
        }
    }
    let wrong = Matrix::zeros(2, 145, 3).unwrap();
    assert!(product::illuminance(&wrong, &sky).unwrap_err().message.contains("145 columns"));
}

#[test]
fn streamed_product_equals_the_whole_product() {
    let sky = random_sky(146, 203, 21);
    let dc = Matrix::from_vec(53, 146, 3, random(53 * 146 * 3, 23)).unwrap();
    let whole = product::illuminance(&dc, &sky).unwrap();
    for (block_hours, max_sensors) in [(24, None), (7, Some(10)), (500, Some(53)), (1, Some(1))] {
        let prepared = PhotopicSky::new(&sky, 3, block_hours).unwrap();
        let mut got = vec![f32::NAN; 53 * 203];
        let mut next = (0, 0);
        prepared
            .for_each_block(&dc, max_sensors, |sensors, hours, values| {
                assert!(hours.len() <= block_hours && sensors.len() <= max_sensors.unwrap_or(53));
                assert_eq!(values.len(), sensors.len() * hours.len());
                // In order: hour blocks within a sensor chunk.
                assert_eq!((sensors.start, hours.start), next, "block order");
                next = if hours.end == 203 { (sensors.end, 0) } else { (sensors.start, hours.end) };
                for (i, s) in sensors.clone().enumerate() {
                    got[s * 203 + hours.start..][..hours.len()]
                        .copy_from_slice(&values[i * hours.len()..][..hours.len()]);
                }
                Ok(())
            })
            .unwrap();
        // The same sums in the same order: bit for bit.
        assert_eq!(got, whole.data(), "block_hours {block_hours}, max_sensors {max_sensors:?}");
    }
    // An error from the visitor stops the stream.
    let mut calls = 0;
    let err = product::for_each_hour_block(&dc, &sky, 10, |_, _, _| {
        calls += 1;
        Err(solstice::Error::invalid("stop"))
    })
    .unwrap_err();
    assert_eq!((calls, err.message.as_str()), (1, "stop"));
}

// ---------------------------------------------------------------------------------------------
// Metrics
// ---------------------------------------------------------------------------------------------

/// Metrics of one sensor per series, every series 8760 hours, default schedule.
fn metrics_of(series: &[Vec<f32>], direct: Option<&[Vec<f32>]>) -> solstice::annual::metrics::AnnualMetrics {
    let occ = Occupancy::office_hours();
    let mut acc = MetricsAccumulator::new(series.len(), &occ, MetricsOptions::default()).unwrap();
    for (i, s) in series.iter().enumerate() {
        // Uneven blocks, to exercise the bookkeeping.
        acc.add_total(i..i + 1, 0..1000, &s[..1000]).unwrap();
        acc.add_total(i..i + 1, 1000..8760, &s[1000..]).unwrap();
        if let Some(d) = direct {
            acc.add_direct(i..i + 1, 0..8760, &d[i]).unwrap();
        }
    }
    acc.finish().unwrap()
}

#[test]
fn constant_illuminance_series() {
    let m = metrics_of(&[vec![500.0; 8760], vec![150.0; 8760], vec![50.0; 8760], vec![4000.0; 8760]], None);
    let s = &m.sensors;
    assert_eq!(m.occupied_hours, 3650);
    assert_eq!((s[0].da, s[0].cda, s[0].udi_low, s[0].udi_mid, s[0].udi_up), (100.0, 100.0, 0.0, 100.0, 0.0));
    assert_eq!((s[1].da, s[1].udi_mid), (0.0, 100.0));
    assert!((s[1].cda - 50.0).abs() < 1e-9, "{}", s[1].cda);
    assert_eq!((s[2].da, s[2].udi_low), (0.0, 100.0));
    assert!((s[2].cda - 100.0 / 6.0).abs() < 1e-6);
    assert_eq!((s[3].da, s[3].cda, s[3].udi_up), (100.0, 100.0, 100.0));
    let sp = m.spatial(None).unwrap();
    assert_eq!((sp.sda, sp.ase), (50.0, None));
    assert_eq!(sp.da_mean, 50.0);
    assert_eq!(sp.udi, [25.0, 50.0, 25.0]);
    // Area weights: the bright sensors cover three quarters of the floor.
    let sp = m.spatial(Some(&[1.0, 0.5, 0.5, 2.0])).unwrap();
    assert_eq!(sp.sda, 75.0);
}

#[test]
fn thresholds_are_inclusive_where_honeybee_is() {
    // One value per occupied hour of day 1..: E cycles through the threshold edges.
    let edges: [f32; 8] = [300.0, 299.99997, 100.0, 99.99999, 3000.0, 3000.0002, 0.0, 1e6];
    let occ = Occupancy::office_hours();
    let mut series = vec![0.0f32; 8760];
    let mut k = 0;
    for (h, v) in series.iter_mut().enumerate() {
        if occ.is_occupied(h) {
            *v = edges[k % edges.len()];
            k += 1;
        } else {
            *v = 1e9; // unoccupied hours never count, however bright
        }
    }
    let m = metrics_of(&[series], None);
    let s = m.sensors[0];
    let n = 3650.0;
    // Counts per cycle of 8: DA (≥ 300): 300, 3000, 3000.0002, 1e6 → 4;
    // low (< 100): 99.99999, 0 → 2; up (> 3000): 3000.0002, 1e6 → 2;
    // mid: 300, 299.99997, 100, 3000 → 4. 3650 = 456·8 + 2 (the extra two are 300 and
    // 299.99997: DA +1, mid +2).
    assert_eq!(s.da, 100.0 * (456.0 * 4.0 + 1.0) / n);
    assert_eq!(s.udi_low, 100.0 * (456.0 * 2.0) / n);
    assert_eq!(s.udi_up, 100.0 * (456.0 * 2.0) / n);
    assert_eq!(s.udi_mid, 100.0 * (456.0 * 4.0 + 2.0) / n);
    assert!((s.udi_low + s.udi_mid + s.udi_up - 100.0).abs() < 1e-9);
}

#[test]
fn ase_needs_250_hours_strictly_above_1000_lux() {
    let occ = Occupancy::office_hours();
    let occupied: Vec<usize> = (0..8760).filter(|&h| occ.is_occupied(h)).collect();
    let direct = |hours: usize, value: f32| {
        let mut d = vec![0.0f32; 8760];
        for &h in &occupied[..hours] {
            d[h] = value;
        }
        // Unoccupied sunny hours never count.
        d[3] = 5e4;
        d
    };
    let total = vec![vec![500.0f32; 8760]; 4];
    let d = [direct(249, 2000.0), direct(250, 2000.0), direct(400, 1000.0), direct(250, 1000.0001)];
    let m = metrics_of(&total, Some(&d));
    let hours: Vec<u32> = m.sensors.iter().map(|s| s.ase_hours.unwrap()).collect();
    assert_eq!(hours, vec![249, 250, 0, 250]);
    assert_eq!(m.spatial(None).unwrap().ase, Some(50.0));
}

#[test]
fn default_schedule_matches_the_weather_calendar() {
    let wea =
        solstice::weather::read_wea(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/weather/greensboro.wea")).unwrap();
    assert_eq!(wea.records.len(), 8760);
    let from_calendar = Occupancy::from_standard_times(wea.records.iter().map(|r| r.standard_time()), 8.0, 18.0);
    assert_eq!(from_calendar.occupied_hours(), 3650);
    assert_eq!(from_calendar, Occupancy::office_hours());
    // The same schedule as a Honeybee-style CSV file.
    let dir = temp_dir("schedule");
    let path = dir.join("occ.csv");
    let text: String = Occupancy::office_hours().flags().iter().map(|&o| if o { "1\n" } else { "0\n" }).collect();
    std::fs::write(&path, format!("schedule\n{text}")).unwrap();
    assert_eq!(Occupancy::read_csv(&path).unwrap(), from_calendar);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn streamed_metrics_equal_metrics_of_the_whole_matrix() {
    // 24 × 20 = 480 hours, occupied 8–18 every day; sky with night columns.
    let hours = 480;
    let occ = Occupancy::daily(hours, 8, 18).unwrap();
    let sky = random_sky(146, hours, 31);
    let dc = Matrix::from_vec(29, 146, 3, random(29 * 146 * 3, 37)).unwrap();
    // Scale so values straddle the thresholds.
    let dc = Matrix::from_vec(29, 146, 3, dc.data().iter().map(|v| v * 0.08).collect()).unwrap();
    let options = MetricsOptions::default();
    let whole = product::illuminance(&dc, &sky).unwrap();
    let mut a = MetricsAccumulator::new(29, &occ, options).unwrap();
    a.add_total(0..29, 0..hours, whole.data()).unwrap();
    a.add_direct(0..29, 0..hours, whole.data()).unwrap();
    let a = a.finish().unwrap();
    let prepared = PhotopicSky::new(&sky, 3, 37).unwrap();
    let mut b = MetricsAccumulator::new(29, &occ, options).unwrap();
    prepared.for_each_block(&dc, Some(8), |s, h, v| b.add_total(s, h, v)).unwrap();
    prepared.for_each_block(&dc, None, |s, h, v| b.add_direct(s, h, v)).unwrap();
    let b = b.finish().unwrap();
    assert_eq!(a, b);
    let da: Vec<f64> = a.sensors.iter().map(|s| s.da).collect();
    assert!(da.iter().any(|&d| d > 0.0 && d < 100.0), "the test should straddle the threshold: {da:?}");
}

#[test]
fn metrics_json_and_sensors_csv() {
    let m = metrics_of(&[vec![500.0; 8760], vec![50.0; 8760]], Some(&[vec![2000.0; 8760], vec![0.0; 8760]]));
    let j = m.to_json(None).unwrap();
    assert_eq!(j["sensors"], 2);
    assert_eq!(j["occupied_hours"], 3650);
    assert_eq!(j["sda"], 50.0);
    assert_eq!(j["ase"], 50.0);
    assert_eq!(j["da_mean"], 50.0);
    assert_eq!(j["udi"]["low"], 50.0);
    assert_eq!(j["udi"]["mid"], 50.0);
    assert_eq!(j["udi"]["up"], 0.0);
    assert_eq!(j["thresholds"]["da"], 300.0);
    assert_eq!(j["thresholds"]["ase_hours"], 250);
    assert!((j["cda_mean"].as_f64().unwrap() - (100.0 + 100.0 / 6.0) / 2.0).abs() < 1e-6);
    let mut csv = Vec::new();
    m.write_sensors_csv(&mut csv, Some(&[[1.0, 2.0, 0.8], [1.5, 2.0, 0.8]])).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "index,x,y,z,da,cda,ase_hours,udi_low,udi_mid,udi_up");
    assert_eq!(lines[1], "0,1,2,0.8,100.0000,100.0000,3650,0.0000,100.0000,0.0000");
    assert_eq!(lines[2], "1,1.5,2,0.8,0.0000,16.6667,0,100.0000,0.0000,0.0000");
    let mut csv = Vec::new();
    metrics_of(&[vec![0.0; 8760]], None).write_sensors_csv(&mut csv, None).unwrap();
    assert!(String::from_utf8(csv).unwrap().ends_with("\n0,,,,0.0000,0.0000,,100.0000,0.0000,0.0000\n"));
}

#[test]
fn annual_glare_from_dgps() {
    let occ = Occupancy::office_hours();
    // DGPs = 0.35 at Ev = (0.35 − 0.184)/6.22e-5 = 2668.81 lx.
    assert!((dgps(2668.81) - 0.35).abs() < 1e-6);
    let occupied: Vec<usize> = (0..8760).filter(|&h| occ.is_occupied(h)).collect();
    // 2 positions × 8 directions; position 0 direction 3 has 183 glare hours (5.01 %), position
    // 1's worst has 182 (4.99 %).
    let mut ev = vec![0.0f32; 16 * 8760];
    for &h in &occupied[..183] {
        ev[3 * 8760 + h] = 3000.0;
    }
    for &h in &occupied[..182] {
        ev[13 * 8760 + h] = 3000.0;
    }
    let mut acc = GlareAccumulator::new(16, &occ, AnnualGlareOptions::default()).unwrap();
    for h0 in (0..8760).step_by(1000) {
        let h1 = (h0 + 1000).min(8760);
        let block: Vec<f32> = (0..16).flat_map(|s| ev[s * 8760 + h0..s * 8760 + h1].to_vec()).collect();
        acc.add_ev(0..16, h0..h1, &block).unwrap();
    }
    let g = acc.finish().unwrap();
    let p = g.positions();
    assert_eq!((p[0].worst_direction, p[0].exceeds), (3, true));
    assert_eq!((p[1].worst_direction, p[1].exceeds), (5, false));
    assert_eq!(g.positions_exceeding_percent(), 50.0);
    let j = g.to_json();
    assert_eq!((j["positions"].as_u64(), j["dgp_threshold"].as_f64()), (Some(2), Some(0.35)));
    assert!(GlareAccumulator::new(12, &occ, AnnualGlareOptions::default()).is_err());
}

// ---------------------------------------------------------------------------------------------
// Against RADIANCE's dctimestep
// ---------------------------------------------------------------------------------------------

/// The pyradiance package directory (bin/ and lib/), or None to skip.
fn radiance() -> Option<PathBuf> {
    let dir = std::env::var("SOLSTICE_RADIANCE").map(PathBuf::from).unwrap_or_else(|_| {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/lib/python3.11/site-packages/pyradiance"))
    });
    if dir.join("bin/dctimestep").exists() {
        return Some(dir);
    }
    if std::env::var("SOLSTICE_REQUIRE_RADIANCE").as_deref() == Ok("1") {
        panic!("RADIANCE not found at {} (SOLSTICE_REQUIRE_RADIANCE=1)", dir.display());
    }
    eprintln!("skipping: RADIANCE (pyradiance) not installed; ./test.sh installs it");
    None
}

fn run_to_file(rad: &Path, name: &str, args: &[&str], out: &Path) {
    let result = Command::new(rad.join("bin").join(name))
        .args(args)
        .env("RAYPATH", format!(".:{}", rad.join("lib").display()))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {name}: {e}"));
    assert!(result.status.success(), "{name} {args:?} failed: {}", String::from_utf8_lossy(&result.stderr));
    std::fs::write(out, &result.stdout).unwrap();
}

#[test]
fn product_equals_dctimestep() {
    let Some(rad) = radiance() else { return };
    let dir = temp_dir("dctimestep");
    let wea = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/weather/greensboro.wea");
    let sky_path = dir.join("sky.mtx");
    run_to_file(&rad, "gendaymtx", &["-m", "1", "-of", wea], &sky_path);
    let sky = Matrix::read(&sky_path).unwrap();
    assert_eq!(sky.shape(), (146, 8760, 3));
    let dc = Matrix::from_vec(24, 146, 3, random(24 * 146 * 3, 41).iter().map(|v| v * 0.05).collect()).unwrap();
    let dc_path = dir.join("dc.mtx");
    dc.save(&dc_path, MatrixFormat::Float).unwrap();
    let (d, s) = (dc_path.to_str().unwrap(), sky_path.to_str().unwrap());
    let float_out = dir.join("out_float.mtx");
    run_to_file(&rad, "dctimestep", &["-of", d, s], &float_out);
    let ascii_out = dir.join("out_ascii.mtx");
    run_to_file(&rad, "dctimestep", &[d, s], &ascii_out);
    let theirs = Matrix::read(&float_out).unwrap();
    let theirs_ascii = Matrix::read(&ascii_out).unwrap();
    assert_eq!(theirs.shape(), (24, 8760, 3));
    assert_eq!(theirs_ascii.shape(), (24, 8760, 3));
    let ours = product::multiply(&dc, &sky).unwrap();
    let lux = product::illuminance(&dc, &sky).unwrap();
    let mut worst = 0.0f64;
    for sensor in 0..24 {
        for h in 0..8760 {
            let (t, a, o) = (theirs.get(sensor, h), theirs_ascii.get(sensor, h), ours.get(sensor, h));
            let mut e = 0.0;
            for c in 0..3 {
                // dctimestep sums in double and rounds once to float; our f32 sums of 146
                // non-negative terms are within a few ulps of that.
                let tol = 4e-6 * f64::from(t[c]).abs() + 1e-30;
                let diff = f64::from(o[c] - t[c]).abs();
                worst = worst.max(diff / (f64::from(t[c]).abs() + 1e-30));
                assert!(diff <= tol, "sensor {sensor} hour {h} channel {c}: {} vs dctimestep {}", o[c], t[c]);
                // Its ascii output is %.6e: 7 significant digits.
                assert!(f64::from(a[c] - t[c]).abs() <= 6e-7 * f64::from(t[c]).abs() + 1e-30);
                e += f64::from(PHOTOPIC_WEIGHTS[c]) * f64::from(t[c]);
            }
            let got = f64::from(lux.get(sensor, h)[0]);
            assert!((got - e).abs() <= 4e-6 * e + 1e-30, "lux sensor {sensor} hour {h}: {got} vs {e}");
        }
    }
    eprintln!("largest relative difference from dctimestep: {worst:.2e}");
    std::fs::remove_dir_all(&dir).ok();
}
