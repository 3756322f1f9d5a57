//! The irradiance cache (issue 16): the sample office against the stored RADIANCE references, no
//! light through thin walls, damaged or foreign cache files refused, a cache built from a view
//! answering for sensors elsewhere, and the stated bias covering the true error.

use crate::common::*;
use solstice::ErrorKind;
use solstice::cache::fingerprint::scene_fingerprint;
use solstice::cache::placement::view_rays;
use solstice::cache::sensors::{cached_sensor_values, compute_sensors_cached};
use solstice::cache::{CacheOptions, IrradianceCache, RadiusRule, build_cache, file};
use solstice::image::view::View;
use solstice::points::parse_points;
use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use solstice::trace::sensors::{Sensor, SensorOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read_values(p: &Path) -> Vec<f64> {
    std::fs::read_to_string(p).unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect()
}

fn office(sky: &str) -> (Scene, PreparedScene, Vec<Sensor>) {
    office_with(&["materials.rad", "office.rad", &format!("sky_{sky}.rad")])
}

/// The sample office's files `files` (in samples/office) and its 160 sensors.
fn office_with(files: &[&str]) -> (Scene, PreparedScene, Vec<Sensor>) {
    let dir = root().join("samples/office");
    let mut scene = Scene::new();
    for &f in files {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    let pts = dir.join("grid.pts");
    let sensors = parse_points(&std::fs::read_to_string(&pts).unwrap(), &pts.display().to_string()).unwrap();
    let prep = PreparedScene::new(&scene);
    (scene, prep, sensors)
}

/// The office reference as in tests/office.rs: mean of the two `-as 0` runs, |a − b|/2 as SE.
/// `case`: the sky, or `blinds_clear` (make_reference_blinds.sh).
fn office_reference(case: &str) -> Vec<(f64, f64)> {
    two_run_reference(&root().join("tests/data/office"), &format!("ref_as0_{case}"))
}

/// Mean of the runs `NAME.txt` and `NAME_rev.txt` in `dir`, with |a − b|/2 as its SE.
fn two_run_reference(dir: &Path, name: &str) -> Vec<(f64, f64)> {
    let a = read_values(&dir.join(format!("{name}.txt")));
    let b = read_values(&dir.join(format!("{name}_rev.txt")));
    a.iter().zip(&b).map(|(x, y)| ((x + y) / 2.0, (x - y).abs() / 2.0)).collect()
}

fn build(
    scene: &Scene,
    prep: &PreparedScene,
    sensors: &[Sensor],
    rays: &[(glam::DVec3, glam::DVec3)],
    o: &CacheOptions,
) -> IrradianceCache {
    build_cache(prep, scene_fingerprint(scene), sensors, rays, o, &mut |_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("cache build: {}", e.message))
}

fn check_office(sky: &str) {
    let (scene, prep, sensors) = office(sky);
    check_cached(sky, &scene, &prep, &sensors, &office_reference(sky), None, &issue_cache_options());
}

/// The cache the issue's sensor figures are measured with (the dynamic placement).
fn issue_cache_options() -> CacheOptions {
    CacheOptions { seed: 7, ..CacheOptions::default() }
}

/// 2 % sampling error, so that the 3 % RMS criterion measures the cache more than the noise.
fn issue_sensor_options() -> SensorOptions {
    SensorOptions { seed: 2024, target_error: 0.02, ..SensorOptions::default() }
}

/// Errors of sensor values against a reference, over the sensors above 50 lx.
struct Figures {
    /// Mean relative error and its standard error (noise of both sides).
    bias: f64,
    bias_se: f64,
    /// RMS relative error, raw and with the mean noise variance removed.
    rms: f64,
    rms_corrected: f64,
    /// The worst sensor's relative error beyond 2 combined standard errors.
    worst: f64,
    used: usize,
}

fn figures(values: &[solstice::trace::sensors::SensorResult], refs: &[(f64, f64)]) -> Figures {
    let (mut rel, mut noise2, mut worst) = (Vec::new(), Vec::new(), 0.0f64);
    for (x, (m, se)) in values.iter().zip(refs) {
        if *m <= 50.0 {
            continue;
        }
        rel.push((x.lux - m) / m);
        noise2.push((se / m).powi(2) + (x.std_error_lux / m).powi(2));
        let noise = (se * se + x.std_error_lux.powi(2)).sqrt();
        worst = worst.max(((x.lux - m).abs() - 2.0 * noise).max(0.0) / m);
    }
    let n = rel.len() as f64;
    let rms = (rel.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let mean_noise2 = noise2.iter().sum::<f64>() / n;
    Figures {
        bias: rel.iter().sum::<f64>() / n,
        bias_se: noise2.iter().sum::<f64>().sqrt() / n,
        rms,
        rms_corrected: (rms * rms - mean_noise2).max(0.0).sqrt(),
        worst,
        used: rel.len(),
    }
}

/// The issue's sensor figures for a cache built for `sensors` with `o`: mean bias within 1.5 %,
/// the stated bias agreeing with the measured one and covering ≥ 90 % of the sensors, and either
/// (`per_sensor` None) the RMS error within 3 % or every sensor within `per_sensor` relative
/// error beyond 2 combined standard errors (the blinds case, whose reference is noisier).
/// Returns the cache's record count and the figures.
fn check_cached(
    sky: &str,
    scene: &Scene,
    prep: &PreparedScene,
    sensors: &[Sensor],
    refs: &[(f64, f64)],
    per_sensor: Option<f64>,
    o: &CacheOptions,
) -> (usize, Figures) {
    let t0 = Instant::now();
    let cache = build(scene, prep, sensors, &[], o);
    let t_build = t0.elapsed();
    let info = cache.info();
    let so = issue_sensor_options();
    let t1 = Instant::now();
    let (res, val) = compute_sensors_cached(prep, scene_fingerprint(scene), &cache, sensors, &so, 24).unwrap();
    let t_sensors = t1.elapsed();
    let values: Vec<_> = res.iter().map(|r| r.result.clone()).collect();
    let f = figures(&values, refs);
    let (mut covered, mut used) = (0usize, 0usize);
    for (r, (m, se)) in res.iter().zip(refs) {
        if *m <= 50.0 {
            continue;
        }
        used += 1;
        let x = &r.result;
        // The stated bias covers the true error: within bias ± 2 of the combined standard errors.
        let total_se = (r.cache_bias_std_error.powi(2) + x.std_error_lux.powi(2) + se * se).sqrt();
        if ((x.lux - m) - r.cache_bias).abs() <= 2.0 * total_se {
            covered += 1;
        }
    }
    let samples: u64 = res.iter().map(|r| r.result.samples as u64).sum();
    println!(
        "cache office {sky}: {} records {:?}, build {:.2} s, sensors {:.2} s ({} samples)",
        info.records,
        info.records_per_level,
        t_build.as_secs_f64(),
        t_sensors.as_secs_f64(),
        samples
    );
    println!(
        "cache office {sky}: bias {:+.2} % (± {:.2} %), RMS {:.2} % raw, {:.2} % noise removed; stated bias {:+.2} % ± {:.2} % (scatter {:.2} %, {} of {} validated); covered {covered}/{used}",
        100.0 * f.bias,
        100.0 * f.bias_se,
        100.0 * f.rms,
        100.0 * f.rms_corrected,
        100.0 * val.relative_bias,
        100.0 * val.relative_bias_std_error,
        100.0 * val.relative_scatter,
        val.used,
        val.drawn
    );
    let (bias, bias_se) = (f.bias, f.bias_se);
    assert!(bias.abs() <= 0.015 + 3.0 * bias_se, "office {sky}: mean bias {:+.2} % exceeds 1.5 %", 100.0 * bias);
    if per_sensor.is_none() {
        assert!(f.rms <= 0.03, "office {sky}: RMS relative error {:.2} % exceeds 3 %", 100.0 * f.rms);
    }
    // The stated mean bias agrees with the measured one (both with their standard errors).
    let z = (bias - val.relative_bias) / (bias_se.powi(2) + val.relative_bias_std_error.powi(2)).sqrt();
    assert!(
        z.abs() <= 3.0,
        "office {sky}: stated bias {:+.2} % vs measured {:+.2} % (z {z:.1})",
        100.0 * val.relative_bias,
        100.0 * bias
    );
    assert!(covered as f64 >= 0.9 * used as f64, "office {sky}: stated bias covers only {covered} of {used} sensors");
    println!("cache office {sky}: worst sensor {:.2} % beyond 2 combined SE", 100.0 * f.worst);
    if let Some(limit) = per_sensor {
        assert!(f.worst <= limit, "office {sky}: a sensor is {:.2} % off (beyond 2 SE)", 100.0 * f.worst);
    }
    (info.records, f)
}

/// A fixed-size (k-means) cache's figures on the office files `files`, `k` records per level.
fn fixed_figures(files: &[&str], case: &str, k: u32) -> (IrradianceCache, Figures) {
    let (scene, prep, sensors) = office_with(files);
    let o = CacheOptions { fixed_records: Some(k), ..issue_cache_options() };
    let t0 = Instant::now();
    let cache = build(&scene, &prep, &sensors, &[], &o);
    let t_build = t0.elapsed();
    let values =
        cached_sensor_values(&prep, scene_fingerprint(&scene), &cache, &sensors, &issue_sensor_options()).unwrap();
    let f = figures(&values, &office_reference(case));
    println!(
        "fixed cache {case}, {k} per level: {} records {:?}, build {:.2} s: bias {:+.2} % (± {:.2} %), RMS {:.2} % ({:.2} % noise removed), worst sensor {:.2} % beyond 2 SE ({} sensors)",
        cache.records.len(),
        cache.info().records_per_level,
        t_build.as_secs_f64(),
        100.0 * f.bias,
        100.0 * f.bias_se,
        100.0 * f.rms,
        100.0 * f.rms_corrected,
        100.0 * f.worst,
        f.used
    );
    (cache, f)
}

#[test]
fn office_clear_within_issue_tolerances() {
    check_office("clear");
}

/// The geometric Hessian radii (`--radii hessian`, elliptical records) on the same case: the same
/// tolerances, with records that are ellipses shortened towards near surfaces. Their figures
/// against the split sphere's: BENCHMARKS.md §9, "Record radii".
#[test]
fn office_clear_with_hessian_radii_within_issue_tolerances() {
    let (scene, prep, sensors) = office("clear");
    let o = CacheOptions { radii: RadiusRule::Hessian, ..issue_cache_options() };
    check_cached("clear, Hessian radii", &scene, &prep, &sensors, &office_reference("clear"), None, &o);
    let cache = build(&scene, &prep, &sensors, &[], &CacheOptions { bounces: 1, ..o });
    let elongated = cache.records.iter().filter(|r| r.radii[1] > 1.2 * r.radii[0]).count();
    // 84 of 1,115 first-level records (seed 7); the split sphere makes none.
    assert!(
        elongated * 20 >= cache.records.len(),
        "{elongated} of {} records are ellipses longer than 1.2:1",
        cache.records.len()
    );
    for r in &cache.records {
        assert!(r.axis.dot(r.normal).abs() < 1e-3 && r.radii[0] <= r.radii[1], "{r:?}");
    }
}

#[test]
fn office_overcast_within_issue_tolerances() {
    check_office("overcast");
}

/// The office with its exterior blinds (thin slats 8 cm apart in front of the window) under the
/// clear sky: the issue's "within 5 % per sensor", against make_reference_blinds.sh's reference.
/// Beside it, the fixed-size comparison mode. MEASURED, AGAINST THE ISSUE'S EXPECTATION: with as
/// many records as the dynamic cache (6,933 against 6,865) it passes the 5 % too (worst 3.38 %,
/// bias +0.03 %; the dynamic one 3.71 %, +0.82 %); it fails only at a small count (100 per level:
/// worst 12.4 %), where a dynamic cache of that size (`-aa 0.4`: 747 records, worst 20.5 %) fails
/// as well. The test pins both figures (BENCHMARKS.md §9, "Fixed-size cache").
#[test]
fn office_with_blinds_within_issue_tolerances() {
    let files = ["materials.rad", "office.rad", "blinds.rad", "sky_clear.rad"];
    let (scene, prep, sensors) = office_with(&files);
    let refs = office_reference("blinds_clear");
    let (dynamic_records, _) =
        check_cached("blinds_clear", &scene, &prep, &sensors, &refs, Some(0.05), &issue_cache_options());
    // k-means with the dynamic cache's record count over the same levels (2 % more, for the few
    // representatives on seams that get no record).
    let levels = issue_cache_options().bounces as usize;
    let k = (dynamic_records * 102 / 100).div_ceil(levels) as u32;
    let (fixed, f) = fixed_figures(&files, "blinds_clear", k);
    assert!(
        fixed.records.len() >= dynamic_records,
        "fixed cache has {} records, fewer than the dynamic cache's {dynamic_records}: not a fair comparison",
        fixed.records.len()
    );
    assert!(f.bias.abs() <= 0.03 && f.worst <= 0.08, "fixed cache at {k} per level on the blinds: not a working cache");
    // Where the fixed count is too small for the blinds.
    let (_, small) = fixed_figures(&files, "blinds_clear", 100);
    assert!(small.worst > 0.05, "100 records per level pass the blinds' 5 % (worst {:.2} %)", 100.0 * small.worst);
}

/// The fixed-size comparison mode on the plain office, clear sky: a working cache (bias and RMS
/// within a few per cent), with its record count as asked.
#[test]
fn fixed_size_cache_on_the_office_within_sensible_bounds() {
    let k = 500;
    let (cache, f) = fixed_figures(&["materials.rad", "office.rad", "sky_clear.rad"], "clear", k);
    let per_level = cache.info().records_per_level;
    assert!(per_level.iter().all(|&n| n as u32 <= k), "a level has more than {k} records: {per_level:?}");
    assert!(per_level[0] as u32 >= k * 9 / 10, "level 1 has {} of {k} records", per_level[0]);
    assert!(f.bias.abs() <= 0.05 + 3.0 * f.bias_se, "fixed cache on the office: bias {:+.2} %", 100.0 * f.bias);
    assert!(f.rms <= 0.08, "fixed cache on the office: RMS {:.2} %", 100.0 * f.rms);
}

/// A 10 m deep side-lit room (tests/data/deep_room, reference by its make_reference.sh) under the
/// clear sky: light at the back arrives after several bounces, where records read each other's
/// errors most. The office's criteria (mean bias 1.5 %, RMS 3 %, stated bias covering ≥ 90 %).
#[test]
fn deep_room_within_issue_tolerances() {
    let dir = root().join("tests/data/deep_room");
    let office = root().join("samples/office");
    let mut scene = Scene::new();
    for f in [office.join("materials.rad"), dir.join("room.rad"), office.join("sky_clear.rad")] {
        scene.load(&f).unwrap_or_else(|e| panic!("{}: {}", f.display(), e.message));
    }
    let pts = dir.join("grid.pts");
    let sensors = parse_points(&std::fs::read_to_string(&pts).unwrap(), &pts.display().to_string()).unwrap();
    let prep = PreparedScene::new(&scene);
    check_cached(
        "deep_room",
        &scene,
        &prep,
        &sensors,
        &two_run_reference(&dir, "ref_clear"),
        None,
        &issue_cache_options(),
    );
}

/// A lit box open to a uniform sky at the top, and a closed box beside it behind a 1 cm gap
/// (the two walls 1 cm apart, floors coplanar): records on the lit floor next to the wall are
/// the ones that could leak.
fn two_boxes() -> String {
    let mut s = String::from("void plastic grey\n0\n0\n5 0.6 0.6 0.6 0 0\n");
    s += &uniform_sky(10.0, 2.0);
    let (x0, x1, y1, h) = (0.0, 2.0, 2.0, 2.0);
    // Lit box: floor and four walls, no ceiling.
    s += &polygon("grey", "a_floor", &[[x0, 0.0, 0.0], [x1, 0.0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]]);
    s += &polygon("grey", "a_w0", &[[x0, 0.0, 0.0], [x0, y1, 0.0], [x0, y1, h], [x0, 0.0, h]]);
    s += &polygon("grey", "a_w1", &[[x1, 0.0, 0.0], [x1, 0.0, h], [x1, y1, h], [x1, y1, 0.0]]);
    s += &polygon("grey", "a_w2", &[[x0, 0.0, 0.0], [x0, 0.0, h], [x1, 0.0, h], [x1, 0.0, 0.0]]);
    s += &polygon("grey", "a_w3", &[[x0, y1, 0.0], [x1, y1, 0.0], [x1, y1, h], [x0, y1, h]]);
    // Closed box 1 cm further along x.
    s += &box_inward("grey", "b", [x1 + 0.01, 0.0, 0.0], [x1 + 2.01, y1, h]);
    s
}

fn box_sensors() -> Vec<Sensor> {
    let mut v = Vec::new();
    for k in 0..8 {
        let y = 0.2 + 0.2 * k as f64;
        // Lit side, close to the shared wall, and the closed side just across it.
        v.push(sensor([1.9, y, 0.05], [0.0, 0.0, 1.0]));
        v.push(sensor([1.0, y, 0.8], [0.0, 0.0, 1.0]));
        v.push(sensor([2.03, y, 0.02], [0.0, 0.0, 1.0]));
        v.push(sensor([2.5, y, 0.8], [-1.0, 0.0, 0.0]));
    }
    v
}

#[test]
fn no_light_through_a_thin_wall() {
    let text = two_boxes();
    let (scene, prep) = prepare(&text);
    let sensors = box_sensors();
    let o = CacheOptions { seed: 3, gather_samples: 256, ..CacheOptions::default() };
    let cache = build(&scene, &prep, &sensors, &[], &o);
    let so = SensorOptions { seed: 5, min_samples: 256, ..SensorOptions::default() };
    let res = cached_sensor_values(&prep, scene_fingerprint(&scene), &cache, &sensors, &so).unwrap();
    // Records of the lit floor lie within a valid radius of the closed box's floor sensors.
    // (Record positions are in the scene frame: world = accel.center + position.)
    let world_x = |r: &solstice::cache::Record| prep.accel.center.x + r.position.x as f64;
    let near = cache
        .records
        .iter()
        .filter(|r| (1.7..2.0).contains(&world_x(r)) && r.normal.z > 0.9 && r.irradiance.x > 0.0)
        .count();
    assert!(near > 0, "no lit records next to the wall: the test would not test anything");
    let traced = run(&prep, &sensors, &so);
    let dark: Vec<(f64, f64)> = sensors
        .iter()
        .zip(&res)
        .zip(&traced)
        .filter(|((s, _), _)| s.position.x > 2.0)
        .map(|((_, c), t)| (c.lux, t.lux))
        .collect();
    println!("thin wall: closed-box sensors (cached, path traced) lx: {dark:?}");
    // The issue asks for 0 lx. Before the accelerator's traversal backoff (src/accel, BACKOFF), path
    // vertices within 0.1 mm of a wall saw through it and the cache spread that light (0.006-0.09
    // lx here). Seeds 3, 4 and 6 now read exactly 0; seed 5 reads up to 5e-7 lx (1e-10 of the lit
    // side) from one gather path in ~10^6, a hit point rounded past a box edge. A record lending its
    // light through the wall would give hundreds of lux.
    let lit = res.iter().zip(&sensors).filter(|(_, s)| s.position.x < 2.0).map(|(r, _)| r.lux).sum::<f64>() / 16.0;
    for (i, (s, r)) in sensors.iter().zip(&res).enumerate() {
        if s.position.x > 2.0 {
            assert_eq!(traced[i].lux, 0.0, "sensor {i} in the closed box: path tracing reads {} lx", traced[i].lux);
            assert!(r.lux <= 1e-6, "sensor {i} in the closed box reads {} lx (lit side {lit:.0} lx)", r.lux);
        } else {
            assert!(r.lux > 100.0, "sensor {i} in the lit box reads only {} lx", r.lux);
        }
    }
}

#[test]
fn same_cache_and_results_on_one_and_two_threads() {
    let (scene, prep) = prepare(&two_boxes());
    let sensors = box_sensors();
    let o = CacheOptions { seed: 11, gather_samples: 64, ..CacheOptions::default() };
    let so = SensorOptions { seed: 2, min_samples: 64, ..SensorOptions::default() };
    let fp = scene_fingerprint(&scene);
    let run = |threads: usize, o: &CacheOptions| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let c = build(&scene, &prep, &sensors, &[], o);
            let r = cached_sensor_values(&prep, fp, &c, &sensors, &so).unwrap();
            (c.records, r.iter().map(|x| (x.lux, x.samples)).collect::<Vec<_>>())
        })
    };
    let (r1, s1) = run(1, &o);
    let (r2, s2) = run(2, &o);
    assert!(!r1.is_empty());
    assert_eq!(r1, r2);
    assert_eq!(s1, s2);
    // The fixed-size comparison mode too (k-means assignment runs in parallel).
    let fixed = CacheOptions { fixed_records: Some(40), ..o.clone() };
    let (f1, t1) = run(1, &fixed);
    let (f2, t2) = run(2, &fixed);
    assert!(!f1.is_empty() && f1.len() <= 40 * fixed.bounces as usize);
    assert_eq!(f1, f2);
    assert_eq!(t1, t2);
}

