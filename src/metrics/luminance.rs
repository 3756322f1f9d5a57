//! Luminance images for glare evaluation: cd/m² per pixel plus the view they were
//! taken with, read from a RADIANCE picture as evalglare reads it.

use crate::error::{Error, Result};
use crate::image::{Format, Picture, View, ViewFrame};

/// RADIANCE's luminous efficacy of white light (lm/W).
pub const WHITE_EFFICACY: f64 = 179.0;

/// RADIANCE's `CIE_rf`, `CIE_gf`, `CIE_bf` (nominal CRT primaries, equal-energy white)
/// as stored in the evalglare binary.
pub const CIE_RGB_WEIGHTS: [f64; 3] = [0.265_105_820_105_820_07, 0.670_105_820_105_819_9, 0.064_788_359_788_359_78];

/// Luminance (cd/m²) of a RADIANCE RGB radiance value, `179·bright(rgb)`, summed in the
/// order evalglare's binary sums it.
#[inline]
pub fn rgb_luminance(rgb: [f32; 3]) -> f64 {
    let [r, g, b] = rgb.map(|c| c as f64);
    let [wr, wg, wb] = CIE_RGB_WEIGHTS;
    WHITE_EFFICACY * (g * wg + (r * wr + b * wb))
}

/// Luminance of a pictool grey value g = L/179 (all three channels g).
#[inline]
fn grey_luminance(g: f32) -> f64 {
    rgb_luminance([g; 3])
}

/// A luminance picture: `lum[row * width + x]` in cd/m², rows from the top, and the
/// view it was taken with.
#[derive(Clone, Debug)]
pub struct LuminanceImage {
    pub width: usize,
    pub height: usize,
    /// cd/m², row-major from the top row.
    pub lum: Vec<f32>,
    pub view: ViewFrame,
    /// evalglare's own pixel values when read from a picture: L/179 in f32 (pictool's
    /// grey picture). [`super::evaluate`] uses them where they still agree with `lum`,
    /// so that results match evalglare to the last printed digit.
    grey: Option<Vec<f32>>,
}

impl LuminanceImage {
    /// Wrap luminance values (cd/m², rows from the top). Errors when the size does not
    /// match or the image is empty. Values are checked by [`super::evaluate`].
    pub fn new(width: usize, height: usize, lum: Vec<f32>, view: ViewFrame) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!("luminance image must not be empty, got {width}x{height}")));
        }
        if lum.len() != width * height {
            return Err(Error::invalid(format!(
                "luminance image {width}x{height} needs {} values, got {}",
                width * height,
                lum.len()
            )));
        }
        Ok(LuminanceImage { width, height, lum, view, grey: None })
    }

    /// Luminance of a RADIANCE picture, as evalglare reads it:
    /// - pixel values are divided by the product of the `EXPOSURE=` lines (in f32, as
    ///   pictool's `scalecolor` does);
    /// - RGBE pixels become `179·bright(rgb)` with RADIANCE's primaries; XYZE pixels
    ///   `179·Y` (evalglare would apply the RGB weights to X, Y, Z: a deliberate
    ///   difference);
    /// - the view is `view` if given (evalglare's command-line view, which replaces the
    ///   header's entirely), else the header's `VIEW=` (and other view) lines; an error
    ///   if there is none, or for `-vtl`.
    /// - an `EXPOSURE=` line with a TAB is an error, as in evalglare.
    ///
    /// `lum` holds the luminances rounded to f32; the image also keeps evalglare's
    /// own f32 values (L/179), which [`super::evaluate`] uses while `lum` is unchanged,
    /// so that results match evalglare's to the last digit.
    pub fn from_picture(pic: &Picture, view: Option<&View>) -> Result<LuminanceImage> {
        if pic.width == 0 || pic.height == 0 {
            return Err(Error::invalid("glare evaluation needs a non-empty picture"));
        }
        if pic.pixels.len() != pic.width * pic.height {
            return Err(Error::invalid(format!(
                "picture {}x{} has {} pixels",
                pic.width,
                pic.height,
                pic.pixels.len()
            )));
        }
        if pic.header.iter().any(|l| l.contains("EXPOSURE=") && l.contains('\t')) {
            return Err(Error::parse("header contains invalid exposure entry (TAB in an EXPOSURE= line)"));
        }
        let view_given = view.is_some();
        let view = match view {
            Some(v) => *v,
            None => header_view(pic)?,
        };
        let frame = view.frame()?;
        if view.kind == crate::image::ViewType::Parallel {
            return Err(Error::invalid("wrong view type! must not be parallel (-vtl) for glare evaluation"));
        }
        let inv_exp = 1.0 / pic.exposure;
        let scale = |c: f32| (c as f64 * inv_exp) as f32;
        // pictool turns the picture grey (L/179 in f32), and once more when the view
        // comes from the command line
        let regrey = view_given;
        let grey: Vec<f32> = match pic.format {
            Format::Rgbe => pic
                .pixels
                .iter()
                .map(|p| {
                    let g = (rgb_luminance(p.map(scale)) / WHITE_EFFICACY) as f32;
                    if regrey { (rgb_luminance([g; 3]) / WHITE_EFFICACY) as f32 } else { g }
                })
                .collect(),
            Format::Xyze => pic.pixels.iter().map(|p| scale(p[1])).collect(),
        };
        let lum = grey.iter().map(|&g| grey_luminance(g) as f32).collect();
        let mut img = LuminanceImage::new(pic.width, pic.height, lum, frame)?;
        img.grey = Some(grey);
        Ok(img)
    }

    /// Luminance of pixel `i` (storage order of `lum`) as evaluations use it: from
    /// evalglare's grey value when the image came from a picture and `lum[i]` was not
    /// changed since, else `lum[i]`.
    #[inline]
    pub(crate) fn luminance_f64(&self, i: usize) -> f64 {
        let l = self.lum[i];
        if let Some(g) = &self.grey {
            let lg = grey_luminance(g[i]);
            if lg as f32 == l {
                return lg;
            }
        }
        l as f64
    }

    /// Luminance at column x, row from the top.
    pub fn get(&self, x: usize, row: usize) -> f32 {
        self.lum[row * self.width + x]
    }
}

