//! Per-pixel view geometry as evalglare 3.06 computes it: the direction of each pixel
//! centre (`pict_get_dir`), the solid angle of each pixel (`pict_get_sangle`), the
//! validity flags evalglare tests before using a pixel, and the position index of
//! every pixel. Built once per view and resolution ([`PixelGeometry::new`]) and shared
//! by every evaluation of images with that view.
//!
//! The arithmetic follows the evalglare binary shipped with pyradiance (RADIANCE's
//! `setview`, `viewray` and `normalize` as compiled there, including the order of the
//! floating-point additions), so that directions agree to the last bit where the math
//! library does: evalglare's neighbour searches test `acos(a·b)`, which is NaN when a
//! direction's length exceeds 1 by a rounding error, and that changes which pixels are
//! searched.
//!
//! Coordinates: evalglare counts pixel rows from the **bottom** of the picture
//! (`y = 0` is the last scanline of a standard `-Y N +X M` file). [`PixelGeometry`]
//! stores everything in that convention, column by column (index `x * height + y`,
//! evalglare's scan order); its public accessors take rows counted from the top, like
//! [`crate::image::Picture`].
//!
//! Quirk reproduced: pictool computes the direction of pixel (x, y) at image location
//! ((x+½)/xres, (y+½)/yres) but its solid angle at the vertically mirrored location
//! ((x+½)/xres, (yres−1−y+½)/yres). The two agree for views that are symmetric about
//! the horizontal centre line (no `-vl` lift), which is every usual glare view.

use crate::error::{Error, Result};
use crate::image::{View, ViewFrame, ViewType};

use super::posindex::{PositionIndexModel, position_index_of_angles, view_angles};

/// RADIANCE's FTINY.
const FTINY: f64 = 1e-6;
const PI: f64 = std::f64::consts::PI;

pub(crate) type Vec3 = [f64; 3];

#[inline]
pub(crate) fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// RADIANCE's `fcross`.
#[inline]
pub(crate) fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// RADIANCE's `normalize` as compiled in the evalglare binary: a first-order
/// approximation for near-unit vectors; returns the old length (0 leaves `v` alone).
pub(crate) fn normalize(v: &mut Vec3) -> f64 {
    let d = v[0] * v[0] + (v[2] * v[2] + v[1] * v[1]);
    if d == 0.0 {
        return 0.0;
    }
    // 1.0 ± FTINY as the compiler folded them
    let (len, f) = if d > f64::from_bits(0x3ff000010c6f7a0b) || d < f64::from_bits(0x3feffffde7210be9) {
        let len = d.sqrt();
        (len, 1.0 / len)
    } else {
        let len = (d + 1.0) * 0.5;
        (len, 2.0 - len)
    };
    v[0] *= f;
    v[1] *= f;
    v[2] *= f;
    len
}

/// `sin` as the evalglare binary's `setview` gets it: the compiler vectorised those
/// calls into glibc's libmvec, which is not correctly rounded. At π/2 (the 180° of the
/// standard `-vth -vh 180 -vv 180` fisheye) it returns 1 − 2⁻⁵³ instead of 1, which
/// moves the edge of the fisheye circle by one rounding; other angles use `sin` (they
/// can differ from libmvec by one ulp).
fn setview_sin(a: f64) -> f64 {
    if a == std::f64::consts::FRAC_PI_2 { f64::from_bits(0x3fefffffffffffff) } else { a.sin() }
}

/// A view after RADIANCE's `setview`, with the fields `viewray` uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EgView {
    pub kind: ViewType,
    pub vdir: Vec3,
    pub vup: Vec3,
    pub hvec: Vec3,
    pub vvec: Vec3,
    pub horiz: f64,
    pub vert: f64,
    pub hoff: f64,
    pub voff: f64,
    pub hn2: f64,
    pub vn2: f64,
}

