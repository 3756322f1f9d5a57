//! Daylight coefficients (`annual::coefficients`) and the direct-sun term: analytic cases, the
//! direct/indirect split, determinism, and the sample office against RADIANCE's rcontrib (stored
//! references in tests/data/annual/, and a live run when RADIANCE is installed).
//!
//! Every Monte Carlo estimate has a fixed seed. Standard errors come from independent batches
//! (different seeds) of the same estimator, and tolerances are k·SE.

use crate::common;

use common::*;
use glam::{DVec3, Vec3};
use solstice::annual::coefficients::{
    DaylightCoefficients, DcOptions, SunOptions, SunStep, daylight_coefficients, direct_sun, direct_sun_rows, lux,
};
use solstice::annual::skymtx::PatchBasis;
use solstice::error::ErrorKind;
use solstice::material::Glass;
use solstice::points::parse_points;
use solstice::scene::Scene;
use solstice::trace::integrator::{PreparedScene, TraceSettings};
use solstice::trace::sensors::Sensor;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn dc(prep: &PreparedScene, sensors: &[Sensor], opts: &DcOptions) -> DaylightCoefficients {
    daylight_coefficients(prep, sensors, opts, &mut |_| {}, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("daylight_coefficients: {}", e.message))
}

/// Brightness (0.265 R + 0.670 G + 0.065 B) of an RGB coefficient: the luminous part, in W/m².
fn bright(c: [f32; 3]) -> f64 {
    lux(c) / 179.0
}

/// Per-entry mean and standard error of the mean of `total` and of `indirect` (brightness) over
/// independent batches: the same estimator at seeds seed, seed+1, ….
struct Batched {
    patches: usize,
    total: Vec<(f64, f64)>,
    indirect: Vec<(f64, f64)>,
    /// total − indirect: the sky seen straight through glass.
    direct: Vec<(f64, f64)>,
}

/// Runs `batches` seeds of the DC and returns them with their per-entry statistics.
fn runs_and_stats(
    prep: &PreparedScene,
    sensors: &[Sensor],
    opts: &DcOptions,
    batches: u32,
) -> (Vec<DaylightCoefficients>, Batched) {
    let runs: Vec<DaylightCoefficients> =
        (0..batches).map(|b| dc(prep, sensors, &DcOptions { seed: opts.seed + b, ..opts.clone() })).collect();
    let stats = |get: &dyn Fn(&DaylightCoefficients, usize) -> f64| -> Vec<(f64, f64)> {
        (0..runs[0].total.len()).map(|k| mean_se(&runs.iter().map(|r| get(r, k)).collect::<Vec<_>>())).collect()
    };
    let b = Batched {
        patches: runs[0].patches,
        total: stats(&|r, k| bright(r.total[k])),
        indirect: stats(&|r, k| bright(r.indirect[k])),
        direct: stats(&|r, k| bright(r.total[k]) - bright(r.indirect[k])),
    };
    (runs, b)
}

/// Reinhart MF 1 patches written out independently of the library (reference.md §5.2): per patch
/// (altitude range, azimuth range) in degrees, azimuth east of north, index 0 the ground.
fn reinhart_mf1_patches() -> Vec<((f64, f64), (f64, f64))> {
    let mut out = vec![((-90.0, 0.0), (0.0, 360.0))];
    let alpha = 90.0 / 7.5;
    for (row, n) in [30, 30, 24, 24, 18, 12, 6].into_iter().enumerate() {
        let inc = 360.0 / n as f64;
        for j in 0..n {
            let c = inc * j as f64;
            out.push(((alpha * row as f64, alpha * (row + 1) as f64), (c - inc / 2.0, c + inc / 2.0)));
        }
    }
    out.push(((90.0 - alpha / 2.0, 90.0), (0.0, 360.0)));
    out
}

/// ∫ f(d) dω over a patch by the midpoint rule (`n` × `n` cells in altitude and azimuth; 8n for
/// the ground and the zenith cap, which span the full circle).
fn patch_integral(((h0, h1), (a0, a1)): ((f64, f64), (f64, f64)), n: usize, f: &dyn Fn(DVec3) -> f64) -> f64 {
    let n = if a1 - a0 >= 360.0 { 8 * n } else { n };
    let (h0, h1, a0, a1) = (h0.to_radians(), h1.to_radians(), a0.to_radians(), a1.to_radians());
    let (dh, da) = ((h1 - h0) / n as f64, (a1 - a0) / n as f64);
    let mut sum = 0.0;
    for i in 0..n {
        let h = h0 + (i as f64 + 0.5) * dh;
        for j in 0..n {
            let a = a0 + (j as f64 + 0.5) * da;
            let d = DVec3::new(h.cos() * a.sin(), h.cos() * a.cos(), h.sin());
            sum += f(d) * h.cos();
        }
    }
    sum * dh * da
}

/// k·SE tolerance for Gaussian estimates checked a few hundred times: a false failure needs a 5σ
/// deviation somewhere (about 1 in 10⁴ runs of this file; the seeds are fixed, so in practice a
/// failure is a real change).
const K: f64 = 5.0;

