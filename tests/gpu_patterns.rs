//! The GPU engine on `.cal` and data patterns (issue 17; src/cal/flat.rs, src/gpu/pattern.rs,
//! shaders/pattern.wgsl): the scenes whose rtrace references tests/cal.rs and tests/illum.rs hold
//! for the CPU engine (a glow sky shaped by an expression, a light shaped by a 2-D data file in a
//! turned frame, mkillum's distribution through illum.cal), and a view of a floor coloured by a
//! `colorfunc`. Before, the GPU engine refused them.
//!
//! Both engines trace the same paths on the same sample sequences, and the patterns differ only
//! by single against double precision, so sensors agree to rounding (tests/gpu.rs'
//! `assert_parity`) and most pixels of a view within 0.1 %.

use crate::common::*;
use crate::gpu::{
    assert_parity, assert_pixels_agree, assert_view_parity, glare_of, gpu_or_skip, parity_of, parity_samples,
    render_with,
};

use solstice::gpu::Engine;
use solstice::gpu::pattern::{PatternProbe, PatternTables, pattern_check};
use solstice::image::View;
use solstice::render::Camera;
use solstice::scene::Scene;
use solstice::scene::pattern::{CalKind, PatternFiles, cal_pattern};
use solstice::scene::{CalPattern, PatternContext};
use solstice::trace::PreparedScene;
use solstice::trace::sensors::{SensorOptions, compute_sensors};
use std::path::PathBuf;

fn data(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(dir)
}

