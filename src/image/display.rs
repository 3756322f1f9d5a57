//! Display images: tone mapping and false colour to 8-bit sRGB, and PNG output.
//!
//! - Tone mapping is the global photographic operator of Reinhard, Stark, Shirley and
//!   Ferwerda (2002, eq. 2–4): luminance is scaled by key/L̄, where L̄ is the log-average
//!   luminance of the lit pixels and the key is 0.18 (middle grey), then compressed by
//!   L·(1 + L/L_white²)/(1 + L); L_white is the scaled 99.5th-percentile luminance, so a
//!   sun of a few pixels does not grey out the rest. Colour ratios are kept, and the
//!   result is encoded with the sRGB transfer curve.
//! - False colour maps luminance (cd/m²) on a log (default 10–10,000 cd/m²) or linear
//!   scale to RADIANCE falsecolor's "spec" palette (red = 1.6v − 0.6, green = 8v/3 below
//!   v = 0.375 else 1.6 − 1.6v, blue = 1 − 8v/3, clipped, shown with gamma 2.2), with a
//!   legend strip on the left labelled in cd/m², as falsecolor draws it.

use super::font;
use crate::color::{WHITE_EFFICACY, bright_f32};
use crate::error::{Error, Result};

/// Luminance (cd/m²) of a radiance colour (W/sr/m²).
#[inline]
pub fn luminance(c: [f32; 3]) -> f32 {
    WHITE_EFFICACY as f32 * bright_f32(glam::Vec3::from_array(c))
}

/// sRGB transfer curve of a linear value in [0, 1], as a byte.
fn srgb_byte(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let s = if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// Photographic tone mapping of radiance pixels to RGBA8 (alpha 255).
pub fn tonemap_rgba8(rgb: &[[f32; 3]]) -> Vec<u8> {
    let lit: Vec<f32> = rgb.iter().map(|&c| luminance(c)).filter(|l| l.is_finite() && *l > 0.0).collect();
    let mut out = vec![0u8; rgb.len() * 4];
    if lit.is_empty() {
        for px in out.chunks_exact_mut(4) {
            px[3] = 255;
        }
        return out;
    }
    let log_avg = (lit.iter().map(|&l| (1e-4 + l as f64).ln()).sum::<f64>() / lit.len() as f64).exp() as f32;
    let scale = 0.18 / log_avg;
    let mut sorted = lit;
    let k = ((sorted.len() as f64 * 0.995) as usize).min(sorted.len() - 1);
    let (_, white, _) = sorted.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    let white = (*white * scale).max(1.0);
    let inv_w2 = 1.0 / (white * white);
    for (px, &c) in out.chunks_exact_mut(4).zip(rgb) {
        let l = luminance(c);
        if l.is_finite() && l > 0.0 {
            let lm = l * scale;
            let ld = lm * (1.0 + lm * inv_w2) / (1.0 + lm);
            let f = ld / l;
            for k in 0..3 {
                px[k] = srgb_byte(c[k] * f * WHITE_EFFICACY as f32);
            }
        }
        px[3] = 255;
    }
    out
}

/// The false-colour scale: luminance range and mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FalseColorScale {
    /// Luminance at the bottom of the scale (cd/m²); with `log`, must be > 0.
    pub min: f64,
    /// Luminance at the top of the scale (cd/m²).
    pub max: f64,
    /// Logarithmic (true) or linear mapping.
    pub log: bool,
}

impl Default for FalseColorScale {
    fn default() -> Self {
        FalseColorScale { min: 10.0, max: 10_000.0, log: true }
    }
}

impl FalseColorScale {
    pub fn validate(&self) -> Result<()> {
        let ok = self.min.is_finite() && self.max.is_finite() && self.max > self.min && (!self.log || self.min > 0.0);
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(format!(
                "false-colour range {}…{} cd/m² must be finite and increasing{}",
                self.min,
                self.max,
                if self.log { ", with a positive minimum on a log scale" } else { "" }
            )))
        }
    }

    /// Position of luminance `l` on the scale, clipped to [0, 1].
    pub fn position(&self, l: f64) -> f64 {
        let v = if self.log {
            (l.max(1e-30).ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (l - self.min) / (self.max - self.min)
        };
        if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) }
    }

    /// Luminance at scale position v ∈ [0, 1].
    pub fn value_at(&self, v: f64) -> f64 {
        if self.log {
            (self.min.ln() + v * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + v * (self.max - self.min)
        }
    }
}

