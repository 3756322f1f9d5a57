//! Position index P of a direction in the field of view, as evalglare 3.06's
//! `get_posindex`: Guth's model (IES handbook form) above the line of sight, Iwata and
//! Osterhaus' model (CIE 2010, in the coordinates of Kikuchi's correction) below it,
//! capped at 16; or Kim's model (`-P 1`, no cap).
//!
//! The angles are pictool's: σ = angle from the line of sight, τ = angle of the
//! direction's projection on the image plane from the up vector, φ = elevation above
//! the horizontal plane of the view (only its sign matters).

use super::geometry::{Vec3, cross, dot, normalize};

/// Which position-index model (evalglare's `-P`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PositionIndexModel {
    /// `-P 0` (default): Guth above the line of sight, Iwata/Kikuchi below, P ≤ 16.
    #[default]
    Guth,
    /// `-P 1`: Kim's model (no cap).
    Kim,
}

/// The angles pictool derives for direction `d` (not necessarily unit length) in a
/// view with unit direction `vdir` and unit up vector `vup`:
/// (φ elevation, θ horizontal angle, σ, τ), radians.
pub(crate) fn view_angles(d: &Vec3, vdir: &Vec3, vup: &Vec3) -> (f64, f64, f64, f64) {
    let hv = cross(vdir, vup);
    let vv = cross(vdir, &hv);
    let phi = dot(&vv, d).acos() - std::f64::consts::FRAC_PI_2;
    let teta = std::f64::consts::FRAC_PI_2 - dot(&hv, d).acos();
    let sigma = dot(vdir, d).acos();
    // pict_get_tau recomputes σ with its dot product summed as (y + z) + x and
    // multiplies by 1/cos σ (as the binary has it)
    let sigma_t = ((vdir[1] * d[1] + vdir[2] * d[2]) + vdir[0] * d[0]).acos();
    let c = 1.0 / sigma_t.cos();
    let mut h = *d;
    normalize(&mut h);
    for (hi, v) in h.iter_mut().zip(vdir) {
        *hi = *hi * c - v;
    }
    normalize(&mut h);
    let tau = dot(vup, &h).acos();
    (phi, teta, sigma, tau)
}

/// evalglare's degrees-per-radian constant (it uses 3.1415927 for π).
#[allow(clippy::approx_constant)]
pub(crate) const EG_DEG: f64 = 180.0 / 3.1415927;

/// Radians per evalglare degree, 3.1415927/180, as the binary stores it.
const EG_RAD: f64 = 0.01745329277777778;

/// Position index of direction `d`, rounded to f32 as evalglare returns it. The
/// formulas are evaluated in the order of the binary:
/// Guth: P = exp(((35.2 − 0.31889τ − 1.22·e^(−2τ/9))·10⁻³ + (21 + 0.26667τ −
/// 0.002963τ²)·10⁻⁵·σ)·σ); below the line of sight
/// P = exp((2.1e-4·β + 6.49e-3)·β), β = atan(tan σ·√(1 + 0.3225 cos²τ)); P ≤ 16.
/// Kim: P = exp((σ − (−9e-6τ³ + 0.0014τ² + 0.0866τ + 21.633)) / (−9e-6τ³ + 0.0013τ² +
/// 0.0853τ + 8.772)). Angles in degrees.
pub fn position_index(d: &Vec3, vdir: &Vec3, vup: &Vec3, model: PositionIndexModel) -> f32 {
    position_index_of_angles(view_angles(d, vdir, vup), model)
}

/// [`position_index`] from the angles of [`view_angles`].
pub(crate) fn position_index_of_angles(angles: (f64, f64, f64, f64), model: PositionIndexModel) -> f32 {
    let (phi, _teta, sigma, tau) = angles;
    // evalglare replaces an exact zero of φ, which only matters for its sign
    let phi = if phi == 0.0 { 0.00001 } else { phi };
    let tau = tau * EG_DEG;
    let sigma = sigma.abs() * EG_DEG;
    let tau2 = tau * tau;
    match model {
        PositionIndexModel::Kim => {
            let t3 = 9e-6 * tau * tau2;
            let num = ((t3 - 0.0866 * tau) + sigma) + (-21.633 - 0.0014 * tau2);
            let den = (0.0013 * tau2 - t3) + (0.0853 * tau + 8.772);
            (num / den).exp() as f32
        }
        PositionIndexModel::Guth => {
            let p = if phi < 0.0 {
                let t = (EG_RAD * sigma).tan();
                let c = (EG_RAD * tau).cos();
                let beta = ((c * c * 0.3225 + 1.0).sqrt() * t).atan() * EG_DEG;
                ((0.00021 * beta + 0.00649) * beta).exp() as f32
            } else {
                let e = (tau * (-2.0 / 9.0)).exp();
                let a = (35.2 - 0.31889 * tau) - 1.22 * e;
                let b = (0.26667 * tau + 21.0) - 0.002963 * tau2;
                ((a * 0.001 + b * (1e-5 * sigma)) * sigma).exp() as f32
            };
            p.min(16.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VD: Vec3 = [0.0, 1.0, 0.0];
    const VU: Vec3 = [0.0, 0.0, 1.0];

    fn dir(elev_deg: f64, azim_deg: f64) -> Vec3 {
        let (e, a) = (elev_deg.to_radians(), azim_deg.to_radians());
        [e.cos() * a.sin(), e.cos() * a.cos(), e.sin()]
    }

    #[test]
    fn line_of_sight_is_one() {
        let p = position_index(&VD, &VD, &VU, PositionIndexModel::Guth);
        assert!((p - 1.0).abs() < 1e-6, "{p}");
    }

    #[test]
    fn grows_away_from_line_of_sight_and_caps() {
        let p10 = position_index(&dir(10.0, 0.0), &VD, &VU, PositionIndexModel::Guth);
        let p30 = position_index(&dir(30.0, 0.0), &VD, &VU, PositionIndexModel::Guth);
        let p80 = position_index(&dir(80.0, 0.0), &VD, &VU, PositionIndexModel::Guth);
        assert!(1.0 < p10 && p10 < p30 && p30 <= p80 && p80 <= 16.0);
        // below the line of sight the Iwata/Kikuchi branch applies
        // below the line of sight the Iwata/Kikuchi branch applies (τ = 180°)
        let below = position_index(&dir(-20.0, 0.0), &VD, &VU, PositionIndexModel::Guth);
        let beta = (20f64.to_radians().tan() * 1.3225f64.sqrt()).atan().to_degrees();
        let expect = (6.49e-3 * beta + 21e-5 * beta * beta).exp();
        assert!((below as f64 - expect).abs() < 1e-4 * expect, "{below} vs {expect}");
    }
}
