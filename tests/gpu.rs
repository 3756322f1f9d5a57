//! The GPU engine against the CPU engine (issue 17), on whatever adapter `--engine gpu` picks:
//! lavapipe (Mesa's Vulkan on the CPU) in CI, a real GPU where there is one.
//!
//! Without any Vulkan/Metal/DX12 adapter these tests say so and pass, unless
//! `SOLSTICE_REQUIRE_GPU=1` (test.sh sets it after installing mesa-vulkan-drivers), where that
//! is a failure.
//!
//! Parity criterion: per sensor, |GPU − CPU| within 3 combined standard errors
//! √(SE_gpu² + SE_cpu²); with 160 independent sensors a few 3σ excursions are expected by chance
//! (0.27 % each), so the test asserts at most 2 % of sensors beyond 3σ and none beyond 4.5σ, plus
//! a mean relative bias within 0.5 % over sensors above 50 lux (see each test for how).

use crate::common;

use common::*;
use solstice::gpu::shaders::Stage;
use solstice::gpu::{AdapterChoice, Engine, Gpu};
use solstice::image::View;
use solstice::metrics::{GlareOptions, PixelGeometry, Region};
use solstice::points::parse_points;
use solstice::render::{Accumulation, Budget, Camera, render_on};
use solstice::scene::Scene;
use solstice::session::glare::{GlareEstimate, SessionRegion, estimate};
use solstice::trace::PreparedScene;
use solstice::trace::integrator::TraceSettings;
use solstice::trace::rng::Sampler;
use solstice::trace::sensors::{SensorOptions, compute_sensors};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// The device `--engine gpu` uses, or None (after saying why) when there is no adapter.
pub(crate) fn gpu_or_skip(test: &str) -> Option<Arc<Gpu>> {
    match Gpu::open(AdapterChoice::Any) {
        Ok(g) => {
            println!("{test}: on {}", g.describe());
            Some(g)
        }
        Err(e) => {
            if std::env::var("SOLSTICE_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("{test}: SOLSTICE_REQUIRE_GPU=1 but {}", e.message);
            }
            println!("{test}: skipped, {}", e.message);
            None
        }
    }
}

fn office(sky: &str) -> (PreparedScene, Vec<solstice::trace::sensors::Sensor>) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office");
    let mut scene = Scene::new();
    for f in ["materials.rad", "office.rad", &format!("sky_{sky}.rad")] {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    let pts = dir.join("grid.pts");
    let sensors = parse_points(&std::fs::read_to_string(&pts).unwrap(), "grid.pts").unwrap();
    (PreparedScene::new(&scene), sensors)
}

/// GPU against CPU on the office's 160 sensors with `samples` samples each (fixed counts, so that
/// both engines trace the same sample indices with the same seeds).
fn parity(sky: &str, samples: u32) -> (usize, f64, f64, f64) {
    let test = format!("gpu office {sky}");
    let (prep, sensors) = office(sky);
    let p = parity_of(&test, &prep, &sensors, 17, samples);
    assert!(p.beyond3 as f64 <= 0.02 * sensors.len() as f64, "{test}: {} sensors beyond 3 combined SE", p.beyond3);
    assert!(p.worst <= 4.5, "{test}: a sensor {:.2} combined SE from the CPU engine", p.worst);
    (p.beyond3, p.worst, p.bias, p.bias_se)
}

/// One scene's sensors on both engines, compared.
pub(crate) struct Parity {
    /// Sensors more than 3 combined standard errors √(SE_gpu² + SE_cpu²) apart.
    pub(crate) beyond3: usize,
    /// The largest |z| (difference in combined standard errors).
    pub(crate) worst: f64,
    /// Mean relative difference (GPU − CPU)/CPU over the sensors above 50 lux, and its SE.
    pub(crate) bias: f64,
    pub(crate) bias_se: f64,
    /// Per sensor: z.
    pub(crate) z: Vec<f64>,
    pub(crate) cpu: Vec<solstice::trace::sensors::SensorResult>,
    pub(crate) gpu: Vec<solstice::trace::sensors::SensorResult>,
}

/// `sensors` of `prep` on the CPU and the GPU engine, `samples` samples each with `seed`.
pub(crate) fn parity_of(
    test: &str,
    prep: &PreparedScene,
    sensors: &[solstice::trace::sensors::Sensor],
    seed: u32,
    samples: u32,
) -> Parity {
    parity_with(test, prep, sensors, &TraceSettings::default(), seed, samples)
}

/// [`parity_of`] with trace settings `trace` on both engines.
pub(crate) fn parity_with(
    test: &str,
    prep: &PreparedScene,
    sensors: &[solstice::trace::sensors::Sensor],
    trace: &TraceSettings,
    seed: u32,
    samples: u32,
) -> Parity {
    let cpu_o = SensorOptions {
        seed,
        min_samples: samples,
        max_samples: samples,
        trace: trace.clone(),
        ..SensorOptions::default()
    };
    let gpu_o = SensorOptions { engine: Engine::Gpu, ..cpu_o.clone() };
    let t0 = Instant::now();
    let cpu = compute_sensors(prep, sensors, &cpu_o).unwrap();
    let t_cpu = t0.elapsed();
    let t1 = Instant::now();
    let gpu = compute_sensors(prep, sensors, &gpu_o).unwrap_or_else(|e| panic!("{test}: {}", e.message));
    let t_gpu = t1.elapsed();
    let (mut beyond3, mut worst, mut rel, mut rel_var, mut zs) = (0, 0.0f64, Vec::new(), 0.0, Vec::new());
    for (i, (c, g)) in cpu.iter().zip(&gpu).enumerate() {
        assert_eq!(c.samples, g.samples);
        let se = (c.std_error_lux.powi(2) + g.std_error_lux.powi(2)).sqrt().max(1e-9);
        let z = (g.lux - c.lux) / se;
        zs.push(z);
        if z.abs() > 3.0 {
            beyond3 += 1;
            println!(
                "{test}: sensor {i}: CPU {:.2} ± {:.2}, GPU {:.2} ± {:.2} lux (z {z:+.2})",
                c.lux, c.std_error_lux, g.lux, g.std_error_lux
            );
        }
        worst = worst.max(z.abs());
        if c.lux > 50.0 {
            rel.push((g.lux - c.lux) / c.lux);
            rel_var += (se / c.lux).powi(2);
        }
    }
    let n = rel.len() as f64;
    let bias = rel.iter().sum::<f64>() / n;
    let bias_se = rel_var.sqrt() / n;
    println!(
        "{test}: {} sensors × {samples} samples, {beyond3} beyond 3σ, worst |z| {worst:.2}, mean bias {:+.3} % \
         (SE {:.3} %) over {} sensors > 50 lx; CPU {:.2} s, GPU {:.2} s",
        sensors.len(),
        bias * 100.0,
        bias_se * 100.0,
        rel.len(),
        t_cpu.as_secs_f64(),
        t_gpu.as_secs_f64(),
    );
    Parity { beyond3, worst, bias, bias_se, z: zs, cpu, gpu }
}