impl EgView {
    /// `setview`; errors for the view types evalglare refuses (`-vtl`).
    pub fn new(v: &View) -> Result<EgView> {
        if v.kind == ViewType::Parallel {
            return Err(Error::invalid("evalglare: wrong view type! must not be parallel (-vtl)"));
        }
        if v.vo < -FTINY || v.va < -FTINY || (v.va > FTINY && v.va <= v.vo) {
            return Err(Error::invalid("illegal fore/aft clipping plane"));
        }
        let mut vdir = [v.vd.x, v.vd.y, v.vd.z];
        if normalize(&mut vdir) == 0.0 {
            return Err(Error::invalid("zero view direction"));
        }
        let mut vup = [v.vu.x, v.vu.y, v.vu.z];
        if normalize(&mut vup) == 0.0 {
            return Err(Error::invalid("zero view up vector"));
        }
        let mut hvec = cross(&vdir, &vup);
        if normalize(&mut hvec) == 0.0 {
            return Err(Error::invalid("view up parallel to view direction"));
        }
        let mut vvec = cross(&hvec, &vdir);
        if v.vh <= FTINY {
            return Err(Error::invalid("illegal horizontal view size"));
        }
        if v.vv <= FTINY {
            return Err(Error::invalid("illegal vertical view size"));
        }
        let half = PI / 360.0;
        let deg = PI / 180.0;
        let ill_h = || Error::invalid("illegal horizontal view size");
        let ill_v = || Error::invalid("illegal vertical view size");
        let (hn, vn, scale_h, scale_v) = match v.kind {
            ViewType::Perspective => {
                if v.vh >= 180.0 - FTINY {
                    return Err(ill_h());
                }
                if v.vv >= 180.0 - FTINY {
                    return Err(ill_v());
                }
                (2.0 * (half * v.vh).tan(), 2.0 * (half * v.vv).tan(), true, true)
            }
            ViewType::Hemispherical => {
                if v.vh > 180.0 + FTINY {
                    return Err(ill_h());
                }
                if v.vv > 180.0 + FTINY {
                    return Err(ill_v());
                }
                (2.0 * setview_sin(half * v.vh), 2.0 * setview_sin(half * v.vv), true, true)
            }
            ViewType::Angular => {
                if v.vh > 360.0 + FTINY {
                    return Err(ill_h());
                }
                if v.vv > 360.0 + FTINY {
                    return Err(ill_v());
                }
                (deg * v.vh, deg * v.vv, false, false)
            }
            ViewType::Cylindrical => {
                if v.vh > 360.0 + FTINY {
                    return Err(ill_h());
                }
                if v.vv >= 180.0 - FTINY {
                    return Err(ill_v());
                }
                (deg * v.vh, 2.0 * (half * v.vv).tan(), false, true)
            }
            ViewType::Planisphere => {
                if v.vh >= 360.0 - FTINY {
                    return Err(ill_h());
                }
                if v.vv >= 360.0 - FTINY {
                    return Err(ill_v());
                }
                let f = |a: f64| 2.0 * setview_sin(half * a) / ((half * a).cos() + 1.0);
                (f(v.vh), f(v.vv), false, false)
            }
            ViewType::Parallel => unreachable!(),
        };
        if scale_h {
            hvec = hvec.map(|c| c * hn);
        }
        if scale_v {
            vvec = vvec.map(|c| c * vn);
        }
        Ok(EgView {
            kind: v.kind,
            vdir,
            vup,
            hvec,
            vvec,
            horiz: v.vh,
            vert: v.vv,
            hoff: v.vs,
            voff: v.vl,
            hn2: hn * hn,
            vn2: vn * vn,
        })
    }