/// Does this header line hold a view for evalglare (`VIEW=` or a line starting with
/// one of RADIANCE's view-writing program names, after any directory)?
fn is_view_line(line: &str) -> bool {
    let first = line.split(' ').next().unwrap_or("");
    let base = first.rsplit(['/', '\\']).next().unwrap_or(first);
    ["VIEW=", "evalglare", "rpict", "rvu", "rpiece", "pinterp"].iter().any(|n| base.starts_with(n))
}

/// The view in a picture's header: every view line applied in order to RADIANCE's
/// default view.
fn header_view(pic: &Picture) -> Result<View> {
    let mut v = View::default();
    let mut found = 0;
    for line in &pic.header {
        if !is_view_line(line) {
            continue;
        }
        let body = line.strip_prefix("VIEW=").unwrap_or(line);
        if v.apply_options_str(body)? > 0 {
            found += 1;
        }
    }
    if found == 0 {
        return Err(Error::invalid("no valid view specified (no VIEW= in the picture header and no view given)"));
    }
    v.validate()?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one() {
        let s: f64 = CIE_RGB_WEIGHTS.iter().sum();
        assert!((s - 1.0).abs() < 1e-15);
        assert!((rgb_luminance([1.0; 3]) - 179.0).abs() < 1e-12);
    }

    #[test]
    fn picture_without_view_is_an_error() {
        let mut pic = Picture::new(4, 4);
        pic.pixels.iter_mut().for_each(|p| *p = [1.0; 3]);
        assert!(LuminanceImage::from_picture(&pic, None).is_err());
        pic.header.push("VIEW= -vta -vh 180 -vv 180".into());
        let img = LuminanceImage::from_picture(&pic, None).unwrap();
        assert!((img.lum[0] - 179.0).abs() < 1e-3);
        pic.header[0] = "VIEW= -vtl -vh 2 -vv 2".into();
        assert!(LuminanceImage::from_picture(&pic, None).is_err());
    }

    #[test]
    fn exposure_divides() {
        let mut pic = Picture::new(2, 2);
        pic.pixels.iter_mut().for_each(|p| *p = [2.0; 3]);
        pic.exposure = 2.0;
        let (v, _) =
            View::parse_args(&["-vth".into(), "-vh".into(), "180".into(), "-vv".into(), "180".into()]).unwrap();
        let img = LuminanceImage::from_picture(&pic, Some(&v)).unwrap();
        assert!((img.lum[3] - 179.0).abs() < 1e-3);
    }
}
