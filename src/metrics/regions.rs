//! Luminance of image regions (task-area luminance, TAL) and contrast ratios between
//! regions.
//!
//! A region's luminance is the ω-weighted mean over the pixels evalglare would use
//! (valid pixels of the view), with a standard error from the spread of the pixel
//! values: with weights ω_i, mean m = Σω_i L_i / Σω_i, weighted variance
//! s² = Σω_i (L_i − m)² / Σω_i and the effective number of samples
//! n_eff = (Σω_i)² / Σω_i², the standard error is √(s² / n_eff). It measures how
//! uneven the region is (and, for a progressive render, part of its noise), not a
//! rendering error bound.
//!
//! Contrast ratio: CR = L_task / L_surround, the ratio of the mean luminances of two
//! regions. (The definitions of CRv and CRd in Jones' Accelerad work could not be
//! consulted here; [`contrast_ratio`] is the plain luminance ratio, and the caller
//! chooses the regions, e.g. a task cone and the annulus around it.)

use crate::error::{Error, Result};

use super::geometry::{PixelGeometry, Vec3, dot};
use super::luminance::LuminanceImage;

/// A set of pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// Pixels with x0 ≤ x < x1 and row0 ≤ row < row1 (rows counted from the top).
    PixelRect { x0: usize, row0: usize, x1: usize, row1: usize },
    /// Pixels whose direction is within `half_angle` (radians) of `direction`.
    Cone { direction: [f64; 3], half_angle: f64 },
    /// Pixels whose direction is more than `inner` and at most `outer` radians from
    /// `direction` (the surround of a task cone).
    Annulus { direction: [f64; 3], inner: f64, outer: f64 },
}

impl Region {
    /// The cone of `half_angle` radians around the direction of pixel (x, row from
    /// the top), or `None` if that pixel has no direction.
    pub fn cone_at(geom: &PixelGeometry, x: usize, row: usize, half_angle: f64) -> Option<Region> {
        geom.direction(x, row).map(|d| Region::Cone { direction: d, half_angle })
    }

    /// Whether pixel (x, row from the top) belongs to the region (validity of the pixel
    /// for the view is checked separately, by [`PixelGeometry::is_valid`]).
    pub fn contains(&self, geom: &PixelGeometry, x: usize, row: usize) -> bool {
        match *self {
            Region::PixelRect { x0, row0, x1, row1 } => (x0..x1).contains(&x) && (row0..row1).contains(&row),
            Region::Cone { direction, half_angle } => {
                let d = geom.direction(x, row).unwrap_or([0.0; 3]);
                angle_between(&direction, &d) <= half_angle
            }
            Region::Annulus { direction, inner, outer } => {
                let d = geom.direction(x, row).unwrap_or([0.0; 3]);
                let a = angle_between(&direction, &d);
                a > inner && a <= outer
            }
        }
    }

    pub fn check(&self) -> Result<()> {
        let bad = |what: &str| Err(Error::invalid(format!("region: {what}")));
        match *self {
            Region::PixelRect { x0, row0, x1, row1 } => {
                if x0 >= x1 || row0 >= row1 {
                    return bad("empty pixel rectangle");
                }
            }
            Region::Cone { direction, half_angle } => {
                if !direction.iter().all(|c| c.is_finite()) || dot(&direction, &direction) == 0.0 {
                    return bad("direction must be finite and non-zero");
                }
                if !half_angle.is_finite() || half_angle < 0.0 {
                    return bad("half angle must be finite and ≥ 0");
                }
            }
            Region::Annulus { direction, inner, outer } => {
                if !direction.iter().all(|c| c.is_finite()) || dot(&direction, &direction) == 0.0 {
                    return bad("direction must be finite and non-zero");
                }
                if !(inner.is_finite() && outer.is_finite() && 0.0 <= inner && inner < outer) {
                    return bad("need finite 0 ≤ inner < outer");
                }
            }
        }
        Ok(())
    }
}

/// Luminance statistics of a region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionStats {
    /// ω-weighted mean luminance (cd/m²).
    pub mean: f64,
    /// Standard error of the mean (see the module documentation).
    pub std_error: f64,
    /// Weighted standard deviation of the pixel luminances.
    pub std_dev: f64,
    /// Number of pixels.
    pub npix: usize,
    /// Total solid angle (sr).
    pub omega: f64,
}

fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    let c = dot(a, b) / (dot(a, a) * dot(b, b)).sqrt();
    c.clamp(-1.0, 1.0).acos()
}

/// Luminance statistics of `region` in `img` (geometry from `geom`, which must match
/// the image). Errors for an empty region (no valid pixel) or a NaN, infinite or
/// negative luminance inside it.
pub fn region_luminance(img: &LuminanceImage, geom: &PixelGeometry, region: &Region) -> Result<RegionStats> {
    if img.width != geom.width() || img.height != geom.height() {
        return Err(Error::invalid("region_luminance: geometry and image sizes differ"));
    }
    region.check()?;
    let (w, h) = (img.width, img.height);
    let mut px: Vec<(f64, f64)> = Vec::new(); // (ω, L) of the pixels inside
    for row in 0..h {
        for x in 0..w {
            if !geom.is_valid(x, row) {
                continue;
            }
            if !region.contains(geom, x, row) {
                continue;
            }
            let l = img.get(x, row) as f64;
            if !l.is_finite() || l < 0.0 {
                return Err(Error::invalid(format!(
                    "luminance {l} at pixel ({x}, {row}) is not a finite non-negative number"
                )));
            }
            px.push((geom.omega(x, row), l));
        }
    }
    let sw: f64 = px.iter().map(|p| p.0).sum();
    if px.is_empty() || sw <= 0.0 {
        return Err(Error::invalid("region contains no valid pixel"));
    }
    let n = px.len();
    let mean = px.iter().map(|p| p.0 * p.1).sum::<f64>() / sw;
    let var = px.iter().map(|p| p.0 * (p.1 - mean) * (p.1 - mean)).sum::<f64>() / sw;
    let n_eff = sw * sw / px.iter().map(|p| p.0 * p.0).sum::<f64>();
    Ok(RegionStats { mean, std_error: (var / n_eff).sqrt(), std_dev: var.sqrt(), npix: n, omega: sw })
}

/// Contrast ratio L_task / L_surround of the mean luminances of two regions. Errors
/// when either region is empty or the surround is black.
pub fn contrast_ratio(img: &LuminanceImage, geom: &PixelGeometry, task: &Region, surround: &Region) -> Result<f64> {
    let t = region_luminance(img, geom, task)?;
    let s = region_luminance(img, geom, surround)?;
    if s.mean <= 0.0 {
        return Err(Error::invalid("contrast ratio: surround luminance is 0"));
    }
    Ok(t.mean / s.mean)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::View;

    fn image(lum: impl Fn(usize, usize) -> f32, n: usize) -> (LuminanceImage, PixelGeometry) {
        let args: Vec<String> = "-vta -vh 180 -vv 180".split(' ').map(String::from).collect();
        let f = View::parse_args(&args).unwrap().0.frame().unwrap();
        let mut v = Vec::new();
        for row in 0..n {
            for x in 0..n {
                v.push(lum(x, row));
            }
        }
        let img = LuminanceImage::new(n, n, v, f).unwrap();
        let g = PixelGeometry::for_image(&img).unwrap();
        (img, g)
    }

    #[test]
    fn uniform_region_has_no_spread() {
        let (img, g) = image(|_, _| 100.0, 64);
        let r = Region::cone_at(&g, 32, 32, 0.3).unwrap();
        let s = region_luminance(&img, &g, &r).unwrap();
        assert!((s.mean - 100.0).abs() < 1e-9 && s.std_error < 1e-9 && s.npix > 10);
    }

    #[test]
    fn contrast_of_bright_task() {
        let (img, g) = image(
            |x, row| {
                if (28..36).contains(&x) && (28..36).contains(&row) { 500.0 } else { 100.0 }
            },
            64,
        );
        let task = Region::PixelRect { x0: 28, row0: 28, x1: 36, row1: 36 };
        let d = g.direction(32, 32).unwrap();
        let sur = Region::Annulus { direction: d, inner: 0.4, outer: 0.8 };
        let cr = contrast_ratio(&img, &g, &task, &sur).unwrap();
        assert!((cr - 5.0).abs() < 1e-9, "{cr}");
        assert!(region_luminance(&img, &g, &Region::PixelRect { x0: 3, row0: 3, x1: 3, row1: 9 }).is_err());
    }
}