/// Statistical comparison of per-patch estimates against exact values: every |z| ≤ K and the mean
/// z² near 1 (a check that the standard errors themselves are right, not only small).
fn check_patches(what: &str, est: &[(f64, f64)], exact: &[f64], floor: f64) {
    let mut z2 = Vec::new();
    for (p, (&(m, se), &x)) in est.iter().zip(exact).enumerate() {
        if se == 0.0 {
            assert!((m - x).abs() <= floor, "{what}: patch {p}: {m} exactly, expected {x}");
            continue;
        }
        let z = (m - x) / se;
        assert!(z.abs() <= K || (m - x).abs() <= floor, "{what}: patch {p}: {m} ± {se}, expected {x} (z = {z:.2})");
        z2.push(z * z);
    }
    let mean_z2 = if z2.is_empty() { 0.0 } else { z2.iter().sum::<f64>() / z2.len() as f64 };
    println!("{what}: {} patches with noise, mean z² {mean_z2:.3}", z2.len());
    assert!(
        z2.len() < 20 || (0.5..=1.6).contains(&mean_z2),
        "{what}: mean z² {mean_z2:.3}: the errors do not match the SEs"
    );
}

/// An empty scene under the unit sky: DC[p] = ∫_patch max(0, n·d) dω, whose sum over the sphere
/// is π for any orientation. Upward, downward, vertical and tilted sensors. (With no portals the
/// only sampling is the cosine-weighted ray, so each path puts exactly π into one patch: the sum
/// has no noise and each patch is a stratified multinomial share.)
#[test]
fn empty_scene_gives_projected_solid_angles() {
    let (_, prep) = prepare("");
    let normals = [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.3, -0.5, 0.6]];
    let sensors: Vec<Sensor> = normals.iter().map(|&n| sensor([0.0, 0.0, 0.0], n)).collect();
    let opts = DcOptions { samples: 1024, seed: 101, ..DcOptions::default() };
    let (runs, b) = runs_and_stats(&prep, &sensors, &opts, 48);
    let patches = reinhart_mf1_patches();
    assert_eq!(b.patches, patches.len());
    for (s, n) in normals.iter().enumerate() {
        let n = DVec3::from(*n).normalize();
        let exact: Vec<f64> = patches.iter().map(|&q| patch_integral(q, 64, &|d| n.dot(d).max(0.0))).collect();
        let row = &b.total[s * b.patches..(s + 1) * b.patches];
        // The quadrature's own error is far below the noise; `floor` absorbs it and f32 rounding
        // where there is no noise (the downward sensor's ground patch is π exactly).
        check_patches(&format!("sensor {n:?}"), row, &exact, 2e-5);
        // Nothing is indirect in an empty scene.
        assert!(b.indirect[s * b.patches..(s + 1) * b.patches].iter().all(|&(m, _)| m == 0.0));
        // The sum over the sphere is π; its SE from the batches of the row sum.
        let sums: Vec<f64> = runs.iter().map(|r| r.row(s).iter().map(|&c| bright(c)).sum()).collect();
        let (sum, se) = mean_se(&sums);
        println!("sensor {n:?}: Σ DC = {sum:.5} ± {se:.5} (π = {PI:.5})");
        assert!((sum - PI).abs() <= K * se + 1e-5, "Σ DC = {sum} ± {se}, expected π");
    }
    // The upward sensor sees no ground, the downward one nothing else: exactly.
    assert_eq!(b.total[0].0, 0.0);
    let down = &b.total[b.patches..2 * b.patches];
    assert!(down[1..].iter().all(|&(m, _)| m == 0.0));
}

const PANE: &str = "void glass pane\n0\n0\n3 0.96 0.96 0.96\n\
    pane polygon roof\n0\n0\n12\n -1000 -1000 1\n 1000 -1000 1\n 1000 1000 1\n -1000 1000 1\n";

/// An upward sensor under an unbounded horizontal glass pane: the sky is seen straight through
/// it (direct, ∫ T(θ) cos θ dω per patch), and the pane's reflection sends the rest of the
/// sensor's view to the ground glow (indirect, ∫ R(θ) cos θ dω in patch 0, nothing else).
#[test]
fn glass_pane_splits_direct_and_indirect() {
    let (_, prep) = prepare(PANE);
    // Off the pane's diagonal, where its two triangles meet.
    let sensors = [sensor([0.3, -0.2, 0.0], [0.0, 0.0, 1.0])];
    let opts = DcOptions { samples: 1024, seed: 7, ..DcOptions::default() };
    let (_, b) = runs_and_stats(&prep, &sensors, &opts, 48);
    let glass = Glass::new(Vec3::splat(0.96), 1.52);
    let t = |d: DVec3| glass.coefficients(d.z as f32).0.x as f64 * d.z.max(0.0);
    let r = |d: DVec3| glass.coefficients(d.z as f32).1.x as f64 * d.z.max(0.0);
    let patches = reinhart_mf1_patches();
    let direct_exact: Vec<f64> =
        patches.iter().enumerate().map(|(p, &q)| if p == 0 { 0.0 } else { patch_integral(q, 64, &t) }).collect();
    check_patches("direct through glass", &b.direct, &direct_exact, 1e-6);
    let reflected: f64 = patches[1..].iter().map(|&q| patch_integral(q, 64, &r)).sum();
    let (ground, se) = b.indirect[0];
    println!("reflected to the ground: {ground:.5} ± {se:.5}, expected {reflected:.5}");
    assert!((ground - reflected).abs() <= K * se, "indirect ground {ground} ± {se}, expected {reflected}");
    assert_eq!(b.total[0], b.indirect[0], "the ground is reached only by reflection");
    assert!(b.indirect[1..].iter().all(|&(m, _)| m == 0.0), "no sky patch is reached by reflection");
}