/// Samples per sensor in the parity tests: few enough for lavapipe in CI;
/// `SOLSTICE_GPU_PARITY_SAMPLES` raises it (bench/gpu.sh does, on a real GPU).
pub(crate) fn parity_samples(default: u32) -> u32 {
    std::env::var("SOLSTICE_GPU_PARITY_SAMPLES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Overcast: no sun, so the GPU engine runs the CPU engine's estimator step for step on the same
/// sample sequences; the engines differ only by rounding, and the mean bias must be within
/// 0.5 % outright.
#[test]
fn office_overcast_matches_cpu() {
    if gpu_or_skip("gpu office overcast").is_none() {
        return;
    }
    let (_, _, bias, _) = parity("overcast", parity_samples(64));
    assert!(bias.abs() <= 0.005, "mean bias {:+.3} %", bias * 100.0);
}

/// Clear sky: sun, sky and the sunlit-patch strategy (the pane is a portal), which the GPU
/// engine runs as the CPU engine's sensors do (a landing traced per vertex, the same draws), so
/// the engines trace the same paths and the mean bias must be within 0.5 % outright. Before the
/// strategy was on the GPU the estimators differed and agreed only statistically.
#[test]
fn office_clear_matches_cpu() {
    if gpu_or_skip("gpu office clear").is_none() {
        return;
    }
    let (_, worst, bias, _) = parity("clear", parity_samples(64));
    assert!(bias.abs() <= 0.005, "mean bias {:+.3} %", bias * 100.0);
    assert!(worst <= 1.0, "a sensor {worst:.2} combined SE from the CPU engine");
}

/// Without `use_portals` (the C ABI's `use_portals = 0`) neither engine samples the sky or the
/// indirect rays through the pane, yet both run the sunlit patch on it (the CPU engine's portals
/// stay known): the same paths again. Before the GPU kept the portals' table for the patch it
/// left the strategy out here, a different estimator that agrees only statistically (so no
/// worst |z| within 1 over 40 sensors).
#[test]
fn office_clear_without_portal_sampling_matches_cpu() {
    if gpu_or_skip("gpu office clear, use_portals off").is_none() {
        return;
    }
    let (prep, sensors) = office("clear");
    let trace = TraceSettings { use_portals: false, ..TraceSettings::default() };
    let test = "gpu office clear, use_portals off";
    let p = parity_with(test, &prep, &sensors[..40], &trace, 17, parity_samples(64));
    assert_parity(test, &p);
    assert!(p.worst <= 1.0, "{test}: a sensor {:.2} combined SE from the CPU engine", p.worst);
}

/// A ground plane of dark grey plastic and a 4 × 2 m wall mirror at y = 3 facing −y, under a
/// uniform sky and a sun (6e6 W/sr/m²) in front of the mirror, whose image the mirror throws onto
/// the ground and the sensors in front of it. `mirror`: the mirror's material line.
pub(crate) fn mirror_wall_text(mirror: &str) -> String {
    format!(
        "void plastic grey 0 0 5 .2 .2 .2 0 0\n{mirror}\n{}{}{}{}",
        polygon("grey", "floor", &[[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [5.0, 5.0, 0.0], [-5.0, 5.0, 0.0]]),
        polygon("silver", "wall", &[[-2.0, 3.0, 0.0], [2.0, 3.0, 0.0], [2.0, 3.0, 2.0], [-2.0, 3.0, 2.0]]),
        sun(6e6, MIRROR_WALL_SUN),
        uniform_sky(20.0, 4.0)
    )
}

pub(crate) const MIRROR_WALL_SUN: [f64; 3] = [0.3, -0.5, 0.8];

/// The wall mirror's sensors (see `mirror_virtual_sun_matches_cpu`).
pub(crate) fn mirror_wall_sensors() -> Vec<solstice::trace::sensors::Sensor> {
    let (facing, up) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    vec![
        sensor([0.0, 2.5, 0.5], facing),
        sensor([-1.0, 2.6, 0.4], facing),
        sensor([0.5, 2.2, 0.6], facing),
        sensor([1.0, 2.5, 0.3], facing),
        sensor([0.0, 2.5, 0.05], up),
        sensor([-1.0, 2.2, 0.05], up),
        sensor([0.0, 0.0, 0.05], up),
        sensor([3.5, 2.5, 0.05], up),
        sensor([0.0, 3.5, 0.05], up),
        sensor([0.0, 5.0, 0.05], up),
    ]
}

/// The wall mirror's virtual sun on the GPU engine against the CPU engine (no glass, hence no
/// portals and no sunlit-patch strategy: both engines draw the same sample sequences, so they
/// agree to rounding and the mean bias must be within 0.5 % outright). Sensors 0–3 face the
/// mirror (+y) with the sun behind them: they receive sun only by way of the mirror, its image
/// (0.9 × the sun's irradiance at cos 0.505, about 33,000 lux) two thirds of their light; 4–5 on
/// the ground in the mirror's sun patch (sun and its image), 6–7 in the sun only, 8 in the
/// mirror's shadow behind it, 9 behind it in the sun. Without the virtual source on the GPU,
/// sensors 0–5 read 33,000 lux less there (z in the hundreds).
#[test]
fn mirror_virtual_sun_matches_cpu() {
    if gpu_or_skip("gpu mirror wall").is_none() {
        return;
    }
    let (_, prep) = prepare(&mirror_wall_text("void mirror silver 0 0 3 .9 .9 .9"));
    assert_eq!(prep.mirrors.len(), 1, "one mirror plane");
    let p = parity_of("gpu mirror wall", &prep, &mirror_wall_sensors(), 31, parity_samples(1024));
    for (i, ((c, g), z)) in p.cpu.iter().zip(&p.gpu).zip(&p.z).enumerate() {
        println!(
            "gpu mirror wall: sensor {i}: CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux (z {z:+.2})",
            c.lux, c.std_error_lux, g.lux, g.std_error_lux
        );
    }
    // The image's irradiance at the facing sensors: mirror × sun radiance × disc × cos.
    let l = glam::DVec3::from(MIRROR_WALL_SUN).normalize();
    let image = 179.0 * 0.9 * 6e6 * disc_solid_angle(0.533) * l.y.abs();
    for i in 0..4 {
        assert!(
            p.cpu[i].lux > image,
            "sensor {i}: the CPU engine's {:.0} lux lack the image's {image:.0}",
            p.cpu[i].lux
        );
        assert!(p.cpu[i].lux < 1.6 * image, "sensor {i}: {:.0} lux, the image {image:.0}", p.cpu[i].lux);
    }
    assert!(p.cpu[8].lux < 0.2 * p.cpu[9].lux, "sensor 8 in the mirror's shadow");
    assert_eq!(p.beyond3, 0, "sensors beyond 3 combined SE (worst |z| {:.2})", p.worst);
    assert!(p.bias.abs() <= 0.005, "mean bias {:+.3} %", p.bias * 100.0);
}

/// tests/data/mirror_shelf (tests/mirror_shelf.rs' room with its exterior mirror light shelf)
/// under its sky: the data folder and the prepared scene.
fn mirror_shelf() -> (PathBuf, PreparedScene) {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/mirror_shelf");
    let mut scene = Scene::new();
    scene.load(&data.join("shelf.rad")).unwrap();
    scene.load(&data.join("sky.rad")).unwrap();
    (data, PreparedScene::new(&scene))
}

/// The brightest pixel's luminance (cd/m²).
fn peak_luminance(a: &Accumulation) -> f64 {
    a.luminance_image().iter().cloned().fold(0.0f32, f32::max) as f64
}

/// The sun-image view's light shelf (tests/mirror_shelf.rs: a side-lit room, an exterior light
/// shelf whose mirror top throws the sun through the upper pane onto the ceiling) on the GPU
/// engine against the CPU engine. The pane is a portal, so both engines add the sunlit-patch
/// strategy and trace the same paths (`assert_parity`). Ceiling sensors 0 and 1 are lit by the reflected sun,
/// which rtrace -dr 0 (no virtual sources) puts at a fifteenth: checked on the GPU too.
#[test]
fn mirror_light_shelf_matches_cpu() {
    if gpu_or_skip("gpu mirror shelf").is_none() {
        return;
    }
    let (data, prep) = mirror_shelf();
    assert_eq!(prep.mirrors.len(), 1, "one mirror plane");
    let sensors = sensor_points(&data.join("sensors.pts"));
    let without = repeats(&data.join("reference_dr0.txt"));
    let p = parity_of("gpu mirror shelf", &prep, &sensors, 11, parity_samples(8192));
    for (i, ((c, g), z)) in p.cpu.iter().zip(&p.gpu).zip(&p.z).enumerate() {
        println!(
            "gpu mirror shelf: sensor {i}: CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux (z {z:+.2}); rtrace -dr 0 {:.1}",
            c.lux, c.std_error_lux, g.lux, g.std_error_lux, without[i].0
        );
    }
    for i in [0, 1] {
        assert!(p.gpu[i].lux > 10.0 * without[i].0, "sensor {i}: the GPU misses the mirror's sun");
    }
    assert_parity("gpu mirror shelf", &p);
}

/// Sensor parity where both engines run the same strategies on the same sample sequences (every
/// sensor scene since the sunlit patch is on the GPU): they differ by rounding only, so no sensor
/// beyond 3 combined SE and the mean bias within 0.5 % outright.
pub(crate) fn assert_parity(test: &str, p: &Parity) {
    for (i, ((c, g), z)) in p.cpu.iter().zip(&p.gpu).zip(&p.z).enumerate() {
        println!(
            "{test}: sensor {i}: CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux (z {z:+.2})",
            c.lux, c.std_error_lux, g.lux, g.std_error_lux
        );
    }
    assert_eq!(p.beyond3, 0, "{test}: sensors beyond 3 combined SE (worst |z| {:.2})", p.worst);
    assert!(p.bias.abs() <= 0.005, "{test}: mean bias {:+.3} %", p.bias * 100.0);
}

/// Uniform sky of radiance L over an open plane: E = π·L exactly, as tight as the CPU test
/// (analytic.rs): within 0.5 % and within 4 SE (+0.05 % for single precision).
#[test]
fn uniform_sky_is_analytic() {
    if gpu_or_skip("gpu uniform sky").is_none() {
        return;
    }
    let l = 10.0;
    let (_, prep) = prepare(&uniform_sky(l, 2.0));
    let sensors = [sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), sensor([3.0, -2.0, 1.5], [0.0, 0.0, 1.0])];
    let o = SensorOptions { engine: Engine::Gpu, ..options(11, 0.001) };
    let res = compute_sensors(&prep, &sensors, &o).unwrap_or_else(|e| panic!("{}", e.message));
    let expected = 179.0 * std::f64::consts::PI * l;
    for r in &res {
        println!(
            "gpu uniform sky: E = {:.3} lux, expected {expected:.3}, SE {:.4} ({} samples)",
            r.lux, r.std_error_lux, r.samples
        );
        assert!(r.std_error_lux < 0.001 * expected, "SE {} too large for a 0.5 % test", r.std_error_lux);
        assert!((r.lux - expected).abs() <= 0.005 * expected, "E = {} lux, expected {expected}", r.lux);
        assert!(
            (r.lux - expected).abs() <= 4.0 * r.std_error_lux + 5e-4 * expected,
            "E = {} lux, expected {expected}",
            r.lux
        );
    }
}

/// The kernels draw the CPU engine's sample sequences value for value.
#[test]
fn sampler_matches_cpu() {
    let Some(gpu) = gpu_or_skip("gpu sampler") else { return };
    let keys: Vec<[u32; 4]> =
        (0..256u32).map(|i| [i % 5 + 1, i.wrapping_mul(2_654_435_761), i * 7 + (i >> 3) * 1_000_003, 0]).collect();
    let draws = solstice::gpu::sensors::sampler_check(&gpu, &keys).unwrap_or_else(|e| panic!("{}", e.message));
    for (k, d) in keys.iter().zip(draws.chunks(2)) {
        let mut s = Sampler::new(k[0], k[1], k[2]);
        let (a, b) = s.next_2d();
        let (c, e) = (s.next_1d(), s.next_1d());
        for _ in 0..12 {
            s.next_2d();
        }
        let (f, g) = s.next_2d();
        let h = s.next_1d();
        assert_eq!([d[0][0], d[0][1], d[0][2], d[0][3]], [a, b, c, e], "key {k:?}");
        assert_eq!([d[1][0], d[1][1], d[1][2]], [f, g, h], "key {k:?} (PCG part)");
    }
}

/// A broken shader through the test hook: an error status with the file and line, no panic,
/// and the device still works afterwards.
#[test]
fn broken_shader_is_an_error() {
    let Some(gpu) = gpu_or_skip("gpu broken shader") else { return };
    let source = Stage::SamplerCheck.source().replace("fn sampler_check(", "fn sampler_check(broken ");
    let e = solstice::gpu::sensors::pipeline(&gpu, Stage::SamplerCheck, &source, &[])
        .expect_err("a broken shader compiled");
    println!("broken shader: {}", e.message);
    assert_eq!(e.kind, solstice::ErrorKind::Gpu);
    assert!(e.message.contains("shader error"), "{}", e.message);
    assert!(solstice::gpu::sensors::sampler_check(&gpu, &[[1, 2, 3, 0]]).is_ok(), "device unusable after the error");
}

/// A buffer over the adapter's limits is refused with a message naming the limit.
#[test]
fn buffer_over_the_limit_is_an_error() {
    let Some(gpu) = gpu_or_skip("gpu buffer limit") else { return };
    let too_big = gpu.limits.max_buffer_size.max(gpu.limits.max_storage_buffer_binding_size) + 16;
    let e = gpu.check_buffer("a test buffer", too_big).unwrap_err();
    println!("buffer limit: {}", e.message);
    assert!(e.message.contains("over the adapter's limit"), "{}", e.message);
}

/// A lost device (destroyed here) makes the next run fail with a message, not a panic.
#[test]
fn lost_device_is_an_error() {
    if gpu_or_skip("gpu device loss").is_none() {
        return;
    }
    let gpu = Gpu::open_new(AdapterChoice::Any).unwrap();
    gpu.device.destroy();
    let _ = gpu.device.poll(wgpu::PollType::wait_indefinitely());
    let (_, prep) = prepare(&uniform_sky(1.0, 1.0));
    let sensors = [sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
    let o = SensorOptions { engine: Engine::Gpu, ..options(1, 0.05) };
    let e = solstice::trace::sensors::compute_sensors_on(&gpu, &prep, &sensors, &o).unwrap_err();
    println!("device loss: {}", e.message);
    assert_eq!(e.kind, solstice::ErrorKind::Gpu);
}

/// `auto` never picks a CPU adapter: where only lavapipe exists it runs on the CPU engine and
/// gives the CPU engine's numbers exactly.
#[test]
fn auto_without_a_hardware_gpu_is_the_cpu_engine() {
    if Gpu::open(AdapterChoice::Hardware).is_ok() {
        println!("auto: a hardware GPU exists; nothing to check here");
        return;
    }
    let (_, prep) = prepare(&uniform_sky(1.0, 1.0));
    let sensors = [sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
    let cpu = compute_sensors(&prep, &sensors, &options(5, 0.02)).unwrap();
    let auto = compute_sensors(&prep, &sensors, &SensorOptions { engine: Engine::Auto, ..options(5, 0.02) }).unwrap();
    assert_eq!(cpu[0].lux, auto[0].lux);
    assert_eq!(cpu[0].samples, auto[0].samples);
}

/// The sample office's view `vf` (views/VF.vf) under `sky`, with its camera at `side`².
pub(crate) fn office_view(sky: &str, vf: &str, side: usize) -> (PreparedScene, Camera) {
    let (prep, _) = office(sky);
    let mut view = View::default();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("samples/office/views/{vf}.vf"));
    view.apply_view_file(&path.display().to_string()).unwrap();
    (prep, Camera::new(&view, side, side).unwrap())
}

/// `passes` passes of `camera` on `engine` (seed 23), with the engine's time.
pub(crate) fn render_with(engine: Engine, prep: &PreparedScene, camera: &Camera, passes: u32) -> (Accumulation, f64) {
    let t = Instant::now();
    let budget = Budget { passes: Some(passes), time: None };
    let r = render_on(engine, prep, camera, &TraceSettings::default(), 23, budget, |_, _| Ok(()))
        .unwrap_or_else(|e| panic!("{engine:?} render: {}", e.message));
    assert_eq!(r.engine, engine);
    (r.acc, t.elapsed().as_secs_f64())
}

/// The session's glare estimate of an accumulated image (Ev, DGP and the image quadrants' mean
/// luminance, with standard errors from the per-pixel variances).
pub(crate) fn glare_of(acc: &Accumulation, camera: &Camera) -> GlareEstimate {
    let geom = PixelGeometry::new(&camera.frame, camera.width, camera.height).unwrap();
    let (w, h) = (camera.width, camera.height);
    let regions: Vec<SessionRegion> = (0..4)
        .map(|q| {
            let (x0, row0) = ((q % 2) * w / 2, (q / 2) * h / 2);
            SessionRegion {
                name: format!("quadrant {q}"),
                region: Region::PixelRect { x0, row0, x1: x0 + w / 2, row1: row0 + h / 2 },
                surround: None,
            }
        })
        .collect();
    let (lum, var) = (acc.luminance_image(), acc.variance_image());
    estimate(&lum, &var, acc.passes, &geom, &GlareOptions::default(), &regions).unwrap()
}

/// Two renders of one camera that trace the same paths (the same seed and strategies): at least
/// 95 % of the pixels' mean luminance within 0.1 % of the CPU's, which an independent estimator
/// of the noise would not meet.
pub(crate) fn assert_pixels_agree(test: &str, cpu: &Accumulation, gpu: &Accumulation) {
    let n = cpu.width * cpu.height;
    let close = (0..n)
        .filter(|&i| {
            let (a, b) = (gpu.mean_luminance(i), cpu.mean_luminance(i));
            (a - b).abs() <= 1e-3 * b.abs().max(1e-3)
        })
        .count();
    println!("{test}: {close} of {n} pixels within 0.1 % of the CPU's");
    assert!(close as f64 >= 0.95 * n as f64, "{test}: only {close} of {n} pixels agree");
}

/// |a − b| in combined standard errors.
pub(crate) fn z(a: f64, sa: f64, b: f64, sb: f64) -> f64 {
    (a - b) / (sa * sa + sb * sb).sqrt().max(1e-12)
}

/// One view's glare estimates on the CPU (`c`) and GPU (`g`) engine: Ev and each quadrant's
/// mean luminance within 3 combined standard errors.
pub(crate) fn assert_view_parity(test: &str, c: &GlareEstimate, g: &GlareEstimate) {
    let z_ev = z(g.ev, g.ev_se, c.ev, c.ev_se);
    println!("{test}: Ev CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux (z {z_ev:+.2})", c.ev, c.ev_se, g.ev, g.ev_se);
    assert!(z_ev.abs() <= 3.0, "{test}: Ev {z_ev:+.2} combined SE apart");
    for (rc, rg) in c.regions.iter().zip(&g.regions) {
        let zr = z(rg.tal, rg.tal_se, rc.tal, rc.tal_se);
        println!(
            "{test} {}: CPU {:.2} ± {:.2}, GPU {:.2} ± {:.2} cd/m² (z {zr:+.2})",
            rc.name, rc.tal, rc.tal_se, rg.tal, rg.tal_se
        );
        assert!(zr.abs() <= 3.0, "{test}: {}: {zr:+.2} combined SE apart", rc.name);
    }
}

/// A 256² render of the office's sunlit view (angular fisheye, clear sky: sun, sky, the sunlit
/// patch on the floor) on both engines: Ev, DGP and each quadrant's mean luminance within 3
/// combined standard errors (the session's glare estimate on both images, its standard errors
/// from the per-pixel variance of 4 passes). Both engines draw each pass's sunlit-patch landings
/// from the same set (traced on the host), so they trace the same paths: at least 95 % of the
/// pixels' mean luminance within 0.1 % of the CPU's (an independent estimator of this noise
/// would match almost none).
#[test]
fn render_matches_cpu() {
    if gpu_or_skip("gpu render").is_none() {
        return;
    }
    let (prep, camera) = office_view("clear", "sunlit", 256);
    let passes = 4;
    let (cpu, t_cpu) = render_with(Engine::Cpu, &prep, &camera, passes);
    let (gpu, t_gpu) = render_with(Engine::Gpu, &prep, &camera, passes);
    assert_eq!(gpu.passes, passes);
    let (c, g) = (glare_of(&cpu, &camera), glare_of(&gpu, &camera));
    println!(
        "gpu render {}×{} × {passes} passes: Ev CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux; DGP CPU {:.4} ± {:.4}, \
         GPU {:.4} ± {:.4}; CPU {t_cpu:.2} s, GPU {t_gpu:.2} s",
        camera.width, camera.height, c.ev, c.ev_se, g.ev, g.ev_se, c.dgp, c.dgp_se, g.dgp, g.dgp_se
    );
    assert!(c.ev > 100.0 && c.dgp > 0.1, "a view with light in it (Ev {}, DGP {})", c.ev, c.dgp);
    let z_dgp = z(g.dgp, g.dgp_se, c.dgp, c.dgp_se);
    assert!(z_dgp.abs() <= 3.0, "DGP {z_dgp:+.2} combined SE apart");
    assert_view_parity("gpu render", &c, &g);
    assert_pixels_agree("gpu render", &cpu, &gpu);
    for rc in &c.regions {
        assert!(rc.tal > 0.0 && rc.tal_se > 0.0, "{}: no light or no spread", rc.name);
    }
}

/// The office's fisheye sees the sun through the window: the sun pixels' exact term (coverage ×
/// glass transmittance, traced on the device) gives the CPU engine's Ev, which the sun
/// dominates (about 48,000 lux of it).
#[test]
fn render_sun_pixels_match_cpu() {
    if gpu_or_skip("gpu render sun").is_none() {
        return;
    }
    let (prep, camera) = office_view("clear", "fisheye", 64);
    let (cpu, _) = render_with(Engine::Cpu, &prep, &camera, 4);
    let (gpu, _) = render_with(Engine::Gpu, &prep, &camera, 4);
    let (c, g) = (glare_of(&cpu, &camera), glare_of(&gpu, &camera));
    let z_ev = z(g.ev, g.ev_se, c.ev, c.ev_se);
    // The brightest pixel is a sun pixel on both: its luminance to f32 rounding of the same
    // four transmittance rays per pass, plus its small remaining (sky-hidden) part.
    let (pc, pg) = (peak_luminance(&cpu), peak_luminance(&gpu));
    println!(
        "gpu render sun: Ev CPU {:.1} ± {:.1}, GPU {:.1} ± {:.1} lux (z {z_ev:+.2}); peak pixel CPU {pc:.4e}, \
         GPU {pg:.4e} cd/m²",
        c.ev, c.ev_se, g.ev, g.ev_se
    );
    assert!(pc > 1e6, "no sun pixel in the CPU image (peak {pc} cd/m²)");
    assert!((pg - pc).abs() <= 0.01 * pc, "peak pixel {pg} against {pc} cd/m²");
    assert!(z_ev.abs() <= 3.0, "Ev {z_ev:+.2} combined SE apart");
}

/// A camera that sees the sun's image in the light shelf's mirror through the pane
/// (tests/mirror_shelf.rs' sun-image view, 48², 1.5° across): the image's pixels are the exact
/// mirror term (coverage × transmittance to the mirror, reflected into the sun's disc, traced on
/// the device), so the GPU's image total Σ L·ω and its brightest pixel are the CPU engine's
/// (both within 0.5 %), and the total is rtrace's radiance along the image × the disc (0.5 %, as
/// on the CPU).
#[test]
fn render_sun_image_in_a_mirror_matches_cpu() {
    if gpu_or_skip("gpu render mirror image").is_none() {
        return;
    }
    let (data, prep) = mirror_shelf();
    let text = std::fs::read_to_string(data.join("sun_image_view.txt")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let (ray, radiance) = (&rows[0], rows[1][0]);
    let view = View::parse_header_line(&format!(
        "-vtv -vp {} {} {} -vd {} {} {} -vu 0 0 1 -vh 1.5 -vv 1.5",
        ray[0], ray[1], ray[2], ray[3], ray[4], ray[5]
    ))
    .unwrap();
    let camera = Camera::new(&view, 48, 48).unwrap();
    let (cpu, t_cpu) = render_with(Engine::Cpu, &prep, &camera, 4);
    let (gpu, t_gpu) = render_with(Engine::Gpu, &prep, &camera, 4);
    let (w, h) = (camera.width, camera.height);
    let total = |a: &Accumulation| -> f64 {
        a.luminance_image()
            .iter()
            .enumerate()
            .map(|(k, &l)| l as f64 / 179.0 * camera.frame.pixel_omega(k % w, k / w, w, h))
            .sum()
    };
    let disc = disc_solid_angle(0.533);
    let (tc, tg, pc, pg) = (total(&cpu), total(&gpu), peak_luminance(&cpu), peak_luminance(&gpu));
    println!(
        "gpu render mirror image 48² × 4 passes: Σ L·ω CPU {tc:.5e}, GPU {tg:.5e}, rtrace × Ω_sun {:.5e}; peak pixel \
         CPU {pc:.4e}, GPU {pg:.4e} cd/m²; CPU {t_cpu:.2} s, GPU {t_gpu:.2} s",
        radiance * disc
    );
    assert!(pc > 1e8, "the CPU image sees the sun's image (peak {pc:.3e} cd/m²)");
    assert!((tg / tc - 1.0).abs() <= 5e-3, "Σ L·ω {tg:.5e} against the CPU's {tc:.5e}");
    assert!((tg / (radiance * disc) - 1.0).abs() <= 5e-3, "Σ L·ω {tg:.5e} against rtrace's");
    assert!((pg / pc - 1.0).abs() <= 5e-3, "peak pixel {pg:.4e} against {pc:.4e} cd/m²");
}

/// Every view type the CPU supports makes the same camera rays on the GPU: under the overcast
/// sky (no CPU-only strategy) both engines trace the same paths for each (seed, pixel, pass),
/// so the images agree pixel by pixel to rounding; a wrong ray (a flipped axis, a wrong fisheye
/// mapping or circle) would move whole regions.
#[test]
fn render_view_types_match_cpu() {
    if gpu_or_skip("gpu render views").is_none() {
        return;
    }
    let (prep, _) = office("overcast");
    let views = [
        "-vtv -vp 1.2 0.9 1.2 -vd 0.3 -1 0.1 -vu 0 0 1 -vh 70 -vv 50 -vs 0.1 -vl -0.05",
        "-vtl -vp 2.5 5 1.4 -vd 0 -1 0 -vu 0 0 1 -vh 4 -vv 2.5",
        "-vth -vp 1.2 0.9 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180",
        "-vta -vp 0.8 6.0 1.5 -vd 0 -1 -0.5 -vu 0 0 1 -vh 180 -vv 150",
        "-vts -vp 1.2 0.9 1.2 -vd 0 -1 0.2 -vu 0 0 1 -vh 200 -vv 200",
        "-vtc -vp 2.5 3 1.4 -vd 0 -1 0 -vu 0 0 1 -vh 300 -vv 60",
    ];
    for v in views {
        let args: Vec<String> = v.split_whitespace().map(String::from).collect();
        let (view, _) = View::parse_args(&args).unwrap();
        let camera = Camera::new(&view, 48, 48).unwrap();
        let (cpu, _) = render_with(Engine::Cpu, &prep, &camera, 2);
        let (gpu, _) = render_with(Engine::Gpu, &prep, &camera, 2);
        let (lc, lg) = (cpu.luminance_image(), gpu.luminance_image());
        let close = lc.iter().zip(&lg).filter(|&(&a, &b)| (a - b).abs() <= 1e-3 * a.abs().max(1e-3)).count();
        let (sc, sg) = (lc.iter().map(|&x| x as f64).sum::<f64>(), lg.iter().map(|&x| x as f64).sum::<f64>());
        let lit = lc.iter().filter(|&&x| x > 0.0).count();
        println!(
            "gpu render {v}: {}×{}, {close} of {} pixels within 0.1 %, mean luminance CPU {:.3}, GPU {:.3}",
            camera.width,
            camera.height,
            lc.len(),
            sc / lc.len() as f64,
            sg / lc.len() as f64
        );
        assert!(lit > lc.len() / 3, "{v}: only {lit} lit pixels");
        assert!(close as f64 >= 0.95 * lc.len() as f64, "{v}: only {close} of {} pixels agree", lc.len());
        assert!((sg - sc).abs() <= 0.01 * sc, "{v}: mean luminance {sg} against {sc}");
    }
}

/// `solstice render --engine gpu` where the Vulkan loader finds no driver (VK_ICD_FILENAMES
/// names none): an error naming what is missing, no panic; `--engine auto` renders on the CPU.
#[test]
fn render_without_an_adapter_is_an_error() {
    let out = std::env::temp_dir().join(format!("solstice_gpu_noadapter_{}.hdr", std::process::id()));
    let run = |engine: &str| {
        office_without_adapter(|c| {
            c.args(["render", "--engine", engine, "materials.rad", "office.rad", "sky_overcast.rad"])
                .args(["-vf", "views/desk.vf", "-x", "16", "-y", "16", "--passes", "1", "--quiet", "-o"])
                .arg(&out)
        })
    };
    let gpu = run("gpu");
    let err = String::from_utf8_lossy(&gpu.stderr);
    println!("render --engine gpu without adapter: {err}");
    assert!(!gpu.status.success(), "rendered without an adapter");
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let auto = run("auto");
    assert!(auto.status.success(), "auto: {}", String::from_utf8_lossy(&auto.stderr));
    assert!(out.exists());
    let _ = std::fs::remove_file(&out);
}

/// `auto` never renders on a CPU adapter: where only lavapipe (or nothing) exists it renders on
/// the CPU engine, says why, and gives the CPU engine's image exactly.
#[test]
fn render_auto_without_a_hardware_gpu_is_the_cpu_engine() {
    if Gpu::open(AdapterChoice::Hardware).is_ok() {
        println!("render auto: a hardware GPU exists; nothing to check here");
        return;
    }
    let (prep, camera) = office_view("clear", "desk", 24);
    let budget = Budget { passes: Some(2), time: None };
    let trace = TraceSettings::default();
    let auto = render_on(Engine::Auto, &prep, &camera, &trace, 5, budget, |_, _| Ok(())).unwrap();
    let cpu = render_on(Engine::Cpu, &prep, &camera, &trace, 5, budget, |_, _| Ok(())).unwrap();
    println!("render auto: {} ({:?})", auto.device, auto.fallback);
    assert_eq!(auto.engine, Engine::Cpu);
    assert!(
        auto.fallback.as_deref().is_some_and(|why| why.contains("no discrete or integrated GPU")),
        "{:?}",
        auto.fallback
    );
    assert_eq!(auto.acc.luminance_image(), cpu.acc.luminance_image());
    assert_eq!(auto.acc.variance_image(), cpu.acc.variance_image());
}

// ------------------------------------------------------------------------------------------------
// Sessions on the GPU engine

use solstice::session::{FrameInfo, LiveScene, Session, SessionOptions};
use std::time::Duration;

/// The sample office under `sky` as a live scene, the exterior blinds on layer 1 (`blinds`
/// visible or not).
pub(crate) fn live_office(sky: &str, blinds: bool) -> Arc<LiveScene> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office");
    let live = Arc::new(LiveScene::new());
    for f in ["materials.rad", "office.rad", &format!("sky_{sky}.rad")] {
        live.load(&dir.join(f), 0).unwrap();
    }
    live.load(&dir.join("blinds.rad"), 1).unwrap();
    live.edit(|s| {
        s.set_layer_visible(1, blinds);
        Ok(())
    })
    .unwrap();
    live
}

fn office_view_file(vf: &str) -> View {
    let mut view = View::default();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("samples/office/views/{vf}.vf"));
    view.apply_view_file(&path.display().to_string()).unwrap();
    view
}

pub(crate) fn session_on(engine: Engine, live: &Arc<LiveScene>, vf: &str, side: usize) -> Session {
    let options = SessionOptions { width: side, height: side, seed: 29, engine, ..SessionOptions::default() };
    Session::new(live.clone(), office_view_file(vf), options).unwrap_or_else(|e| panic!("{engine:?}: {}", e.message))
}

/// One frame (`step` with a zero budget renders exactly one).
pub(crate) fn one_frame(s: &Session) -> FrameInfo {
    let info = s.step(Duration::ZERO).unwrap();
    assert_eq!(info.frames_rendered, 1);
    info
}

/// Pixels (of the current images) within 0.1 % of each other, and the mean luminances.
pub(crate) fn pixels_agree(a: &Session, b: &Session) -> (usize, usize, f64, f64) {
    let lum = |s: &Session| -> Vec<f32> {
        s.radiance().unwrap().2.iter().map(|&c| solstice::image::display::luminance(c)).collect()
    };
    let (la, lb) = (lum(a), lum(b));
    let close = la.iter().zip(&lb).filter(|&(&x, &y)| (x - y).abs() <= 1e-3 * x.abs().max(1e-3)).count();
    let mean = |l: &[f32]| l.iter().map(|&x| x as f64).sum::<f64>() / l.len() as f64;
    (close, la.len(), mean(&la), mean(&lb))
}

/// 128² sessions of the office on the GPU engine against the same sessions on the CPU engine
/// (seed 29), clear sky. The fisheye sees the sun through the window: frame 0 exists on the GPU
/// and is the CPU's direct-only 2×2-block preview, whose Ev the sun pixels' exact term dominates
/// (the same to rounding on both). The sunlit view (the sun patch on the floor, sampled from the
/// same per-pass landing sets on both): after three path-traced frames Ev and DGP within 3
/// combined standard errors and 95 % of the pixels within 0.1 % (the same paths).
#[test]
fn session_on_gpu_matches_cpu() {
    if gpu_or_skip("gpu session").is_none() {
        return;
    }
    let live = live_office("clear", false);
    let t = Instant::now();
    let gpu = session_on(Engine::Gpu, &live, "fisheye", 128);
    let cpu = session_on(Engine::Cpu, &live, "fisheye", 128);
    let g0 = one_frame(&gpu);
    let t0 = t.elapsed().as_secs_f64();
    let c0 = one_frame(&cpu);
    assert_eq!((g0.engine, g0.fallback.as_deref()), (Engine::Gpu, None), "frame 0 on the GPU engine");
    assert_eq!(c0.engine, Engine::Cpu);
    assert_eq!((g0.frames_total, c0.frames_total), (1, 1));
    let (eg, ec) = (gpu.glare().unwrap(), cpu.glare().unwrap());
    println!("gpu session fisheye frame 0 (with any compile): {t0:.2} s; Ev GPU {:.1}, CPU {:.1} lux", eg.ev, ec.ev);
    assert!(ec.ev > 10_000.0, "the fisheye sees the sun (Ev {} lux)", ec.ev);
    assert!((eg.ev - ec.ev).abs() <= 0.01 * ec.ev, "frame 0 Ev {} against {} lux", eg.ev, ec.ev);

    let gpu = session_on(Engine::Gpu, &live, "sunlit", 128);
    let cpu = session_on(Engine::Cpu, &live, "sunlit", 128);
    let t = Instant::now();
    for _ in 0..4 {
        let g = one_frame(&gpu);
        assert_eq!(g.engine, Engine::Gpu, "{:?}", g.fallback);
    }
    let t_frames = t.elapsed().as_secs_f64() / 4.0;
    for _ in 0..4 {
        one_frame(&cpu);
    }
    let (g, c) = (gpu.glare().unwrap(), cpu.glare().unwrap());
    assert_eq!((g.frames, g.passes), (4, 3));
    let z_ev = z(g.ev, g.ev_se, c.ev, c.ev_se);
    let z_dgp = z(g.dgp, g.dgp_se, c.dgp, c.dgp_se);
    println!(
        "gpu session sunlit 128² after 3 frames: Ev GPU {:.1} ± {:.1}, CPU {:.1} ± {:.1} lux (z {z_ev:+.2}); DGP GPU \
         {:.4} ± {:.4}, CPU {:.4} ± {:.4} (z {z_dgp:+.2}); GPU {t_frames:.2} s per frame (frame 0 included)",
        g.ev, g.ev_se, c.ev, c.ev_se, g.dgp, g.dgp_se, c.dgp, c.dgp_se
    );
    assert!(c.ev > 100.0 && c.dgp > 0.1 && c.dgp < 0.9, "a view with light in it (Ev {}, DGP {})", c.ev, c.dgp);
    assert!(g.ev_se > 0.0 && c.ev_se > 0.0 && g.dgp_se > 0.0 && c.dgp_se > 0.0, "standard errors from 3 frames");
    assert!(z_ev.abs() <= 3.0, "Ev {z_ev:+.2} combined SE apart");
    assert!(z_dgp.abs() <= 3.0, "DGP {z_dgp:+.2} combined SE apart");
    let (close, n, _, _) = pixels_agree(&gpu, &cpu);
    println!("gpu session sunlit: {close} of {n} pixels within 0.1 % of the CPU's");
    assert!(close as f64 >= 0.95 * n as f64, "only {close} of {n} pixels agree");
}

/// An edit on a GPU session (the exterior blinds hidden, overcast sky: no CPU-only strategy, so
/// both engines trace the same paths): the scene version changes, the image restarts at frame
/// 0, which is the new scene's (the CPU session's frame 0 after the same edit, pixel for pixel
/// to rounding) and brighter than with the blinds; the next frame is frame 1 of the new image.
#[test]
fn session_edit_restarts_on_gpu() {
    if gpu_or_skip("gpu session edit").is_none() {
        return;
    }
    let live = live_office("overcast", true);
    let gpu = session_on(Engine::Gpu, &live, "desk", 128);
    let cpu = session_on(Engine::Cpu, &live, "desk", 128);
    for s in [&gpu, &cpu] {
        one_frame(s);
        one_frame(s);
    }
    let before = gpu.info();
    assert_eq!((before.frames_total, before.engine), (2, Engine::Gpu), "{:?}", before.fallback);
    let (close, n, mg, mc) = pixels_agree(&gpu, &cpu);
    println!(
        "gpu session edit, frame 1 with blinds: {close} of {n} pixels within 0.1 %, mean {mg:.4} GPU, {mc:.4} CPU"
    );
    assert!(close as f64 >= 0.95 * n as f64, "frame 1: only {close} of {n} pixels agree");
    let ev_blinds = gpu.glare().unwrap().ev;
    live.edit(|s| {
        s.set_layer_visible(1, false);
        Ok(())
    })
    .unwrap();
    let t = Instant::now();
    let after = one_frame(&gpu);
    let t_edit = t.elapsed().as_secs_f64() * 1e3;
    one_frame(&cpu);
    assert!(after.scene_version > before.scene_version, "{} then {}", before.scene_version, after.scene_version);
    assert_eq!((after.frames_total, after.engine), (1, Engine::Gpu), "{:?}", after.fallback);
    let (close, n, mg, mc) = pixels_agree(&gpu, &cpu);
    let ev_open = gpu.glare().unwrap().ev;
    println!(
        "gpu session edit: blinds hidden → frame 0 in {t_edit:.0} ms; {close} of {n} pixels within 0.1 % of the CPU's, \
         mean {mg:.4} GPU, {mc:.4} CPU; Ev {ev_blinds:.1} lux with blinds (frame 1), {ev_open:.1} without (frame 0)"
    );
    assert!(close as f64 >= 0.95 * n as f64, "frame 0 after the edit: only {close} of {n} pixels agree");
    assert!((mg - mc).abs() <= 0.01 * mc, "mean luminance {mg} against {mc}");
    assert!(ev_open > 1.2 * ev_blinds, "hiding the blinds: Ev {ev_blinds} → {ev_open} lux");
    let next = one_frame(&gpu);
    assert_eq!((next.frames_total, next.scene_version), (2, after.scene_version));
}

/// A scene the GPU engine refuses (a mirror with an alternate material: the alternate is not on
/// the GPU engine) in a GPU session: frame 0 renders on the CPU engine, and the session
/// says so.
#[test]
fn session_gpu_error_falls_back_to_cpu() {
    if gpu_or_skip("gpu session fallback").is_none() {
        return;
    }
    // Three patterns in one modifier chain: the GPU engine's material records hold two.
    let chain = "void brightfunc p1 2 skybr skybright.cal 0 3 3 1 1\n\
                 p1 brightfunc p2 2 skybr skybright.cal 0 3 3 1 1\n\
                 p2 brightfunc p3 2 skybr skybright.cal 0 3 3 1 1\n\
                 p3 mirror silver 0 0 3 .9 .9 .9";
    let s = mirror_wall_session(Engine::Gpu, chain);
    let info = one_frame(&s);
    println!("gpu session fallback: {:?}", info.fallback);
    assert_eq!(info.engine, Engine::Cpu);
    assert!(info.fallback.as_deref().is_some_and(|w| w.contains("3 patterns")), "{:?}", info.fallback);
    assert!(s.glare().unwrap().ev > 0.0);
    assert_eq!(one_frame(&s).engine, Engine::Cpu, "stays on the CPU engine");
}

/// A 16² session of the wall mirror's scene (`mirror`: its material line) looking at the mirror.
pub(crate) fn mirror_wall_session(engine: Engine, mirror: &str) -> Session {
    let path = std::env::temp_dir().join(format!("solstice_gpu_mirror_{}_{engine:?}.rad", std::process::id()));
    std::fs::write(&path, mirror_wall_text(mirror)).unwrap();
    let live = Arc::new(LiveScene::new());
    live.load(&path, 0).unwrap();
    let _ = std::fs::remove_file(&path);
    let args: Vec<String> =
        "-vtv -vp 0 -2 1.5 -vd 0 1 -0.2 -vu 0 0 1 -vh 60 -vv 60".split_whitespace().map(String::from).collect();
    let (view, _) = View::parse_args(&args).unwrap();
    let options = SessionOptions { width: 16, height: 16, seed: 29, engine, ..SessionOptions::default() };
    Session::new(live, view, options).unwrap()
}

/// A planar mirror with a sun no longer sends a GPU session to the CPU: frames 0 and 1 render on
/// the GPU engine, pixel for pixel the CPU session's to rounding (no portals, so both engines
/// trace the same paths), and the mirror's sun patch on the ground lights the view.
#[test]
fn session_with_a_mirror_and_a_sun_on_gpu() {
    if gpu_or_skip("gpu session mirror").is_none() {
        return;
    }
    let mirror = "void mirror silver 0 0 3 .9 .9 .9";
    let (gpu, cpu) = (mirror_wall_session(Engine::Gpu, mirror), mirror_wall_session(Engine::Cpu, mirror));
    for frame in 0..2 {
        let g = one_frame(&gpu);
        one_frame(&cpu);
        assert_eq!((g.engine, g.fallback.as_deref()), (Engine::Gpu, None), "frame {frame} on the GPU engine");
        let (close, n, mg, mc) = pixels_agree(&gpu, &cpu);
        let (eg, ec) = (gpu.glare().unwrap().ev, cpu.glare().unwrap().ev);
        println!(
            "gpu session mirror frame {frame}: {close} of {n} pixels within 0.1 %, mean {mg:.4} GPU, {mc:.4} CPU; \
             Ev GPU {eg:.1}, CPU {ec:.1} lux"
        );
        assert!(close as f64 >= 0.95 * n as f64, "frame {frame}: only {close} of {n} pixels agree");
        assert!((eg - ec).abs() <= 0.01 * ec, "frame {frame}: Ev {eg} against {ec} lux");
    }
}

/// `auto` never renders a session on a CPU adapter: where only lavapipe (or nothing) exists the
/// session renders on the CPU engine, says why, and gives the CPU session's image exactly.
#[test]
fn session_auto_without_a_hardware_gpu_is_the_cpu_engine() {
    if Gpu::open(AdapterChoice::Hardware).is_ok() {
        println!("session auto: a hardware GPU exists; nothing to check here");
        return;
    }
    let live = live_office("overcast", false);
    let auto = session_on(Engine::Auto, &live, "desk", 24);
    let cpu = session_on(Engine::Cpu, &live, "desk", 24);
    for _ in 0..2 {
        let (a, _) = (one_frame(&auto), one_frame(&cpu));
        assert_eq!(a.engine, Engine::Cpu);
        assert!(a.fallback.as_deref().is_some_and(|w| w.contains("no discrete or integrated GPU")), "{:?}", a.fallback);
    }
    assert_eq!(auto.radiance().unwrap().2, cpu.radiance().unwrap().2);
}

/// `solstice session --engine gpu` where the Vulkan loader finds no driver: an error at
/// `Session::new` (before any frame) naming what is missing, no panic; `--engine auto` renders
/// on the CPU engine and says so.
#[test]
fn session_without_an_adapter_is_an_error() {
    let run = |engine: &str| {
        office_without_adapter(|c| {
            c.args(["session", "--engine", engine, "materials.rad", "office.rad", "sky_overcast.rad"]).args([
                "-vf",
                "views/desk.vf",
                "-x",
                "16",
                "-y",
                "16",
                "--frames",
                "1",
                "--seconds",
                "1",
            ])
        })
    };
    let gpu = run("gpu");
    let err = String::from_utf8_lossy(&gpu.stderr);
    println!("session --engine gpu without adapter: {err}");
    assert!(!gpu.status.success(), "a session without an adapter");
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(String::from_utf8_lossy(&gpu.stdout).is_empty(), "no frame before the error");
    let auto = run("auto");
    let err = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success(), "auto: {err}");
    assert!(err.contains("engine cpu (engine auto: the CPU engine renders"), "{err}");
}

/// The C ABI (1.7): `SolSessionOptions.engine` (80 bytes in 1.7, 88 in 1.8) picks the engine; a caller of the
/// 72-byte struct of ABI ≤ 1.6 (whatever lies past its size) gets the CPU engine; an unknown
/// value is refused naming the field; `SolFrameInfo.engine` says which engine rendered.
#[test]
fn session_engine_through_the_c_abi() {
    use solstice::ffi::sensors::{SOL_ENGINE_AUTO, SOL_ENGINE_CPU, SOL_ENGINE_GPU};
    use solstice::ffi::*;
    use std::ffi::CString;
    let office = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office");
    let last_error = || {
        let mut buf = [0 as std::ffi::c_char; 512];
        // SAFETY: a writable buffer of that length.
        unsafe { sol_last_error(buf.as_mut_ptr(), buf.len()) };
        // SAFETY: sol_last_error NUL-terminates within the buffer.
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    };
    // SAFETY: handles from the library, structs initialised by its *_default functions.
    unsafe {
        let mut scene = std::ptr::null_mut();
        assert_eq!(sol_scene_new(&mut scene), SOL_OK);
        for f in ["materials.rad", "office.rad", "sky_overcast.rad"] {
            let path = CString::new(office.join(f).display().to_string()).unwrap();
            assert_eq!(sol_scene_load(scene, path.as_ptr()), SOL_OK, "{f}");
        }
        let mut view: SolView = std::mem::zeroed();
        sol_view_default(&mut view);
        let mut o: SolSessionOptions = std::mem::zeroed();
        sol_session_options_default(&mut o);
        assert_eq!((o.size, o.engine, o.reserved_tail), (88, SOL_ENGINE_CPU, 0));
        (o.width, o.height) = (8, 8);
        let frame_engine = |o: &SolSessionOptions| -> Result<(u8, u8), String> {
            let mut session = std::ptr::null_mut();
            if sol_session_new(scene, &view, o, &mut session) != SOL_OK {
                return Err(last_error());
            }
            let mut info = SolFrameInfo { size: std::mem::size_of::<SolFrameInfo>() as u32, ..Default::default() };
            assert_eq!(sol_session_info(session, &mut info), SOL_OK);
            let before = info.engine;
            assert_eq!(sol_session_step(session, 0.0, &mut info), SOL_OK, "{}", last_error());
            assert_eq!(info.frames_total, 1);
            sol_session_free(session);
            Ok((before, info.engine))
        };
        let old = SolSessionOptions { size: 72, engine: 0x7f7f_7f7f, reserved_tail: 0x7f7f_7f7f, ..o };
        assert_eq!(frame_engine(&old), Ok((0, 0)), "a 72-byte caller gets the CPU engine");
        assert_eq!(frame_engine(&o), Ok((0, 0)));
        let err = frame_engine(&SolSessionOptions { engine: 3, ..o }).unwrap_err();
        assert!(err.contains("options->engine is 3"), "{err}");
        let err = frame_engine(&SolSessionOptions { reserved_tail: 1, ..o }).unwrap_err();
        assert!(err.contains("options->reserved_tail"), "{err}");
        if gpu_or_skip("gpu session C ABI").is_some() {
            assert_eq!(frame_engine(&SolSessionOptions { engine: SOL_ENGINE_GPU, ..o }), Ok((1, 1)));
        }
        if Gpu::open(AdapterChoice::Hardware).is_err() {
            assert_eq!(frame_engine(&SolSessionOptions { engine: SOL_ENGINE_AUTO, ..o }), Ok((0, 0)));
        }
        sol_scene_free(scene);
    }
}

/// The `solstice` command in samples/office with Vulkan pointed at a driver that does not exist
/// (no GPU adapter), its arguments added by `args`.
fn office_without_adapter(
    args: impl FnOnce(&mut std::process::Command) -> &mut std::process::Command,
) -> std::process::Output {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_solstice"));
    c.current_dir(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office"))
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json");
    args(&mut c).output().unwrap()
}

/// Per-path statistics of the CPU engine's daylight-coefficient estimator, for honest standard
/// errors: the same paths as `daylight_coefficients` (Tracer::for_uniform_sky, sampler keys
/// (seed, sensor, sample)), each path's terms gathered per patch, then Σx and Σx² over paths of
/// each path's row sum (photopic, total and indirect) and of each patch's coefficient (photopic).
struct DcPathStats {
    n: f64,
    /// Per sensor: [Σ total, Σ total², Σ indirect, Σ indirect²] of the row sum, lux per unit sky.
    rows: Vec<[f64; 4]>,
    /// Per sensor × patch: [Σ total, Σ total², Σ indirect, Σ indirect²].
    patches: Vec<[f64; 4]>,
}

struct PathTally<'b> {
    basis: &'b solstice::annual::skymtx::PatchBasis,
    /// This path's (total, indirect) photopic contribution per patch.
    path: Vec<[f64; 2]>,
}

impl solstice::trace::integrator::SkyResponse for PathTally<'_> {
    const SCENE_SOURCES: bool = false;

    fn radiance(&self, _dir: glam::Vec3, _indirect: bool) -> glam::Vec3 {
        glam::Vec3::ONE
    }

    fn record(&mut self, dir: glam::Vec3, c: glam::Vec3, direct: bool) {
        if !c.is_finite() {
            return;
        }
        let v = solstice::annual::coefficients::lux(c.to_array());
        let k = self.basis.patch_of_direction(dir.as_dvec3());
        self.path[k][0] += v;
        if !direct {
            self.path[k][1] += v;
        }
    }
}

