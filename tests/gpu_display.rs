//! The display made on the device (src/gpu/display.rs, shaders/display.wgsl) against the CPU's
//! functions it follows, on one set of sums: the render kernel's passes read back as an
//! `Accumulation` are the CPU's input, the same sums on the device the GPU's. So the comparison
//! measures the display code alone, not the noise of two renders: the mean image to rounding, the
//! variance of the mean to the precision of f32 sums, the display bytes (filtered and not, tone
//! mapped and in false colour) to a level in nearly every channel.

use crate::gpu::{gpu_or_skip, office_view};
use solstice::gpu::display::DisplayMap;
use solstice::gpu::render::RenderKernel;
use solstice::image::denoise::filter_display;
use solstice::image::display::{FalseColorScale, falsecolor_rgba8, luminance, tonemap_rgba8};
use solstice::render::Accumulation;
use solstice::trace::integrator::TraceSettings;

/// Channels (R, G, B of every pixel) whose bytes differ by more than one level, and the largest
/// difference; alpha must be 255 in both.
fn byte_differences(test: &str, cpu: &[u8], gpu: &[u8]) -> (f64, u8) {
    assert_eq!(cpu.len(), gpu.len(), "{test}: sizes");
    let (mut over, mut worst) = (0usize, 0u8);
    for (c, g) in cpu.chunks(4).zip(gpu.chunks(4)) {
        assert_eq!((c[3], g[3]), (255, 255), "{test}: alpha");
        for k in 0..3 {
            let d = c[k].abs_diff(g[k]);
            worst = worst.max(d);
            over += (d > 1) as usize;
        }
    }
    let frac = over as f64 / (3 * cpu.len() / 4) as f64;
    println!("{test}: {:.3} % of channels more than 1 level apart, largest difference {worst}", 100.0 * frac);
    (frac, worst)
}

/// The CPU session's display of an accumulation (Session::rgba8_with_filter).
fn cpu_display(acc: &Accumulation, map: DisplayMap, filter: bool) -> Vec<u8> {
    let n = acc.width * acc.height;
    let mean: Vec<[f32; 3]> = (0..n).map(|i| acc.mean(i)).collect();
    let shown =
        if filter { filter_display(acc.width, acc.height, &mean, &acc.variance_image(), acc.passes) } else { mean };
    match map {
        DisplayMap::Tonemap => tonemap_rgba8(&shown),
        DisplayMap::FalseColour(s) => {
            falsecolor_rgba8(&shown.iter().map(|&c| luminance(c)).collect::<Vec<_>>(), None, &s)
        }
    }
}

