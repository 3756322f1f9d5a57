//! The GPU engine on antimatter (issue 17; m_clip.c, the CPU engine's src/trace/clip.rs): the
//! antimatter window of tests/data/antimatter (a thick wall, an antimatter box cutting a glazed
//! opening, its cut faces shaded with the wall's material), whose rtrace references
//! tests/antimatter.rs holds for the CPU engine. Before, the GPU engine refused antimatter.
//!
//! Both engines trace the same paths on the same sample sequences (with antimatter neither runs
//! the sunlit-patch strategy: a landing's clip set would be unknown), so sensors agree to
//! rounding (tests/gpu.rs' `assert_parity`).

use crate::common::*;
use crate::gpu::{assert_parity, assert_view_parity, glare_of, gpu_or_skip, parity_of, parity_samples, render_with, z};

use solstice::gpu::Engine;
use solstice::image::View;
use solstice::render::Camera;
use solstice::trace::PreparedScene;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/antimatter")
}

/// The window scene and its sky; `void_cut`: the eraser's first modifier `void` (no cut faces:
/// the reveals vanish and rays see the wall's inside).
fn window(void_cut: bool) -> PreparedScene {
    let mut text = std::fs::read_to_string(data().join("window.rad")).unwrap();
    if void_cut {
        let from = "void antimatter wall_eraser 1 wall_mat 0 0";
        assert!(text.contains(from));
        text = text.replace(from, "void antimatter wall_eraser 2 void wall_mat 0 0");
    }
    let sky = std::fs::read_to_string(data().join("sky.rad")).unwrap();
    let (_, prep) = prepare(&format!("{text}\n{sky}"));
    assert!(prep.clip.is_some(), "the eraser's clip table");
    prep
}

/// The window's 11 sensors on both engines, with cut faces and without.
#[test]
fn antimatter_window_matches_cpu() {
    if gpu_or_skip("gpu antimatter").is_none() {
        return;
    }
    let sensors = sensor_points(&data().join("sensors.pts"));
    let mut gpu = Vec::new();
    for void_cut in [false, true] {
        let test = format!("gpu antimatter (first modifier {})", if void_cut { "void" } else { "wall_mat" });
        let p = parity_of(&test, &window(void_cut), &sensors, 7, parity_samples(1024));
        assert_parity(&test, &p);
        gpu.push(p.gpu);
    }
    // The cut faces show: without them the reveals are gone and the room is darker (the
    // sensors' sum, its SE from theirs: 12,456 ± 297 against 9,242 ± 220 lux over sensors 3–10
    // when measured).
    let sum = |r: &[solstice::trace::sensors::SensorResult]| {
        (r.iter().map(|s| s.lux).sum::<f64>(), r.iter().map(|s| s.std_error_lux.powi(2)).sum::<f64>().sqrt())
    };
    let ((cut, cut_se), (gone, gone_se)) = (sum(&gpu[0]), sum(&gpu[1]));
    let z_cut = z(cut, cut_se, gone, gone_se);
    println!(
        "gpu antimatter: sensors' sum {cut:.0} ± {cut_se:.0} lux, without cut faces {gone:.0} ± {gone_se:.0} (z {z_cut:+.1})"
    );
    assert!(z_cut > 5.0, "the cut faces change the sensors by only {z_cut:+.1} SE");
}

/// A 64² view of the opening from inside: the reveals (cut faces, sunlit sill) and the sky through
/// the pane, on both engines: Ev and the quadrants' mean luminance within 3 combined SE.
#[test]
fn view_of_the_cut_opening_matches_cpu() {
    if gpu_or_skip("gpu antimatter view").is_none() {
        return;
    }
    let prep = window(false);
    let args: Vec<String> =
        "-vtv -vp 2 3.5 1.5 -vd 0 1 0 -vu 0 0 1 -vh 90 -vv 90".split_whitespace().map(String::from).collect();
    let (view, _) = View::parse_args(&args).unwrap();
    let camera = Camera::new(&view, 64, 64).unwrap();
    let (cpu, _) = render_with(Engine::Cpu, &prep, &camera, 8);
    let (gpu, _) = render_with(Engine::Gpu, &prep, &camera, 8);
    let (c, g) = (glare_of(&cpu, &camera), glare_of(&gpu, &camera));
    assert_view_parity("gpu antimatter view", &c, &g);
    // Without cut faces the view differs (the reveals vanish).
    let (void_gpu, _) = render_with(Engine::Gpu, &window(true), &camera, 8);
    let v = glare_of(&void_gpu, &camera);
    let z_void = z(v.ev, v.ev_se, g.ev, g.ev_se);
    println!("gpu antimatter view: Ev without cut faces {:.1} ± {:.1} lux (z {z_void:+.2})", v.ev, v.ev_se);
    // Measured: 1,959.5 ± 12.9 against 2,712.5 ± 12.7 lux.
    assert!(z_void < -10.0, "without cut faces Ev changes by only {z_void:+.1} SE");
}
