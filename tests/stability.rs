//! Numerical robustness: self-intersection, coplanar geometry, thin walls, small openings, large
//! coordinates and a large dynamic range. Every Monte Carlo check uses a fixed seed and states its
//! tolerance; k = 4 standard errors throughout (a false alarm about once in 16 000 runs).

use crate::common;

use common::*;
use glam::DVec3;
use solstice::trace::integrator::{TraceSettings, Tracer};
use solstice::trace::rng::Sampler;
use std::f64::consts::PI;

const K: f64 = 4.0;

/// Sun radiance giving `e_normal` lux on a surface facing it (0.533° disc).
fn sun_radiance_for(e_normal: f64) -> f64 {
    e_normal / 179.0 / disc_solid_angle(0.533)
}

/// Configuration factor (times π: E = L·πF) of an a×b rectangle parallel to a point's surface at
/// distance c, the point under one corner.
fn pi_f_corner(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    0.5 * (x / sx * (y / sx).atan() + y / sy * (x / sy).atan())
}

/// πF of a w×w square centred above the point at height h.
fn pi_f_centred_square(w: f64, h: f64) -> f64 {
    4.0 * pi_f_corner(w / 2.0, w / 2.0, h)
}

const SUN_DIR: [f64; 3] = [0.766044443, 0.0, 0.64278761]; // 40° altitude