    /// `viewray` at image location (x, y) ∈ [0, 1]² (y up): the ray direction, or
    /// `None` outside a fisheye's circle.
    pub fn ray(&self, x: f64, y: f64) -> Option<Vec3> {
        let x = (x + -0.5) + self.hoff;
        let y = (y + -0.5) + self.voff;
        let (h, v, d) = (&self.hvec, &self.vvec, &self.vdir);
        let comb = |a: f64, b: f64, z: f64| -> Vec3 {
            [(h[0] * a + v[0] * b) + d[0] * z, (h[1] * a + v[1] * b) + d[1] * z, (h[2] * a + v[2] * b) + d[2] * z]
        };
        match self.kind {
            ViewType::Perspective => {
                let mut r = [(h[0] * x + v[0] * y) + d[0], (h[1] * x + v[1] * y) + d[1], (h[2] * x + v[2] * y) + d[2]];
                normalize(&mut r);
                Some(r)
            }
            ViewType::Hemispherical => {
                let s = (x * x) * self.hn2 + (y * y) * self.vn2;
                if s > 1.0 {
                    return None;
                }
                Some(comb(x, y, (1.0 - s).sqrt()))
            }
            ViewType::Angular => {
                let c = 1.0 / 180.0;
                let xa = x * (self.horiz * c);
                let ya = y * (self.vert * c);
                let d2 = xa * xa + ya * ya;
                if d2 > 1.0 {
                    return None;
                }
                let r = d2.sqrt();
                let z = (PI * r).cos();
                let s = if d2 <= 1e-12 { PI } else { (1.0 - z * z).sqrt() / r };
                Some(comb(xa * s, ya * s, z))
            }
            ViewType::Cylindrical => {
                let a = (self.horiz * (PI / 180.0)) * x;
                let (sa, ca) = (a.sin(), a.cos());
                let mut r = [
                    (d[0] * ca + h[0] * sa) + v[0] * y,
                    (d[1] * ca + h[1] * sa) + v[1] * y,
                    (d[2] * ca + h[2] * sa) + v[2] * y,
                ];
                normalize(&mut r);
                Some(r)
            }
            ViewType::Planisphere => {
                let xa = x * self.hn2.sqrt();
                let ya = y * self.vn2.sqrt();
                let d2 = xa * xa + ya * ya;
                let z = (1.0 - d2) / (d2 + 1.0);
                let f = 1.0 + z;
                Some(comb(xa * f, ya * f, z))
            }
            ViewType::Parallel => None,
        }
    }

    /// `pict_get_dir` for pixel (x, y), y counted from the bottom.
    pub fn pixel_dir(&self, x: usize, y: usize, xres: usize, yres: usize) -> Option<Vec3> {
        let lx = (x as f64 + 0.5) / xres as f64;
        let ly = (y as f64 + 0.5) / yres as f64;
        self.ray(lx, ly)
    }

    /// pictool's `splane_normal`: unit normal of the plane through the rays at two
    /// image locations (a failed ray counts as the zero vector).
    #[cfg(test)]
    fn plane_normal(&self, e1x: f64, e1y: f64, e2x: f64, e2y: f64) -> Option<Vec3> {
        let e1 = self.ray(e1x, e1y).unwrap_or([0.0; 3]);
        let n = self.ray(e2x, e2y).unwrap_or([0.0; 3]);
        let e2 = [n[0] - e1[0], n[1] - e1[1], n[2] - e1[2]];
        let mut n = cross(&e1, &e2);
        if normalize(&mut n) == 0.0 { None } else { Some(n) }
    }

    /// `pict_get_sangle` for pixel location index (px, py) (py as pix2loc gets it):
    /// the spherical quadrilateral of the 4 corner rays; 0 when a corner has no ray,
    /// −1 (invalid) when the angle sum is inconsistent.
    #[cfg(test)]
    pub fn pixel_sangle(&self, px: usize, py: usize, xres: usize, yres: usize) -> f64 {
        let (xr, yr) = (xres as f64, yres as f64);
        let hpx = 0.5 / xr;
        let hpy = 0.5 / yr;
        let p0 = (px as f64 + 0.5) / xr - hpx;
        let p1 = (py as f64 + 0.5) / yr - hpy;
        let x2 = 2.0 * hpx + p0;
        let y2 = 2.0 * hpy + p1;
        let n = [
            self.plane_normal(p0, p1, p0, y2),
            self.plane_normal(p0, y2, x2, y2),
            self.plane_normal(x2, y2, x2, p1),
            self.plane_normal(x2, p1, p0, p1),
        ];
        let [Some(n0), Some(n1), Some(n2), Some(n3)] = n else {
            return 0.0;
        };
        let a0 = dot(&n0, &n1).acos();
        let a1 = dot(&n1, &n2).acos();
        let a2 = dot(&n2, &n3).acos();
        let a3 = dot(&n3, &n0).acos();
        // Σ(π − a) − 2π, summed as the binary does
        let s = (4.0 * PI - (a1 + a0)) - (a3 + a2);
        if s >= 2.0 * PI {
            s - 2.0 * PI
        } else {
            -1.0 // "Normal error in pict_get_sangle" (NaN lands here too)
        }
    }

