//! Analytic validation cases (validation.md, "Analytic cases"): uniform sky, CIE overcast sky,
//! integrating sphere, inverse-square and cosine laws.
//!
//! Every Monte Carlo estimate uses a fixed seed. Tolerances are `k·SE` (k = 4: a false failure
//! about once in 16 000 runs for a Gaussian estimate) plus, where stated, a model tolerance for
//! what the analytic formula leaves out.

use crate::common;

use common::*;
use glam::DVec3;
use solstice::scene::{Pattern, Scene};
use solstice::sky::SkyFunction;
use std::f64::consts::PI;

const K: f64 = 4.0;

/// Uniform hand-written sky of radiance L: E = π·L, lux = 179·π·L.
#[test]
fn uniform_sky_hand_written() {
    let l = 10.0;
    let (_, prep) = prepare(&uniform_sky(l, 2.0));
    let sensors = [sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), sensor([3.0, -2.0, 1.5], [0.0, 0.0, 1.0])];
    let res = run(&prep, &sensors, &options(11, 0.001));
    let expected = 179.0 * PI * l;
    for r in &res {
        let rel = (r.lux - expected) / expected;
        println!(
            "uniform sky: E = {:.3} lux, expected {expected:.3}, rel {rel:+.5}, SE {:.4} ({} samples)",
            r.lux, r.std_error_lux, r.samples
        );
        // The SE must be small enough that the 0.5 % acceptance means something.
        assert!(r.std_error_lux < 0.001 * expected, "SE {} too large for a 0.5 % test", r.std_error_lux);
        // Acceptance: within 0.5 % (the formula is exact here).
        assert!((r.lux - expected).abs() <= 0.005 * expected, "uniform sky E = {} lux, expected {expected}", r.lux);
        // Statistical consistency: the formula is exact, so the error must also be within 4·SE
        // (+0.05 % for single-precision accumulation), which is stricter than 0.5 % here.
        assert!(
            (r.lux - expected).abs() <= K * r.std_error_lux + 5e-4 * expected,
            "uniform sky E = {} lux, expected {expected} (SE {})",
            r.lux,
            r.std_error_lux
        );
    }
}

/// A horizontal sensor's illuminance under a sky function, by numerical quadrature over the
/// upper hemisphere: ∫ f(d) cosθ dω with f in W/sr/m², returned in lux (colour 1 1 1).
fn integrate_upper(f: &dyn Fn(DVec3) -> f64) -> f64 {
    // Midpoint rule in μ = cosθ (fine near the horizon where the blend varies fastest) and φ.
    let (nmu, nphi) = (4000, 64);
    let mut sum = 0.0;
    for i in 0..nmu {
        let mu = (i as f64 + 0.5) / nmu as f64;
        let s = (1.0 - mu * mu).sqrt();
        for j in 0..nphi {
            let phi = 2.0 * PI * (j as f64 + 0.5) / nphi as f64;
            sum += f(DVec3::new(s * phi.cos(), s * phi.sin(), mu)) * mu;
        }
    }
    179.0 * sum * (1.0 / nmu as f64) * (2.0 * PI / nphi as f64)
}

fn sky_function(scene: &Scene, material: &str) -> SkyFunction {
    let m = scene.materials.iter().find(|m| m.name == material).expect("sky material");
    match &m.patterns[..] {
        [Pattern::Sky(f)] => f.clone(),
        other => panic!("expected one sky pattern on {material}, got {other:?}"),
    }
}

const GENSKY_GLOWS: &str = "skyfunc glow sky_glow\n0\n0\n4 1 1 1 0\nsky_glow source sky\n0\n0\n4 0 0 1 180\n\
    skyfunc glow ground_glow\n0\n0\n4 1 1 1 0\nground_glow source ground\n0\n0\n4 0 0 -1 180\n";