/// The office's sunlit view (the floor's sun patch, sky, sun pixels) at 96² on the device: after
/// 1 pass the filtered tone map (its guide the spatial variance) as below; after 3 passes the mean within 1e-6 of the CPU's and the variance of the mean within 0.1 % plus
/// 2e-7 L² (the f32 rounding of a sample's L²); the four displays with at most 0.1 % of channels
/// more than a level apart (the filter's f32 box sums and exp2, the tone map's f32 log average)
/// and none more than 3 levels apart. Measured on lavapipe: no channel more than 1 level apart.
#[test]
fn display_matches_cpu() {
    let Some(gpu) = gpu_or_skip("gpu display") else { return };
    let t = std::time::Instant::now();
    solstice::gpu::display::DisplayPipelines::compile(&gpu).unwrap();
    println!("gpu display: the display stage compiles in {:.2} s", t.elapsed().as_secs_f64());
    let (prep, camera) = office_view("clear", "sunlit", 96);
    let mut kernel = RenderKernel::new(gpu, &prep, &camera, &TraceSettings::default(), 41).unwrap();
    // One pass: no per-pixel variance yet, the filter's guide is the 5×5 spatial variance.
    kernel.pass(None).unwrap();
    let one = kernel.accumulation().unwrap();
    let g = kernel.display_rgba8(DisplayMap::Tonemap, true).unwrap();
    let (frac, worst) = byte_differences("gpu display after 1 pass", &cpu_display(&one, DisplayMap::Tonemap, true), &g);
    assert!(frac <= 0.001 && worst <= 3, "after 1 pass: {:.3} % of channels apart, worst {worst}", 100.0 * frac);
    for _ in 0..2 {
        kernel.pass(None).unwrap();
    }
    let acc = kernel.accumulation().unwrap();
    let (mean, var) = kernel.mean_and_variance().unwrap();
    let cpu_var = acc.variance_image();
    // The variance's error budget: 0.1 % of it, plus the f32 rounding of L and L² (the device
    // weighs the mean's luminance in f32, the CPU in f64: 6e-8 L² apart; each sample's L² was
    // rounded to f32 when it was added, up to 6e-8 L² more), 2e-7 L². Measured on lavapipe:
    // 0.59 of this budget.
    let (mut worst_mean, mut worst_var, mut with_variance) = (0.0f64, 0.0f64, 0usize);
    for i in 0..mean.len() {
        let m = acc.mean(i);
        for k in 0..3 {
            worst_mean = worst_mean.max(((mean[i][k] - m[k]).abs() / m[k].abs().max(1e-6)) as f64);
        }
        let l = acc.mean_luminance(i);
        let budget = 1e-3 * cpu_var[i] as f64 + 2e-7 * l * l;
        worst_var = worst_var.max((var[i] - cpu_var[i]).abs() as f64 / budget.max(1e-30));
        with_variance += (cpu_var[i] as f64 > 1e-4 * l * l) as usize;
    }
    println!(
        "gpu display: mean within {worst_mean:.2e} (relative), variance within {worst_var:.2} of its budget \
         ({with_variance} pixels with a variance above 1e-4 L²)"
    );
    assert!(worst_mean <= 1e-6, "mean {worst_mean:.2e} from the CPU's");
    assert!(worst_var <= 1.0, "variance {worst_var:.2} × its error budget from the CPU's");
    assert!(with_variance > mean.len() / 2, "too few pixels with a variance to compare: {with_variance}");

    let fc = DisplayMap::FalseColour(FalseColorScale::default());
    for (name, map, filter) in [
        ("tone map, filtered", DisplayMap::Tonemap, true),
        ("tone map, unfiltered", DisplayMap::Tonemap, false),
        ("false colour, filtered", fc, true),
        ("false colour, unfiltered", fc, false),
    ] {
        let test = format!("gpu display {name}");
        let g = kernel.display_rgba8(map, filter).unwrap();
        let c = cpu_display(&acc, map, filter);
        let (frac, worst) = byte_differences(&test, &c, &g);
        assert!(frac <= 0.001, "{test}: {:.3} % of channels apart", 100.0 * frac);
        assert!(worst <= 3, "{test}: a channel {worst} levels apart");
    }
}

/// A session's frame 0 (the direct-only block preview, no pass averaged) shown from the pass
/// image as it is: the same bytes as the CPU's tone map of the preview read back, to a level.
#[test]
fn preview_display_matches_cpu() {
    let Some(gpu) = gpu_or_skip("gpu preview display") else { return };
    let (prep, camera) = office_view("clear", "fisheye", 64);
    let trace = TraceSettings { direct_only: true, ..TraceSettings::default() };
    let kernel = RenderKernel::new(gpu, &prep, &camera, &trace, 5).unwrap();
    let preview = kernel.preview_image(0x8000_0000, 2).unwrap();
    let g = kernel.display_rgba8(DisplayMap::Tonemap, true).unwrap();
    let (frac, worst) = byte_differences("gpu preview display", &tonemap_rgba8(&preview), &g);
    assert!(frac <= 0.001 && worst <= 2, "preview display: {:.3} %, worst {worst}", 100.0 * frac);
    let (mean, var) = kernel.mean_and_variance().unwrap();
    assert_eq!(mean, preview, "the preview is shown as it is");
    assert!(var.iter().all(|&v| v == 0.0), "a preview has no variance");
}

