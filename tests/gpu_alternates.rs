//! The GPU engine on the materials that hand rays on to another material (issue 17): mirrors with
//! an alternate material and illum (mkillum's secondary sources), against the CPU engine with the
//! same seeds (tests/gpu.rs' `assert_parity`), on the CPU engine's own test scenes (tests/data/
//! illum, whose rtrace references tests/illum.rs holds). Before, the GPU engine refused both.

use crate::common::*;
use crate::gpu::{
    MIRROR_WALL_SUN, assert_parity, assert_view_parity, glare_of, gpu_or_skip, mirror_wall_sensors,
    mirror_wall_session, mirror_wall_text, one_frame, parity_of, parity_samples, pixels_agree, render_with,
};

use solstice::gpu::Engine;
use solstice::image::View;
use solstice::render::Camera;
use solstice::scene::Scene;
use solstice::trace::PreparedScene;
use std::path::PathBuf;

fn data(folder: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(folder)
}

fn load(folder: &str, files: &[&str]) -> PreparedScene {
    let mut scene = Scene::new();
    for f in files {
        scene.load(&data(folder).join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    PreparedScene::new(&scene)
}

/// The illum window (tests/illum.rs: mkillum's uniform illum on the pane, glass alternate) under
/// the sun and under an overcast sky. The room's light comes in through the illum's source
/// sampling only (indirect rays see its front black), the sun through its alternate glass; the
/// GPU engine gives the CPU engine's lux, which tests/illum.rs holds against rtrace. Sensor 0
/// faces the pane.
#[test]
fn illum_window_matches_cpu() {
    if gpu_or_skip("gpu illum").is_none() {
        return;
    }
    for sky in ["sun", "overcast"] {
        let test = format!("gpu illum {sky}");
        let prep = load("illum", &["room.rad", &format!("illum_{sky}.rad"), &format!("sky_{sky}.rad")]);
        assert!(prep.lights.is_some(), "the illum is a sampled source");
        let sensors = sensor_points(&data("illum").join("sensors.pts"));
        let p = parity_of(&test, &prep, &sensors, 13, parity_samples(2048));
        assert_parity(&test, &p);
        assert!(p.gpu.iter().all(|r| r.lux > 10.0), "{test}: the illum lights every sensor");
    }
}

/// A view through the illum window sees the alternate glass and the sky behind it, not the
/// illum's radiance (passillum): a 64² render of the window wall on both engines, Ev and the
/// quadrants' mean luminance within 3 combined SE. Were the GPU to show the illum as a light, the
/// window's pixels would read the illum's 20.1 W/sr/m² where the CPU engine's show the sky.
#[test]
fn view_through_an_illum_matches_cpu() {
    if gpu_or_skip("gpu illum view").is_none() {
        return;
    }
    let prep = load("illum", &["room.rad", "illum_sun.rad", "sky_sun.rad"]);
    let args: Vec<String> =
        "-vtv -vp 2 3 1.5 -vd 0 -1 0 -vu 0 0 1 -vh 70 -vv 70".split_whitespace().map(String::from).collect();
    let (view, _) = View::parse_args(&args).unwrap();
    let camera = Camera::new(&view, 64, 64).unwrap();
    let (cpu, _) = render_with(Engine::Cpu, &prep, &camera, 8);
    let (gpu, _) = render_with(Engine::Gpu, &prep, &camera, 8);
    let (c, g) = (glare_of(&cpu, &camera), glare_of(&gpu, &camera));
    assert_view_parity("gpu illum view", &c, &g);
    // A pixel just above the window's centre sees the sky through the glass (RADIANCE's sky, far from the
    // illum's 179 × 20.1 = 3,600 cd/m²).
    let (centre, centre_cpu) = (gpu.mean_luminance(26 * 64 + 32), cpu.mean_luminance(26 * 64 + 32));
    println!("gpu illum view: window pixel GPU {centre:.0}, CPU {centre_cpu:.0} cd/m²");
    assert!((centre / centre_cpu - 1.0).abs() < 0.05, "window pixel GPU {centre:.0} vs CPU {centre_cpu:.0}");
    assert!((centre / (179.0 * 20.12) - 1.0).abs() > 0.2, "the window pixel shows the illum's radiance");
}

/// A mirror with an alternate material (m_mirror): camera rays and rays from the back see the
/// alternate (here the grey plastic, or nothing), while the diffuse surfaces still get the sun's
/// image by way of the mirror (its virtual source). No glass: both engines trace the same paths,
/// so sensors agree to rounding (none beyond 3 SE, bias within 0.5 % outright) and session frames
/// pixel for pixel; and the alternate shows: the view of the wall differs from the plain mirror's.
#[test]
fn mirror_alternates_match_cpu() {
    if gpu_or_skip("gpu mirror alternates").is_none() {
        return;
    }
    // Frame 0 of the plain mirror's session, to tell the alternate's view from it.
    let plain = mirror_wall_session(Engine::Gpu, "void mirror silver 0 0 3 .9 .9 .9");
    one_frame(&plain);
    for mirror in ["void mirror silver 1 grey 0 3 .9 .9 .9", "void mirror silver 1 void 0 3 .9 .9 .9"] {
        let test = format!("gpu mirror alternate '{mirror}'");
        let (_, prep) = prepare(&mirror_wall_text(mirror));
        assert_eq!(prep.mirrors.len(), 1, "the mirror is still a virtual source");
        let p = parity_of(&test, &prep, &mirror_wall_sensors(), 31, parity_samples(1024));
        assert_parity(&test, &p);
        // The facing sensors still receive the sun's image (0.9 × the sun's irradiance there).
        let l = glam::DVec3::from(MIRROR_WALL_SUN).normalize();
        let image = 179.0 * 0.9 * 6e6 * disc_solid_angle(0.533) * l.y.abs();
        assert!(p.gpu[0].lux > image, "{test}: sensor 0 {:.0} lux lacks the image's {image:.0}", p.gpu[0].lux);
        let (gpu, cpu) = (mirror_wall_session(Engine::Gpu, mirror), mirror_wall_session(Engine::Cpu, mirror));
        for frame in 0..2 {
            let g = one_frame(&gpu);
            one_frame(&cpu);
            assert_eq!((g.engine, g.fallback.as_deref()), (Engine::Gpu, None), "{test}: frame {frame} on the GPU");
            let (close, n, mg, mc) = pixels_agree(&gpu, &cpu);
            println!("{test}: frame {frame}: {close} of {n} pixels within 0.1 %, mean {mg:.4} GPU, {mc:.4} CPU");
            assert!(close as f64 >= 0.95 * n as f64, "{test}: frame {frame}: only {close} of {n} pixels agree");
            if frame == 0 {
                // The mirror fills a good part of the view: those pixels show the alternate.
                let (same, _, _, _) = pixels_agree(&gpu, &plain);
                println!("{test}: frame 0: {} of {n} pixels differ from the plain mirror's", n - same);
                assert!(n - same >= n / 8, "{test}: only {} of {n} pixels differ from the plain mirror's", n - same);
            }
        }
    }
}
