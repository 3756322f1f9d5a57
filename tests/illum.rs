//! illum (mkillum's secondary sources, m_light.c semantics) against rtrace: a room with one glazed
//! window whose pane mkillum turned into an illum with the glass as its alternate material
//! (tests/data/illum, made by make_reference.sh: 16 rtrace runs per sensor, CIE clear sky with
//! sun and CIE overcast). Every sensor within 3 % of rtrace's mean or 3 combined standard errors;
//! view rays that look at the window see the sky and ground through the alternate glass, not the
//! illum's radiance; and the illum'd room agrees with the original room (the illum brings in the
//! window's light) within what mkillum's diffuse (`d=0`) assumption allows.

use crate::common;

use solstice::scene::Scene;
use solstice::trace::integrator::{PreparedScene, TraceSettings, Tracer};
use solstice::trace::rng::Sampler;
use solstice::trace::sensors::{Sensor, SensorResult};
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/illum"))
}

/// Per line of `file` (comments skipped): mean and standard error of its repeats.
fn repeats(file: &str) -> Vec<(f64, f64)> {
    common::repeats(&data().join(file))
}

/// Lines of six numbers: sensors (position, direction) or view rays (origin, direction).
fn six(file: &str) -> Vec<[f64; 6]> {
    let text = std::fs::read_to_string(data().join(file)).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect()
}

fn sensors() -> Vec<Sensor> {
    common::sensor_points(&data().join("sensors.pts"))
}