fn dc_path_stats(
    prep: &PreparedScene,
    sensors: &[solstice::trace::sensors::Sensor],
    opts: &solstice::annual::coefficients::DcOptions,
) -> DcPathStats {
    let basis = solstice::annual::skymtx::PatchBasis::new(opts.mf).unwrap();
    let np = basis.count();
    let tracer = solstice::trace::integrator::Tracer::for_uniform_sky(prep, &opts.trace);
    let mut rows = vec![[0.0; 4]; sensors.len()];
    let mut patches = vec![[0.0; 4]; sensors.len() * np];
    for (i, s) in sensors.iter().enumerate() {
        let (p, n) = (prep.accel.to_frame(s.position), s.direction.normalize().as_vec3());
        for k in 0..opts.samples {
            let mut tally = PathTally { basis: &basis, path: vec![[0.0; 2]; np] };
            let mut sampler = Sampler::new(opts.seed, i as u32, k);
            tracer.irradiance_sample_with(p, n, &mut sampler, &mut tally);
            let (mut t, mut d) = (0.0, 0.0);
            for (j, [a, b]) in tally.path.iter().enumerate() {
                t += a;
                d += b;
                let e = &mut patches[i * np + j];
                *e = [e[0] + a, e[1] + a * a, e[2] + b, e[3] + b * b];
            }
            let r = &mut rows[i];
            *r = [r[0] + t, r[1] + t * t, r[2] + d, r[3] + d * d];
        }
    }
    DcPathStats { n: f64::from(opts.samples), rows, patches }
}