#[test]
fn damaged_or_foreign_cache_files_are_refused() {
    let (scene, prep) = prepare(&two_boxes());
    let sensors = box_sensors();
    let o = CacheOptions { seed: 1, gather_samples: 16, min_gather_samples: 16, bounces: 2, ..CacheOptions::default() };
    let cache = build(&scene, &prep, &sensors, &[], &o);
    let dir = std::env::temp_dir().join(format!("solstice-cache-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("boxes.cache");
    file::save(&cache, &path).unwrap();
    let fp = scene_fingerprint(&scene);
    let back = file::load(&path, Some(fp)).unwrap();
    assert_eq!(back.records, cache.records);
    // Another scene: the same boxes with a darker grey.
    let other = scene_from_text(&two_boxes().replace("5 0.6 0.6 0.6", "5 0.5 0.5 0.5"));
    let e = file::load(&path, Some(scene_fingerprint(&other))).unwrap_err();
    assert_eq!(e.kind, ErrorKind::SceneMismatch, "{}", e.message);
    assert!(e.message.contains("another scene"), "{}", e.message);
    let e = cached_sensor_values(&prep, scene_fingerprint(&other), &cache, &sensors, &SensorOptions::default())
        .unwrap_err();
    assert_eq!(e.kind, ErrorKind::SceneMismatch);
    // Truncated.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = file::load(&path, Some(fp)).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Parse);
    assert!(e.message.contains("truncated") && e.message.contains("boxes.cache"), "{}", e.message);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cache_from_a_view_answers_for_sensors_elsewhere() {
    let (scene, prep, sensors) = office("overcast");
    let refs = office_reference("overcast");
    let mut view = View::default();
    view.apply_view_file(&root().join("samples/office/views/desk.vf").display().to_string()).unwrap();
    let rays = view_rays(&view, 48).unwrap();
    let cache = build(&scene, &prep, &[], &rays, &CacheOptions { seed: 9, ..CacheOptions::default() });
    // The back half of the grid: sensors the view's records were not placed for.
    let pick: Vec<usize> = (0..sensors.len()).filter(|&i| i % 2 == 0).collect();
    let sub: Vec<Sensor> = pick.iter().map(|&i| sensors[i]).collect();
    let so = SensorOptions { seed: 77, ..SensorOptions::default() };
    let (res, val) = compute_sensors_cached(&prep, scene_fingerprint(&scene), &cache, &sub, &so, 16).unwrap();
    let (mut rel, mut noise2, mut covered) = (Vec::new(), Vec::new(), 0usize);
    for (r, &i) in res.iter().zip(&pick) {
        let (m, se) = refs[i];
        if m <= 50.0 {
            continue;
        }
        rel.push((r.result.lux - m) / m);
        noise2.push((se / m).powi(2) + (r.result.std_error_lux / m).powi(2));
        let total = (r.cache_bias_std_error.powi(2) + r.result.std_error_lux.powi(2) + se * se).sqrt();
        covered += (((r.result.lux - m) - r.cache_bias).abs() <= 2.0 * total) as usize;
    }
    let n = rel.len() as f64;
    let bias = rel.iter().sum::<f64>() / n;
    let bias_se = noise2.iter().sum::<f64>().sqrt() / n;
    println!(
        "cache from desk view: {} records, {} sensors: bias {:+.2} % (± {:.2} %), stated {:+.2} % ± {:.2} %, covered {covered}/{}",
        cache.records.len(),
        rel.len(),
        100.0 * bias,
        100.0 * bias_se,
        100.0 * val.relative_bias,
        100.0 * val.relative_bias_std_error,
        rel.len()
    );
    assert!(bias.abs() <= 0.015 + 3.0 * bias_se, "view-built cache: bias {:+.2} %", 100.0 * bias);
    let z = (bias - val.relative_bias) / (bias_se.powi(2) + val.relative_bias_std_error.powi(2)).sqrt();
    assert!(z.abs() <= 3.0, "stated bias {:+.2} % vs measured {:+.2} %", 100.0 * val.relative_bias, 100.0 * bias);
    assert!(covered as f64 >= 0.9 * n, "stated bias covers {covered} of {n}");
}
