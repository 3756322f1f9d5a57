//! antimatter (m_clip.c semantics) against rtrace: a thick wall with an antimatter box cutting a
//! glazed opening, the cut faces shaded with the wall's material (tests/data/antimatter, made by
//! make_reference.sh: 8 independent rtrace runs per sensor). Every sensor within 2 % of rtrace's
//! mean; the 2 % also holds the noise of both estimates (each below 0.5 %, checked).

use crate::common;

use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/antimatter"))
}

/// Per sensor: mean and standard error of the reference runs.
fn reference() -> Vec<(f64, f64)> {
    common::repeats(&data().join("reference.txt"))
}

fn sensors() -> Vec<solstice::trace::sensors::Sensor> {
    common::sensor_points(&data().join("sensors.pts"))
}

#[test]
fn antimatter_window_against_rtrace() {
    let mut scene = Scene::new();
    scene.load(&data().join("window.rad")).unwrap();
    scene.load(&data().join("sky.rad")).unwrap();
    let prep = PreparedScene::new(&scene);
    assert!(prep.clip.is_some(), "the eraser's clip table");
    let refs = reference();
    let sensors = sensors();
    assert_eq!(refs.len(), sensors.len());
    let results = common::run(&prep, &sensors, &common::options(7, 0.004));
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let z = (r.lux - m) / (r.std_error_lux.powi(2) + se.powi(2)).sqrt();
        eprintln!(
            "sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} % (z {z:+.1})",
            r.lux,
            r.std_error_lux,
            100.0 * rel
        );
        assert!(*se < 0.005 * m && r.std_error_lux < 0.005 * r.lux, "sensor {i}: estimates too noisy for a 2 % test");
        if rel.abs() > 0.02 {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %)", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Without the eraser's cut faces (`void` first modifier) the reveals vanish: a ray aimed at the
/// sill sees the wall's inside, and the sunlit sill's light is gone. With `wall_mat` first, the
/// sill is a wall surface lit by the sun.
#[test]
fn cut_face_is_shaded_with_the_first_modifier() {
    use solstice::trace::integrator::{TraceSettings, Tracer};
    use solstice::trace::rng::Sampler;
    let text = std::fs::read_to_string(data().join("window.rad")).unwrap();
    let sky = std::fs::read_to_string(data().join("sky.rad")).unwrap();
    let radiance = |text: &str| {
        let prep = PreparedScene::new(&common::scene_from_text(&format!("{text}\n{sky}")));
        let settings = TraceSettings { max_diffuse_bounces: 0, ..TraceSettings::default() };
        let tracer = Tracer::new(&prep, &settings);
        let dir = glam::Vec3::new(0.0, 1.0, -1.0).normalize();
        let n = 4000;
        let origin = prep.accel.to_frame(glam::DVec3::new(2.0, 4.5, 1.7));
        let sum: f64 =
            (0..n).map(|i| common::lux_v(tracer.radiance_sample(origin, dir, &mut Sampler::new(3, 0, i)))).sum();
        sum / n as f64 / 179.0
    };
    let rtrace: Vec<f64> = std::fs::read_to_string(data().join("sill_ray.txt"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.trim().parse().unwrap())
        .collect();
    let cut = radiance(&text);
    // RADIANCE sees the sun as a point here (-dj 0), Solstice as a disc: 2 %.
    assert!((cut / rtrace[0] - 1.0).abs() < 0.02, "sill radiance {cut} vs rtrace {}", rtrace[0]);
    let voided = radiance(&text.replace("antimatter wall_eraser 1 wall_mat", "antimatter wall_eraser 2 void wall_mat"));
    // What is seen instead (the wall's inside, lit through the glass's reflection) is dim in both.
    assert!(
        voided < 0.2 * cut && rtrace[1] < 0.2 * rtrace[0],
        "void first modifier: {voided} vs {cut}, rtrace {rtrace:?}"
    );
}