/// Same paths for every MF: the basis only changes where the weights go.
#[test]
fn deterministic_and_independent_of_threads_and_basis() {
    let (sensors, prep) = office(None);
    let sensors = &sensors[..12];
    let opts = DcOptions { samples: 64, seed: 3, ..DcOptions::default() };
    let a = dc(&prep, sensors, &opts);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut fractions = Vec::new();
    let b = pool.install(|| {
        daylight_coefficients(&prep, sensors, &opts, &mut |f| fractions.push(f), &AtomicBool::new(false)).unwrap()
    });
    assert_eq!(a, b, "results depend on the number of threads");
    assert!(fractions.windows(2).all(|w| w[0] < w[1]) && fractions.last() == Some(&1.0), "progress {fractions:?}");
    let mf4 = dc(&prep, sensors, &DcOptions { mf: 4, ..opts.clone() });
    assert_eq!((a.patches, mf4.patches), (146, 2306));
    for s in 0..sensors.len() {
        assert_eq!(a.row(s)[0], mf4.row(s)[0], "sensor {s}: the ground patch is the same in every basis");
        let (s1, s4): (f64, f64) =
            (a.row(s).iter().map(|&c| bright(c)).sum(), mf4.row(s).iter().map(|&c| bright(c)).sum());
        assert!((s1 - s4).abs() <= 1e-5 * s1, "sensor {s}: Σ MF1 {s1} vs Σ MF4 {s4}");
    }
    let cancelled = daylight_coefficients(&prep, sensors, &opts, &mut |_| {}, &AtomicBool::new(true));
    assert_eq!(cancelled.unwrap_err().kind, ErrorKind::Cancelled);
    let direct_only = TraceSettings { direct_only: true, ..TraceSettings::default() };
    for bad in [
        DcOptions { mf: 0, ..opts.clone() },
        DcOptions { samples: 0, ..opts.clone() },
        DcOptions { trace: direct_only, ..opts.clone() },
    ] {
        let e = daylight_coefficients(&prep, sensors, &bad, &mut |_| {}, &AtomicBool::new(false)).unwrap_err();
        assert_eq!(e.kind, ErrorKind::InvalidArgument);
    }
}

/// The sample office (geometry and materials) and its 160 sensors; `extra` adds scene text.
fn office(extra: Option<&str>) -> (Vec<Sensor>, PreparedScene) {
    let dir = root().join("samples/office");
    let mut scene = Scene::new();
    for f in ["materials.rad", "office.rad"] {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    if let Some(text) = extra {
        solstice::scene::rad::load_rad_text(&mut scene, text, "extra.rad").unwrap();
    }
    let pts = dir.join("grid.pts");
    let sensors = parse_points(&std::fs::read_to_string(&pts).unwrap(), "grid.pts").unwrap();
    (sensors, PreparedScene::new(&scene))
}

/// rcontrib's default specular threshold (`rcontrib -defaults`: `-st 0.02`; rtrace's, and
/// [`TraceSettings::default`]'s, is 0.15). Every comparison with rcontrib runs Solstice at it: the
/// office's `desk_gloss` (specularity 0.03) lies between the two, and its sheen is a traced
/// specular event below 0.03 but part of the diffuse (ambient) coefficient above. At a truncated
/// `-ab` that decides whether a path may still reflect the sky there (BENCHMARKS.md §8, "The
/// bounce limit and the specular threshold").
const RCONTRIB_ST: f32 = 0.02;

/// The 21 March 10:00 sun of `sky_clear.rad` (samples/office/README.md).
const OFFICE_SUN: [f64; 3] = [0.468, -0.601, 0.648];

/// Direct sun through glass: DNI · T(θ) · cos θ on an upward sensor under the pane, per channel;
/// nothing from a sun behind the surface or without irradiance.
#[test]
fn direct_sun_through_glass() {
    let (_, prep) = prepare(PANE);
    let sensors = [sensor([0.3, -0.2, 0.0], [0.0, 0.0, 1.0]), sensor([5.0, 2.0, 0.5], [0.0, 0.0, 1.0])];
    let d = DVec3::from(OFFICE_SUN).normalize();
    let suns = [
        SunStep { direction: d, normal_irradiance: [800.0, 400.0, 0.0] },
        SunStep { direction: DVec3::new(0.0, -1.0, -0.2), normal_irradiance: [800.0; 3] },
        SunStep { direction: d, normal_irradiance: [0.0; 3] },
        SunStep { direction: DVec3::Z * 3.0, normal_irradiance: [100.0; 3] },
    ];
    let out = direct_sun(
        &prep,
        &sensors,
        &suns,
        &SunOptions { rays: 16, ..SunOptions::default() },
        &mut |_| {},
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(out.len(), sensors.len() * suns.len());
    let glass = Glass::new(Vec3::splat(0.96), 1.52);
    let tcos = |z: f64| glass.coefficients(z as f32).0.x as f64 * z;
    for s in 0..sensors.len() {
        let row = &out[s * suns.len()..(s + 1) * suns.len()];
        let e = tcos(d.z);
        // The disc's 0.27° radius changes T·cos by far less than 1e-3 over the disc.
        for (c, dni) in [(0, 800.0), (1, 400.0)] {
            assert!(
                (row[0][c] as f64 - dni * e).abs() <= 1e-3 * dni * e,
                "sensor {s} channel {c}: {} vs {}",
                row[0][c],
                dni * e
            );
        }
        assert_eq!(row[0][2], 0.0);
        assert_eq!(row[1], [0.0; 3], "a sun below the horizon does not reach an upward sensor");
        assert_eq!(row[2], [0.0; 3], "no irradiance, no sun");
        assert!(
            (row[3][0] as f64 - 100.0 * tcos(1.0)).abs() <= 1e-3 * 100.0 * tcos(1.0),
            "sensor {s}: zenith sun {:?} vs {}",
            row[3],
            100.0 * tcos(1.0)
        );
    }
}

/// An opaque edge through the sun's centre hides half the disc: the penumbra comes from the
/// stratified disc samples (16 of 32 in the shadow, give or take one).
#[test]
fn direct_sun_penumbra() {
    let text = "void plastic black\n0\n0\n5 0 0 0 0 0\n\
        black polygon edge\n0\n0\n12\n -100 -100 1\n 0 -100 1\n 0 100 1\n -100 100 1\n";
    let (_, prep) = prepare(text);
    let sensors = [sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])];
    let suns = [SunStep { direction: DVec3::Z, normal_irradiance: [1000.0; 3] }];
    for rays in [32, 256] {
        let out = direct_sun(
            &prep,
            &sensors,
            &suns,
            &SunOptions { rays, seed: 5, ..SunOptions::default() },
            &mut |_| {},
            &AtomicBool::new(false),
        )
        .unwrap();
        let f = out[0][0] as f64 / 1000.0;
        println!("{rays} rays: visible fraction {f:.4}");
        assert!((f - 0.5).abs() <= 1.0 / rays as f64 + 1e-4, "{rays} rays: visible fraction {f}, expected 0.5");
    }
    let point = direct_sun(
        &prep,
        &sensors,
        &suns,
        &SunOptions { rays: 1, ..SunOptions::default() },
        &mut |_| {},
        &AtomicBool::new(false),
    );
    assert!(point.unwrap()[0][0] <= 1000.0);
    let bad = [SunStep { direction: DVec3::ZERO, normal_irradiance: [1.0; 3] }];
    let e =
        direct_sun(&prep, &sensors, &bad, &SunOptions::default(), &mut |_| {}, &AtomicBool::new(false)).unwrap_err();
    assert_eq!(e.kind, ErrorKind::InvalidArgument);
}

