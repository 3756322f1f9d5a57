//! Helpers shared by the validation tests (scene building, sensors, statistics).
#![allow(dead_code)]

use glam::{DVec3, Vec3};
use solstice::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use solstice::scene::{Scene, rad};
use solstice::trace::integrator::PreparedScene;
use solstice::trace::sensors::{Sensor, SensorOptions, SensorResult, compute_sensors};

/// Build a scene from RADIANCE text (panics with the reader's message on error).
pub fn scene_from_text(text: &str) -> Scene {
    let mut s = Scene::new();
    rad::load_rad_text(&mut s, text, "test.rad").unwrap_or_else(|e| panic!("scene did not load: {}", e.message));
    s
}

pub fn prepare(text: &str) -> (Scene, PreparedScene) {
    let s = scene_from_text(text);
    let p = PreparedScene::new(&s);
    (s, p)
}

pub fn sensor(p: [f64; 3], d: [f64; 3]) -> Sensor {
    Sensor { position: DVec3::from(p), direction: DVec3::from(d) }
}

/// Sensor options with a fixed seed and a given relative target.
pub fn options(seed: u32, target: f64) -> SensorOptions {
    SensorOptions { seed, target_error: target, absolute_error_lux: 1e-6, ..SensorOptions::default() }
}

pub fn run(prep: &PreparedScene, sensors: &[Sensor], o: &SensorOptions) -> Vec<SensorResult> {
    compute_sensors(prep, sensors, o).unwrap_or_else(|e| panic!("compute_sensors failed: {}", e.message))
}

/// RGB (W) → lux / cd/m².
pub fn lux(rgb: [f64; 3]) -> f64 {
    WHITE_EFFICACY * (LUMINANCE_WEIGHTS[0] * rgb[0] + LUMINANCE_WEIGHTS[1] * rgb[1] + LUMINANCE_WEIGHTS[2] * rgb[2])
}

pub fn lux_v(c: Vec3) -> f64 {
    lux([c.x as f64, c.y as f64, c.z as f64])
}

/// `mod polygon name` text from vertices.
pub fn polygon(modifier: &str, name: &str, pts: &[[f64; 3]]) -> String {
    let mut s = format!("{modifier} polygon {name}\n0\n0\n{}\n", pts.len() * 3);
    for p in pts {
        s.push_str(&format!("  {} {} {}\n", p[0], p[1], p[2]));
    }
    s
}

/// An axis-aligned box [lo, hi] as 6 polygons with outward normals.
pub fn box_outward(modifier: &str, name: &str, lo: [f64; 3], hi: [f64; 3]) -> String {
    box_faces(modifier, name, lo, hi, false)
}

/// The same box with inward normals.
pub fn box_inward(modifier: &str, name: &str, lo: [f64; 3], hi: [f64; 3]) -> String {
    box_faces(modifier, name, lo, hi, true)
}

fn box_faces(modifier: &str, name: &str, lo: [f64; 3], hi: [f64; 3], inward: bool) -> String {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    // Counter-clockwise seen from outside.
    let faces: [[[f64; 3]; 4]; 6] = [
        [[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]], // bottom (-z)
        [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], // top (+z)
        [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], // -y
        [[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]], // +y
        [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], // -x
        [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]], // +x
    ];
    let mut s = String::new();
    for (i, f) in faces.iter().enumerate() {
        let mut f = f.to_vec();
        if inward {
            f.reverse();
        }
        s.push_str(&polygon(modifier, &format!("{name}_{i}"), &f));
    }
    s
}

/// A uniform sky of radiance `l` (W/sr/m²) over the upper hemisphere and a uniform ground `lg` below.
pub fn uniform_sky(l: f64, lg: f64) -> String {
    format!(
        "void glow sky_glow\n0\n0\n4 {l} {l} {l} 0\nsky_glow source sky\n0\n0\n4 0 0 1 180\n\
         void glow ground_glow\n0\n0\n4 {lg} {lg} {lg} 0\nground_glow source ground\n0\n0\n4 0 0 -1 180\n"
    )
}

/// A sun of radiance `l` from unit direction `d` with RADIANCE's 0.533° disc.
pub fn sun(l: f64, d: [f64; 3]) -> String {
    let v = DVec3::from(d).normalize();
    format!("void light solar\n0\n0\n3 {l} {l} {l}\nsolar source sun\n0\n0\n4 {} {} {} 0.533\n", v.x, v.y, v.z)
}

/// Solid angle of a distant source of angular diameter `deg`.
pub fn disc_solid_angle(deg: f64) -> f64 {
    2.0 * std::f64::consts::PI * (1.0 - (deg.to_radians() * 0.5).cos())
}

/// Mean and standard error of a sample.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

/// Sensor points of an rtrace-style file (`x y z dx dy dz` per line, blank lines skipped).
pub fn sensor_points(path: &std::path::Path) -> Vec<Sensor> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            sensor([v[0], v[1], v[2]], [v[3], v[4], v[5]])
        })
        .collect()
}

/// A reference file of repeated estimates (one line per sensor, `#` comments skipped): each
/// line's mean and standard error.
pub fn repeats(path: &std::path::Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| mean_se(&l.split_whitespace().map(|v| v.parse().unwrap()).collect::<Vec<f64>>()))
        .collect()
}