/// gensky -u: the sky is uniform (zenith brightness 10) but skybright.cal blends it with the
/// ground brightness near the horizon, so the reference is the numerical integral of the actual
/// function; π·L holds only to within the blend's effect, computed here.
#[test]
fn uniform_gensky_sky() {
    let text = format!("!gensky 3 21 12 -u -b 10 -a 42.36 -o 71.06 -m 75\n{GENSKY_GLOWS}");
    let (scene, prep) = prepare(&text);
    let f = sky_function(&scene, "sky_glow");
    let SkyFunction::SkyBright { args } = &f else { panic!("not skybright") };
    let zenith = args[1];
    let reference = integrate_upper(&|d| f.eval(d));
    let pi_l = 179.0 * PI * zenith;
    let blend = (reference - pi_l) / pi_l;
    println!(
        "gensky -u: zenith {zenith}, ground {}, ∫ = {reference:.2} lux, π·L·179 = {pi_l:.2} (blend effect {blend:+.4})",
        args[2]
    );
    let res = run(&prep, &[sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])], &options(12, 0.001));
    let r = &res[0];
    println!("gensky -u: E = {:.2} lux ± {:.2}", r.lux, r.std_error_lux);
    assert!(r.std_error_lux < 0.001 * reference);
    // Against the quadrature of the actual function: 4·SE (the quadrature error is < 1e-5).
    assert!((r.lux - reference).abs() <= K * r.std_error_lux + 1e-5 * reference, "E {} vs ∫ {reference}", r.lux);
    // π·L within 0.5 % plus the blend's effect (|blend| is ~1 %: the ground is darker than the sky).
    assert!((r.lux - pi_l).abs() <= 0.005 * pi_l + blend.abs() * pi_l + K * r.std_error_lux);
}

/// CIE overcast (gensky -c): E_h = 7π/9 · L_z for the pure CIE distribution. skybright.cal blends
/// sky and ground with weights (Dz+1.01)^±10 near the horizon, which lowers the integral by the
/// amount computed here (~0.2 %), so the engine is checked against the numerical integral of
/// `SkyFunction::eval` (4·SE), and the 7π/9 relation with 0.5 % + |blend effect| + 4·SE.
#[test]
fn cie_overcast_sky() {
    let text = format!("!gensky 3 21 12 -c -a 42.36 -o 71.06 -m 75 -B 200\n{GENSKY_GLOWS}");
    let (scene, prep) = prepare(&text);
    let f = sky_function(&scene, "sky_glow");
    let SkyFunction::SkyBright { args } = &f else { panic!("not skybright") };
    assert_eq!(args[0].round() as i32, 2, "gensky -c writes sky type 2");
    let lz = args[1] * 179.0; // zenith luminance, cd/m²
    let cie = 7.0 * PI / 9.0 * lz;
    // The pure CIE overcast function integrates to 7π/9 exactly: check the quadrature itself.
    let pure = integrate_upper(&|d| args[1] * (1.0 + 2.0 * d.z) / 3.0);
    assert!((pure - cie).abs() < 1e-5 * cie, "quadrature {pure} vs 7π/9·Lz {cie}");
    let reference = integrate_upper(&|d| f.eval(d));
    let blend = (reference - cie) / cie;
    println!(
        "CIE overcast: Lz = {lz:.1} cd/m², 7π/9·Lz = {cie:.1} lux, ∫ skybr = {reference:.1} lux (blend effect {blend:+.5})"
    );
    let res = run(&prep, &[sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])], &options(13, 0.001));
    let r = &res[0];
    println!(
        "CIE overcast: E = {:.1} lux ± {:.1} ({} samples), rel to 7π/9·Lz {:+.5}",
        r.lux,
        r.std_error_lux,
        r.samples,
        (r.lux - cie) / cie
    );
    assert!(r.std_error_lux < 0.001 * cie);
    assert!(
        (r.lux - reference).abs() <= K * r.std_error_lux + 1e-5 * reference,
        "E {} vs ∫ {reference} (SE {})",
        r.lux,
        r.std_error_lux
    );
    assert!((r.lux - cie).abs() <= 0.005 * cie + blend.abs() * cie + K * r.std_error_lux);
}

/// Total area of a scene's triangles whose material has `name`.
fn area_of(scene: &Scene, name: &str) -> f64 {
    let mut a = 0.0;
    for m in scene.meshes.iter().filter(|m| scene.materials[m.material as usize].name == name) {
        for t in &m.triangles {
            let p = t.map(|i| m.world_vertex(i as usize));
            a += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        }
    }
    a
}