fn load(dir: &str, files: &[&str]) -> PreparedScene {
    let mut scene = Scene::new();
    for f in files {
        scene.load(&data(dir).join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    PreparedScene::new(&scene)
}

/// A glow sky and ground of two `brightfunc` expressions (`if`, `cos`, `acos`, the real
/// arguments A1, A2) seen through a roof hole: the patterns run on rays that leave the scene.
#[test]
fn ring_sky_brightfunc_matches_cpu() {
    if gpu_or_skip("gpu ring sky").is_none() {
        return;
    }
    let prep = load("cal", &["room.rad", "ringsky.rad"]);
    let sensors = sensor_points(&data("cal").join("ring_sensors.pts"));
    let p = parity_of("gpu ring sky", &prep, &sensors, 5, parity_samples(1024));
    assert_parity("gpu ring sky", &p);
}

/// A `light` shaped by `brightdata` (lamp.dat: 2-D, uneven in azimuth, in a frame turned 90°
/// about z; lamp.cal's `boost` of A1 and `mod`/`atan2` coordinates): the pattern runs on the
/// light's shadow rays and on rays that meet the lamp.
#[test]
fn lamp_brightdata_matches_cpu() {
    if gpu_or_skip("gpu lamp").is_none() {
        return;
    }
    let prep = load("cal", &["lamp.rad"]);
    let sensors = sensor_points(&data("cal").join("lamp_sensors.pts"));
    let p = parity_of("gpu lamp", &prep, &sensors, 5, parity_samples(1024));
    assert_parity("gpu lamp", &p);
    // The distribution shapes the light: without it (a plain light of the same radiance) the
    // sensors' sum differs far beyond noise.
    let text = std::fs::read_to_string(data("cal").join("lamp.rad")).unwrap();
    let pattern = "void brightdata lamp_distribution\n7 boost lamp.dat lamp.cal lamp_alt lamp_azi -rz 90\n0\n1 1.5\n";
    assert!(text.contains(pattern));
    let plain_text = text.replace(pattern, "").replace("lamp_distribution light lamp_light", "void light lamp_light");
    let plain = PreparedScene::new(&scene_from_text(&plain_text));
    let q = parity_of("gpu lamp without its distribution", &plain, &sensors, 5, parity_samples(1024));
    let sum = |r: &[solstice::trace::sensors::SensorResult]| {
        (r.iter().map(|s| s.lux).sum::<f64>(), r.iter().map(|s| s.std_error_lux.powi(2)).sum::<f64>().sqrt())
    };
    let ((a, sa), (b, sb)) = (sum(&p.gpu), sum(&q.gpu));
    let zd = crate::gpu::z(a, sa, b, sb);
    println!("gpu lamp: sensors' sum {a:.1} ± {sa:.1} lux, without the distribution {b:.1} ± {sb:.1} (z {zd:+.1})");
    assert!(zd.abs() > 10.0, "the distribution changes the sensors by only {zd:+.1} SE");
}

/// mkillum's window illum with its distribution (`brightdata noneg illum_sun_dist.dat illum.cal
/// il_alth il_azih` with a 9-argument frame, Solstice's built-in illum.cal): the pattern runs on
/// the illum's shadow rays.
#[test]
fn illum_distribution_matches_cpu() {
    if gpu_or_skip("gpu illum distribution").is_none() {
        return;
    }
    let prep = load("illum", &["room.rad", "illum_sun_dist.rad", "sky_sun.rad"]);
    assert!(prep.lights.is_some(), "the illum is sampled as a source");
    let sensors = sensor_points(&data("illum").join("sensors.pts"));
    let p = parity_of("gpu illum distribution", &prep, &sensors, 5, parity_samples(512));
    assert_parity("gpu illum distribution", &p);
}

/// A floor of `colorfunc` checks (three channels of `if`, `sin`, `floor` and `mod` of the hit
/// point) under a uniform sky, seen from above: the pattern runs on camera rays and shadow rays'
/// neighbours alike; the view's glare estimate agrees and nearly every pixel within 0.1 %.
#[test]
fn colorfunc_floor_view_matches_cpu() {
    if gpu_or_skip("gpu colorfunc view").is_none() {
        return;
    }
    let text = "void colorfunc checks\n\
                4 if(sin(PI*Px)*sin(PI*Py),1,.2) if(sin(PI*Px)*sin(PI*Py),.3,1) .4+.3*mod(floor(Px)+floor(Py),3) .\n\
                0 0\n\
                checks plastic floor_mat 0 0 5 .7 .7 .7 0 0\n\
                floor_mat polygon floor 0 0 12 -4 -4 0  4 -4 0  4 4 0  -4 4 0\n\
                void plastic grey 0 0 5 .5 .5 .5 0 0\n\
                grey polygon block 0 0 12 -1 -1 .5  1 -1 .5  1 1 .5  -1 1 .5\n\
                void glow sky_glow 0 0 4 1 1 1 0\n\
                sky_glow source sky 0 0 4 0 0 1 180\n";
    let (_, prep) = prepare(text);
    let args: Vec<String> =
        "-vtv -vp 0.3 0.2 3 -vd 0 0 -1 -vu 0 1 0 -vh 100 -vv 100".split_whitespace().map(String::from).collect();
    let (view, _) = View::parse_args(&args).unwrap();
    let camera = Camera::new(&view, 64, 64).unwrap();
    let (cpu, _) = render_with(Engine::Cpu, &prep, &camera, 4);
    let (gpu, _) = render_with(Engine::Gpu, &prep, &camera, 4);
    let (c, g) = (glare_of(&cpu, &camera), glare_of(&gpu, &camera));
    assert_view_parity("gpu colorfunc view", &c, &g);
    assert_pixels_agree("gpu colorfunc view", &cpu, &gpu);
    let n = camera.width * camera.height;
    // The checks show: the brightest and darkest pixels differ by more than the pattern's
    // channels' weights allow for an unpatterned floor.
    let lum: Vec<f64> = (0..n).map(|i| gpu.mean_luminance(i)).collect();
    let (lo, hi) = lum.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    println!("gpu colorfunc view: luminance {lo:.3} to {hi:.3}");
    assert!(hi > 2.0 * lo, "no checks in the picture ({lo:.3} to {hi:.3})");
}

/// A pattern the GPU engine cannot flatten (a definition that calls itself) is refused with a
/// GPU error naming the material and why, which the CPU engine then computes.
#[test]
fn recursive_pattern_is_refused_naming_it() {
    if gpu_or_skip("gpu recursive pattern").is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("solstice_gpu_recursive_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("fact.cal"), "fact(n) = if(n - 1.5, n*fact(n-1), 1);\nv = fact(3)/6;\n").unwrap();
    std::fs::write(
        dir.join("scene.rad"),
        "void brightfunc fact_sky 2 v fact.cal 0 0\n\
         fact_sky glow sky_glow 0 0 4 1 1 1 0\n\
         sky_glow source sky 0 0 4 0 0 1 180\n",
    )
    .unwrap();
    let mut scene = Scene::new();
    scene.load(&dir.join("scene.rad")).unwrap();
    let prep = PreparedScene::new(&scene);
    let sensors = vec![sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
    let o = SensorOptions { min_samples: 64, max_samples: 64, ..SensorOptions::default() };
    let e = compute_sensors(&prep, &sensors, &SensorOptions { engine: Engine::Gpu, ..o.clone() })
        .expect_err("the GPU engine flattened a recursive definition");
    println!("gpu recursive pattern: {}", e.message);
    assert_eq!(e.kind, solstice::error::ErrorKind::Gpu, "{}", e.message);
    assert!(e.message.contains("sky_glow") && e.message.contains("calls itself"), "{}", e.message);
    // The CPU engine evaluates it: fact(3)/6 = 1, so E = π under a unit sky.
    let cpu = compute_sensors(&prep, &sensors, &o).unwrap();
    assert!((cpu[0].lux / (179.0 * std::f64::consts::PI) - 1.0).abs() < 0.01, "{} lux", cpu[0].lux);
    std::fs::remove_dir_all(&dir).ok();
}

/// One pattern for the interpreter check: (type, string arguments, real arguments, folder).
const CHECKED: [(&str, &str, &[f64], &str); 19] = [
    ("brightfunc", "Dx^3+Py^2 .", &[], "cal"),
    // A negative base needs a whole exponent; a zero base a positive one.
    ("brightfunc", "Px^0.5+Dz^0 .", &[], "cal"),
    ("brightfunc", "0^Dz+2 .", &[], "cal"),
    ("brightfunc", "log(Px)+log10(Py+2)+exp(3*Dx)+sqrt(Pz) .", &[], "cal"),
    ("brightfunc", "asin(Dx*1.2)+acos(Dy)+atan(Px*3)+atan2(Py,Px) .", &[], "cal"),
    ("brightfunc", "sin(7*Px)+cos(5*Py)+tan(Dz) .", &[], "cal"),
    ("brightfunc", "erf(Px)+erfc(Py)+erf(.1*Dx)+erfc(-3*Dz) .", &[], "cal"),
    ("brightfunc", "floor(2*Px)+ceil(3*Py)+floor(-.5) .", &[], "cal"),
    // select: an index by the ray (out of range faults, 0 is the count); arg past the last faults.
    ("brightfunc", "select(1+floor(3*abs(Dx)),10,20,30)+select(Dy*4,1,2) .", &[], "cal"),
    ("brightfunc", "arg(1+floor(6*abs(Nx*Ny)))+arg(0) .", &[0.25, 4.0], "cal"),
    ("brightfunc", "min(Px,Py,Pz)-max(Dx,Dy) .", &[], "cal"),
    ("brightfunc", "if(Dx,1/Dy,Dz/.5)+1/floor(Px) .", &[], "cal"),
    ("brightfunc", "Rdot*T+Ts+S .", &[], "cal"),
    // Three channels in a scaled, turned and moved frame.
    ("colorfunc", "Nx+Px Ny*Py Nz-Pz+Dx . -rz 30 -s 2 -t 1 2 3", &[], "cal"),
    // A file's functions of real arguments, and data: even and uneven dimensions, extrapolated
    // below the lamp's first point; mkillum's distribution through the built-in illum.cal.
    ("brightdata", "boost lamp.dat lamp.cal lamp_alt lamp_azi -rz 90", &[1.5], "cal"),
    ("colordata", "boost boost boost lamp.dat lamp.dat lamp.dat lamp.cal lamp_alt lamp_azi", &[2.0], "cal"),
    (
        "brightdata",
        "noneg illum_sun_dist.dat illum.cal il_alth il_azih",
        &[1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0],
        "illum",
    ),
    ("brightfunc", "noneg(Dx)+sq(Dy)+bound(-.2,Dz,.3)+Acos(2*Dx)+Exp(50*Dy) .", &[], "cal"),
    ("brightfunc", "rand(Px*10)+rand(Py) .", &[], "cal"),
];

/// The interpreter (shaders/pattern.wgsl, single precision) against the CPU engine's evaluation
/// (double precision) for 19 patterns × 256 rays: every operation, fault and data path. A fault
/// gives 1 on both; values agree to 5e-5 relative (5.4e-6 at worst on lavapipe when measured;
/// `rand`'s f32 hash is checked for its range only).
#[test]
fn interpreter_matches_the_cpu_evaluation() {
    let Some(gpu) = gpu_or_skip("gpu pattern interpreter") else { return };
    let mut tables = Vec::new();
    let mut pt = PatternTables::default();
    let mut patterns: Vec<(std::sync::Arc<CalPattern>, usize)> = Vec::new();
    for (kind, strings, reals, dir) in CHECKED {
        let args: Vec<String> = strings.split_whitespace().map(String::from).collect();
        let p = cal_pattern(
            CalKind::from_type(kind).unwrap(),
            strings,
            &args,
            reals,
            Some(&data(dir)),
            &mut PatternFiles::default(),
            &mut Vec::new(),
        )
        .unwrap_or_else(|e| panic!("{strings}: {}", e.message));
        let p = std::sync::Arc::new(p);
        let base = pt.push(&p, &mut tables, strings).unwrap_or_else(|e| panic!("{}", e.message));
        patterns.push((p, base));
    }
    let mut u = 0.377_f64;
    let mut next = || {
        u = (u * 997.0 + 0.1234).fract();
        u as f32 * 2.0 - 1.0
    };
    let mut probes = Vec::new();
    let mut expected = Vec::new();
    for (k, (p, base)) in patterns.iter().enumerate() {
        for _ in 0..256 {
            let mut v = || glam::Vec3::new(next(), next(), next());
            let (dir, point, normal) = (v().normalize_or(glam::Vec3::Z), v() * 2.5, v().normalize_or(glam::Vec3::X));
            let dist = 0.5 + 2.0 * next().abs();
            probes.push(PatternProbe { base: *base, dir, point, normal, dist });
            expected.push((k, p.eval(&PatternContext::hit(dir, point, normal, dist))));
        }
    }
    let got = pattern_check(&gpu, &tables, &probes).unwrap_or_else(|e| panic!("{}", e.message));
    let mut worst = vec![0.0f64; CHECKED.len()];
    let mut faults = vec![0usize; CHECKED.len()];
    for ((k, want), g) in expected.iter().zip(&got) {
        let name = CHECKED[*k].1;
        faults[*k] += (want.x == 1.0 && want.y == 1.0 && want.z == 1.0) as usize;
        for c in 0..3 {
            let (w, g) = (want[c], g[c] as f64);
            if name.starts_with("rand") {
                assert!((0.0..2.0).contains(&g), "{name}: {g} (two draws in [0, 1))");
                continue;
            }
            let err = (g - w).abs() / w.abs().max(1.0);
            worst[*k] = worst[*k].max(err);
            assert!(err <= 5e-5, "{name}: GPU {g} against CPU {w} (channel {c})");
        }
    }
    for (k, (_, strings, _, _)) in CHECKED.iter().enumerate() {
        println!(
            "gpu pattern interpreter: {strings}: worst relative error {:.1e}, {} of 256 rays fault",
            worst[k], faults[k]
        );
    }
    // The fault paths are exercised: sqrt and x^0.5 of negative coordinates, 1/floor(Px) = 1/0,
    // select and arg out of range.
    for k in [1, 2, 3, 8, 9, 11] {
        assert!(faults[k] > 10, "{}: only {} faults", CHECKED[k].1, faults[k]);
    }
}
