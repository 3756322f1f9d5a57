//! The sky brightness functions that gensky and gendaylit descriptions refer
//! to, evaluated as RADIANCE's calcomp evaluates them:
//!
//! * `skybr` from skybright.cal (gensky): arguments type, zenith, ground, F2,
//!   sun x, y, z (types 2 and 3, overcast and uniform, need only the first 3).
//! * `skybright` from perezlum.cal (gendaylit): diffuse normalisation, ground,
//!   Perez a..e, sun x, y, z.
//!
//! Both blend sky and ground with weights (Dz+1.01)^±10, so the ground
//! brightness still contributes about 45% at the horizon.
//! rayinit.cal's `Acos` clamps its argument to [-1, 1] and `Exp(x)` is 0 for
//! x < -100; calcomp's `if(c, a, b)` takes `a` when c > 0.

use glam::DVec3;

/// calcomp's `wmean(a, x, b, y)`.
fn wmean(a: f64, x: f64, b: f64, y: f64) -> f64 {
    (a * x + b * y) / (a + b)
}

/// The sky/ground horizon blend common to both files.
fn horizon_blend(dz: f64, sky: f64, ground: f64) -> f64 {
    let w = (dz + 1.01).powi(10);
    wmean(w, sky, 1.0 / w, ground)
}

/// rayinit.cal's `Acos`.
fn acos_clamped(x: f64) -> f64 {
    x.clamp(-1.0, 1.0).acos()
}

/// rayinit.cal's `Exp`.
fn exp_floored(x: f64) -> f64 {
    if -x - 100.0 > 0.0 { 0.0 } else { x.exp() }
}

fn unit_dir(dir: DVec3, who: &str) -> Result<DVec3, String> {
    let len = dir.length();
    if !(len.is_finite() && len > 0.0) {
        return Err(format!("{who}: direction must be a finite non-zero vector, got {dir}"));
    }
    Ok(dir / len)
}

/// skybright.cal's sky type from A1, rounded as calcomp's `select` rounds it.
fn sky_type(a1: f64) -> Option<i32> {
    let n = (a1 + 0.5).floor();
    (1.0..=4.0).contains(&n).then_some(n as i32)
}

/// Check a `skybr` argument list: 3 arguments for overcast/uniform (types 2
/// and 3), 7 for clear/intermediate (types 1 and 4), which also use the sun.
pub fn check_skybright_args(args: &[f64]) -> Result<(), String> {
    if args.len() != 3 && args.len() != 7 {
        return Err(format!(
            "skybright.cal: skybr expects 3 or 7 real arguments (type zenith ground [F2 sx sy sz]), got {}",
            args.len()
        ));
    }
    let ty = sky_type(args[0])
        .ok_or_else(|| format!("skybright.cal: sky type (A1) must be 1, 2, 3 or 4, got {}", args[0]))?;
    if (ty == 1 || ty == 4) && args.len() != 7 {
        return Err(format!(
            "skybright.cal: sky type {ty} needs 7 real arguments (type zenith ground F2 sx sy sz), got {}",
            args.len()
        ));
    }
    Ok(())
}

/// Check a perezlum.cal `skybright` argument list (10 arguments).
pub fn check_perezlum_args(args: &[f64]) -> Result<(), String> {
    if args.len() != 10 {
        return Err(format!(
            "perezlum.cal: skybright expects 10 real arguments (diffnorm ground a b c d e sx sy sz), got {}",
            args.len()
        ));
    }
    Ok(())
}