    /// Unit vector of the image's vertical axis (`hvec × vdir` before scaling).
    fn up_axis(&self) -> Vec3 {
        let mut v = self.vvec;
        normalize(&mut v);
        v
    }
}

/// Per-pixel direction, solid angle, validity and position index for one view and
/// resolution, in evalglare's conventions. Build once ([`PixelGeometry::new`]) and
/// reuse for every image with the same view and size.
///
/// Storage is column-major in evalglare's scan order: index `x * height + y`, with y
/// counted from the bottom.
#[derive(Clone, Debug)]
pub struct PixelGeometry {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) view: EgView,
    /// The view as given (for error messages and accessors).
    pub(crate) frame: ViewFrame,
    /// Ray direction of each pixel centre; zero where there is none.
    pub(crate) dir: Vec<Vec3>,
    /// The same directions row by row (index y * width + x), for the neighbour
    /// searches, which walk along rows.
    pub(crate) dir_rows: Vec<Vec3>,
    /// Solid angle (sr) as `pict_get_sangle` gives it (0 or −1 for unusable pixels).
    pub(crate) omega: Vec<f64>,
    /// (dir·vdir)·ω: the weight of a pixel's luminance in the vertical illuminance.
    pub(crate) cos_omega: Vec<f64>,
    /// The pixel centre has a ray (evalglare's `pict_get_hangle` succeeds).
    pub(crate) has_ray: Vec<bool>,
    /// `has_ray` and `pict_is_validpixel`: the pixel takes part in the evaluation.
    pub(crate) valid: Vec<bool>,
    /// Position index of each pixel (Guth/Iwata, `-P 0`), as f32 like evalglare.
    pub(crate) posindex_guth: Vec<f32>,
    /// Position index of each pixel with Kim's model (`-P 1`).
    pub(crate) posindex_kim: Vec<f32>,
    /// Elevation of each pixel's direction above the image's horizontal plane (rad).
    /// Angular distance ≥ |Δelevation|, which bounds the neighbour searches.
    pub(crate) elevation: Vec<f64>,
    /// Per row: (min, max) elevation of the pixels with rays.
    pub(crate) row_elev: Vec<(f64, f64)>,
    /// Per pixel: (min, max) elevation over its column's rows 0..=y and y..height.
    pub(crate) col_below: Vec<(f32, f32)>,
    pub(crate) col_above: Vec<(f32, f32)>,
    /// The view vectors after the in-place renormalisations pictool applies while
    /// computing position indices (used where evalglare uses them).
    pub(crate) vdir_pos: Vec3,
    pub(crate) vup_pos: Vec3,
}

/// Sorted distinct values and, for each input, the index of its value.
fn distinct(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
    let idx = values.iter().map(|x| v.binary_search_by(|p| p.total_cmp(x)).unwrap_or(0)).collect();
    (v, idx)
}

