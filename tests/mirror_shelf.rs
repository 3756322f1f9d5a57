//! Mirrors as virtual sources (RADIANCE's -dr 1): an exterior light shelf with a mirror top
//! reflects the sun through the upper glazing onto the ceiling (tests/data/mirror_shelf, made by
//! make_reference.sh: rtrace -dr 1 -ab 12 -lr -12 -aa 0 -ad 16384, 8 repeats per sensor). Ceiling
//! sensors lit by the reflected sun, a work-plane sensor in direct sun and shaded ones: each within
//! 3 % of rtrace. Without virtual sources (rtrace -dr 0) the reflected-sun ceiling reads 15 times
//! less, so the test fails if the mirror's sun is lost or counted twice.

use crate::common;

use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mirror_shelf"))
}

fn reference(file: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(data().join(file)).expect("reference file");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| common::mean_se(&l.split_whitespace().map(|v| v.parse().unwrap()).collect::<Vec<f64>>()))
        .collect()
}

#[test]
fn mirror_light_shelf_lights_the_ceiling_as_rtrace_dr1() {
    let mut scene = Scene::new();
    scene.load(&data().join("shelf.rad")).unwrap();
    scene.load(&data().join("sky.rad")).unwrap();
    let prep = PreparedScene::new(&scene);
    assert_eq!(prep.mirrors.len(), 1, "one mirror plane");
    let sensors: Vec<_> = std::fs::read_to_string(data().join("sensors.pts"))
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            common::sensor([v[0], v[1], v[2]], [v[3], v[4], v[5]])
        })
        .collect();
    let refs = reference("reference_dr1.txt");
    let without = reference("reference_dr0.txt");
    assert_eq!(refs.len(), sensors.len());
    // The two ceiling sensors in the reflected sun: what -dr 1 adds is most of their light.
    for i in [0, 1] {
        assert!(refs[i].0 > 10.0 * without[i].0, "sensor {i}: the reference's reflected sun");
    }
    let results = common::run(&prep, &sensors, &common::options(11, 0.005));
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let z = (r.lux - m) / (r.std_error_lux.powi(2) + se.powi(2)).sqrt();
        eprintln!(
            "sensor {i}: solstice {:.1} ± {:.1}, rtrace -dr 1 {m:.1} ± {se:.1} (-dr 0 {:.1}): {:+.2} % (z {z:+.1})",
            r.lux,
            r.std_error_lux,
            without[i].0,
            100.0 * rel
        );
        assert!(*se < 0.005 * m && r.std_error_lux < 0.006 * r.lux, "sensor {i}: estimates too noisy for a 3 % test");
        if rel.abs() > 0.03 {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %)", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The same shelf whose mirror has an alternate material (`1 wall_mat`): every ray but those aimed
/// at the sun's image sees a diffuse shelf, the image still lights the ceiling (RADIANCE's
/// m_mirror). Against rtrace -dr 1 on the same scene (reference_alternate.txt), within 3 %.
#[test]
fn mirror_with_an_alternate_material_against_rtrace() {
    let text = std::fs::read_to_string(data().join("shelf.rad"))
        .unwrap()
        .replace("void mirror shelf_mirror 0 0 3", "void mirror shelf_mirror 1 wall_mat 0 3");
    let sky = std::fs::read_to_string(data().join("sky.rad")).unwrap();
    let (_, prep) = common::prepare(&format!("{text}\n{sky}"));
    assert_eq!(prep.mirrors.len(), 1);
    let sensors: Vec<_> = std::fs::read_to_string(data().join("sensors.pts"))
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            common::sensor([v[0], v[1], v[2]], [v[3], v[4], v[5]])
        })
        .collect();
    let refs = reference("reference_alternate.txt");
    let results = common::run(&prep, &sensors, &common::options(13, 0.005));
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        eprintln!(
            "alternate, sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} %",
            r.lux,
            r.std_error_lux,
            100.0 * rel
        );
        if rel.abs() > 0.03 {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %)", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
