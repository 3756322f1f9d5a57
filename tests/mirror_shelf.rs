//! Mirrors as virtual sources (RADIANCE's -dr 1): an exterior light shelf with a mirror top
//! reflects the sun through the upper glazing onto the ceiling (tests/data/mirror_shelf, made by
//! make_reference.sh: rtrace -dr 1 -ab 12 -lr -12 -aa 0 -ad 16384, 8 repeats per sensor). Ceiling
//! sensors lit by the reflected sun, a work-plane sensor in direct sun and shaded ones: each within
//! 3 % of rtrace. Without virtual sources (rtrace -dr 0) the reflected-sun ceiling reads 15 times
//! less, so the test fails if the mirror's sun is lost or counted twice. And a render that sees
//! the sun's image in the mirror, against rtrace's radiance along it.

use crate::common;

use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mirror_shelf"))
}

fn reference(file: &str) -> Vec<(f64, f64)> {
    common::repeats(&data().join(file))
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

/// The view of `sun_image_view.txt`: from inside the room through the pane at the sun's image in
/// the shelf's mirror (view direction: the sun reflected in the shelf's plane), 1.5° across.
fn sun_image_view() -> (solstice::image::View, f64) {
    let text = std::fs::read_to_string(data().join("sun_image_view.txt")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    // Row 1: the ray (point, direction); row 2: rtrace's radiance along it (RGB).
    let (ray, rgb) = (&rows[0], &rows[1]);
    let view = solstice::image::View::parse_header_line(&format!(
        "-vtv -vp {} {} {} -vd {} {} {} -vu 0 0 1 -vh 1.5 -vv 1.5",
        ray[0], ray[1], ray[2], ray[3], ray[4], ray[5]
    ))
    .unwrap();
    (view, rgb[0])
}

/// A lighting designer's first mirror case: a camera that sees the sun's image in the shelf's
/// mirror through the pane. RADIANCE's reflected ray sees the sun (rtrace: 4.684e6 W/sr/m² along
/// the image's centre, 0.9 × T(41.4°) × 6e6); Solstice's renderer adds that image exactly, per
/// pixel by the part of the pixel it covers, as it does for the sun seen straight through glass.
/// Checked: the image's total in every pass against rtrace × the disc's solid angle, every
/// pixel's mean over the passes against rtrace's radiance × the coverage computed here (a finer,
/// offset sub-pixel grid), and edge pixels against plain jittered path tracing through the pixel
/// (which sees the sun at random). Before the image was exact, a pixel read 0 or the full
/// radiance pass by pass (and 0 whenever the pane reflected the ray), which fails all three.
#[test]
fn render_adds_the_suns_image_in_a_mirror_exactly() {
    use solstice::render::{Camera, Renderer};
    use solstice::trace::integrator::{TraceSettings, Tracer};
    use solstice::trace::rng::Sampler;
    let mut scene = Scene::new();
    scene.load(&data().join("shelf.rad")).unwrap();
    scene.load(&data().join("sky.rad")).unwrap();
    let prep = PreparedScene::new(&scene);
    let (view, radiance) = sun_image_view();
    let camera = Camera::new(&view, 48, 48).unwrap();
    let (w, h) = (camera.width, camera.height);
    // The sun of sky.rad (0.533° disc) reflected in the shelf's plane z = 1.8.
    let sun = glam::DVec3::new(0.2, 0.75, 0.63).normalize();
    let image = glam::DVec3::new(sun.x, sun.y, -sun.z);
    let cos_half = (0.533f64.to_radians() / 2.0).cos();
    let g = 200;
    let coverage: Vec<f64> = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            // Pixels (0.031° across) whose centre is far off the disc's edge see none of it.
            let (x, y) = camera.image_point(i, j, 0.5, 0.5);
            if camera.frame.ray(x, y).unwrap().1.normalize().dot(image) < 0.4f64.to_radians().cos() {
                return 0.0;
            }
            let mut inside = 0;
            for a in 0..g {
                for b in 0..g {
                    let (x, y) = camera.image_point(i, j, (a as f32 + 0.5) / g as f32, (b as f32 + 0.5) / g as f32);
                    let (_, d) = camera.frame.ray(x, y).unwrap();
                    inside += (d.normalize().dot(image) >= cos_half) as usize;
                }
            }
            inside as f64 / (g * g) as f64
        })
        .collect();
    let settings = TraceSettings::default();
    let renderer = Renderer::new(&prep, camera, &settings, 17);
    let luminance = |c: [f32; 3]| 0.265 * c[0] as f64 + 0.670 * c[1] as f64 + 0.065 * c[2] as f64;
    let disc = 2.0 * std::f64::consts::PI * (1.0 - cos_half);
    // Each pass takes the transmittance of 4 of a pixel's covered sub-pixel directions, so an
    // edge pixel's value moves a little pass to pass; the image's total hardly does.
    let passes = 64;
    let mut mean = vec![0.0; w * h];
    for pass in 0..passes {
        let px = renderer.pass(pass);
        let mut total = 0.0;
        for (k, &c) in px.iter().enumerate() {
            mean[k] += luminance(c) / passes as f64;
            total += luminance(c) * camera.frame.pixel_omega(k % w, k / w, w, h);
        }
        if pass < 4 {
            println!("pass {pass}: Σ L·ω = {total:.5e}, rtrace × Ω_sun = {:.5e}", radiance * disc);
        }
        assert!((total / (radiance * disc) - 1.0).abs() <= 5e-3, "pass {pass}: Σ L·ω {total:.5e}");
    }
    // Per pixel: the sky and ground seen in the mirror, and the room in the pane's reflection,
    // add about 30 W/sr/m², 6e-6 of the image; the tolerance is the coverage grids' steps and the
    // disc's edge, which the tracer tests in f32 (up to 2 % of an edge pixel's sub-directions).
    let mut worst = 0.0f64;
    for (k, &v) in mean.iter().enumerate() {
        let want = radiance * coverage[k];
        worst = worst.max((v - want).abs() / radiance);
        assert!(
            (v - want).abs() <= 0.02 * radiance,
            "pixel ({}, {}): {v:.4e} over {passes} passes, expected {want:.4e} (coverage {:.3})",
            k % w,
            k / w,
            coverage[k]
        );
    }
    println!("largest per-pixel difference over {passes} passes: {:.2} % of the image's radiance", 100.0 * worst);
    // Edge pixels: the exact image against jittered rays that see the sun (unbiased, noisy).
    let tracer = Tracer::new(&prep, &settings);
    let edges: Vec<usize> = (0..w * h).filter(|&k| (0.2..0.8).contains(&coverage[k])).take(4).collect();
    assert_eq!(edges.len(), 4);
    for &k in &edges {
        let n = 2048;
        let samples: Vec<f64> = (0..n)
            .map(|s| {
                let mut sampler = Sampler::new(23, k as u32, s);
                let (u, v) = sampler.next_2d();
                let (x, y) = camera.image_point(k % w, k / w, u, v);
                let (o, d) = camera.frame.ray(x, y).unwrap();
                luminance(
                    tracer.radiance_sample(prep.accel.to_frame(o), d.normalize().as_vec3(), &mut sampler).to_array(),
                )
            })
            .collect();
        let (m, se) = common::mean_se(&samples);
        let e = mean[k];
        println!("pixel ({}, {}): exact {e:.4e}, jittered {m:.4e} ± {se:.1e}", k % w, k / w);
        assert!((m - e).abs() <= 5.0 * se, "pixel ({}, {}): exact {e:.4e}, jittered {m:.4e} ± {se:.1e}", k % w, k / w);
    }
}
