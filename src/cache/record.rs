//! One irradiance record and RADIANCE-style validity: where a record's value may stand in for
//! the indirect irradiance of a nearby surface point.

use glam::Vec3;

/// Indirect irradiance sampled at one surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Position in the scene frame (`Accel::to_frame`).
    pub position: Vec3,
    /// Unit surface normal, on the side the record was sampled from.
    pub normal: Vec3,
    /// Unit tangent along which `radii[0]` applies; `radii[1]` applies along normal × axis.
    pub axis: Vec3,
    /// Ambient radii (RADIANCE's r, one per axis of the validity ellipse, radii[0] ≤ radii[1]):
    /// from the Hessian bound of the record's probe rays ([`super::hessian`]) or the split-sphere
    /// harmonic mean distance (then both equal), clamped to [r_min, r_max]. The record is valid
    /// within `accuracy × radii`.
    pub radii: [f32; 2],
    /// Indirect irradiance, W/m² per channel: light reaching the surface after at least one
    /// reflection (sky and sources seen directly are the direct part, computed at every lookup).
    pub irradiance: Vec3,
    /// Bounce level: 1 for the surfaces the sensors and views see, n + 1 for what level n's
    /// hemisphere rays hit.
    pub level: u8,
}

/// Cosine of the largest normal deviation a record accepts (25°, RADIANCE's 10° + aa for aa
/// about 0.25 rad; a wider cone blurs corners).
pub const COS_MAX_ANGLE: f32 = 0.906_307_8;

impl Record {
    /// A record whose validity region is a disc of `radius` (irradiance still unknown).
    pub fn isotropic(position: Vec3, normal: Vec3, radius: f32, level: u8) -> Record {
        let axis = normal.any_orthonormal_vector();
        Record { position, normal, axis, radii: [radius; 2], irradiance: Vec3::ZERO, level }
    }

    /// The longer radius: what bounds the record's reach.
    #[inline]
    pub fn max_radius(&self) -> f32 {
        self.radii[1]
    }

    /// The hat-function weight of this record at point `x` with normal `n` for accuracy `a`
    /// (RADIANCE's `sumambient`: (1 − δt/a)(1 − δθ/θmax), δt the distance in units of the
    /// ellipse's radii), or None where it is not valid: too far, a normal too different, or `x`
    /// clearly behind the record's tangent plane.
    #[inline]
    pub fn weight(&self, x: Vec3, n: Vec3, a: f32) -> Option<f32> {
        let (short, long) = (a * self.radii[0], a * self.radii[1]);
        let d = x - self.position;
        if d.length_squared() >= long * long {
            return None;
        }
        let cos = n.dot(self.normal);
        if cos <= COS_MAX_ANGLE {
            return None;
        }
        let off_plane = d.dot(self.normal);
        if off_plane < -0.05 * short {
            return None;
        }
        // δt: the distance in units of the radii (a disc's is the plain distance; the long-radius
        // test above already refused it beyond the disc).
        let delta = if self.radii[0] == self.radii[1] {
            d.length() / short
        } else {
            let along_short = d.dot(self.axis) / short;
            let along_long = d.dot(self.normal.cross(self.axis)) / long;
            let q = along_short * along_short + along_long * along_long + (off_plane / short).powi(2);
            if q >= 1.0 {
                return None;
            }
            q.sqrt()
        };
        let wt = 1.0 - delta;
        let wa = 1.0 - (1.0 - cos) / (1.0 - COS_MAX_ANGLE);
        Some((wt * wa).max(1e-6))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec() -> Record {
        Record { irradiance: Vec3::ONE, ..Record::isotropic(Vec3::ZERO, Vec3::Z, 1.0, 1) }
    }

    #[test]
    fn weight_is_a_hat_in_distance_and_angle() {
        let r = rec();
        assert_eq!(r.weight(Vec3::ZERO, Vec3::Z, 0.2), Some(1.0));
        let half = r.weight(Vec3::new(0.1, 0.0, 0.0), Vec3::Z, 0.2).unwrap();
        assert!((half - 0.5).abs() < 1e-6, "{half}");
        assert_eq!(r.weight(Vec3::new(0.2, 0.0, 0.0), Vec3::Z, 0.2), None);
        // 30° off the record's normal is outside the cone.
        let tilted = Vec3::new(0.5, 0.0, 0.866_025_4);
        assert_eq!(r.weight(Vec3::ZERO, tilted, 0.2), None);
        // An opposite face (the other side of a wall) never matches.
        assert_eq!(r.weight(Vec3::ZERO, -Vec3::Z, 0.2), None);
        // Behind the tangent plane by more than 5 % of the valid radius.
        assert_eq!(r.weight(Vec3::new(0.0, 0.0, -0.02), Vec3::Z, 0.2), None);
    }

    #[test]
    fn an_ellipse_reaches_further_along_its_long_axis() {
        let r = Record { axis: Vec3::X, radii: [0.5, 1.0], ..rec() };
        // Half way to the edge along either axis: weight 1/2.
        let short = r.weight(Vec3::new(0.05, 0.0, 0.0), Vec3::Z, 0.2).unwrap();
        let long = r.weight(Vec3::new(0.0, 0.1, 0.0), Vec3::Z, 0.2).unwrap();
        assert!((short - 0.5).abs() < 1e-5 && (long - 0.5).abs() < 1e-5, "{short} {long}");
        assert_eq!(r.weight(Vec3::new(0.1, 0.0, 0.0), Vec3::Z, 0.2), None);
        assert!(r.weight(Vec3::new(0.0, 0.19, 0.0), Vec3::Z, 0.2).is_some());
    }
}