/// Photopic row sum (total or indirect) of sensor `s`: lux per unit radiance of the whole sky.
fn dc_row_lux(dc: &solstice::annual::coefficients::DaylightCoefficients, s: usize, indirect: bool) -> f64 {
    let row = if indirect { dc.indirect_row(s) } else { dc.row(s) };
    row.iter().map(|c| solstice::annual::coefficients::lux(*c)).sum()
}

/// The sample office's daylight-coefficient matrix (MF 1) on the GPU against the CPU engine's:
/// per sensor, the row sums (total and indirect, photopic) and the four largest coefficients
/// within 3 combined standard errors, with the GPU on an independent seed. Standard errors from
/// the per-path variance of the CPU estimator (the GPU traces the same estimator, so its
/// variance is the same): √(2·var/N). 5 sensors × (2 rows + 4 coefficients) = 30 comparisons;
/// by chance 0.08 of them would be beyond 3σ, so at most one is allowed and none beyond 4.5σ.
/// On the same seed the engines trace the same paths: the row sums must then agree within a
/// tenth of a standard error (rounding only).
#[test]
fn daylight_coefficients_match_cpu() {
    use solstice::annual::coefficients::{DcOptions, daylight_coefficients, lux};
    if gpu_or_skip("gpu daylight coefficients").is_none() {
        return;
    }
    let (prep, all) = office("overcast");
    let sensors: Vec<_> = all.iter().step_by(32).cloned().collect();
    let samples = parity_samples(512);
    let cpu_o = DcOptions { mf: 1, samples, seed: 17, ..DcOptions::default() };
    let gpu_o = DcOptions { engine: Engine::Gpu, seed: 18, ..cpu_o.clone() };
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let t0 = Instant::now();
    let cpu = daylight_coefficients(&prep, &sensors, &cpu_o, &mut |_| {}, &cancel).unwrap();
    let t_cpu = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let gpu = daylight_coefficients(&prep, &sensors, &gpu_o, &mut |_| {}, &cancel)
        .unwrap_or_else(|e| panic!("gpu daylight coefficients: {}", e.message));
    let t_gpu = t1.elapsed().as_secs_f64();
    let same =
        daylight_coefficients(&prep, &sensors, &DcOptions { seed: 17, ..gpu_o.clone() }, &mut |_| {}, &cancel).unwrap();
    assert_eq!((gpu.sensors, gpu.patches, gpu.samples), (cpu.sensors, 146, samples));
    let stats = dc_path_stats(&prep, &sensors, &cpu_o);
    let n = stats.n;
    let se = |sum: f64, sq: f64| ((sq / n - (sum / n).powi(2)).max(0.0) / (n - 1.0)).sqrt();
    let (mut beyond3, mut worst, mut worst_same) = (0, 0.0f64, 0.0f64);
    let mut check = |what: String, c: f64, g: f64, se1: f64| {
        let z = (g - c) / (2f64.sqrt() * se1).max(1e-12);
        println!("gpu dc {what}: CPU {c:.4}, GPU {g:.4} (SE {se1:.4}), z {z:+.2}");
        if z.abs() > 3.0 {
            beyond3 += 1;
        }
        worst = worst.max(z.abs());
    };
    for s in 0..sensors.len() {
        let r = stats.rows[s];
        // The path statistics are the CPU run's own paths.
        assert!((r[0] / n - dc_row_lux(&cpu, s, false)).abs() <= 1e-4 * (1.0 + r[0] / n), "sensor {s}: CPU tally");
        for (k, indirect) in [(0, false), (2, true)] {
            let se1 = se(r[k], r[k + 1]);
            let what = format!("sensor {s} row sum {}", if indirect { "indirect" } else { "total" });
            check(what, dc_row_lux(&cpu, s, indirect), dc_row_lux(&gpu, s, indirect), se1);
            let zs = (dc_row_lux(&same, s, indirect) - dc_row_lux(&cpu, s, indirect)).abs() / se1.max(1e-12);
            worst_same = worst_same.max(zs);
        }
        let mut order: Vec<usize> = (0..cpu.patches).collect();
        order.sort_by(|&a, &b| lux(cpu.row(s)[b]).total_cmp(&lux(cpu.row(s)[a])));
        for &p in &order[..4] {
            let e = stats.patches[s * cpu.patches + p];
            check(format!("sensor {s} patch {p}"), lux(cpu.row(s)[p]), lux(gpu.row(s)[p]), se(e[0], e[1]));
        }
    }
    println!(
        "gpu dc: {} sensors × {samples} paths, {beyond3} beyond 3σ, worst |z| {worst:.2}, same seed worst {worst_same:.3} SE; \
         CPU {t_cpu:.2} s, GPU {t_gpu:.2} s",
        sensors.len()
    );
    assert!(beyond3 <= 1, "{beyond3} comparisons beyond 3 combined SE");
    assert!(worst <= 4.5, "a comparison {worst:.2} combined SE from the CPU engine");
    assert!(worst_same <= 0.1, "same seed: row sums {worst_same:.3} SE apart");
}