/// skybright.cal's `skybr` for the direction `dir` (toward the sky).
pub fn skybright(args: &[f64], dir: DVec3) -> Result<f64, String> {
    check_skybright_args(args)?;
    let d = unit_dir(dir, "skybright.cal")?;
    let (zenith, ground) = (args[1], args[2]);
    let sky = match sky_type(args[0]) {
        Some(2) => zenith * (1.0 + 2.0 * d.z) / 3.0,
        Some(3) => zenith,
        Some(ty) => {
            let (f2, sun) = (args[3], DVec3::new(args[4], args[5], args[6]));
            let cosgamma = d.dot(sun);
            let gamma = acos_clamped(cosgamma);
            if ty == 1 {
                // CIE clear sky
                let horizon = if d.z - 0.01 > 0.0 { 1.0 - (-0.32 / d.z).exp() } else { 1.0 };
                zenith * (0.91 + 10.0 * (-3.0 * gamma).exp() + 0.45 * cosgamma * cosgamma) * horizon / f2
            } else {
                // CIE intermediate sky
                let zt = acos_clamped(args[6]);
                let eta = acos_clamped(d.z);
                zenith * ((1.35 * (5.631 - 3.59 * eta).sin() + 3.12) * (4.396 - 2.6 * zt).sin() + 6.37 - eta) / 2.326
                    * (gamma * -0.563 * ((2.629 - eta) * (1.562 - zt) + 0.812)).exp()
                    / f2
            }
        }
        None => return Err(format!("skybright.cal: bad sky type {}", args[0])),
    };
    Ok(horizon_blend(d.z, sky, ground))
}

/// perezlum.cal's `skybright` for the direction `dir` (toward the sky).
pub fn perezlum(args: &[f64], dir: DVec3) -> Result<f64, String> {
    check_perezlum_args(args)?;
    let d = unit_dir(dir, "perezlum.cal")?;
    let (norm, ground) = (args[0], args[1]);
    let (a, b, c, dd, e) = (args[2], args[3], args[4], args[5], args[6]);
    let sun = DVec3::new(args[7], args[8], args[9]);
    let cosgamma = d.dot(sun);
    let gamma = acos_clamped(cosgamma);
    // Below Dz = 0.01 the gradation term is frozen at its Dz = 0.01 value.
    let dz = if d.z - 0.01 > 0.0 { d.z } else { 0.01 };
    let sky = norm * (1.0 + a * exp_floored(b / dz)) * (1.0 + c * exp_floored(dd * gamma) + e * cosgamma * cosgamma);
    Ok(horizon_blend(d.z, sky, ground))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn argument_counts_are_checked() {
        assert!(skybright(&[1.0, 2.0, 3.0], DVec3::Z).is_err());
        assert!(skybright(&[2.0, 2.0], DVec3::Z).is_err());
        assert!(skybright(&[5.0, 2.0, 3.0], DVec3::Z).is_err());
        assert!(skybright(&[2.0, 2.0, 3.0], DVec3::Z).is_ok());
        assert!(perezlum(&[1.0; 9], DVec3::Z).is_err());
        assert!(perezlum(&[1.0; 10], DVec3::ZERO).is_err());
    }

    #[test]
    fn uniform_and_overcast() {
        // At the zenith the ground weight is 2.01^-20, so the sky value dominates.
        let u = skybright(&[3.0, 10.0, 2.0], DVec3::Z).unwrap();
        assert!((u - 10.0).abs() < 1e-4);
        let o = skybright(&[2.0, 9.0, 0.0], DVec3::Z).unwrap();
        assert!((o - 9.0).abs() < 1e-4);
        // Straight down only the ground is seen.
        let g = skybright(&[2.0, 9.0, 4.0], -DVec3::Z).unwrap();
        assert!((g - 4.0).abs() < 1e-12);
        // At the horizon the blend weights are 1.01^10 and 1.01^-10.
        let h = skybright(&[3.0, 10.0, 0.0], DVec3::X).unwrap();
        let w = 1.01f64.powi(10);
        assert!((h - 10.0 * w / (w + 1.0 / w)).abs() < 1e-12);
    }

    #[test]
    fn perez_below_horizon_uses_floor() {
        let args = [1.0, 0.0, -1.0, -0.3, 5.0, -2.0, 0.3, 0.0, -0.5, 0.866];
        let v = perezlum(&args, DVec3::new(0.0, 1.0, 0.005).normalize()).unwrap();
        assert!(v.is_finite() && v > 0.0);
    }
}
