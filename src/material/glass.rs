//! glass (glass.c): a thin pane with two parallel Fresnel interfaces and internal reflections summed.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Glass {
    /// Transmissivity at normal incidence per channel (not transmittance).
    pub transmissivity: Vec3,
    pub index: f32,
}

impl Glass {
    pub fn new(transmissivity: Vec3, index: f32) -> Glass {
        Glass { transmissivity, index }
    }

    /// Total transmittance T and reflectance R at incidence cosine `cos1` (orientation does not matter).
    /// T is multiplied by the pattern colour by the caller; R is not (as in glass.c).
    pub fn coefficients(&self, cos1: f32) -> (Vec3, Vec3) {
        let n = self.index;
        let cos1 = cos1.abs().max(1e-6);
        let cos2 = (1.0 - 1.0 / (n * n) + cos1 * cos1 / (n * n)).sqrt();
        let rs = ((cos1 - n * cos2) / (cos1 + n * cos2)).powi(2);
        let rp = ((1.0 / cos1 - n / cos2) / (1.0 / cos1 + n / cos2)).powi(2);
        let per_channel = |tn: f32| -> (f32, f32) {
            let d = tn.max(0.0).powf(1.0 / cos2);
            let t = 0.5 * (1.0 - rs).powi(2) * d / (1.0 - rs * rs * d * d)
                + 0.5 * (1.0 - rp).powi(2) * d / (1.0 - rp * rp * d * d);
            let r = 0.5 * rs * (1.0 + (1.0 - 2.0 * rs) * d * d) / (1.0 - rs * rs * d * d)
                + 0.5 * rp * (1.0 + (1.0 - 2.0 * rp) * d * d) / (1.0 - rp * rp * d * d);
            (t, r)
        };
        let (tr, rr) = per_channel(self.transmissivity.x);
        let (tg, rg) = per_channel(self.transmissivity.y);
        let (tb, rb) = per_channel(self.transmissivity.z);
        (Vec3::new(tr, tg, tb), Vec3::new(rr, rg, rb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_matches_reference_note() {
        // reference.md §2.2: tn = 0.96 gives T = 0.8815 and R = 0.0786 at normal incidence.
        let g = Glass::new(Vec3::splat(0.96), 1.52);
        let (t, r) = g.coefficients(1.0);
        assert!((t.x - 0.8815).abs() < 5e-4, "T = {}", t.x);
        assert!((r.x - 0.0786).abs() < 5e-4, "R = {}", r.x);
    }
}
