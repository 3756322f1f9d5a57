//! Luminance along rays (rtrace -ov without -I) on the sample office against stored rtrace runs
//! (tests/data/luminance/make_reference.sh): window views of the sky and of the neighbouring
//! block, sunlit and shaded desks and floor, walls, ceiling and the window mullion, under the
//! clear (sun) and the overcast sky. Each ray agrees within 3 % or 3 combined standard errors.

use solstice::points::parse_points;
use solstice::scene::Scene;
use solstice::trace::integrator::PreparedScene;
use solstice::trace::sensors::{SensorOptions, compute_luminance};
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// (mean cd/m², standard error) per ray of tests/data/luminance/ref_{sky}.txt.
fn reference(sky: &str) -> Vec<(f64, f64)> {
    let p = root().join(format!("tests/data/luminance/ref_{sky}.txt"));
    std::fs::read_to_string(&p)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect()
}

fn office(sky: &str) -> PreparedScene {
    let dir = root().join("samples/office");
    let mut scene = Scene::new();
    for f in ["materials.rad", "office.rad", &format!("sky_{sky}.rad")] {
        scene.load(&dir.join(f)).unwrap_or_else(|e| panic!("{f}: {}", e.message));
    }
    PreparedScene::new(&scene)
}

fn check(sky: &str) {
    let rays_path = root().join("tests/data/luminance/rays.txt");
    let rays = parse_points(&std::fs::read_to_string(&rays_path).unwrap(), "rays.txt").unwrap();
    let refs = reference(sky);
    assert_eq!(refs.len(), rays.len());
    let options = SensorOptions { seed: 11, target_error: 0.005, absolute_error_lux: 0.01, ..SensorOptions::default() };
    let ours = compute_luminance(&office(sky), &rays, &options).unwrap();
    for (i, (r, &(rm, rse))) in ours.iter().zip(&refs).enumerate() {
        let comb = (r.std_error * r.std_error + rse * rse).sqrt();
        let d = r.luminance - rm;
        println!(
            "{sky} ray {}: Solstice {:.2} ± {:.2} cd/m², rtrace {rm:.2} ± {rse:.2} ({:+.2} %, z = {:.2})",
            i + 1,
            r.luminance,
            r.std_error,
            100.0 * d / rm,
            d / comb
        );
        assert!(
            d.abs() <= (0.03 * rm).max(3.0 * comb),
            "{sky} ray {} ({:?}): Solstice {:.2} ± {:.2}, rtrace {rm:.2} ± {rse:.2} cd/m²",
            i + 1,
            rays[i].position,
            r.luminance,
            r.std_error
        );
        assert!(r.luminance.is_finite() && r.std_error.is_finite());
    }
}

#[test]
fn office_clear_sky_rays_match_rtrace() {
    check("clear");
}

#[test]
fn office_overcast_rays_match_rtrace() {
    check("overcast");
}

/// `solstice sensors --luminance` prints the library's numbers, one cd/m² per line, in ray order.
#[test]
fn cli_prints_the_librarys_luminance() {
    let dir = root().join("samples/office");
    let rays = root().join("tests/data/luminance/rays.txt");
    let out = Command::new(env!("CARGO_BIN_EXE_solstice"))
        .args(["sensors", "--luminance", "--seed", "3", "--target-error", "0.05", "--points"])
        .arg(&rays)
        .args([dir.join("materials.rad"), dir.join("office.rad"), dir.join("sky_overcast.rad")])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let printed: Vec<f64> = String::from_utf8(out.stdout).unwrap().lines().map(|l| l.parse().unwrap()).collect();
    let points = parse_points(&std::fs::read_to_string(&rays).unwrap(), "rays.txt").unwrap();
    let options = SensorOptions { seed: 3, target_error: 0.05, ..SensorOptions::default() };
    let lib = compute_luminance(&office("overcast"), &points, &options).unwrap();
    assert_eq!(printed.len(), lib.len());
    for (p, l) in printed.iter().zip(&lib) {
        assert!((p - l.luminance).abs() <= 1e-6 * l.luminance.max(1.0), "printed {p}, library {}", l.luminance);
    }
}
