//! Rendering against analytic cases and RADIANCE: the camera, the pass accumulation, the
//! picture writers, and the vertical eye illuminance of rendered fisheyes.

use crate::common;

use common::prepare;
use solstice::image::{View, openexr, rgbe};
use solstice::render::{Accumulation, Budget, Camera, render};
use solstice::trace::integrator::TraceSettings;

fn view(s: &str) -> View {
    View::parse_header_line(s).unwrap()
}

/// Ev = Σ L·cos·ω over the pixels in front of the view (evalglare's sum), and its standard
/// error from the per-pixel variance of the passes.
fn eye_illuminance(acc: &Accumulation, camera: &Camera) -> (f64, f64) {
    let f = &camera.frame;
    let (w, h) = (camera.width, camera.height);
    let (mut ev, mut var) = (0.0, 0.0);
    for j in 0..h {
        for i in 0..w {
            let Some((_, d)) = f.pixel_ray(i, j, w, h) else { continue };
            let cos = d.normalize().dot(f.vdir);
            if cos <= 0.0 {
                continue;
            }
            let k = j * w + i;
            let wgt = cos * f.pixel_omega(i, j, w, h);
            ev += acc.mean_luminance(k) * wgt;
            var += acc.luminance_variance_of_mean(k) * wgt * wgt;
        }
    }
    (ev, var.sqrt())
}

#[test]
fn uniform_sky_fills_every_pixel_exactly() {
    let (_, prep) = prepare("void glow g 0 0 4 0.5 0.5 0.5 0\ng source s 0 0 4 0 0 1 360\n");
    let camera = Camera::new(&view("-vta -vp 0 0 0 -vd 0 0 1 -vu 0 1 0 -vh 180 -vv 180"), 64, 64).unwrap();
    let acc = render(&prep, &camera, &TraceSettings::default(), 1, Budget { passes: Some(3), time: None }, |_, _| {});
    for k in 0..64 * 64 {
        assert_eq!(acc.mean(k), [0.5; 3], "pixel {k}");
    }
    // Ev of a uniform hemisphere of L = 0.5·179 cd/m² is π·L; evalglare's per-pixel solid
    // angle at 64² leaves out only the partial pixels at the rim (cos ≈ 0 there).
    let (ev, se) = eye_illuminance(&acc, &camera);
    let exact = std::f64::consts::PI * 0.5 * 179.0;
    assert_eq!(se, 0.0);
    assert!((ev / exact - 1.0).abs() < 2e-3, "Ev {ev} vs {exact}");
}

#[test]
fn sun_in_view_keeps_eye_illuminance() {
    // A sun of 100,000 lux at the zenith (10⁹ cd/m² order) over a 10 cd/m² sky, seen by an
    // upward fisheye: Ev = E_sun + π·10.
    let sun_solid_angle = 2.0 * std::f64::consts::PI * (1.0 - (0.533f64.to_radians() / 2.0).cos());
    let l_sun = 100_000.0 / 179.0 / sun_solid_angle;
    let l_sky = 10.0 / 179.0;
    let text = format!(
        "void light solar 0 0 3 {l_sun} {l_sun} {l_sun}\nsolar source sun 0 0 4 0 0 1 0.533\n\
         void glow skyglow 0 0 4 {l_sky} {l_sky} {l_sky} 0\nskyglow source sky 0 0 4 0 0 1 180\n"
    );
    let (_, prep) = prepare(&text);
    let camera = Camera::new(&view("-vta -vp 0 0 0 -vd 0 0 1 -vu 0 1 0 -vh 180 -vv 180"), 512, 512).unwrap();
    let acc = render(&prep, &camera, &TraceSettings::default(), 7, Budget { passes: Some(16), time: None }, |_, _| {});
    let (ev, se) = eye_illuminance(&acc, &camera);
    let exact = 100_000.0 + std::f64::consts::PI * 10.0;
    eprintln!("sun: Ev {ev:.1} ± {se:.1} vs {exact:.1}");
    let peak = (0..512 * 512).map(|k| acc.mean_luminance(k)).fold(0.0, f64::max);
    assert!(peak > 1e8, "the sun's pixels hold its luminance: peak {peak:.3e} cd/m²");
    assert!(se > 0.0 && se < 0.02 * exact, "standard error {se}");
    assert!((ev - exact).abs() < 4.0 * se + 5e-4 * exact, "Ev {ev:.1} ± {se:.1} vs {exact:.1}");
}