/// MF 4 (2306 patches) fits the kernel too: the row sums on the same seed as the CPU engine's
/// agree within a tenth of their standard error, and the patches' total equals MF 1's row sum
/// on the same paths (the binning only moves terms between patches).
#[test]
fn daylight_coefficients_mf4_match_cpu() {
    use solstice::annual::coefficients::{DcOptions, daylight_coefficients};
    if gpu_or_skip("gpu daylight coefficients MF 4").is_none() {
        return;
    }
    let (prep, all) = office("overcast");
    let sensors: Vec<_> = all.iter().step_by(80).cloned().collect();
    let o = DcOptions { mf: 4, samples: 256, seed: 5, engine: Engine::Gpu, ..DcOptions::default() };
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let g4 = daylight_coefficients(&prep, &sensors, &o, &mut |_| {}, &cancel).unwrap();
    let g1 = daylight_coefficients(&prep, &sensors, &DcOptions { mf: 1, ..o.clone() }, &mut |_| {}, &cancel).unwrap();
    let c4 =
        daylight_coefficients(&prep, &sensors, &DcOptions { engine: Engine::Cpu, ..o.clone() }, &mut |_| {}, &cancel)
            .unwrap();
    assert_eq!(g4.patches, 2306);
    let stats = dc_path_stats(&prep, &sensors, &DcOptions { engine: Engine::Cpu, ..o.clone() });
    for s in 0..sensors.len() {
        for (k, indirect) in [(0, false), (2, true)] {
            let r = stats.rows[s];
            let n = stats.n;
            let se1 = ((r[k + 1] / n - (r[k] / n).powi(2)).max(0.0) / (n - 1.0)).sqrt();
            let (a, b, c) = (dc_row_lux(&g4, s, indirect), dc_row_lux(&c4, s, indirect), dc_row_lux(&g1, s, indirect));
            println!(
                "gpu dc MF 4 sensor {s} indirect {indirect}: GPU {a:.4}, CPU {b:.4}, GPU MF 1 {c:.4} (SE {se1:.4})"
            );
            assert!((a - b).abs() <= 0.1 * se1, "sensor {s}: MF 4 row sums {a} vs {b}");
            assert!((a - c).abs() <= 1e-4 * a.max(1e-6), "sensor {s}: MF 4 and MF 1 totals {a} vs {c}");
        }
    }
}