/// Integrating sphere: a plastic `bubble` of radius R and reflectance ρ around a `light` sphere of
/// radius r and radiance L. The flux is Φ = π·L·a (a = emitting area, Lambertian). Every wall
/// point gets, besides its direct irradiance, the indirect irradiance
///   E_ind = Φ·ρ(1−f) / (A·(1 − ρ(1−f))),   f = a/A,
/// where f is the fraction of the light reflected by the wall that lands on the light sphere and
/// is lost there (indirect rays see `light` surfaces as black, as in RADIANCE); f → 0 gives the
/// textbook Φρ/(A(1−ρ)). The areas are those of the tessellated surfaces. The direct part is
/// measured by the same run with ρ = 0 (and checked against π·L·(r/d)²).
#[test]
fn integrating_sphere() {
    let (big_r, r, l) = (1.0, 0.05, 1000.0);
    let scene_text = |rho: f64| {
        format!(
            "void plastic wall\n0\n0\n5 {rho} {rho} {rho} 0 0\nwall bubble shell\n0\n0\n4 0 0 0 {big_r}\n\
             void light lamp\n0\n0\n3 {l} {l} {l}\nlamp sphere bulb\n0\n0\n4 0 0 0 {r}\n"
        )
    };
    // Sensors 1 cm inside the wall (the tessellated wall lies at most 0.4 mm inside R), facing the centre.
    let dirs = [DVec3::new(1.0, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0), DVec3::new(-0.48, 0.6, 0.64)];
    let d = big_r - 0.01;
    let sensors: Vec<_> = dirs.iter().map(|u| sensor((*u * d).into(), (-*u).into())).collect();

    let (s0, p0) = prepare(&scene_text(0.0));
    let a_light = area_of(&s0, "lamp");
    let a_wall = area_of(&s0, "wall");
    let direct = run(&p0, &sensors, &options(21, 0.001));
    let e_direct_analytic = 179.0 * PI * l * (r / d).powi(2);
    for (i, e) in direct.iter().enumerate() {
        // The tessellated light sphere is a polyhedron inscribed in the sphere: its projected
        // area is smaller than πr² by about the area deficit (a/4πr² − 1), allowed here.
        let deficit = 1.0 - a_light / (4.0 * PI * r * r);
        println!(
            "sphere direct[{i}]: {:.2} ± {:.3} lux, analytic {e_direct_analytic:.2} (area deficit {deficit:.4})",
            e.lux, e.std_error_lux
        );
        assert!((e.lux - e_direct_analytic).abs() <= (deficit + 0.002) * e_direct_analytic + K * e.std_error_lux);
    }
    for rho in [0.5, 0.8] {
        let (_, p) = prepare(&scene_text(rho));
        let total = run(&p, &sensors, &options(22, 0.002));
        let phi = PI * l * a_light;
        let f = a_light / a_wall;
        let e_ind = 179.0 * phi * rho * (1.0 - f) / (a_wall * (1.0 - rho * (1.0 - f)));
        let mut pooled = Vec::new();
        for (i, (t, dr)) in total.iter().zip(&direct).enumerate() {
            let ind = t.lux - dr.lux;
            let se = (t.std_error_lux.powi(2) + dr.std_error_lux.powi(2)).sqrt();
            println!(
                "sphere ρ={rho} [{i}]: total {:.2}, indirect {ind:.2} ± {se:.2} lux, analytic {e_ind:.2} (rel {:+.4})",
                t.lux,
                (ind - e_ind) / e_ind
            );
            // Acceptance: 1 % of the indirect part, plus 4·SE of the difference.
            assert!((ind - e_ind).abs() <= 0.01 * e_ind + K * se, "ρ={rho}: indirect {ind} vs {e_ind} (SE {se})");
            pooled.push((ind, se));
        }
        // The sensors are independent estimates of the same value: their mean must be within
        // 1 % outright, and its SE small enough for that to be meaningful (< 0.3 %).
        let n = pooled.len() as f64;
        let mean = pooled.iter().map(|p| p.0).sum::<f64>() / n;
        let se = pooled.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt() / n;
        println!(
            "sphere ρ={rho}: mean indirect {mean:.2} ± {se:.2}, analytic {e_ind:.2} (rel {:+.4})",
            (mean - e_ind) / e_ind
        );
        assert!(se < 0.003 * e_ind, "pooled SE {se} too large for a 1 % test");
        assert!((mean - e_ind).abs() <= 0.01 * e_ind, "ρ={rho}: mean indirect {mean} vs {e_ind}");
    }
}