#[test]
fn written_pictures_read_back() {
    let (_, prep) = prepare("void glow g 0 0 4 0.25 2.0 1000 0\ng source s 0 0 4 0 0 1 360\n");
    let v = view("-vth -vp 1 2 3 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180");
    let camera = Camera::new(&v, 40, 30).unwrap();
    let acc = render(&prep, &camera, &TraceSettings::default(), 1, Budget { passes: Some(1), time: None }, |_, _| {});
    let mut pic = acc.picture();
    pic.view = Some(v.to_options_string());
    let hdr = rgbe::read(&rgbe::write(&pic)).unwrap();
    assert_eq!((hdr.width, hdr.height), (30, 30), "square pixels: a 180° × 180° view is square");
    assert_eq!(View::parse_header_line(hdr.view.as_deref().unwrap()).unwrap().frame().unwrap(), v.frame().unwrap());
    for (a, b) in hdr.pixels.iter().zip(&pic.pixels) {
        for c in 0..3 {
            // RGBE keeps 8 bits of mantissa relative to the largest channel
            assert!((a[c] - b[c]).abs() <= 1000.0 / 128.0, "{a:?} vs {b:?}");
        }
    }
    let exr = openexr::read(&openexr::write(&pic).unwrap()).unwrap();
    assert_eq!(exr.pixels, pic.pixels, "OpenEXR round-trips exactly");
    assert_eq!(exr.view.as_deref().map(str::trim), pic.view.as_deref().map(str::trim));
}

#[test]
fn camera_rejects_bad_sizes_and_fits_aspect() {
    let v = view("-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 60 -vv 45");
    for (w, h) in [(0, 10), (10, 0), (100_000, 10)] {
        assert!(Camera::new(&v, w, h).is_err(), "{w}×{h}");
    }
    let c = Camera::new(&v, 512, 512).unwrap();
    // tan(22.5°)/tan(30°) = 0.7174: rpict makes 512×367
    assert_eq!((c.width, c.height), (512, 367));
}

/// RADIANCE's Ev at the sample office's glare views (tests/data/render/ev_reference.txt).
fn ev_reference(name: &str) -> f64 {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/render/ev_reference.txt")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .find(|l| l.split_whitespace().next() == Some(name))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no reference for {name}"))
}

/// Render the sample office under `sky` from `views/view_file` at res² with `trace` and `seed`.
fn office_render(
    sky: &str,
    view_file: &str,
    res: usize,
    passes: u32,
    trace: &TraceSettings,
    seed: u32,
) -> (Accumulation, Camera) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/office/");
    let mut scene = solstice::scene::Scene::new();
    for f in ["materials.rad", "office.rad", sky] {
        scene.load(std::path::Path::new(&format!("{dir}{f}"))).unwrap();
    }
    let prep = solstice::trace::PreparedScene::new(&scene);
    let mut v = View::default();
    v.apply_view_file(&format!("{dir}views/{view_file}")).unwrap();
    let camera = Camera::new(&v, res, res).unwrap();
    let acc = render(&prep, &camera, trace, seed, Budget { passes: Some(passes), time: None }, |_, _| {});
    (acc, camera)
}

fn office_ev(sky: &str, view_file: &str, passes: u32) -> (f64, f64) {
    let (acc, camera) = office_render(sky, view_file, 128, passes, &TraceSettings::default(), 3);
    eye_illuminance(&acc, &camera)
}

#[test]
fn office_fisheye_ev_matches_radiance() {
    for (name, sky, vf) in [
        ("clear_fisheye", "sky_clear.rad", "fisheye.vf"),
        ("overcast_fisheye", "sky_overcast.rad", "fisheye.vf"),
        ("clear_sunlit", "sky_clear.rad", "sunlit.vf"),
    ] {
        let reference = ev_reference(name);
        let (ev, se) = office_ev(sky, vf, 24);
        let rel = ev / reference - 1.0;
        eprintln!("{name}: Ev {ev:.1} ± {se:.1} lux vs RADIANCE {reference:.1} ({:+.2} %)", rel * 100.0);
        assert!(se < 0.01 * reference, "{name}: standard error {se:.1} too large for a 3 % check");
        assert!(rel.abs() < 0.03, "{name}: Ev {ev:.1} vs {reference:.1}");
    }
}

