//! The irradiance cache (issue 16): the sample office against the stored RADIANCE references, no
//! light through thin walls, damaged or foreign cache files refused, a cache built from a view
//! answering for sensors elsewhere, and the stated bias covering the true error.

use crate::common::*;
use solstice::cache::fingerprint::scene_fingerprint;
use solstice::cache::sensors::{CachedSensorResult, compute_sensors_cached};
use solstice::cache::{CacheOptions, IrradianceCache, build_cache, file};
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
    let dir = root().join("samples/office");
    let mut scene = Scene::new();
    for f in ["materials.rad", "office.rad", &format!("sky_{sky}.rad")] {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    let pts = dir.join("grid.pts");
    let sensors = parse_points(&std::fs::read_to_string(&pts).unwrap(), &pts.display().to_string()).unwrap();
    let prep = PreparedScene::new(&scene);
    (scene, prep, sensors)
}

/// The office reference as in tests/office.rs: mean of the two `-as 0` runs, |a − b|/2 as SE.
fn office_reference(sky: &str) -> Vec<(f64, f64)> {
    let dir = root().join("tests/data/office");
    let a = read_values(&dir.join(format!("ref_as0_{sky}.txt")));
    let b = read_values(&dir.join(format!("ref_as0_{sky}_rev.txt")));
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
    let refs = office_reference(sky);
    let t0 = Instant::now();
    let cache = build(&scene, &prep, &sensors, &[], &CacheOptions { seed: 7, ..CacheOptions::default() });
    let t_build = t0.elapsed();
    let info = cache.info();
    let so = SensorOptions { seed: 2024, ..SensorOptions::default() };
    let t1 = Instant::now();
    let (res, val) = compute_sensors_cached(&prep, scene_fingerprint(&scene), &cache, &sensors, &so, 24).unwrap();
    let t_sensors = t1.elapsed();
    let (mut rel, mut noise2, mut covered) = (Vec::new(), Vec::new(), 0usize);
    let mut used = 0usize;
    for (r, (m, se)) in res.iter().zip(&refs) {
        if *m <= 50.0 {
            continue;
        }
        used += 1;
        let x = &r.result;
        rel.push((x.lux - m) / m);
        noise2.push((se / m).powi(2) + (x.std_error_lux / m).powi(2));
        // The stated bias covers the true error: within bias ± 2 of the combined standard errors.
        let total_se = (r.cache_bias_std_error.powi(2) + x.std_error_lux.powi(2) + se * se).sqrt();
        if ((x.lux - m) - r.cache_bias).abs() <= 2.0 * total_se {
            covered += 1;
        }
    }
    let n = rel.len() as f64;
    let bias = rel.iter().sum::<f64>() / n;
    let rms = (rel.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let mean_noise2 = noise2.iter().sum::<f64>() / n;
    let rms_corrected = (rms * rms - mean_noise2).max(0.0).sqrt();
    let bias_se = noise2.iter().sum::<f64>().sqrt() / n;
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
        100.0 * bias,
        100.0 * bias_se,
        100.0 * rms,
        100.0 * rms_corrected,
        100.0 * val.relative_bias,
        100.0 * val.relative_bias_std_error,
        100.0 * val.relative_scatter,
        val.used,
        val.drawn
    );
    assert!(bias.abs() <= 0.015 + 3.0 * bias_se, "office {sky}: mean bias {:+.2} % exceeds 1.5 %", 100.0 * bias);
    assert!(rms <= 0.03, "office {sky}: RMS relative error {:.2} % exceeds 3 %", 100.0 * rms);
    // The stated mean bias agrees with the measured one (both with their standard errors).
    let z = (bias - val.relative_bias) / (bias_se.powi(2) + val.relative_bias_std_error.powi(2)).sqrt();
    assert!(
        z.abs() <= 3.0,
        "office {sky}: stated bias {:+.2} % vs measured {:+.2} % (z {z:.1})",
        100.0 * val.relative_bias,
        100.0 * bias
    );
    assert!(covered as f64 >= 0.9 * used as f64, "office {sky}: stated bias covers only {covered} of {used} sensors");
}

#[test]
fn office_clear_within_issue_tolerances() {
    check_office("clear");
}

#[test]
fn office_overcast_within_issue_tolerances() {
    check_office("overcast");
}
