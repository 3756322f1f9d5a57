//! RGB radiometry with RADIANCE's primaries: luminance weights and the 179 lm/W efficacy.

use glam::Vec3;

/// RADIANCE's `CIE_rf, CIE_gf, CIE_bf` for its default primaries (color.h); they sum to 1.
pub const LUMINANCE_WEIGHTS: [f64; 3] = [0.265074126, 0.670114631, 0.064811243];
/// WHTEFFICACY: lumens per watt of equal-energy white, turning RGB radiance into cd/m² and irradiance into lux.
pub const WHITE_EFFICACY: f64 = 179.0;

/// RADIANCE's `bright()`: the luminous part of an RGB triple (still in W units).
pub fn bright(c: [f64; 3]) -> f64 {
    LUMINANCE_WEIGHTS[0] * c[0] + LUMINANCE_WEIGHTS[1] * c[1] + LUMINANCE_WEIGHTS[2] * c[2]
}

/// `bright()` for the tracer's single-precision colours.
pub fn bright_f32(c: Vec3) -> f32 {
    (LUMINANCE_WEIGHTS[0] as f32) * c.x + (LUMINANCE_WEIGHTS[1] as f32) * c.y + (LUMINANCE_WEIGHTS[2] as f32) * c.z
}

/// Irradiance RGB (W/m²) to illuminance (lux), or radiance to luminance (cd/m²).
pub fn to_lux(c: [f64; 3]) -> f64 {
    WHITE_EFFICACY * bright(c)
}