/// A Solstice render of the sample office and its glare metrics (evalglare's defaults), with
/// the mean luminance of a pixel rectangle given at 512² and scaled to the render's size, and
/// that mean's standard error.
fn office_glare(sky: &str, view_file: &str, res: usize, passes: u32, rect512: [usize; 4]) -> (f64, f64, f64, f64) {
    use solstice::metrics::regions::{Region, region_luminance};
    use solstice::metrics::uncertainty::region_std_error;
    use solstice::metrics::{GlareOptions, LuminanceImage, PixelGeometry, evaluate};
    // The reference renders stop at -ab 6, which leaves a few per cent of the interreflected
    // light out in this deep room: compare like with like.
    let trace = TraceSettings { max_diffuse_bounces: 6, ..TraceSettings::default() };
    let (acc, camera) = office_render(sky, view_file, res, passes, &trace, 3);
    let img = LuminanceImage::new(res, res, acc.luminance_image(), camera.frame).unwrap();
    let geom = PixelGeometry::for_image(&img).unwrap();
    let g = evaluate(&img, &geom, &GlareOptions::default()).unwrap();
    let s = |k: usize| rect512[k] * res / 512;
    let region = Region::PixelRect { x0: s(0), row0: s(1), x1: s(2), row1: s(3) };
    let lum = region_luminance(&img, &geom, &region).unwrap().mean;
    let lum_se = region_std_error(&geom, &acc.variance_image(), &region);
    (g.dgp, g.ev, lum, lum_se)
}

fn hq_reference(name: &str) -> Vec<f64> {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/render/hq_reference.txt")).unwrap();
    let line = text.lines().find(|l| l.split_whitespace().next() == Some(name)).unwrap();
    let t: Vec<&str> = line.split_whitespace().collect();
    vec![t[1].parse().unwrap(), t[2].parse().unwrap(), t[6].parse().unwrap()]
}

#[test]
fn office_glare_matches_radiance_renders() {
    // 256² and 32 passes to keep the test short; the 512² × 64-pass figures are in BENCHMARKS.md.
    // The region means (100 pixels on the desk, 2,000 on the sill at 256²) are checked against
    // their own standard error: 4 SE, plus 1 % for the reference render's noise (64 ambient
    // samples per pixel-centre ray). The desk's SE is about 3 % here.
    for (name, sky, vf, rect) in [
        ("clear_sunlit", "sky_clear.rad", "sunlit.vf", [135, 237, 175, 246]),
        ("overcast_fisheye", "sky_overcast.rad", "fisheye.vf", [150, 310, 350, 360]),
    ] {
        let r = hq_reference(name);
        let (dgp, ev, lum, lum_se) = office_glare(sky, vf, 256, 32, rect);
        eprintln!(
            "{name}: DGP {dgp:.4} vs {:.4}, Ev {ev:.1} vs {:.1}, region {lum:.2} ± {lum_se:.2} vs {:.2} cd/m²",
            r[0], r[1], r[2]
        );
        assert!((dgp - r[0]).abs() <= 0.02, "{name}: DGP {dgp} vs RADIANCE {}", r[0]);
        assert!((ev / r[1] - 1.0).abs() <= 0.03, "{name}: Ev {ev} vs RADIANCE {}", r[1]);
        assert!(lum_se > 0.0 && lum_se < 0.05 * lum, "{name}: region standard error {lum_se} unusable");
        assert!(
            (lum - r[2]).abs() <= 4.0 * lum_se + 0.01 * r[2],
            "{name}: region luminance {lum} ± {lum_se} vs RADIANCE {}",
            r[2]
        );
    }
}