/// No adapter: `--engine gpu` on `annual` fails with a message naming what is missing.
#[test]
fn annual_without_an_adapter_is_an_error() {
    let out = office_without_adapter(|c| {
        c.args([
            "annual",
            "--engine",
            "gpu",
            "--weather",
            "weather/USA_NC_Greensboro.723170_TMY3.epw",
            "--points",
            "grid.pts",
            "--samples",
            "4",
            "materials.rad",
            "office.rad",
        ])
    });
    let err = String::from_utf8_lossy(&out.stderr);
    println!("annual --engine gpu without an adapter: {err}");
    assert!(!out.status.success());
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `auto` never picks a CPU adapter: where only lavapipe exists the coefficients are the CPU
/// engine's exactly.
#[test]
fn daylight_coefficients_auto_without_a_hardware_gpu_is_the_cpu_engine() {
    use solstice::annual::coefficients::{DcOptions, daylight_coefficients};
    if Gpu::open(AdapterChoice::Hardware).is_ok() {
        println!("dc auto: a hardware GPU exists; nothing to check here");
        return;
    }
    let (prep, all) = office("overcast");
    let sensors = &all[..2];
    let o = DcOptions { samples: 16, ..DcOptions::default() };
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let cpu = daylight_coefficients(&prep, sensors, &o, &mut |_| {}, &cancel).unwrap();
    let auto =
        daylight_coefficients(&prep, sensors, &DcOptions { engine: Engine::Auto, ..o }, &mut |_| {}, &cancel).unwrap();
    assert_eq!(cpu, auto);
}

/// `annual` with the coefficients on the GPU engine, on the sample office and weather: per
/// sensor, the mean occupied-hour illuminance equals the CPU engine's within its noise, and the
/// metrics follow. The noise is measured: the CPU engine runs K = 12 seeds (a run is well under
/// a second), the GPU an independent one; per sensor z = (E_gpu − mean)/(sd·√(1 + 1/K)), a
/// Student t with 11 degrees of freedom: |z| > 5 has probability 0.04 % per sensor (0.6 % for
/// the 16), and the RMS of z (expected 1.1) beyond 1.8 is as rare. The same for the grid's mean
/// DA, within 4.5 (0.1 %). The direct sun is traced on the CPU with one seed in every run, so
/// ASE hours are equal exactly.
#[test]
fn annual_on_gpu_matches_cpu() {
    use solstice::annual::pipeline::{AnnualOptions, AnnualResult, annual};
    if gpu_or_skip("gpu annual").is_none() {
        return;
    }
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office");
    let mut scene = Scene::new();
    for f in ["materials.rad", "office.rad"] {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    let prep = PreparedScene::new(&scene);
    let all = parse_points(&std::fs::read_to_string(dir.join("grid.pts")).unwrap(), "grid.pts").unwrap();
    let sensors: Vec<_> = all.iter().step_by(10).cloned().collect();
    let weather = solstice::weather::WeatherData::read(dir.join("weather/USA_NC_Greensboro.723170_TMY3.epw")).unwrap();
    let run = |engine: Engine, seed: u32| -> (AnnualResult, f64) {
        let mut o = AnnualOptions { hourly: true, ..AnnualOptions::default() };
        o.dc.samples = parity_samples(256);
        o.dc.seed = seed;
        o.dc.engine = engine;
        o.sun.seed = 7;
        let t = Instant::now();
        let r = annual(&prep, &sensors, &weather, &o, &mut |_, _| {}, &std::sync::atomic::AtomicBool::new(false))
            .unwrap_or_else(|e| panic!("annual on {engine:?}: {}", e.message));
        (r, t.elapsed().as_secs_f64())
    };
    const K: u32 = 12;
    let cpu: Vec<AnnualResult> = (0..K).map(|k| run(Engine::Cpu, 100 + k).0).collect();
    let t_cpu = run(Engine::Cpu, 7).1;
    let (g, t_gpu) = run(Engine::Gpu, 8);
    let mean_lux = |r: &AnnualResult| -> Vec<f64> {
        let h = r.hourly.as_ref().unwrap();
        let occupied: Vec<usize> = (0..r.hours).filter(|h| (8..18).contains(&(h % 24))).collect();
        (0..sensors.len())
            .map(|i| occupied.iter().map(|&t| f64::from(h.row(i)[t])).sum::<f64>() / occupied.len() as f64)
            .collect()
    };
    // Mean and sample standard deviation over the CPU seeds.
    let spread = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
    };
    let inflate = (1.0 + 1.0 / f64::from(K)).sqrt();
    let cpu_lux: Vec<Vec<f64>> = cpu.iter().map(mean_lux).collect();
    let eg = mean_lux(&g);
    let mut z = Vec::new();
    for (i, e) in eg.iter().enumerate() {
        let (m, sd) = spread(&cpu_lux.iter().map(|r| r[i]).collect::<Vec<_>>());
        z.push((e - m) / (sd * inflate).max(1e-9));
        println!("gpu annual sensor {i}: CPU {m:.1} ± {sd:.1} lx (sd over {K} seeds), GPU {e:.1} lx, z {:+.2}", z[i]);
    }
    let n = sensors.len() as f64;
    let rms = (z.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let worst = z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let da_mean = |r: &AnnualResult| r.metrics.spatial(None).unwrap().da_mean;
    let (da_m, da_sd) = spread(&cpu.iter().map(da_mean).collect::<Vec<_>>());
    let z_da = (da_mean(&g) - da_m) / (da_sd * inflate).max(1e-9);
    println!(
        "gpu annual: {} sensors, z RMS {rms:.2}, worst {worst:.2}; mean DA CPU {da_m:.2} ± {da_sd:.2}, GPU {:.2} \
         (z {z_da:+.2}); one run: CPU {t_cpu:.1} s, GPU {t_gpu:.1} s",
        sensors.len(),
        da_mean(&g),
    );
    assert!(rms <= 1.8, "z RMS {rms:.2}");
    assert!(worst <= 5.0, "a sensor {worst:.2} σ from the CPU engine");
    assert!(z_da.abs() <= 4.5, "mean DA z {z_da:+.2}");
    let ase = |r: &AnnualResult| r.metrics.sensors.iter().map(|m| m.ase_hours).collect::<Vec<_>>();
    assert_eq!(ase(&g), ase(&cpu[0]), "ASE hours come from the CPU's direct sun on either engine");
}