impl PixelGeometry {
    /// Precompute the geometry of a `width` × `height` picture taken with `view`
    /// (in parallel). Errors for a zero or oversized resolution and for views
    /// evalglare refuses (`-vtl`, invalid view sizes).
    pub fn new(view: &ViewFrame, width: usize, height: usize) -> Result<PixelGeometry> {
        use rayon::prelude::*;
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!("glare evaluation needs a non-empty image, got {width}x{height}")));
        }
        if width > crate::image::rgbe::MAX_DIM || height > crate::image::rgbe::MAX_DIM {
            return Err(Error::invalid(format!("image {width}x{height} is too large for glare evaluation")));
        }
        let eg = EgView::new(&view.view)?;
        // get_posindex renormalises vdir and vup in place on every call; after the
        // first few calls they sit at the fixed point of `normalize`.
        let (mut vdir_pos, mut vup_pos) = (eg.vdir, eg.vup);
        for _ in 0..4 {
            normalize(&mut vdir_pos);
            normalize(&mut vup_pos);
        }
        let eg_pos = EgView { vdir: vdir_pos, vup: vup_pos, ..eg };
        let same_pos_view = eg_pos == eg;
        let (w, h) = (width, height);

        // Pixel corners as pict_get_sangle computes them; neighbouring pixels share
        // corners whenever the coordinates agree to the bit, so trace each distinct
        // corner once.
        let (xr, yr) = (w as f64, h as f64);
        let (hpx, hpy) = (0.5 / xr, 0.5 / yr);
        let x_lo: Vec<f64> = (0..w).map(|px| (px as f64 + 0.5) / xr - hpx).collect();
        let x_hi: Vec<f64> = x_lo.iter().map(|&p| 2.0 * hpx + p).collect();
        let y_lo: Vec<f64> = (0..h).map(|py| (py as f64 + 0.5) / yr - hpy).collect();
        let y_hi: Vec<f64> = y_lo.iter().map(|&p| 2.0 * hpy + p).collect();
        let (xs, xi) = distinct(&[x_lo.as_slice(), x_hi.as_slice()].concat());
        let (ys, yi) = distinct(&[y_lo.as_slice(), y_hi.as_slice()].concat());
        let ny = ys.len();
        let corner_rays: Vec<Option<Vec3>> =
            (0..xs.len() * ny).into_par_iter().map(|c| eg.ray(xs[c / ny], ys[c % ny])).collect();
        let ray_at = |i: usize, j: usize| corner_rays[i * ny + j].unwrap_or([0.0; 3]);
        let plane = |e1: Vec3, n: Vec3| -> Option<Vec3> {
            let e2 = [n[0] - e1[0], n[1] - e1[1], n[2] - e1[2]];
            let mut c = cross(&e1, &e2);
            (normalize(&mut c) != 0.0).then_some(c)
        };
        let up = eg.up_axis();

        struct Pixel {
            dir: Option<Vec3>,
            omega: f64,
            cos_omega: f64,
            valid: bool,
            guth: f32,
            kim: f32,
            elev: f64,
        }
        let pixels: Vec<Pixel> = (0..w * h)
            .into_par_iter()
            .map(|k| {
                let (x, y) = (k / h, k % h);
                // pict_get_sangle mirrors the row (see the module comment)
                let sy = h - 1 - y;
                let (i0, i1) = (xi[x], xi[w + x]);
                let (j0, j1) = (yi[sy], yi[h + sy]);
                let (c00, c01, c11, c10) = (ray_at(i0, j0), ray_at(i0, j1), ray_at(i1, j1), ray_at(i1, j0));
                let omega = match (plane(c00, c01), plane(c01, c11), plane(c11, c10), plane(c10, c00)) {
                    (Some(n0), Some(n1), Some(n2), Some(n3)) => {
                        let a0 = dot(&n0, &n1).acos();
                        let a1 = dot(&n1, &n2).acos();
                        let a2 = dot(&n2, &n3).acos();
                        let a3 = dot(&n3, &n0).acos();
                        let s = (4.0 * PI - (a1 + a0)) - (a3 + a2);
                        if s >= 2.0 * PI { s - 2.0 * PI } else { -1.0 }
                    }
                    _ => 0.0,
                };
                let dir = eg.pixel_dir(x, y, w, h);
                let mut px = Pixel { dir, omega, cos_omega: 0.0, valid: false, guth: 16.0, kim: 16.0, elev: 0.0 };
                if let Some(d) = dir {
                    let cosv = dot(&eg.vdir, &d);
                    px.cos_omega = cosv * omega;
                    px.valid = (eg.kind != ViewType::Angular || cosv >= 0.0) && omega > 0.0;
                    px.elev = (dot(&up, &d) / dot(&d, &d).sqrt()).clamp(-1.0, 1.0).asin();
                    // get_posindex's rays come from the renormalised view direction
                    let dp = if same_pos_view { d } else { eg_pos.pixel_dir(x, y, w, h).unwrap_or(d) };
                    let angles = view_angles(&dp, &vdir_pos, &vup_pos);
                    px.guth = position_index_of_angles(angles, PositionIndexModel::Guth);
                    px.kim = position_index_of_angles(angles, PositionIndexModel::Kim);
                }
                px
            })
            .collect();

        let n = w * h;
        let mut g = PixelGeometry {
            width,
            height,
            view: eg,
            frame: *view,
            dir: Vec::with_capacity(n),
            dir_rows: vec![[0.0; 3]; n],
            omega: Vec::with_capacity(n),
            cos_omega: Vec::with_capacity(n),
            has_ray: Vec::with_capacity(n),
            valid: Vec::with_capacity(n),
            posindex_guth: Vec::with_capacity(n),
            posindex_kim: Vec::with_capacity(n),
            elevation: Vec::with_capacity(n),
            row_elev: vec![(f64::INFINITY, f64::NEG_INFINITY); h],
            col_below: vec![(0.0, 0.0); n],
            col_above: vec![(0.0, 0.0); n],
            vdir_pos,
            vup_pos,
        };
        for (k, p) in pixels.into_iter().enumerate() {
            g.dir.push(p.dir.unwrap_or([0.0; 3]));
            g.dir_rows[(k % h) * w + k / h] = p.dir.unwrap_or([0.0; 3]);
            g.has_ray.push(p.dir.is_some());
            g.valid.push(p.dir.is_some() && p.valid);
            g.omega.push(p.omega);
            g.cos_omega.push(p.cos_omega);
            g.posindex_guth.push(p.guth);
            g.posindex_kim.push(p.kim);
            g.elevation.push(p.elev);
            if p.dir.is_some() {
                let re = &mut g.row_elev[k % h];
                re.0 = re.0.min(p.elev);
                re.1 = re.1.max(p.elev);
            }
        }
        // elevation hulls along each column, below and above each pixel
        let empty = (f32::INFINITY, f32::NEG_INFINITY);
        let grow = |acc: (f32, f32), e: f64| (acc.0.min(e as f32), acc.1.max(e as f32));
        for x in 0..w {
            let mut acc = empty;
            for y in 0..h {
                let k = x * h + y;
                if g.has_ray[k] {
                    acc = grow(acc, g.elevation[k]);
                }
                g.col_below[k] = acc;
            }
            let mut acc = empty;
            for y in (0..h).rev() {
                let k = x * h + y;
                if g.has_ray[k] {
                    acc = grow(acc, g.elevation[k]);
                }
                g.col_above[k] = acc;
            }
        }
        Ok(g)
    }

    /// Geometry for the view and size of `img`.
    pub fn for_image(img: &super::LuminanceImage) -> Result<PixelGeometry> {
        PixelGeometry::new(&img.view, img.width, img.height)
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// The view this geometry was built for.
    pub fn view(&self) -> &ViewFrame {
        &self.frame
    }

    /// Storage index of pixel (x, y counted from the bottom).
    #[inline]
    pub(crate) fn idx(&self, x: usize, y: usize) -> usize {
        x * self.height + y
    }

    /// Storage index of pixel (x, row from the top), or `None` outside the image.
    fn index_top(&self, x: usize, row: usize) -> Option<usize> {
        (x < self.width && row < self.height).then(|| self.idx(x, self.height - 1 - row))
    }

    /// Direction of the centre of pixel (x, row from the top), as evalglare uses it
    /// (not renormalised; |d| = 1 up to rounding). `None` outside the view.
    pub fn direction(&self, x: usize, row: usize) -> Option<[f64; 3]> {
        let k = self.index_top(x, row)?;
        self.has_ray[k].then(|| self.dir[k])
    }

    /// Solid angle of pixel (x, row from the top) in sr (evalglare's value; ≤ 0 for
    /// pixels it does not use).
    pub fn omega(&self, x: usize, row: usize) -> f64 {
        self.index_top(x, row).map_or(0.0, |k| self.omega[k])
    }

    /// Does evalglare use pixel (x, row from the top)?
    pub fn is_valid(&self, x: usize, row: usize) -> bool {
        self.index_top(x, row).is_some_and(|k| self.valid[k])
    }

    /// Position index of pixel (x, row from the top) with the given model (16 where
    /// the pixel has no direction).
    pub fn position_index(&self, x: usize, row: usize, model: PositionIndexModel) -> f64 {
        self.index_top(x, row).map_or(16.0, |k| self.posindex(k, model) as f64)
    }

    pub(crate) fn posindex(&self, k: usize, model: PositionIndexModel) -> f32 {
        match model {
            PositionIndexModel::Guth => self.posindex_guth[k],
            PositionIndexModel::Kim => self.posindex_kim[k],
        }
    }

    /// Sum of the solid angles of the valid pixels (evalglare's `sang`).
    pub fn total_omega(&self) -> f64 {
        let mut s = 0.0;
        for k in 0..self.width * self.height {
            if self.valid[k] {
                s += self.omega[k];
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(opts: &str) -> ViewFrame {
        let args: Vec<String> = opts.split_whitespace().map(String::from).collect();
        View::parse_args(&args).unwrap().0.frame().unwrap()
    }

    #[test]
    fn fisheye_solid_angle_sums() {
        // evalglare's sums: -vta counts whole rim pixels (also their parts behind the
        // view); -vth drops every pixel that straddles the circle, and those carry the
        // largest solid angles (ω ∝ 1/cos θ), so a 128² -vth covers only 86 % of 2π
        for (k, lo, hi) in [("a", 1.0, 1.02), ("h", 0.85, 0.87)] {
            let g = PixelGeometry::new(&frame(&format!("-vt{k} -vh 180 -vv 180")), 128, 128).unwrap();
            let s = g.total_omega() / (2.0 * PI);
            assert!(lo <= s && s <= hi, "-vt{k}: Σω/2π = {s}");
        }
    }

    #[test]
    fn centre_direction_is_view_direction() {
        let g = PixelGeometry::new(&frame("-vta -vh 180 -vv 180"), 65, 65).unwrap();
        let d = g.direction(32, 32).unwrap();
        assert!((d[1] - 1.0).abs() < 1e-12 && d[0].abs() < 1e-12 && d[2].abs() < 1e-12);
        // top row points up
        let d = g.direction(32, 0).unwrap();
        assert!(d[2] > 0.99, "{d:?}");
    }

    #[test]
    fn shared_corners_give_pict_get_sangle() {
        for v in ["-vta -vh 180 -vv 180", "-vth -vh 180 -vv 180", "-vtv -vh 70 -vv 50 -vl 0.1"] {
            let f = frame(v);
            let (w, h) = (37, 29);
            let g = PixelGeometry::new(&f, w, h).unwrap();
            for x in 0..w {
                for y in 0..h {
                    let direct = g.view.pixel_sangle(x, h - 1 - y, w, h);
                    assert_eq!(g.omega[g.idx(x, y)].to_bits(), direct.to_bits(), "{v} ({x},{y})");
                }
            }
        }
    }

    #[test]
    fn refuses_parallel_and_empty() {
        assert!(PixelGeometry::new(&frame("-vtl -vh 2 -vv 2"), 8, 8).is_err());
        assert!(PixelGeometry::new(&frame("-vta -vh 180 -vv 180"), 0, 8).is_err());
    }

    #[test]
    fn normalize_matches_radiance() {
        let mut v = [3.0, 0.0, 4.0];
        assert_eq!(normalize(&mut v), 5.0);
        assert!((v[0] - 0.6).abs() < 1e-15 && (v[2] - 0.8).abs() < 1e-15);
        // near-unit vectors take RADIANCE's first-order shortcut
        let mut u = [1.0 + 1e-9, 0.0, 0.0];
        normalize(&mut u);
        assert!((u[0] - 1.0).abs() < 1e-15);
        let mut z = [0.0; 3];
        assert_eq!(normalize(&mut z), 0.0);
    }
}