/// The "spec" palette colour at position v ∈ [0, 1], as display bytes (gamma 2.2).
pub fn palette(v: f64) -> [u8; 3] {
    let v = v.clamp(0.0, 1.0);
    let r = 1.6 * v - 0.6;
    let g = if v > 0.375 { 1.6 - 1.6 * v } else { 8.0 / 3.0 * v };
    let b = 1.0 - 8.0 / 3.0 * v;
    let byte = |x: f64| (x.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8;
    [byte(r), byte(g), byte(b)]
}

/// False colour of a luminance image (cd/m²) as RGBA8, without legend. Pixels outside the
/// view (`valid` false) are black.
pub fn falsecolor_rgba8(lum: &[f32], valid: Option<&[bool]>, scale: &FalseColorScale) -> Vec<u8> {
    let mut out = vec![0u8; lum.len() * 4];
    for (k, (px, &l)) in out.chunks_exact_mut(4).zip(lum).enumerate() {
        if valid.is_none_or(|v| v[k]) {
            px[..3].copy_from_slice(&palette(scale.position(l as f64)));
        }
        px[3] = 255;
    }
    out
}

/// Legend label for a luminance value: 3 significant digits at most, no exponent.
fn label(v: f64) -> String {
    if v >= 100.0 {
        format!("{:.0}", v)
    } else if v >= 10.0 {
        format!("{:.1}", v).trim_end_matches(".0").to_string()
    } else {
        let s = format!("{:.2}", v);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Width of the legend strip in pixels.
pub const LEGEND_WIDTH: usize = 100;

/// False colour with a legend strip on the left (falsecolor's layout): returns the RGBA8
/// buffer and its width (`width + LEGEND_WIDTH`). The legend has `divisions` colour bands,
/// each labelled with the luminance at its lower edge, and the top value and unit at the top.
pub fn falsecolor_with_legend(
    lum: &[f32],
    valid: Option<&[bool]>,
    width: usize,
    height: usize,
    scale: &FalseColorScale,
    divisions: usize,
) -> (Vec<u8>, usize) {
    let image = falsecolor_rgba8(lum, valid, scale);
    let total = width + LEGEND_WIDTH;
    let mut out = vec![0u8; total * height * 4];
    for row in 0..height {
        let src = &image[row * width * 4..(row + 1) * width * 4];
        out[(row * total + LEGEND_WIDTH) * 4..(row * total + total) * 4].copy_from_slice(src);
        for x in 0..LEGEND_WIDTH {
            out[(row * total + x) * 4 + 3] = 255;
        }
    }
    let divisions = divisions.max(2);
    let text_scale = if height >= 400 { 2 } else { 1 };
    let line = (font::HEIGHT + 3) * text_scale;
    let top = line + 2; // room for the unit
    let bar_h = height.saturating_sub(top + 2);
    if bar_h < divisions {
        return (out, total); // too small to draw a legend
    }
    let bar_w = LEGEND_WIDTH / 3;
    for k in 0..divisions {
        // Band k from the bottom, coloured by its middle.
        let y1 = top + bar_h - k * bar_h / divisions;
        let y0 = top + bar_h - (k + 1) * bar_h / divisions;
        let c = palette((k as f64 + 0.5) / divisions as f64);
        for y in y0..y1 {
            for x in 2..2 + bar_w {
                out[(y * total + x) * 4..(y * total + x) * 4 + 3].copy_from_slice(&c);
            }
        }
        let text = label(scale.value_at(k as f64 / divisions as f64));
        let ty = y1.saturating_sub(font::HEIGHT * text_scale + 1);
        font::draw_text(&mut out, total, bar_w + 6, ty, &text, text_scale, [255, 255, 255]);
    }
    font::draw_text(&mut out, total, bar_w + 6, top, &label(scale.max), text_scale, [255, 255, 255]);
    font::draw_text(&mut out, total, 2, 1, "cd/m2", text_scale, [255, 255, 255]);
    (out, total)
}

/// Encode RGBA8 pixels (rows from the top) as a PNG file.
pub fn write_png(path: &str, width: usize, height: usize, rgba: &[u8]) -> Result<()> {
    if width == 0 || height == 0 || rgba.len() != width * height * 4 || width > u32::MAX as usize {
        return Err(Error::invalid(format!("PNG '{path}': {width}×{height} does not match {} bytes", rgba.len())));
    }
    crate::atomic::write_with(path, |file| {
        let mut enc = png::Encoder::new(file, width as u32, height as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let io = |e: png::EncodingError| Error::io(format!("cannot write PNG '{path}': {e}"));
        let mut w = enc.write_header().map_err(io)?;
        w.write_image_data(rgba).map_err(io)?;
        w.finish().map_err(io)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_scale_positions() {
        let s = FalseColorScale::default();
        assert_eq!(s.position(10.0), 0.0);
        assert!((s.position(100.0) - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.position(1e6), 1.0);
        assert_eq!(s.position(0.0), 0.0);
        assert!((s.value_at(2.0 / 3.0) - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn palette_ends_are_blue_and_red() {
        assert_eq!(palette(0.0), [0, 0, 255]);
        assert_eq!(palette(1.0), [255, 0, 0]);
    }

    #[test]
    fn tonemap_keeps_black_black_and_grey_grey() {
        let px = vec![[0.0; 3], [0.1, 0.1, 0.1], [0.1, 0.1, 0.1]];
        let out = tonemap_rgba8(&px);
        assert_eq!(&out[0..4], &[0, 0, 0, 255]);
        assert_eq!(out[4], out[5]);
        assert_eq!(out[5], out[6]);
        assert!(out[4] > 0 && out[4] < 255);
    }

    #[test]
    fn legend_labels() {
        assert_eq!(label(10.0), "10");
        assert_eq!(label(31.62), "31.6");
        assert_eq!(label(3162.3), "3162");
        assert_eq!(label(0.5), "0.5");
    }
}
