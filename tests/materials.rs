//! Solstice's material models against RADIANCE 6.0a single-bounce references
//! (tests/data/materials/reference.json, written by make_reference.sh / make_reference.py).
//!
//! * `-ab 0` radiance cases: RADIANCE's values are deterministic (direct + specular only, the sun
//!   sampled at its centre with -dj 0). Solstice samples the sun's disc and picks one specular
//!   event per hit, so its value is the mean of N samples per ray; tolerance 4·SE (statistics) +
//!   1 % (model: disc sampling vs. RADIANCE's single central source ray) + 1e-6·|R| (RADIANCE's
//!   printed precision).
//! * `-I -ab 1` irradiance cases are Monte Carlo in RADIANCE too: the reference is the mean of its
//!   16 repeats, whose standard error is stddev/4; tolerance 4·√(SE² + SE_ref²) + 1 % model (which
//!   also covers the +0.3 % bias of RADIANCE's -as 512 that the `_as0` case documents).

use crate::common;

use common::lux;
use glam::{DVec3, Vec3};
use serde_json::Value;
use solstice::trace::integrator::{PreparedScene, TraceSettings, Tracer};
use solstice::trace::rng::Sampler;

const K: f64 = 4.0;
const MODEL: f64 = 0.01;

fn reference() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/materials/reference.json"))
        .expect("reference.json");
    serde_json::from_str(&text).expect("reference.json is JSON")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

/// Mean and standard error per channel of `n` samples.
fn estimate(n: u32, mut f: impl FnMut(u32) -> Vec3) -> ([f64; 3], [f64; 3]) {
    let (mut s, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
    for i in 0..n {
        let v = f(i);
        for c in 0..3 {
            s[c] += v[c] as f64;
            s2[c] += (v[c] as f64).powi(2);
        }
    }
    let nf = n as f64;
    let mut mean = [0.0; 3];
    let mut se = [0.0; 3];
    for c in 0..3 {
        mean[c] = s[c] / nf;
        se[c] = (((s2[c] / nf - mean[c] * mean[c]).max(0.0)) * nf / (nf - 1.0) / nf).sqrt();
    }
    (mean, se)
}

fn prepare(case: &Value) -> PreparedScene {
    let name = case["name"].as_str().unwrap();
    let scene = common::scene_from_text(case["scene"].as_str().unwrap_or_else(|| panic!("{name}: no scene text")));
    PreparedScene::new(&scene)
}

/// Runs every case of one mode; returns the failures as messages (all cases are checked before
/// the test fails, so the log shows every disagreement at once).
fn check_cases(mode: &str) -> Vec<String> {
    let r = reference();
    let mut failures = Vec::new();
    for (ci, case) in r["cases"].as_array().unwrap().iter().enumerate() {
        if case["mode"].as_str() != Some(mode) {
            continue;
        }
        let name = case["name"].as_str().unwrap();
        let opts = case["rtrace_options"].as_str().unwrap();
        let prep = prepare(case);
        match mode {
            "radiance" => {
                assert!(opts.contains("-ab 0"), "{name}: expected an -ab 0 case, got {opts}");
                let settings = TraceSettings { max_diffuse_bounces: 0, ..TraceSettings::default() };
                let tracer = Tracer::new(&prep, &settings);
                let rays = case["rays"].as_array().unwrap();
                let results = case["results"].as_array().unwrap();
                for (ri, (ray, res)) in rays.iter().zip(results).enumerate() {
                    let v: Vec<f64> = ray.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                    let origin = prep.accel.to_frame(DVec3::new(v[0], v[1], v[2]));
                    let dir = DVec3::new(v[3], v[4], v[5]).normalize().as_vec3();
                    let key = (ci * 1000 + ri) as u32;
                    let (mean, se) =
                        estimate(4096, |i| tracer.radiance_sample(origin, dir, &mut Sampler::new(3, key, i)));
                    let want = vec3(res);
                    let ok = (0..3).all(|c| {
                        (mean[c] - want[c]).abs() <= K * se[c] + MODEL * want[c].abs() + 1e-6 * want[c].abs() + 1e-9
                    });
                    println!(
                        "{name} ray {ri:2}: solstice {:.6} ± {:.6}  radiance {:.6}  {}",
                        mean[0],
                        se[0],
                        want[0],
                        if ok { "ok" } else { "MISMATCH" }
                    );
                    if !ok {
                        failures.push(format!("{name} ray {ri} {v:?}: solstice {mean:?} ± {se:?}, RADIANCE {want:?}"));
                    }
                }
            }
            "irradiance" => {
                let ab: u32 =
                    opts.split("-ab ").nth(1).and_then(|s| s.split_whitespace().next()).unwrap().parse().unwrap();
                let settings = TraceSettings { max_diffuse_bounces: ab, ..TraceSettings::default() };
                let tracer = Tracer::new(&prep, &settings);
                let ray: Vec<f64> = case["rays"][0].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
                let p = prep.accel.to_frame(DVec3::new(ray[0], ray[1], ray[2]));
                let n = DVec3::new(ray[3], ray[4], ray[5]).normalize().as_vec3();
                let (mean, se) =
                    estimate(65536, |i| tracer.irradiance_sample(p, n, &mut Sampler::new(4, ci as u32, i)));
                let want = vec3(&case["mean"]);
                let repeats = case["repeats"].as_f64().unwrap_or(1.0);
                let sd = vec3(&case["stddev"]);
                let mut ok = true;
                for c in 0..3 {
                    let se_ref = sd[c] / repeats.sqrt();
                    let tol = K * (se[c] * se[c] + se_ref * se_ref).sqrt() + MODEL * want[c];
                    ok &= (mean[c] - want[c]).abs() <= tol;
                }
                let analytic = case["analytic"]["value"].as_f64();
                println!(
                    "{name}: solstice {:.5} ± {:.5} W/m² ({:.2} lux)  radiance mean {:.5} ± {:.5}  analytic {:?}  {}",
                    mean[0],
                    se[0],
                    lux(mean),
                    want[0],
                    sd[0] / repeats.sqrt(),
                    analytic,
                    if ok { "ok" } else { "MISMATCH" }
                );
                if !ok {
                    failures.push(format!("{name}: solstice {mean:?} ± {se:?}, RADIANCE mean {want:?} (sd {sd:?})"));
                }
                // Where an analytic value exists, Solstice (no -as bias) must match it: 4·SE + 0.2 %.
                if let Some(a) = analytic
                    && (mean[0] - a).abs() > K * se[0] + 0.002 * a
                {
                    failures.push(format!("{name}: solstice {} vs analytic {a} (SE {})", mean[0], se[0]));
                }
            }
            _ => unreachable!(),
        }
    }
    failures
}

#[test]
fn radiance_ab0_cases_match_radiance() {
    let f = check_cases("radiance");
    assert!(f.is_empty(), "{} mismatches:\n{}", f.len(), f.join("\n"));
}

#[test]
fn irradiance_ab1_cases_match_radiance() {
    let f = check_cases("irradiance");
    assert!(f.is_empty(), "{} mismatches:\n{}", f.len(), f.join("\n"));
}