/// Sensors on a surface and 1 mm above it see the same illuminance (no self-shadowing of the
/// sensor by the surface it lies on), and it equals the analytic unobstructed value.
#[test]
fn sensor_on_surface_and_1mm_above() {
    let (ls, lsky, rho) = (sun_radiance_for(1.0e5), 20.0, 0.2);
    let lg = 3.0;
    let text = format!(
        "void plastic ground\n0\n0\n5 {rho} {rho} {rho} 0 0\n{}{}{}",
        polygon("ground", "plane", &[[-10.0, -10.0, 0.0], [10.0, -10.0, 0.0], [10.0, 10.0, 0.0], [-10.0, 10.0, 0.0]]),
        sun(ls, SUN_DIR),
        uniform_sky(lsky, lg)
    );
    let (_, prep) = prepare(&text);
    let sensors = [
        sensor([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        sensor([0.0, 0.0, 0.001], [0.0, 0.0, 1.0]),
        sensor([3.3, -4.1, 0.0], [0.0, 0.0, 1.0]),
        sensor([3.3, -4.1, 0.001], [0.0, 0.0, 1.0]),
        // Facing down, 1 mm and 1 cm above: reflected light ρ·E_h (the plane fills almost all of the view).
        sensor([0.0, 0.0, 0.001], [0.0, 0.0, -1.0]),
        sensor([0.0, 0.0, 0.01], [0.0, 0.0, -1.0]),
    ];
    let res = run(&prep, &sensors, &options(41, 0.002));
    let e_sun = 179.0 * ls * disc_solid_angle(0.533) * SUN_DIR[2];
    let e_up = e_sun + 179.0 * PI * lsky;
    for (i, r) in res.iter().enumerate() {
        println!("surface sensor [{i}]: {:.1} ± {:.1} lux", r.lux, r.std_error_lux);
    }
    for (i, r) in res.iter().enumerate().take(4) {
        assert!(r.lux > 0.0);
        // Analytic: exact up to 0.1 % for the sun's disc average of cosθ and float accumulation.
        assert!((r.lux - e_up).abs() <= 0.001 * e_up + K * r.std_error_lux, "sensor {i}: {} vs {e_up}", r.lux);
    }
    for (a, b) in [(0, 1), (2, 3), (4, 5)] {
        let se = (res[a].std_error_lux.powi(2) + res[b].std_error_lux.powi(2)).sqrt();
        assert!((res[a].lux - res[b].lux).abs() <= K * se, "sensors {a} and {b}: {} vs {}", res[a].lux, res[b].lux);
    }
    // Downward: ρ·E_h·πF/π of the plane + the ground glow beyond it; πF of a 20 m square at 1 mm is 1 − 1e-4.
    for (i, h) in [(4, 0.001), (5, 0.01)] {
        let pf = pi_f_centred_square(20.0, h) / PI;
        let e = rho * e_up * pf + 179.0 * PI * lg * (1.0 - pf);
        let r = &res[i];
        assert!((r.lux - e).abs() <= 0.002 * e + K * r.std_error_lux, "down sensor {i}: {} vs {e}", r.lux);
    }
}

/// Floor variants: one polygon; the same polygon twice (one copy with reversed winding); and
/// overlapping tiles on top of the polygon.
fn floor_scene(variant: usize) -> String {
    let q = |x0: f64, y0: f64, x1: f64, y1: f64| [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]];
    let mut s = String::from("void plastic floor\n0\n0\n5 0.5 0.5 0.5 0 0\n");
    s.push_str(&polygon("floor", "f", &q(-5.0, -5.0, 5.0, 5.0)));
    match variant {
        0 => {}
        1 => {
            let mut p = q(-5.0, -5.0, 5.0, 5.0).to_vec();
            p.reverse();
            s.push_str(&polygon("floor", "f_copy", &p));
        }
        _ => {
            for (i, (x0, y0)) in [(-5.0, -5.0), (-1.0, -5.0), (-5.0, -1.0), (-1.0, -1.0)].iter().enumerate() {
                s.push_str(&polygon("floor", &format!("tile{i}"), &q(*x0, *y0, x0 + 6.0, y0 + 6.0)));
            }
        }
    }
    s
}

/// Coplanar and overlapping polygons: no black speckle. Primary rays at random floor points with
/// -ab 0 see ρ/π·E_sun: each sample varies only by the sun-disc cosine (the disc radius 0.2665° ×
/// cot 40° = ±0.555 %; allowed 0.6 %) and their mean is within 0.05 %, so any dark sample shows a
/// self-shadowing hit; and sensor values equal the single-polygon case.
#[test]
fn coplanar_overlapping_polygons() {
    let ls = sun_radiance_for(1.0e5);
    let e_sun = ls * disc_solid_angle(0.533) * SUN_DIR[2]; // W/m²
    let expected_l = 0.5 / PI * e_sun;
    let mut sensor_values = Vec::new();
    for variant in 0..3 {
        let text = format!("{}{}{}", floor_scene(variant), sun(ls, SUN_DIR), uniform_sky(10.0, 0.0));
        let (_, prep) = prepare(&text);
        let settings = TraceSettings { max_diffuse_bounces: 0, ..TraceSettings::default() };
        let tracer = Tracer::new(&prep, &settings);
        let mut dark = 0;
        let mut worst = 0.0f64;
        let mut sum = 0.0f64;
        let n = 20_000;
        for i in 0..n {
            let mut s = Sampler::new(5, 1000 + variant as u32, i);
            let (u, v) = s.next_2d();
            let target = DVec3::new(-4.9 + 9.8 * u as f64, -4.9 + 9.8 * v as f64, 0.0);
            let origin = target + DVec3::new(0.3, -0.2, 1.0);
            let dir = (target - origin).normalize().as_vec3();
            let l = tracer.radiance_sample(prep.accel.to_frame(origin), dir, &mut s);
            let rel = (l.x as f64 - expected_l) / expected_l;
            if rel < -0.5 {
                dark += 1;
            }
            worst = worst.max(rel.abs());
            sum += l.x as f64;
        }
        let mean_rel = (sum / n as f64 - expected_l) / expected_l;
        println!(
            "floor variant {variant}: {dark} dark samples of {n}, worst relative deviation {worst:.5}, mean {mean_rel:+.6}"
        );
        assert_eq!(dark, 0, "variant {variant}: black speckle");
        assert!(worst < 0.006, "variant {variant}: radiance deviates by {worst}");
        assert!(mean_rel.abs() < 5e-4, "variant {variant}: mean radiance off by {mean_rel}");
        let sensors = [
            sensor([0.0, 0.0, 0.5], [0.0, 0.0, -1.0]),
            sensor([1.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            sensor([-2.0, 0.5, 0.0], [0.0, 0.0, 1.0]),
        ];
        sensor_values.push(run(&prep, &sensors, &options(42, 0.003)));
    }
    for v in 1..3 {
        for (i, (a, b)) in sensor_values[0].iter().zip(&sensor_values[v]).enumerate().take(3) {
            let se = (a.std_error_lux.powi(2) + b.std_error_lux.powi(2)).sqrt();
            println!("floor variant {v} sensor {i}: {:.1} vs single polygon {:.1} (± {se:.1})", b.lux, a.lux);
            assert!((a.lux - b.lux).abs() <= K * se, "variant {v} sensor {i}: {} vs {}", b.lux, a.lux);
        }
    }
}

fn thin_box_text(with_outdoors: bool) -> String {
    let t = 0.001;
    let mut s = format!(
        "void plastic wall\n0\n0\n5 0.6 0.6 0.6 0 0\nvoid plastic ground\n0\n0\n5 0.2 0.2 0.2 0 0\n{}{}",
        box_outward("wall", "outer", [-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]),
        box_inward("wall", "inner", [-1.0 + t, -1.0 + t, t], [1.0 - t, 1.0 - t, 2.0 - t]),
    );
    if with_outdoors {
        s.push_str(&polygon(
            "ground",
            "g",
            &[[-20.0, -20.0, 0.0], [20.0, -20.0, 0.0], [20.0, 20.0, 0.0], [-20.0, 20.0, 0.0]],
        ));
        s.push_str(&sun(sun_radiance_for(1.0e5), SUN_DIR));
        s.push_str(&uniform_sky(20.0, 2.0));
    }
    s
}

fn assert_dark_inside(sensors: &[solstice::trace::sensors::Sensor], label: &str) {
    let (_, prep) = prepare(&thin_box_text(true));
    let mut all = sensors.to_vec();
    // Just outside (0.5 mm from the outer surface) the same walls are lit.
    all.push(sensor([1.0005, 0.0, 1.0], [1.0, 0.0, 0.0]));
    all.push(sensor([0.0, 0.0, 2.0005], [0.0, 0.0, 1.0]));
    let mut o = options(43, 0.02);
    o.min_samples = 4096;
    let res = run(&prep, &all, &o);
    for (i, r) in res.iter().enumerate() {
        println!("{label} sensor [{i}]: {:.6} lux ({} samples)", r.lux, r.samples);
    }
    let n = sensors.len();
    assert!(res[n].lux > 1000.0 && res[n + 1].lux > 1000.0, "outside sensors must be lit");
    for (i, r) in res[..n].iter().enumerate() {
        assert!(r.samples >= 4096);
        assert_eq!(r.lux, 0.0, "{label}: interior sensor {i} got light through a 1 mm wall");
    }
}

/// A closed box with 1 mm thick walls (outer surface outward, inner surface inward), outdoors on a
/// ground plane under sky and sun. Interior sensors must get exactly 0 lux: any light there leaked
/// through a wall (4096 paths each reveal a leak of probability ≥ 1e-3 per path almost surely).
/// Here: the centre, and 0.5 mm from the middle of faces.
#[test]
fn thin_walls_do_not_leak() {
    let e = 0.9985; // 0.5 mm from the inner walls (which lie at ±0.999)
    assert_dark_inside(
        &[
            sensor([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]),
            sensor([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            sensor([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
            sensor([e, 0.0, 1.0], [1.0, 0.0, 0.0]),
            sensor([e, 0.0, 1.0], [-1.0, 0.0, 0.0]),
            sensor([0.0, 0.0, 2.0 - 0.0015], [0.0, 0.0, 1.0]),
            sensor([0.3, -0.2, 0.0015], [0.0, 0.0, -1.0]),
        ],
        "thin wall (faces)",
    );
}

/// The same box, sensors 0.5 mm from the inner edges and corners, facing them.
#[test]
fn thin_walls_do_not_leak_at_edges() {
    let e = 0.9985;
    assert_dark_inside(
        &[
            sensor([e, -e, 1.0], [1.0, -1.0, 0.0]),
            sensor([-e, e, 1.5], [-1.0, 1.0, 0.0]),
            sensor([e, e, 2.0 - 0.0015], [1.0, 1.0, 1.0]),
            sensor([-e, e, 0.0015], [-1.0, 1.0, -1.0]),
        ],
        "thin wall (edges)",
    );
}

/// Geometry-level check behind the leak test: from inside a closed box every ray must hit the
/// box's inner surface, also rays aimed (within ±1e-6 m) at the edge where two inner faces meet.
/// Deterministic: 200 000 rays, zero may pass the inner wall.
#[test]
fn closed_box_intersection_is_watertight_at_edges() {
    use solstice::trace::rng::Pcg32;
    let (_, prep) = prepare(&thin_box_text(false));
    let mut rng = Pcg32::new(7, 9);
    for (label, src) in
        [("from 0.5 mm", DVec3::new(0.9985, -0.9985, 1.0)), ("from the centre", DVec3::new(0.0, 0.0, 1.0))]
    {
        let o = prep.accel.to_frame(src);
        let (mut missed, mut through) = (0, 0);
        let n = 200_000;
        for _ in 0..n {
            let u = rng.next_f32() as f64;
            let j = (rng.next_f32() as f64 - 0.5) * 2e-6;
            let target = DVec3::new(0.999 + j, -0.999 + 0.7 * j, 0.2 + 1.6 * u);
            let d = (target - src).normalize().as_vec3();
            match prep.accel.intersect(o, d, f32::INFINITY) {
                None => missed += 1,
                Some(h) if h.t as f64 > (target - src).length() + 5e-4 => through += 1,
                _ => {}
            }
        }
        println!("edge rays {label}: {through} went through the inner wall, {missed} left the closed box, of {n}");
        assert_eq!((through, missed), (0, 0), "rays {label} slip through the edge between two faces");
    }
}

/// Roof at z = 3 (black, 40 m square) with a 5 cm slot along y; black floor; only the sun, from
/// 30° off the zenith in the y–z plane, so the slot's sunlit strip lies under it. The penumbra
/// half-width is 3.46 m × 0.2665° = 1.6 cm < 2.5 cm, so the middle of the strip sees the whole
/// disc: E = 179·L·Ω·cos30° exactly (but for the disc's cosine spread, < 0.01 %).
fn slot_scene(offset: DVec3) -> String {
    let o = |p: [f64; 3]| -> [f64; 3] { (DVec3::from(p) + offset).into() };
    let w = 0.025;
    let mut s = String::from("void plastic black\n0\n0\n5 0 0 0 0 0\n");
    s.push_str(&polygon(
        "black",
        "roof_w",
        &[o([-20.0, -20.0, 3.0]), o([-w, -20.0, 3.0]), o([-w, 20.0, 3.0]), o([-20.0, 20.0, 3.0])],
    ));
    s.push_str(&polygon(
        "black",
        "roof_e",
        &[o([w, -20.0, 3.0]), o([20.0, -20.0, 3.0]), o([20.0, 20.0, 3.0]), o([w, 20.0, 3.0])],
    ));
    s.push_str(&polygon(
        "black",
        "floor",
        &[o([-20.0, -20.0, 0.0]), o([20.0, -20.0, 0.0]), o([20.0, 20.0, 0.0]), o([-20.0, 20.0, 0.0])],
    ));
    s.push_str(&sun(sun_radiance_for(1.0e5), [0.0, -0.5, 0.866025404]));
    s
}

fn check_slot(offset: DVec3, label: &str) {
    let (_, prep) = prepare(&slot_scene(offset));
    let at = |x: f64, y: f64| sensor((DVec3::new(x, y, 0.0) + offset).into(), [0.0, 0.0, 1.0]);
    let sensors = [
        at(0.0, 0.0),
        at(0.0, 3.0),
        at(-0.003, -2.0),
        at(0.06, 0.0),
        at(-0.06, 0.0),
        at(0.3, 1.0),
        at(-2.0, 0.0),
        at(0.025, 0.0),
    ];
    let mut o = options(44, 0.001);
    o.min_samples = 1024;
    let res = run(&prep, &sensors, &o);
    let e = 1.0e5 * 0.866025404;
    for (i, r) in res.iter().enumerate() {
        println!("{label} slot sensor [{i}]: {:.2} ± {:.2} lux", r.lux, r.std_error_lux);
    }
    for r in &res[..3] {
        assert!((r.lux - e).abs() <= 1e-3 * e + K * r.std_error_lux, "{label}: under the slot {} vs {e}", r.lux);
    }
    for r in &res[3..7] {
        assert_eq!(r.lux, 0.0, "{label}: beside the slot");
    }
    // On the slot's edge about half the disc is visible.
    assert!(res[7].lux > 0.3 * e && res[7].lux < 0.7 * e, "{label}: slot edge {}", res[7].lux);
}

#[test]
fn sun_through_5cm_slot() {
    check_slot(DVec3::ZERO, "origin");
}

#[test]
fn sun_through_5cm_slot_10km_from_origin() {
    check_slot(DVec3::new(10_000.0, -7_000.0, 12.0), "10 km");
}

/// glass.c's total transmittance at normal incidence (reference.md §2.2), in f64.
fn glass_t_normal(tn: f64, n: f64) -> f64 {
    let r = ((1.0 - n) / (1.0 + n)).powi(2);
    (1.0 - r).powi(2) * tn / (1.0 - r * r * tn * tn)
}

/// A black 2 m box on the ground with a glazed 5 cm square opening in the roof. Inside, on the
/// floor under the opening: E = 179·L_sky·πF·T ≈ 3.5 lux (F of the opening, T of the glass; the
/// sun does not reach the floor through it). On the roof: E = 96 klx sun + 20 klx sky.
fn dark_box_scene(offset: DVec3) -> String {
    let o = |p: [f64; 3]| -> [f64; 3] { (DVec3::from(p) + offset).into() };
    let h = 0.025;
    let mut s = String::from("void plastic black\n0\n0\n5 0 0 0 0 0\nvoid glass pane\n0\n0\n3 0.96 0.96 0.96\n");
    let mut walls = box_outward("black", "box", [-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]);
    // Replace the top face (index 1) by four pieces around the opening.
    let top_start = walls.find("black polygon box_1").unwrap();
    let top_end = walls.find("black polygon box_2").unwrap();
    walls.replace_range(top_start..top_end, "");
    s.push_str(&offset_text(&walls, offset));
    let z = 2.0;
    for (i, (x0, y0, x1, y1)) in
        [(-1.0, -1.0, -h, 1.0), (h, -1.0, 1.0, 1.0), (-h, -1.0, h, -h), (-h, h, h, 1.0)].iter().enumerate()
    {
        s.push_str(&polygon(
            "black",
            &format!("roof{i}"),
            &[o([*x0, *y0, z]), o([*x1, *y0, z]), o([*x1, *y1, z]), o([*x0, *y1, z])],
        ));
    }
    s.push_str(&polygon("pane", "opening", &[o([-h, -h, z]), o([h, -h, z]), o([h, h, z]), o([-h, h, z])]));
    s.push_str(&sun(sun_radiance_for(1.5e5), SUN_DIR));
    s.push_str(&uniform_sky(20_000.0 / (179.0 * PI), 0.0));
    s
}

/// Shift every coordinate triple of polygon text (3n reals after "0\n0\n").
fn offset_text(text: &str, offset: DVec3) -> String {
    if offset == DVec3::ZERO {
        return text.to_string();
    }
    let mut out = String::new();
    for line in text.lines() {
        let v: Vec<f64> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
        if v.len() == 3 && line.starts_with("  ") {
            out.push_str(&format!("  {} {} {}\n", v[0] + offset.x, v[1] + offset.y, v[2] + offset.z));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

fn dark_box_results(offset: DVec3, seed: u32) -> Vec<solstice::trace::sensors::SensorResult> {
    let (_, prep) = prepare(&dark_box_scene(offset));
    let sensors = [
        sensor((DVec3::new(0.0, 0.0, 0.0) + offset).into(), [0.0, 0.0, 1.0]),
        sensor((DVec3::new(0.5, 0.4, 2.0) + offset).into(), [0.0, 0.0, 1.0]),
    ];
    run(&prep, &sensors, &options(seed, 0.02))
}

/// Illuminance from ~3.5 lux to ~116,000 lux in one scene: both reach their 2 % relative target
/// (not the sample cap) and agree with the analytic values within 4·SE + 0.2 % (model: the glass
/// transmittance varies by < 1e-4 over the ±1° the opening subtends).
#[test]
fn dynamic_range_shade_and_sun() {
    let res = dark_box_results(DVec3::ZERO, 45);
    let l_sky = 20_000.0 / (179.0 * PI);
    let dark = 179.0 * l_sky * pi_f_centred_square(0.05, 2.0 - 1.1e-4) * glass_t_normal(0.96, 1.52);
    let bright = 1.5e5 * SUN_DIR[2] + 20_000.0;
    for (r, e, what) in [(&res[0], dark, "shade"), (&res[1], bright, "sun")] {
        println!(
            "{what}: {:.4} ± {:.4} lux ({} samples), analytic {e:.4}, rel {:+.4}",
            r.lux,
            r.std_error_lux,
            r.samples,
            (r.lux - e) / e
        );
        assert!(r.std_error_lux <= 0.02 * r.lux * 1.0001, "{what}: target error not reached");
        assert!(r.samples < (1 << 20), "{what}: hit the sample cap");
        assert!((r.lux - e).abs() <= 0.002 * e + K * r.std_error_lux, "{what}: {} vs {e}", r.lux);
    }
}

/// The same scene 10 km from the origin gives the same illuminance (4·SE of the difference).
#[test]
fn translated_10km_same_illuminance() {
    let a = dark_box_results(DVec3::ZERO, 46);
    let b = dark_box_results(DVec3::new(10_000.0, 10_000.0, 0.0), 46);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        let se = (x.std_error_lux.powi(2) + y.std_error_lux.powi(2)).sqrt();
        println!("translated sensor [{i}]: {:.4} vs {:.4} at the origin (± {se:.4})", y.lux, x.lux);
        assert!(y.lux > 0.0);
        assert!((x.lux - y.lux).abs() <= K * se, "sensor {i}: {} (10 km) vs {} (origin)", y.lux, x.lux);
    }
    // And a room with inter-reflections: the thin-wall box with a window, sensors inside.
    let room = |off: DVec3| {
        let mut s = String::from("void plastic wall\n0\n0\n5 0.6 0.6 0.6 0 0\n");
        let mut b = box_inward("wall", "room", [0.0, 0.0, 0.0], [3.0, 4.0, 2.5]);
        // Cut a window into the +y wall (index 3) by replacing it with 4 pieces around a 1×1 m hole.
        let s3 = b.find("wall polygon room_3").unwrap();
        let s4 = b.find("wall polygon room_4").unwrap();
        b.replace_range(s3..s4, "");
        for (i, (x0, z0, x1, z1)) in
            [(0.0, 0.0, 1.0, 2.5), (2.0, 0.0, 3.0, 2.5), (1.0, 0.0, 2.0, 1.0), (1.0, 2.0, 2.0, 2.5)].iter().enumerate()
        {
            b.push_str(&polygon(
                "wall",
                &format!("w{i}"),
                &[[*x0, 4.0, *z0], [*x0, 4.0, *z1], [*x1, 4.0, *z1], [*x1, 4.0, *z0]],
            ));
        }
        s.push_str(&offset_text(&b, off));
        s.push_str(&sun(sun_radiance_for(1.0e5), [0.0, 0.766044443, 0.64278761]));
        s.push_str(&uniform_sky(30.0, 3.0));
        s
    };
    let pts = [[1.5, 2.0, 0.8], [0.5, 0.5, 0.8], [2.5, 3.5, 0.8]];
    let mut out = Vec::new();
    for off in [DVec3::ZERO, DVec3::new(-8_000.0, 9_500.0, 3.0)] {
        let (_, prep) = prepare(&room(off));
        let sensors: Vec<_> = pts.iter().map(|p| sensor((DVec3::from(*p) + off).into(), [0.0, 0.0, 1.0])).collect();
        out.push(run(&prep, &sensors, &options(47, 0.01)));
    }
    for (i, (x, y)) in out[0].iter().zip(&out[1]).enumerate().take(pts.len()) {
        let se = (x.std_error_lux.powi(2) + y.std_error_lux.powi(2)).sqrt();
        println!("room sensor [{i}]: {:.2} (10 km) vs {:.2} (origin) ± {se:.2}", y.lux, x.lux);
        assert!(x.lux > 10.0);
        assert!((x.lux - y.lux).abs() <= K * se, "room sensor {i}: {} vs {}", y.lux, x.lux);
    }
}

/// Rays aimed exactly at the centre of a square polygon (which lies on the diagonal shared by
/// its two triangles) must hit it, from either side: RADIANCE's reference rays in
/// tests/data/materials do exactly this. Deterministic.
#[test]
#[allow(clippy::approx_constant)] // the directions are the reference rays' digits, not constants
fn rays_through_polygon_centre_hit_it() {
    let text = polygon("m", "sq", &[[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [5.0, 5.0, 0.0], [-5.0, 5.0, 0.0]]);
    let (_, prep) = prepare(&format!("void plastic m\n0\n0\n5 .5 .5 .5 0 0\n{text}"));
    let mut missed = Vec::new();
    let dirs = [
        [0.0, 0.0, -1.0],
        [0.0, 0.0, 1.0],
        [0.766044443, 0.0, 0.64278761],
        [-0.664463024, -0.241844763, -0.707106781],
        [0.5, 0.0, -0.866025404],
        [0.0, 0.5, 0.866025404],
    ];
    for d in dirs {
        for target in [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-2.5, -2.5, 0.0]] {
            let dir = DVec3::from(d).normalize();
            let origin = DVec3::from(target) - dir * 1.5;
            if prep.accel.intersect(prep.accel.to_frame(origin), dir.as_vec3(), f32::INFINITY).is_none() {
                missed.push((target, d));
            }
        }
    }
    assert!(missed.is_empty(), "rays through the diagonal seam missed the polygon: {missed:?}");
}

/// A ray that leaves a point within 0.1 mm of a wall meets the wall. obvhs' node test skipped boxes
/// a ray leaves within 1e-4 of its origin (src/accel BACKOFF), so rays from a floor point next to
/// the wall it meets went through the wall: the leak that the irradiance cache spread through
/// closed rooms (tests/cache.rs `no_light_through_a_thin_wall`).
#[test]
fn rays_from_next_to_a_wall_meet_it() {
    let text = "void plastic grey\n0\n0\n5 0.5 0.5 0.5 0 0\n".to_string()
        + &box_inward("grey", "room", [0.0, 0.0, 0.0], [2.0, 2.0, 2.0])
        + &polygon("grey", "slab", &[[5.0, 5.0, 1.0], [6.0, 5.0, 1.0], [6.0, 6.0, 1.0], [5.0, 6.0, 1.0]]);
    let scene = scene_from_text(&text);
    let accel = solstice::accel::Accel::build(&scene);
    for &gap in &[1e-5, 5e-5, 9e-5, 2e-4] {
        // From just above the floor, down and towards the x = 0 wall; from just beside the wall.
        let cases = [
            (DVec3::new(1.0, 1.0, gap), DVec3::new(-0.3, 0.1, -1.0)),
            (DVec3::new(gap, 1.0, 0.7), DVec3::new(-1.0, 0.2, 0.3)),
            (DVec3::new(gap, 1.0, gap), DVec3::new(-0.6, 0.0, -0.8)),
        ];
        for (k, (p, d)) in cases.iter().enumerate() {
            let (o, d) = (accel.to_frame(*p), d.normalize().as_vec3());
            let hit = accel.intersect(o, d, f32::INFINITY);
            let t = hit.map_or(f32::INFINITY, |h| h.t);
            assert!(t.is_finite() && t > 0.0 && t < 2.0 * gap as f32 / 0.6, "gap {gap}, case {k}: hit at {t}");
            assert!(!accel.unoccluded(o, d, 1.0, |_, _, _, _| true), "gap {gap}, case {k}: shadow ray went through");
        }
    }
    // And nothing behind the origin counts: from 1e-5 above the slab, up, nothing is hit.
    let o = accel.to_frame(DVec3::new(5.5, 5.5, 1.0 + 1e-5));
    assert!(accel.intersect(o, glam::Vec3::Z, f32::INFINITY).is_none(), "a surface behind the origin was hit");
    assert!(accel.unoccluded(o, glam::Vec3::Z, 10.0, |_, _, _, _| true));
}