fn load(files: &[&str]) -> PreparedScene {
    let mut scene = Scene::new();
    for f in files {
        scene.load(&data().join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    PreparedScene::new(&scene)
}

/// The illum'd room under `sky` at the sensors, to 0.4 % standard error.
fn illum_room(sky: &str) -> Vec<SensorResult> {
    let prep = load(&["room.rad", &format!("illum_{sky}.rad"), &format!("sky_{sky}.rad")]);
    assert!(prep.lights.is_some(), "the illum is sampled as a source");
    common::run(&prep, &sensors(), &common::options(11, 0.004))
}

fn against_rtrace(sky: &str) {
    let refs = repeats(&format!("reference_{sky}.txt"));
    let results = illum_room(sky);
    assert_eq!(refs.len(), results.len());
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let z = (r.lux - m) / (r.std_error_lux.powi(2) + se.powi(2)).sqrt();
        eprintln!(
            "{sky} sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} % (z {z:+.1})",
            r.lux,
            r.std_error_lux,
            100.0 * rel
        );
        // A test that can fail: both estimates must be well below the 3 % they are held to.
        assert!(*se < 0.01 * m && r.std_error_lux < 0.01 * r.lux, "sensor {i}: estimates too noisy for a 3 % test");
        if rel.abs() > 0.03 && z.abs() > 3.0 {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %, z {z:+.1})", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn illum_window_under_sun_against_rtrace() {
    against_rtrace("sun");
}

#[test]
fn illum_window_under_overcast_sky_against_rtrace() {
    against_rtrace("overcast");
}

/// The illum's radiance (W/sr/m², grey) from its file's third real argument.
fn illum_radiance(file: &str) -> f64 {
    let text = std::fs::read_to_string(data().join(file)).unwrap();
    let at = text.find(" illum ").expect("an illum");
    let reals = text[at..].split("\n3 ").nth(1).expect("its reals");
    reals.split_whitespace().next().unwrap().parse().unwrap()
}

/// View rays that look at the window from inside (passillum: a primary ray sees the alternate
/// glass) against rtrace -ov, and well away from the illum's own radiance.
#[test]
fn view_rays_see_through_the_alternate_glass() {
    for sky in ["sun", "overcast"] {
        let prep = load(&["room.rad", &format!("illum_{sky}.rad"), &format!("sky_{sky}.rad")]);
        let settings = TraceSettings::default();
        let tracer = Tracer::new(&prep, &settings);
        let refs = repeats(&format!("view_{sky}.txt"));
        let illum = illum_radiance(&format!("illum_{sky}.rad"));
        for (k, (ray, (m, se))) in six("view_rays.txt").iter().zip(&refs).enumerate() {
            let origin = prep.accel.to_frame(glam::DVec3::new(ray[0], ray[1], ray[2]));
            let dir = glam::Vec3::new(ray[3] as f32, ray[4] as f32, ray[5] as f32).normalize();
            let n = 20000u32;
            let v: Vec<f64> = (0..n)
                .map(|i| common::lux_v(tracer.radiance_sample(origin, dir, &mut Sampler::new(5, k as u32, i))) / 179.0)
                .collect();
            let (mean, err) = common::mean_se(&v);
            eprintln!("{sky} view ray {k}: solstice {mean:.3} ± {err:.3}, rtrace {m:.3} ± {se:.3}, illum {illum:.3}");
            assert!(err < 0.01 * mean, "view ray {k}: too noisy");
            assert!(
                (mean / m - 1.0).abs() < 0.03 || (mean - m).abs() < 3.0 * (err * err + se * se).sqrt(),
                "{sky} view ray {k}: {mean} vs rtrace {m}"
            );
            // What these rays see differs from the illum's value by far more than the tolerance,
            // so seeing the illum instead of the sky would fail.
            assert!((m / illum - 1.0).abs() > 0.07, "{sky} view ray {k} does not tell the sky from the illum");
        }
    }
}

/// The illum brings in the window's light: the illum'd room against the original room (glass
/// pane, sky seen through it), both by Solstice. mkillum's `d=0` makes the window a uniform
/// (Lambertian) emitter of the mean transmitted radiance: the flux through the pane is kept, its
/// direction is not. So a sensor facing the pane's centre close by (measured ratio 0.979 sun,
/// 0.997 overcast) agrees within 3 %, while room sensors differ by the directional error: under the overcast sky
/// the light came down from the bright zenith and a uniform illum sends as much up to the
/// ceiling, so the workplane 1 m from the window gets 38 % less (measured: sun sky room ratios
/// 0.91–1.05, overcast 0.62–1.3; the bounds below hold those with a margin).
#[test]
fn illum_replaces_the_windows_light() {
    // 0.5 m in front of the pane's centre, facing it (it fills 73 % of the view factor).
    // (Closer than 0.2 m Solstice's shadow rays toward the pane are mostly blocked: an open defect.)
    let pane = [common::sensor([2.0, 0.5, 1.5], [0.0, -1.0, 0.0])];
    for (sky, room_tol) in [("sun", 0.15), ("overcast", 0.5)] {
        let ill = load(&["room.rad", &format!("illum_{sky}.rad"), &format!("sky_{sky}.rad")]);
        let orig = load(&["room.rad", "window.rad", &format!("sky_{sky}.rad")]);
        let opts = common::options(11, 0.004);
        for (i, (a, b)) in common::run(&ill, &pane, &opts).iter().zip(&common::run(&orig, &pane, &opts)).enumerate() {
            let ratio = a.lux / b.lux;
            eprintln!("{sky} pane sensor {i}: illum'd {:.1}, original {:.1}: ratio {ratio:.3}", a.lux, b.lux);
            assert!((ratio - 1.0).abs() < 0.03, "{sky} pane sensor {i}: illum'd {} vs original {}", a.lux, b.lux);
        }
        let room = sensors();
        for (i, (a, b)) in common::run(&ill, &room, &opts).iter().zip(&common::run(&orig, &room, &opts)).enumerate() {
            let ratio = a.lux / b.lux;
            eprintln!("{sky} room sensor {i}: illum'd {:.1}, original {:.1}: ratio {ratio:.3}", a.lux, b.lux);
            assert!((ratio - 1.0).abs() < room_tol, "{sky} room sensor {i}: illum'd {} vs original {}", a.lux, b.lux);
        }
    }
}

/// mkillum's default output (a brightdata distribution with illum.cal) on the sunny window,
/// against rtrace on the same file (reference_sun_dist.txt).
#[test]
fn illum_with_distribution_against_rtrace() {
    let refs = repeats("reference_sun_dist.txt");
    let prep = load(&["room.rad", "illum_sun_dist.rad", "sky_sun.rad"]);
    let results = common::run(&prep, &sensors(), &common::options(11, 0.004));
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let z = (r.lux - m) / (r.std_error_lux.powi(2) + se.powi(2)).sqrt();
        eprintln!(
            "dist sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} %",
            r.lux,
            r.std_error_lux,
            100.0 * rel
        );
        if rel.abs() > 0.03 && z.abs() > 3.0 {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %)", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Daylight coefficients refuse an illum (computed for one sky, it answers no sky patch), naming
/// the material.
#[test]
fn daylight_coefficients_refuse_an_illum() {
    use solstice::annual::coefficients::{DcOptions, daylight_coefficients};
    let prep = load(&["room.rad", "illum_overcast.rad"]);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let opts = DcOptions { samples: 4, ..DcOptions::default() };
    let e = match daylight_coefficients(&prep, &sensors()[..1], &opts, &mut |_| {}, &cancel) {
        Ok(_) => panic!("an illum scene gave daylight coefficients"),
        Err(e) => e,
    };
    assert!(e.message.contains("illum_overcast") && e.message.contains("illum"), "{}", e.message);
}

/// The reader: an illum with no string argument is `void`'s; RADIANCE's mkillum input files (a
/// `void` polygon marking where the illum goes, as RADIANCE's test scene illum_glass.rad) keep
/// loading; a `void`-alternate illum in front of the glass lights the room as the glass-alternate
/// one on the pane does.
#[test]
fn void_alternate_illum_in_front_of_the_glass() {
    let room = std::fs::read_to_string(data().join("room.rad")).unwrap();
    let window = std::fs::read_to_string(data().join("window.rad")).unwrap();
    let sky = std::fs::read_to_string(data().join("sky_overcast.rad")).unwrap();
    let illum = std::fs::read_to_string(data().join("illum_overcast.rad")).unwrap();
    // mkillum input: the glazing plus a void polygon 1 cm inside it (invisible until mkillum runs).
    let input = format!(
        "{window}\n#@mkillum i=void d=0\nvoid polygon marker 0 0 12  1 0.01 2.1  3 0.01 2.1  3 0.01 0.9  1 0.01 0.9\n"
    );
    let scene = common::scene_from_text(&format!("{room}\n{input}"));
    assert_eq!(scene.meshes.iter().filter(|m| m.name.contains("glass_mat")).count(), 1);
    // The same illum on the marker, alternate `void` (no string argument), the glass behind it.
    let l = illum_radiance("illum_overcast.rad");
    let void_illum = format!(
        "{window}\nvoid illum ill 0 0 3 {l} {l} {l}\nill polygon marker 0 0 12  1 0.01 2.1  3 0.01 2.1  3 0.01 0.9  1 0.01 0.9\n"
    );
    let sensors = &sensors()[2..5];
    let run = |text: &str| {
        let prep = PreparedScene::new(&common::scene_from_text(&format!("{room}\n{text}\n{sky}")));
        common::run(&prep, sensors, &common::options(3, 0.004))
    };
    let on_pane = run(&illum);
    let in_front = run(&void_illum);
    for (i, (a, b)) in on_pane.iter().zip(&in_front).enumerate() {
        let z = (a.lux - b.lux) / (a.std_error_lux.powi(2) + b.std_error_lux.powi(2)).sqrt();
        eprintln!("sensor {i}: on the pane {:.1}, void in front {:.1} (z {z:+.1})", a.lux, b.lux);
        // Indirect rays see both illums black from the room (the glass behind the void one is
        // never reached), so only the 1 cm shift of the source and the noise separate them.
        assert!((b.lux / a.lux - 1.0).abs() < 0.01 || z.abs() < 3.0, "sensor {i}: {} vs {}", b.lux, a.lux);
    }
}