/// In the office, the direct-sun term equals the path tracer's own sun sampling with no
/// interreflection (`-ab 0`: the sun through the glazing, nothing else), sensor by sensor.
#[test]
fn direct_sun_matches_path_traced_sun_in_office() {
    let omega = disc_solid_angle(0.533);
    let l = 1e6 / omega / 179.0; // 10⁶ lux direct normal
    let (sensors, prep) = office(Some(&sun(l, OFFICE_SUN)));
    let trace = TraceSettings { max_diffuse_bounces: 0, ..TraceSettings::default() };
    let o = solstice::trace::sensors::SensorOptions { trace, ..options(17, 0.002) };
    let o = solstice::trace::sensors::SensorOptions { absolute_error_lux: 50.0, max_samples: 1 << 16, ..o };
    let traced = run(&prep, &sensors, &o);
    let suns = [SunStep { direction: DVec3::from(OFFICE_SUN), normal_irradiance: [(l * omega) as f32; 3] }];
    let exact = direct_sun(
        &prep,
        &sensors,
        &suns,
        &SunOptions { rays: 64, ..SunOptions::default() },
        &mut |_| {},
        &AtomicBool::new(false),
    )
    .unwrap();
    let d = DVec3::from(OFFICE_SUN).normalize();
    let full = 1e6 * d.z; // an unobstructed upward sensor
    let mut lit = 0;
    for (s, (t, e)) in traced.iter().zip(&exact).enumerate() {
        let e = lux(*e);
        if e > 0.0 {
            lit += 1;
        }
        // 64 stratified disc rays leave a penumbra error of about 1/64 of full sun at most.
        let tol = K * t.std_error_lux + full / 64.0;
        assert!(
            (t.lux - e).abs() <= tol,
            "sensor {s}: path traced {} ± {} lx, direct_sun {e} lx",
            t.lux,
            t.std_error_lux
        );
    }
    println!("{lit} of {} sensors in direct sun", sensors.len());
    assert!((10..60).contains(&lit), "{lit} sunlit sensors: the README expects the first rows");
}

