//! light and glow (source.c). A `light` is a direct source: only explicit source samples count it,
//! indirect rays that hit it see black (RADIANCE's rule against double counting). A `glow` is seen by
//! every ray; on a `source` primitive it is the sky or ground, which Solstice samples explicitly too
//! (with multiple importance sampling, so the expected value is RADIANCE's ambient-only one).

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// Radiance in W/sr/m² per channel.
    pub radiance: Vec3,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Glow {
    pub radiance: Vec3,
    /// > 0: a direct source within this distance in RADIANCE; 0: indirect only; < 0: visible only.
    pub max_radius: f32,
}
