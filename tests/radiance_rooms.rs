//! The rooms of RADIANCE's own test scenes, `test/renders/mirror.rif` and `glass.rif`, against
//! rtrace (issue 18: "the mirror.rif and glass.rif rooms' sensors must agree with rtrace where their
//! materials are supported"). tests/data/radiance_rooms holds the rooms written anew (nothing of
//! RADIANCE's files is copied), without the parts Solstice cannot read yet (mirror.rif's dielectric
//! bubble, glass.rif's mixfunc torus, the sky's picture pattern), and the references made by
//! make_reference.sh (rtrace -ab 12 -lr -12 -lw 1e-5 -aa 0 -as 0 -ad 4096, 8 repeats per sensor).
//!
//! The mirror room is lit through a round antimatter portal with a glass pane by a uniform western
//! sky and a sun just above the horizon, whose light a wall mirror (with a pink plastic alternate)
//! throws onto the room's east cap: rtrace -dr 1 there reads twice -dr 0, so a lost or doubled
//! virtual sun fails the test. 87 sensors on the floor, walls and ceiling, none in a penumbra of
//! the direct or the reflected sun (rtrace's default -dj 0 sees the sun as a point: reference.md).

use crate::common;

use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use solstice::trace::sensors::Sensor;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/radiance_rooms"))
}

fn reference(file: &str) -> Vec<(f64, f64)> {
    common::repeats(&data().join(file))
}

fn sensors(file: &str) -> Vec<Sensor> {
    common::sensor_points(&data().join(file))
}

fn room(files: &[&str]) -> PreparedScene {
    let mut scene = Scene::new();
    for f in files {
        scene.load(&data().join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    PreparedScene::new(&scene)
}

/// Each sensor within 3 % of rtrace or 3 combined standard errors of it, and the room's
/// inverse-variance weighted mean difference within 1 %. Returns Solstice's lux per sensor.
fn compare(what: &str, prep: &PreparedScene, sensors: &str, refs: &[(f64, f64)], seed: u32) -> Vec<f64> {
    let sensors = self::sensors(sensors);
    assert_eq!(refs.len(), sensors.len(), "{what}: one reference line per sensor");
    let results = common::run(prep, &sensors, &common::options(seed, 0.02));
    let mut failures = Vec::new();
    let (mut sum_w, mut sum_wd) = (0.0, 0.0);
    for (i, (r, (m, se))) in results.iter().zip(refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let rel_se = ((r.std_error_lux / m).powi(2) + (se * r.lux / (m * m)).powi(2)).sqrt();
        let z = rel / rel_se;
        eprintln!(
            "{what} sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} % (z {z:+.1})",
            r.lux,
            r.std_error_lux,
            100.0 * rel
        );
        if rel.abs() > 0.03 && z.abs() > 3.0 {
            failures.push(format!(
                "{what} sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %, z {z:+.1})",
                r.lux,
                100.0 * rel
            ));
        }
        let w = rel_se.powi(-2);
        sum_w += w;
        sum_wd += w * rel;
    }
    let (bias, bias_se) = (sum_wd / sum_w, sum_w.powf(-0.5));
    eprintln!("{what}: weighted mean difference {:+.2} % ± {:.2} %", 100.0 * bias, 100.0 * bias_se);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(bias.abs() < 0.01, "{what}: mean difference {:+.2} % ± {:.2} %", 100.0 * bias, 100.0 * bias_se);
    results.iter().map(|r| r.lux).collect()
}

#[test]
fn mirror_rif_room_against_rtrace_dr1() {
    let prep = room(&["room.rad", "mirror_end.rad"]);
    assert_eq!(prep.mirrors.len(), 1, "the wall mirror is one virtual-source plane");
    let refs = reference("mirror_dr1.txt");
    let without = reference("mirror_dr0.txt");
    // The cap sensors in the mirror's sun patch (y 3.5–4.2 m, z 1–2): -dr 1 adds half their light.
    let lit: Vec<usize> = (0..refs.len()).filter(|&i| refs[i].0 > 1.5 * without[i].0).collect();
    assert!(lit.len() >= 5, "the reference's reflected sun reaches {} sensors", lit.len());
    let lux = compare("mirror room", &prep, "mirror_sensors.pts", &refs, 5);
    for i in lit {
        assert!(lux[i] > 1.5 * without[i].0, "sensor {i}: the mirror's sun is missing ({:.0} lux)", lux[i]);
    }
}

#[test]
fn glass_rif_room_against_rtrace() {
    let prep = room(&["room.rad", "glass_end.rad"]);
    compare("glass room", &prep, "glass_sensors.pts", &reference("glass.txt"), 7);
}