/// 128² sessions of the office's desk view under the overcast sky with the blinds (no CPU-only
/// strategy: both engines trace the same paths), frame 0 and two full frames each. The GPU
/// session's image stays on the device and its display is made there; the CPU session's on the
/// host. The bytes a host shows — tone mapped and false colour, through the display filter and
/// not — agree to 2 levels in at least 99 % of channels, and the filter changes the GPU's
/// display (it runs).
#[test]
fn session_display_on_gpu_matches_cpu() {
    use crate::gpu::{live_office, one_frame, session_on};
    use solstice::gpu::Engine;
    if gpu_or_skip("gpu session display").is_none() {
        return;
    }
    let live = live_office("overcast", true);
    let gpu = session_on(Engine::Gpu, &live, "desk", 128);
    let cpu = session_on(Engine::Cpu, &live, "desk", 128);
    for _ in 0..3 {
        assert_eq!(one_frame(&gpu).engine, Engine::Gpu);
        one_frame(&cpu);
    }
    for (name, false_colour, filter) in
        [("tone map", false, true), ("tone map unfiltered", false, false), ("false colour", true, true)]
    {
        let test = format!("gpu session display {name}");
        let (_, _, g) = gpu.rgba8_with_filter(false_colour, filter).unwrap();
        let (_, _, c) = cpu.rgba8_with_filter(false_colour, filter).unwrap();
        let within_2 = c.chunks(4).zip(g.chunks(4)).flat_map(|(a, b)| (0..3).map(move |k| a[k].abs_diff(b[k]) <= 2));
        let frac = within_2.filter(|&ok| ok).count() as f64 / (3 * c.len() / 4) as f64;
        byte_differences(&test, &c, &g);
        println!("{test}: {:.2} % of channels within 2 levels", 100.0 * frac);
        assert!(frac >= 0.99, "{test}: only {:.2} % of channels within 2 levels", 100.0 * frac);
    }
    let filtered = gpu.rgba8_with_filter(false, true).unwrap().2;
    let raw = gpu.rgba8_with_filter(false, false).unwrap().2;
    let changed = filtered.iter().zip(&raw).filter(|(a, b)| a != b).count();
    println!("gpu session display: the filter changes {changed} bytes");
    assert!(changed > raw.len() / 20, "the display filter changed only {changed} bytes");
}

/// A GPU failure at a frame of an image kept on the device (simulated: the session's device is
/// the process's): its sums cannot be trusted, so the session moves to the CPU engine, says why,
/// and the image starts again at frame 0 there, in the same step; later frames add to it on the
/// CPU, and what the host reads comes from the CPU's image.
#[test]
fn session_gpu_failure_mid_image_restarts_on_cpu() {
    use crate::gpu::{live_office, one_frame, session_on};
    use solstice::gpu::Engine;
    if gpu_or_skip("gpu session failure").is_none() {
        return;
    }
    let live = live_office("overcast", true);
    let s = session_on(Engine::Gpu, &live, "desk", 32);
    one_frame(&s);
    assert_eq!(one_frame(&s).frames_total, 2);
    assert!(s.simulate_gpu_failure(), "the image is on the device");
    let info = one_frame(&s);
    println!("gpu session failure: {:?}", info.fallback);
    assert_eq!((info.engine, info.frames_total), (Engine::Cpu, 1), "frame 0 again, on the CPU");
    assert!(info.fallback.as_deref().is_some_and(|w| w.contains("simulated GPU failure")), "{:?}", info.fallback);
    let next = one_frame(&s);
    assert_eq!((next.engine, next.frames_total), (Engine::Cpu, 2));
    assert!(!s.simulate_gpu_failure(), "the image is on the host now");
    assert!(s.glare().unwrap().ev > 0.0 && s.rgba8(false).is_some());
}

/// A picture with nothing lit (inside a grey sphere, no source): the tone map shows black with
/// alpha 255 on both (the CPU's `lit.is_empty()` case: no log average, no percentile), and false
/// colour the scale's bottom colour.
#[test]
fn dark_display_matches_cpu() {
    use solstice::image::View;
    use solstice::render::Camera;
    use solstice::scene::Scene;
    use solstice::trace::PreparedScene;
    let Some(gpu) = gpu_or_skip("gpu dark display") else { return };
    let path = std::env::temp_dir().join(format!("solstice_gpu_dark_{}.rad", std::process::id()));
    std::fs::write(&path, "void plastic grey 0 0 5 .5 .5 .5 0 0\ngrey sphere ball 0 0 4 0 0 0 1\n").unwrap();
    let mut scene = Scene::new();
    scene.load(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    let prep = PreparedScene::new(&scene);
    let camera = Camera::new(&View::default(), 16, 16).unwrap();
    let mut kernel = RenderKernel::new(gpu, &prep, &camera, &TraceSettings::default(), 3).unwrap();
    kernel.pass(None).unwrap();
    kernel.pass(None).unwrap();
    let acc = kernel.accumulation().unwrap();
    assert!((0..256).all(|i| acc.mean(i) == [0.0; 3]), "nothing is lit");
    for map in [DisplayMap::Tonemap, DisplayMap::FalseColour(FalseColorScale::default())] {
        let g = kernel.display_rgba8(map, true).unwrap();
        assert_eq!(g, cpu_display(&acc, map, true), "{map:?}");
        if map == DisplayMap::Tonemap {
            assert!(g.chunks(4).all(|p| p == [0, 0, 0, 255]), "black, opaque");
        }
    }
}