/// Inverse-square and cosine laws: a small square `light` of side s and radiance L, facing the
/// sensor's location, at distance d. For s ≪ d, E = I·cosθ/d² with I = L·s² (on-axis intensity),
/// θ the angle between the sensor normal and the direction to the light. The small-source error
/// is below (s/d)² ≈ 0.06 % for the cases here; the tolerance is 0.2 % + 4·SE.
#[test]
fn inverse_square_and_cosine() {
    let (s, l) = (0.05, 1.0e5);
    let h = s / 2.0;
    // Light facing −z (clockwise seen from above), centred at the origin.
    let light = polygon("lamp", "tile", &[[-h, -h, 0.0], [-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0]]);
    let text = format!("void light lamp\n0\n0\n3 {l} {l} {l}\n{light}");
    let (_, prep) = prepare(&text);
    let mut sensors = Vec::new();
    let mut expected = Vec::new();
    for d in [1.0, 2.0, 4.0] {
        for tilt_deg in [0.0f64, 30.0, 60.0] {
            let t = tilt_deg.to_radians();
            sensors.push(sensor([0.0, 0.0, -d], [t.sin(), 0.0, t.cos()]));
            expected.push(179.0 * l * s * s * t.cos() / (d * d));
        }
    }
    // A sensor off axis: the light's own cosine too (emitter normal −z, direction at 45°).
    let off = DVec3::new(2.0, 0.0, -2.0);
    let to_light = (-off).normalize();
    sensors.push(sensor(off.into(), to_light.into()));
    expected.push(179.0 * l * s * s * (std::f64::consts::FRAC_1_SQRT_2) / off.length_squared());
    // A sensor facing away gets nothing.
    sensors.push(sensor([0.0, 0.0, -1.0], [0.0, 0.0, -1.0]));
    expected.push(0.0);
    let res = run(&prep, &sensors, &options(31, 0.0005));
    for (i, (r, e)) in res.iter().zip(&expected).enumerate() {
        println!("point source [{i}]: {:.4} ± {:.4} lux, expected {e:.4}", r.lux, r.std_error_lux);
        assert!((r.lux - e).abs() <= 0.002 * e + K * r.std_error_lux + 1e-9, "sensor {i}: {} vs {e}", r.lux);
    }
    // The ratios themselves: 1/d² between d = 1, 2, 4 at normal incidence.
    assert!((res[0].lux / res[3].lux - 4.0).abs() < 0.01);
    assert!((res[0].lux / res[6].lux - 16.0).abs() < 0.04);
}

/// A sensor facing a 1 m square `light` panel (radiance L) on its axis at distance h reads
/// 4·π·L·F, with F the corner form factor of a quarter panel (a/h, a/h), times 179 lm/W. Near the
/// panel every shadow ray toward it is grazing: aimed from the sensor instead of from the offset
/// origin, it met the panel's plane early, and a sensor 2 cm below read 0 lux (illum windows
/// lost their light the same way). Within 3 SE at 0.5 m to 2 cm.
#[test]
fn sensor_next_to_a_light_panel_reads_its_form_factor() {
    let l = 100.0;
    let (_s, prep) = common::prepare(&format!(
        "void light bright 0 0 3 {l} {l} {l}\nbright polygon panel 0 0 12  -.5 -.5 1  -.5 .5 1  .5 .5 1  .5 -.5 1\n"
    ));
    let corner = |x: f64, y: f64| {
        (x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan()
            + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan())
            / (2.0 * std::f64::consts::PI)
    };
    for (i, h) in [0.5f64, 0.1, 0.03, 0.02].into_iter().enumerate() {
        let exact = 4.0 * corner(0.5 / h, 0.5 / h) * std::f64::consts::PI * l * 179.0;
        let s = [common::sensor([0.0, 0.0, 1.0 - h], [0.0, 0.0, 1.0])];
        let r = &common::run(&prep, &s, &common::options(40 + i as u32, 0.01))[0];
        let z = (r.lux - exact) / r.std_error_lux;
        eprintln!("h {h}: {:.1} ± {:.1} lux, exact {exact:.1} (z {z:+.2})", r.lux, r.std_error_lux);
        assert!(
            z.abs() < 3.0 && r.std_error_lux < 0.03 * exact,
            "h {h}: {:.1} ± {:.1} vs {exact:.1}",
            r.lux,
            r.std_error_lux
        );
    }
}