/// The direct sun of a range of sensors (how the annual run streams it) is the whole run's rows
/// for those sensors, bit for bit; an out-of-range row set is an error.
#[test]
fn direct_sun_rows_match_the_whole_run() {
    let (sensors, prep) = office(None);
    let suns: Vec<SunStep> = (0..24)
        .map(|k| {
            let a = 0.2 + 0.1 * k as f64;
            SunStep { direction: DVec3::new(a.cos() * 0.6, -0.7, 0.3 + 0.02 * k as f64), normal_irradiance: [700.0; 3] }
        })
        .collect();
    let opts = SunOptions { rays: 8, ..SunOptions::default() };
    let none = AtomicBool::new(false);
    let whole = direct_sun(&prep, &sensors, &suns, &opts, &mut |_| {}, &none).unwrap();
    assert!(whole.iter().filter(|c| c[0] > 0.0).count() > 100, "the test needs sunlit sensor-hours");
    for rows in [0..1, 37..101, 150..160] {
        let part = direct_sun_rows(&prep, &sensors, rows.clone(), &suns, &opts, &mut |_| {}, &none).unwrap();
        assert_eq!(part[..], whole[rows.start * suns.len()..rows.end * suns.len()], "rows {rows:?}");
    }
    let e = direct_sun_rows(&prep, &sensors, 150..161, &suns, &opts, &mut |_| {}, &none).unwrap_err();
    assert_eq!(e.kind, ErrorKind::InvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Against RADIANCE's rcontrib
// ---------------------------------------------------------------------------------------------

/// The pyradiance package directory (bin/ and lib/), or None to skip (tests/radiance_interop.rs).
fn radiance() -> Option<PathBuf> {
    let dir = std::env::var("SOLSTICE_RADIANCE").map(PathBuf::from).unwrap_or_else(|_| {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/lib/python3.11/site-packages/pyradiance"))
    });
    if dir.join("bin/rcontrib").exists() {
        return Some(dir);
    }
    if std::env::var("SOLSTICE_REQUIRE_RADIANCE").as_deref() == Ok("1") {
        panic!("RADIANCE not found at {} (SOLSTICE_REQUIRE_RADIANCE=1)", dir.display());
    }
    eprintln!("skipping: RADIANCE (pyradiance) not installed; ./test.sh installs it");
    None
}

/// Patch groups of the stored references: ground, sky below 36° (MF 1 rows 0–2), sky above.
const GROUPS: [(&str, std::ops::Range<usize>); 3] = [("ground", 0..1), ("low sky", 1..85), ("high sky", 85..146)];

fn read_table(p: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Solstice's group sums per sensor: (mean, SE) over the batches.
fn group_sums(runs: &[DaylightCoefficients]) -> Vec<[(f64, f64); 3]> {
    (0..runs[0].sensors)
        .map(|s| {
            GROUPS.clone().map(|(_, g)| {
                mean_se(
                    &runs.iter().map(|r| r.row(s)[g.clone()].iter().map(|&c| bright(c)).sum()).collect::<Vec<f64>>(),
                )
            })
        })
        .collect()
}

/// The sky patches whose centre a sensor sees through the window: a point sun of
/// [`direct_sun`] there reaches it (through glass only).
fn window_patches(prep: &PreparedScene, sensor: Sensor) -> Vec<usize> {
    let basis = PatchBasis::new(1).unwrap();
    let suns: Vec<SunStep> =
        (1..basis.count()).map(|p| SunStep { direction: basis.direction(p), normal_irradiance: [1.0; 3] }).collect();
    let e = direct_sun(
        prep,
        &[sensor],
        &suns,
        &SunOptions { rays: 1, ..SunOptions::default() },
        &mut |_| {},
        &AtomicBool::new(false),
    )
    .unwrap();
    (1..basis.count()).filter(|&p| e[p - 1][0] > 0.0).collect()
}

/// Compare the coefficients of the patches a sensor sees through the window ([`window_patches`])
/// with a reference: |z| ≤ k each, mean z² within [`mean_z2_bound`].
fn check_window_patches(what: &str, est: &[(f64, f64)], reference: &[(f64, f64)], patches: &[usize], k: f64) {
    let mut z2 = Vec::new();
    for &p in patches {
        let ((m, se), (rm, rse)) = (est[p], reference[p]);
        let z = (m - rm) / (se * se + rse * rse).sqrt();
        if z.abs() > 2.5 {
            println!("{what}, patch {p}: Solstice {m:.4e} ± {se:.1e}, rcontrib {rm:.4e} ± {rse:.1e} (z = {z:.2})");
        }
        assert!(
            z.abs() <= k,
            "{what}, patch {p}: Solstice {m:.4e} ± {se:.1e}, rcontrib {rm:.4e} ± {rse:.1e} (z = {z:.2})"
        );
        z2.push(z * z);
    }
    let mean_z2 = if z2.is_empty() { 0.0 } else { z2.iter().sum::<f64>() / z2.len() as f64 };
    println!("{what}: {} window patches, mean z² {mean_z2:.2}", z2.len());
    assert!(mean_z2 <= mean_z2_bound(z2.len()), "{what}: mean z² {mean_z2:.2} over the window patches");
}

/// Upper bound on the mean of n squared z-scores: 1.2 (SEs estimated from 8–32 batches make
/// E[z²] a little above 1) times the mean of n χ²₁ values that is exceeded with probability
/// 10⁻⁴ (the χ²ₙ quantile by Wilson and Hilferty's cube-root approximation). "1.2 plus 4 standard
/// deviations" before it ignored the χ² tail's skew: for 6 window patches it was a 0.75 %
/// bound, and the live rcontrib test failed about one run in eight there (mean z² 4.65).
fn mean_z2_bound(n: usize) -> f64 {
    let n = n.max(1) as f64;
    let z = 3.719; // the normal quantile of 1 − 10⁻⁴
    let h = 2.0 / (9.0 * n);
    1.2 * (1.0 - h + z * h.sqrt()).powi(3)
}

/// Compare per-sensor group sums with a reference (mean, SE) table: |z| ≤ K each, the mean z²
/// within [`mean_z2_bound`], and the mean relative bias over sensors within 1 % + 3 SE.
fn check_groups(what: &str, ours: &[[(f64, f64); 3]], reference: &[[(f64, f64); 3]], min_value: f64) {
    for (gi, (name, _)) in GROUPS.iter().enumerate() {
        let mut z2 = Vec::new();
        // Relative differences and their variances, for the inverse-variance weighted mean bias.
        let mut rel = Vec::new();
        for (s, (o, r)) in ours.iter().zip(reference).enumerate() {
            let ((m, se), (rm, rse)) = (o[gi], r[gi]);
            if rm < min_value {
                continue;
            }
            let comb = (se * se + rse * rse).sqrt();
            let z = (m - rm) / comb;
            if z.abs() > 2.5 {
                println!(
                    "{what}, {name}, sensor {s}: Solstice {m:.4e} ± {se:.1e}, rcontrib {rm:.4e} ± {rse:.1e} (z = {z:.2})"
                );
            }
            assert!(
                z.abs() <= K,
                "{what}, {name}, sensor {s}: Solstice {m:.5} ± {se:.5}, rcontrib {rm:.5} ± {rse:.5} (z = {z:.2})"
            );
            z2.push(z * z);
            rel.push(((m - rm) / rm, (comb / rm).powi(2)));
        }
        // A common relative bias is estimated by the inverse-variance weighted mean: the plain mean
        // let one faint, noisy sensor (a 20 % relative SE beside 3 % ones) decide it, and failed
        // about one run in five on the live rcontrib side's clock seed.
        let weight: f64 = rel.iter().map(|&(_, v)| 1.0 / v).sum();
        let bias = rel.iter().map(|&(d, v)| d / v).sum::<f64>() / weight;
        let bias_se = weight.sqrt().recip();
        let n = rel.len() as f64;
        let mean_z2 = z2.iter().sum::<f64>() / n;
        println!(
            "{what}, {name}: {} sensors, mean bias {:+.2} % ± {:.2} %, mean z² {mean_z2:.2}",
            rel.len(),
            100.0 * bias,
            100.0 * bias_se
        );
        assert!(bias.abs() <= 0.01 + 3.0 * bias_se, "{what}, {name}: mean bias {:+.2} %", 100.0 * bias);
        assert!(
            mean_z2 <= mean_z2_bound(rel.len()),
            "{what}, {name}: mean z² {mean_z2:.2}: differences beyond the noise"
        );
    }
}

/// The office against the stored rcontrib reference (tests/data/annual/README.md): per-sensor
/// sums over three patch groups for all 160 sensors, and every patch of 8 sensors.
#[test]
fn office_against_stored_rcontrib_reference() {
    let dir = root().join("tests/data/annual");
    let groups_ref: Vec<[(f64, f64); 3]> = read_table(&dir.join("office_groups_ab8.txt"))
        .into_iter()
        .map(|r| [(r[0], r[1]), (r[2], r[3]), (r[4], r[5])])
        .collect();
    assert_eq!(groups_ref.len(), 160);
    let (sensors, prep) = office(None);
    // The reference ran at rcontrib's default -st (README there).
    let trace = TraceSettings { max_diffuse_bounces: 8, specular_threshold: RCONTRIB_ST, ..TraceSettings::default() };
    // 256 paths per batch: at 128 and rcontrib's -st a few dim sensors' batch SEs came out small enough
    // for |z| 4.95 (sensor 120, high sky), though 32 × 8192 paths there agree with the reference.
    let opts = DcOptions { samples: 256, seed: 2024, trace, ..DcOptions::default() };
    let (runs, b) = runs_and_stats(&prep, &sensors, &opts, 16);
    check_groups("office (stored rcontrib -ab 8)", &group_sums(&runs), &groups_ref, 1e-3);
    let mut checked = 0;
    for row in read_table(&dir.join("office_patches_ab8.txt")) {
        let s = row[0] as usize;
        let reference: Vec<(f64, f64)> = (0..146).map(|p| (row[1 + 2 * p], row[2 + 2 * p])).collect();
        let window = window_patches(&prep, sensors[s]);
        checked += window.len();
        check_window_patches(
            &format!("sensor {s} (stored, -ab 8)"),
            &b.total[s * 146..(s + 1) * 146],
            &reference,
            &window,
            K,
        );
    }
    assert!(checked >= 50, "only {checked} window patches checked");
}

/// The -ab limit counts diffuse (ambient) events only: a glossy event at the last ambient level
/// still reflects the sky. The office's `desk_gloss` (specularity 0.03, roughness 0.05) is traced
/// as a glossy lobe at `-st 0.029` and folded into its diffuse coefficient at `-st 0.031`; at
/// `-ab 2` that moves the high-sky coefficients of sensors 85 and 101 (whose ceiling receives
/// the sheen's image of the sky) by 7–8 % in rcontrib. Solstice against the stored rcontrib runs
/// at both thresholds (tests/data/annual/office_ab2_sheen.txt, command there), per group, and
/// the difference between the thresholds per sensor: the test fails if a glossy event is
/// counted as an ambient bounce (or the sheen is lost at the limit), which makes that difference
/// vanish, 16 (sensor 85) and 11 (sensor 101) standard errors away; the group sums alone would
/// miss it at sensor 85 (z ≈ −4).
#[test]
fn office_ab2_glossy_sheen_against_stored_rcontrib() {
    let table = read_table(&root().join("tests/data/annual/office_ab2_sheen.txt"));
    let (all, prep) = office(None);
    let at = |st: f32| {
        let trace = TraceSettings { max_diffuse_bounces: 2, specular_threshold: st, ..TraceSettings::default() };
        let opts = DcOptions { samples: 32768, seed: 85, trace, ..DcOptions::default() };
        runs_and_stats(&prep, &[all[85], all[101]], &opts, 16).0
    };
    let (traced, folded) = (at(0.029), at(0.031));
    let reference = |sensor: usize, st: f64| -> [(f64, f64); 3] {
        let r = table
            .iter()
            .find(|r| r[0] as usize == sensor && (r[1] - st).abs() < 1e-9)
            .unwrap_or_else(|| panic!("office_ab2_sheen.txt: no row for sensor {sensor} at -st {st}"));
        [(r[2], r[3]), (r[4], r[5]), (r[6], r[7])]
    };
    for (s, sensor) in [85usize, 101].into_iter().enumerate() {
        let (rc_traced, rc_folded) = (reference(sensor, 0.029), reference(sensor, 0.031));
        for (what, runs, rc) in [("-st 0.029", &traced, &rc_traced), ("-st 0.031", &folded, &rc_folded)] {
            let ours = &group_sums(runs)[s];
            for (gi, (name, _)) in GROUPS.iter().enumerate() {
                let ((m, se), (rm, rse)) = (ours[gi], rc[gi]);
                let z = (m - rm) / se.hypot(rse);
                println!(
                    "sensor {sensor}, {what}, {name}: Solstice {m:.4e} ± {se:.1e}, rcontrib {rm:.4e} ± {rse:.1e} (z = {z:.2})"
                );
                assert!(
                    z.abs() <= K,
                    "sensor {sensor}, {what}, {name}: Solstice {m:.4e} ± {se:.1e}, rcontrib {rm:.4e} ± {rse:.1e}"
                );
            }
        }
        // The sheen's share of the high sky: the same seeds at both thresholds, so Solstice's
        // difference is taken batch by batch; rcontrib's two runs are independent.
        let high = GROUPS[2].1.clone();
        let sum = |r: &DaylightCoefficients| r.row(s)[high.clone()].iter().map(|&c| bright(c)).sum::<f64>();
        let (d, d_se) = mean_se(&traced.iter().zip(&folded).map(|(a, b)| sum(a) - sum(b)).collect::<Vec<_>>());
        let rd = rc_traced[2].0 - rc_folded[2].0;
        let rd_se = rc_traced[2].1.hypot(rc_folded[2].1);
        let z = (d - rd) / d_se.hypot(rd_se);
        println!(
            "sensor {sensor}, high sky, sheen's share: Solstice {d:.3e} ± {d_se:.1e}, rcontrib {rd:.3e} ± {rd_se:.1e} (z = {z:.2})"
        );
        assert!(
            z.abs() <= K,
            "sensor {sensor}: the sheen adds {d:.3e} ± {d_se:.1e} at -ab 2, rcontrib {rd:.3e} ± {rd_se:.1e}"
        );
    }
}

/// rcontrib run live on 8 office sensors at `-ab 2` (a different bounce limit from the stored
/// reference, so the -ab semantics are checked too): each sensor is fed 96 times, giving 96
/// independent estimates in one process; Solstice gives 32 batches. RADIANCE seeds from the
/// clock, so its side differs run to run. With 32 repeats and a plain mean of relative biases
/// this failed in about one run in five (CI included): one faint sensor's noisy ground sum
/// decided the bias. With 96 repeats, the weighted bias and both sides at rcontrib's -st, 3 of 3
/// runs passed with every sensor in the statistics (high sky mean z² 0.49–0.77, bound 3.2).
#[test]
fn office_against_live_rcontrib() {
    let Some(rad) = radiance() else { return };
    let (all, prep) = office(None);
    let picked = [2usize, 20, 42, 60, 85, 101, 120, 155];
    let sensors: Vec<Sensor> = picked.iter().map(|&i| all[i]).collect();
    // rcontrib's repeats and Solstice's batches: 96 repeats make RADIANCE's standard errors (from
    // skewed interreflection samples) reliable enough that its clock seed no longer decides.
    const REPEATS: usize = 96;
    const BATCHES: u32 = 32;
    let dir = std::env::temp_dir().join(format!("solstice_dc_rc_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("skydome.rad"),
        "void glow skyglow 0 0 4 1 1 1 0\nskyglow source skydome 0 0 4 0 0 1 360\n",
    )
    .unwrap();
    let office_dir = root().join("samples/office");
    let env_path = format!("{}:{}", rad.join("bin").display(), std::env::var("PATH").unwrap_or_default());
    let raypath = format!(".:{}", rad.join("lib").display());
    let oct = std::fs::File::create(dir.join("dc.oct")).unwrap();
    let st = Command::new(rad.join("bin/oconv"))
        .args([
            "-f",
            office_dir.join("materials.rad").to_str().unwrap(),
            office_dir.join("office.rad").to_str().unwrap(),
            "skydome.rad",
        ])
        .current_dir(&dir)
        .env("PATH", &env_path)
        .env("RAYPATH", &raypath)
        .stdout(oct)
        .status()
        .unwrap();
    assert!(st.success(), "oconv failed");
    let mut input = String::new();
    for _ in 0..REPEATS {
        for s in &sensors {
            let (p, d) = (s.position, s.direction);
            input.push_str(&format!("{} {} {} {} {} {}\n", p.x, p.y, p.z, d.x, d.y, d.z));
        }
    }
    let args = "-h -I+ -ab 2 -ad 2048 -lw 1e-6 -st 0.02 -e MF:1 -f reinhart.cal -b rbin -bn Nrbins -m skyglow dc.oct";
    let mut child = Command::new(rad.join("bin/rcontrib"))
        .args(args.split_whitespace())
        .current_dir(&dir)
        .env("PATH", &env_path)
        .env("RAYPATH", &raypath)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("cannot run rcontrib");
    use std::io::Write;
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "rcontrib {args} failed");
    std::fs::remove_dir_all(&dir).ok();
    let rows: Vec<Vec<f64>> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            v.chunks_exact(3).map(|c| bright([c[0] as f32, c[1] as f32, c[2] as f32])).collect()
        })
        .collect();
    assert_eq!(rows.len(), REPEATS * sensors.len());
    assert!(rows.iter().all(|r| r.len() == 146));
    // Per sensor and patch (mean, SE) over the repeats.
    let rc: Vec<Vec<(f64, f64)>> = (0..sensors.len())
        .map(|s| {
            (0..146)
                .map(|p| mean_se(&(0..REPEATS).map(|k| rows[k * sensors.len() + s][p]).collect::<Vec<_>>()))
                .collect()
        })
        .collect();
    let rc_groups: Vec<[(f64, f64); 3]> = (0..sensors.len())
        .map(|s| {
            GROUPS.clone().map(|(_, g)| {
                mean_se(
                    &(0..REPEATS).map(|k| rows[k * sensors.len() + s][g.clone()].iter().sum()).collect::<Vec<f64>>(),
                )
            })
        })
        .collect();
    // -st as rcontrib's (written out in `args` too): at Solstice's default 0.15 sensors 85 and
    // 101 got 7 % less high-sky light than rcontrib, because the glossy desk's sheen then counts
    // as an ambient bounce ([`RCONTRIB_ST`]).
    let trace = TraceSettings { max_diffuse_bounces: 2, specular_threshold: RCONTRIB_ST, ..TraceSettings::default() };
    let opts = DcOptions { samples: 2048, seed: 77, trace, ..DcOptions::default() };
    let (runs, b) = runs_and_stats(&prep, &sensors, &opts, BATCHES);
    check_groups("office (live rcontrib -ab 2)", &group_sums(&runs), &rc_groups, 1e-4);
    for (s, &i) in picked.iter().enumerate() {
        let window = window_patches(&prep, sensors[s]);
        check_window_patches(
            &format!("sensor {i} (live, -ab 2)"),
            &b.total[s * 146..(s + 1) * 146],
            &rc[s],
            &window,
            6.0,
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Benchmark driver (bench/annual/dc_bench.py)
// ---------------------------------------------------------------------------------------------

/// Not a test: computes the office DC for bench/annual/dc_bench.py and writes it in rcontrib's
/// text layout (one line per sensor, tab-separated RGB triples), with the timing in a header
/// comment, the window patches of each sensor ([`window_patches`]) and the indirect part after
/// it. Parameters from the environment: SOLSTICE_DC_OUT (file), SOLSTICE_DC_SAMPLES,
/// SOLSTICE_DC_SEED, SOLSTICE_DC_AB (-ab; default unlimited), SOLSTICE_DC_MF (default 1),
/// SOLSTICE_DC_LW (-lw, the roulette weight), SOLSTICE_DC_POINTS (sensor file; default
/// samples/office/grid.pts), SOLSTICE_DC_ENGINE (cpu, gpu or auto; default cpu: on the GPU a
/// one-sensor warm-up run first compiles the kernel, timed apart as `warmup_s`, so that `dc_s`
/// is the steady state; bench/gpu.sh reads both).
#[test]
#[ignore]
fn dc_bench_driver() {
    let env = |k: &str| std::env::var(k).ok();
    let Some(out) = env("SOLSTICE_DC_OUT") else {
        eprintln!("SOLSTICE_DC_OUT not set: nothing to do");
        return;
    };
    let num = |k: &str, d: u32| env(k).map_or(d, |v| v.parse().unwrap_or_else(|_| panic!("{k}={v}")));
    let t0 = std::time::Instant::now();
    let (mut sensors, prep) = office(None);
    if let Some(p) = env("SOLSTICE_DC_POINTS") {
        sensors = parse_points(&std::fs::read_to_string(&p).unwrap(), &p).unwrap();
    }
    let t_prep = t0.elapsed().as_secs_f64();
    let mut trace = TraceSettings { max_diffuse_bounces: num("SOLSTICE_DC_AB", u32::MAX), ..TraceSettings::default() };
    if let Some(lw) = env("SOLSTICE_DC_LW") {
        trace.min_weight = lw.parse().unwrap();
    }
    let opts = DcOptions {
        mf: num("SOLSTICE_DC_MF", 1),
        samples: num("SOLSTICE_DC_SAMPLES", 1024),
        seed: num("SOLSTICE_DC_SEED", 1),
        trace,
        engine: solstice::gpu::Engine::parse(&env("SOLSTICE_DC_ENGINE").unwrap_or_else(|| "cpu".into())).unwrap(),
    };
    let tw = std::time::Instant::now();
    if opts.engine != solstice::gpu::Engine::Cpu {
        dc(&prep, &sensors[..1], &DcOptions { samples: 64, ..opts.clone() });
    }
    let t_warm = tw.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let r = dc(&prep, &sensors, &opts);
    let t_dc = t1.elapsed().as_secs_f64();
    let mut text = format!(
        "# solstice dc: sensors {} patches {} samples {} seed {} ab {} prepare_s {t_prep:.4} dc_s {t_dc:.4} threads {} engine {:?} warmup_s {t_warm:.4}\n",
        r.sensors,
        r.patches,
        r.samples,
        opts.seed,
        opts.trace.max_diffuse_bounces,
        rayon::current_num_threads(),
        opts.engine,
    );
    // The sky patches each sensor sees through the window (patch centres), for the bench's
    // per-patch metric.
    text.push_str("# window\n");
    for &s in &sensors {
        let w: Vec<String> = window_patches(&prep, s).iter().map(|p| p.to_string()).collect();
        text.push_str(&w.join(" "));
        text.push('\n');
    }
    for (name, m) in [("total", &r.total), ("indirect", &r.indirect)] {
        text.push_str(&format!("# {name}\n"));
        for s in 0..r.sensors {
            let row: Vec<String> = m[s * r.patches..(s + 1) * r.patches]
                .iter()
                .map(|c| format!("{:e} {:e} {:e}", c[0], c[1], c[2]))
                .collect();
            text.push_str(&row.join("\t"));
            text.push('\n');
        }
    }
    std::fs::write(&out, text).unwrap();
    println!("dc: {} sensors × {} samples in {t_dc:.3} s (prepare {t_prep:.3} s) → {out}", r.sensors, r.samples);
}