#[test]
fn stated_uncertainties_match_seed_to_seed_spread() {
    // Two independent renders (different seeds) of the sunlit view: the differences of Ev, of a
    // 32-pixel desk region and of the largest glare source's luminance must be consistent with
    // the standard errors each render states (|a − b| ≤ 4·√(se_a² + se_b²)), and those errors
    // must not be vacuous (each under 15 % of the value).
    use solstice::metrics::regions::{Region, region_luminance};
    use solstice::metrics::uncertainty::{ev_std_error, region_std_error, source_std_errors};
    use solstice::metrics::{GlareOptions, LuminanceImage, PixelGeometry, evaluate};
    let desk = Region::PixelRect { x0: 36, row0: 59, x1: 44, row1: 63 }; // 8 × 4 = 32 pixels
    let mut runs = Vec::new();
    for seed in [21, 22] {
        let (acc, camera) = office_render("sky_clear.rad", "sunlit.vf", 128, 8, &TraceSettings::default(), seed);
        let img = LuminanceImage::new(128, 128, acc.luminance_image(), camera.frame).unwrap();
        let geom = PixelGeometry::for_image(&img).unwrap();
        let var = acc.variance_image();
        let g = evaluate(&img, &geom, &GlareOptions::default()).unwrap();
        let region = region_luminance(&img, &geom, &desk).unwrap();
        assert_eq!(region.npix, 32);
        // the source with the largest solid angle (the sunlit floor patch)
        let (k, big) = g.sources.iter().enumerate().max_by(|a, b| a.1.omega.total_cmp(&b.1.omega)).unwrap();
        let src_se = source_std_errors(&geom, &var, &g)[k];
        runs.push([
            (g.ev, ev_std_error(&geom, &var)),
            (region.mean, region_std_error(&geom, &var, &desk)),
            (big.luminance, src_se),
        ]);
    }
    for (m, name) in ["Ev", "desk region", "largest source"].iter().enumerate() {
        let ((a, sa), (b, sb)) = (runs[0][m], runs[1][m]);
        eprintln!("{name}: {a:.2} ± {sa:.2} vs {b:.2} ± {sb:.2}");
        assert!(sa > 0.0 && sb > 0.0 && sa < 0.15 * a && sb < 0.15 * b, "{name}: errors {sa}, {sb}");
        assert!((a - b).abs() <= 4.0 * (sa * sa + sb * sb).sqrt(), "{name}: {a} ± {sa} vs {b} ± {sb}");
    }
}

#[test]
fn sun_landings_keep_the_image_unbiased() {
    // The sunlit-patch strategy drawing from one set of pre-traced sun landings per pass against
    // each pixel tracing its own: the same mean Ev on the sunlit view (64 passes each, per-pass
    // Ev values, so the error also counts the pixels' shared use of a set within a pass), with
    // the set actually in use (most portal points find a sunlit surface in this office).
    use solstice::render::Renderer;
    use solstice::trace::Tracer;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/samples/office/");
    let mut scene = solstice::scene::Scene::new();
    for f in ["materials.rad", "office.rad", "sky_clear.rad"] {
        scene.load(std::path::Path::new(&format!("{dir}{f}"))).unwrap();
    }
    let prep = solstice::trace::PreparedScene::new(&scene);
    let trace = solstice::session::session_trace();
    let set = Tracer::new(&prep, &trace).trace_sun_landings(8192, 5, 0).expect("a sun and portals");
    assert!(set.len() > 4096, "only {} of 8192 portal points reached a sunlit surface", set.len());
    let mut v = View::default();
    v.apply_view_file(&format!("{dir}views/sunlit.vf")).unwrap();
    let camera = Camera::new(&v, 96, 96).unwrap();
    let mut stats = Vec::new();
    for landings in [true, false] {
        let r = Renderer::new(&prep, camera, &trace, 9).with_sun_landings(landings);
        let evs: Vec<f64> = (0..64)
            .map(|p| {
                let mut acc = Accumulation::new(camera.width, camera.height);
                acc.add_pass(&r.pass(p));
                eye_illuminance(&acc, &camera).0
            })
            .collect();
        let n = evs.len() as f64;
        let mean = evs.iter().sum::<f64>() / n;
        let var = evs.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0);
        stats.push((mean, (var / n).sqrt()));
    }
    let ((a, sa), (b, sb)) = (stats[0], stats[1]);
    eprintln!("Ev with landings {a:.2} ± {sa:.2}, without {b:.2} ± {sb:.2}");
    assert!(sa < 0.01 * a && sb < 0.01 * b, "errors {sa}, {sb} too large for the check");
    assert!((a - b).abs() <= 4.0 * (sa * sa + sb * sb).sqrt(), "{a} ± {sa} vs {b} ± {sb}");
}
