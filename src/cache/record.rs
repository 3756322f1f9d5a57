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
    /// Ambient radius (RADIANCE's r): the split-sphere harmonic mean distance of the record's
    /// hemisphere hits, clamped to [r_min, r_max]. The record is valid within `accuracy × radius`.
    pub radius: f32,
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
    /// The hat-function weight of this record at point `x` with normal `n` for accuracy `a`
    /// (RADIANCE's `sumambient`: (1 − δt/a)(1 − δθ/θmax)), or None where it is not valid:
    /// too far, a normal too different, or `x` clearly behind the record's tangent plane.
    #[inline]
    pub fn weight(&self, x: Vec3, n: Vec3, a: f32) -> Option<f32> {
        let valid = a * self.radius;
        let d = x - self.position;
        let dist2 = d.length_squared();
        if dist2 >= valid * valid {
            return None;
        }
        let cos = n.dot(self.normal);
        if cos <= COS_MAX_ANGLE {
            return None;
        }
        if d.dot(self.normal) < -0.05 * valid {
            return None;
        }
        let wt = 1.0 - dist2.sqrt() / valid;
        let wa = 1.0 - (1.0 - cos) / (1.0 - COS_MAX_ANGLE);
        Some((wt * wa).max(1e-6))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec() -> Record {
        Record { position: Vec3::ZERO, normal: Vec3::Z, radius: 1.0, irradiance: Vec3::ONE, level: 1 }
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
}
