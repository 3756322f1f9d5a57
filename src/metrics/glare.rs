//! Glare metrics of a luminance image as evalglare 3.06 computes them (default code
//! path and the options listed in [`GlareOptions`]): vertical illuminance, glare
//! sources, DGP, DGI, UGR, VCP, CGI, Poynter and CIE veiling luminance, UGP, DGR,
//! DGI_mod, UGR_exp; plus the simplified DGPs (Wienold 2009), which evalglare does not
//! print.
//!
//! Numbers follow the binary: sums run in evalglare's pixel order, the quantities
//! evalglare keeps in `float` (DGI, UGR, VCP, CGI, task luminance, position index…)
//! are rounded to f32 where it rounds them, and expressions are evaluated in the order
//! the binary evaluates them (it was built with `-ffast-math`, which reassociated
//! several). On the test pictures every printed digit agrees.
//!
//! evalglare behaviour reproduced on purpose:
//! - the threshold is a fixed 2000 cd/m² (5× the task luminance with `-t`), and the
//!   DGP low-light correction is off unless `-C l+`;
//! - pixels behind a `-vta` view and pixels whose corners leave a fisheye's circle are
//!   dropped, while rim pixels of `-vta` keep their full solid angle;
//! - a source's position index, direction and σ are those of the pixel at its
//!   truncated centroid; where that pixel has no ray, σ is the previous source's;
//! - `-d` prints `av_lum_pos2` divided by the total solid angle twice;
//! - perspective pictures (`-vtv`) get a warning, and an error when more than 70 % of
//!   their corner pixels are below 7 cd/m² (unless `force`).
//!
//! Where evalglare 3.06 has undefined behaviour we do something defined: `r_contrast`
//! (`-d`) starts its sum from 0 (evalglare from an uninitialised variable), σ of a
//! first source on a pixel without a ray is π/2, the peak-grouping search stops at the
//! last column of pictures taller than wide (evalglare reads past its pixel array and
//! may crash), and a position index on a pixel without a ray is 16.

use crate::error::{Error, Result};
use crate::image::ViewType;

use super::geometry::{PixelGeometry, dot};
use super::luminance::LuminanceImage;
use super::posindex::{EG_DEG, PositionIndexModel};
use super::printf::{c_f, c_fixed};
use super::sources::{Detector, Radius, SourceStats};
use super::special::erf;

/// evalglare's π (it uses 3.1415927 in the background luminance and angles).
#[allow(clippy::approx_constant)]
const EG_PI: f64 = 3.1415927;

/// Task area for the threshold (`-t x y angle`, or `-T`, which only also colours the
/// check image): the ω-weighted mean luminance of the pixels within `angle` of pixel
/// (x, y) replaces the image average. Note evalglare's conventions: `y` counts rows
/// from the **bottom** of the picture, and a pixel is inside when 2·(angle between
/// directions) ≤ `angle`, i.e. `angle` is the cone's full opening in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskArea {
    pub x: i32,
    pub y: i32,
    pub angle: f32,
}

impl TaskArea {
    /// Task area centred on pixel (x, row counted from the top).
    pub fn from_top(x: usize, row: usize, height: usize, angle: f32) -> TaskArea {
        TaskArea { x: x as i32, y: height as i32 - 1 - row as i32, angle }
    }
}

/// How the background luminance L_b is computed (`-q`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BackgroundMode {
    /// `-q 0` (default): (E_v − E_dir)/π, the CIE definition.
    #[default]
    Cie,
    /// `-q 1`: ω-weighted mean luminance of the non-source pixels.
    Mean,
    /// `-q 2`: E_v/π.
    Ev,
}

/// DGP equation coefficients (`-w a1 a2 a3 a4 a5 c1 c2 c3`):
/// DGP = c1·E_v^a5 + c3 + c2·log10(1 + Σ L^a1·ω^a2 / (P^a4·E_v^a3)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DgpCoefficients {
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
}

impl Default for DgpCoefficients {
    fn default() -> Self {
        DgpCoefficients { a1: 2.0, a2: 1.0, a3: 1.87, a4: 2.0, a5: 1.0, c1: 5.87e-05, c2: 0.092, c3: 0.159 }
    }
}

/// evalglare's options that change the numbers. `Default` = evalglare 3.06 defaults.
///
/// Not supported: smoothing `-s`, zones `-l`/`-L`, masking `-A`, band `-B`, view
/// cutting `-G`/`-g`, picture corrections `-m`/`-M`/`-N`/`-O`, patch mode `-z`, the
/// fast and multi-image modes `-1`/`-2`/`-3`/`-Q`, `-u`, and the check pictures
/// `-c`/`-p`; `-a` (age) is refused by evalglare 3.06 itself.
#[derive(Clone, Debug, PartialEq)]
pub struct GlareOptions {
    /// `-b`: glare-source threshold. Above 100 an absolute luminance (cd/m²); at or
    /// below 100 a multiple of the task luminance (the image average, or the task
    /// area's). `None`: 2000 cd/m², or 5× with a task area (evalglare's defaults).
    pub threshold: Option<f32>,
    /// `-t x y angle` / `-T x y angle`: task area.
    pub task: Option<TaskArea>,
    /// `-r`: search radius for merging pixels into sources (default 0.2). Pixels merge
    /// when 2·(angle between them) ≤ r, i.e. within r/2 radians.
    pub search_radius: f64,
    /// `-Y level` (default `Some(50000)`): split pixels at or above `level` cd/m² into
    /// their own sources; `None` = `-x` (no peak extraction).
    pub peak_extraction: Option<f32>,
    /// `-C l+` turns the DGP low-light correction on (off by default since 2.14;
    /// `-C l-`, `-C 0` and `-4` turn it off).
    pub low_light_correction: bool,
    /// `-q`: background luminance mode.
    pub background: BackgroundMode,
    /// `-P`: position-index model.
    pub position_index: PositionIndexModel,
    /// `-w`: DGP coefficients.
    pub dgp_coefficients: DgpCoefficients,
    /// `-i Ev`: external vertical illuminance for DGP (lux); the sources still come
    /// from the image.
    pub external_ev: Option<f64>,
    /// `-k`: per-source CIE veiling luminances at or below this value count as 0.
    pub disability_threshold: Option<f64>,
    /// `-f`: evaluate perspective images with black corners anyway.
    pub force: bool,
    /// Compute the pixel medians of the `-d` line (med_lum, med_lum_pos,
    /// med_lum_pos2); costs a few ms per 512² image, so off by default.
    pub pixel_statistics: bool,
}

impl Default for GlareOptions {
    fn default() -> Self {
        GlareOptions {
            threshold: None,
            task: None,
            search_radius: 0.2,
            peak_extraction: Some(50000.0),
            low_light_correction: false,
            background: BackgroundMode::Cie,
            position_index: PositionIndexModel::Guth,
            dgp_coefficients: DgpCoefficients::default(),
            external_ev: None,
            disability_threshold: None,
            force: false,
            pixel_statistics: false,
        }
    }
}

impl GlareOptions {
    /// Parse evalglare command-line options (without view options and the picture
    /// name): `-b -r -Y -x -y -C -4 -q -P -t -T -w -i -k -f -d`. `-d` only sets
    /// `pixel_statistics` (all outputs are always computed).
    pub fn from_evalglare_args(args: &[&str]) -> Result<GlareOptions> {
        let mut o = GlareOptions::default();
        let mut i = 0;
        let num = |i: usize, flag: &str| -> Result<f64> {
            let s = args.get(i).ok_or_else(|| Error::invalid(format!("evalglare option {flag}: missing value")))?;
            s.parse::<f64>().map_err(|_| Error::invalid(format!("evalglare option {flag}: bad number '{s}'")))
        };
        // C's atoi: leading integer part
        let int = |i: usize, flag: &str| -> Result<i32> { num(i, flag).map(|v| v.trunc() as i32) };
        while i < args.len() {
            let a = args[i];
            match a {
                "-b" => {
                    o.threshold = Some(num(i + 1, a)? as f32);
                    i += 1;
                }
                "-r" => {
                    o.search_radius = num(i + 1, a)?;
                    i += 1;
                }
                "-Y" => {
                    o.peak_extraction = Some(num(i + 1, a)? as f32);
                    i += 1;
                }
                "-y" => o.peak_extraction = o.peak_extraction.or(Some(50000.0)),
                "-x" => o.peak_extraction = None,
                "-4" => o.low_light_correction = false,
                "-C" => {
                    match args.get(i + 1).copied() {
                        Some("l+") => o.low_light_correction = true,
                        Some("l-") | Some("0") => o.low_light_correction = false,
                        Some(_) => {}
                        None => return Err(Error::invalid("evalglare option -C: missing value")),
                    }
                    i += 1;
                }
                "-q" => {
                    o.background = match int(i + 1, a)? {
                        0 => BackgroundMode::Cie,
                        2 => BackgroundMode::Ev,
                        _ => BackgroundMode::Mean,
                    };
                    i += 1;
                }
                "-P" => {
                    o.position_index =
                        if int(i + 1, a)? == 1 { PositionIndexModel::Kim } else { PositionIndexModel::Guth };
                    i += 1;
                }
                "-t" | "-T" => {
                    o.task = Some(TaskArea { x: int(i + 1, a)?, y: int(i + 2, a)?, angle: num(i + 3, a)? as f32 });
                    i += 3;
                }
                "-w" => {
                    let mut v = [0.0; 8];
                    for (j, vj) in v.iter_mut().enumerate() {
                        *vj = num(i + 1 + j, a)?;
                    }
                    o.dgp_coefficients = DgpCoefficients {
                        a1: v[0],
                        a2: v[1],
                        a3: v[2],
                        a4: v[3],
                        a5: v[4],
                        c1: v[5],
                        c2: v[6],
                        c3: v[7],
                    };
                    i += 8;
                }
                "-i" => {
                    o.external_ev = Some(num(i + 1, a)?);
                    i += 1;
                }
                "-k" => {
                    o.disability_threshold = Some(num(i + 1, a)?);
                    i += 1;
                }
                "-f" => o.force = true,
                "-d" => o.pixel_statistics = true,
                other => {
                    return Err(Error::unsupported(format!("evalglare option '{other}' is not supported")));
                }
            }
            i += 1;
        }
        Ok(o)
    }
}

/// One glare source, numbered as evalglare prints them (1, 2, … in order of
/// creation).
#[derive(Clone, Debug, PartialEq)]
pub struct GlareSource {
    /// Number of pixels.
    pub npix: usize,
    /// Centroid column (L·ω-weighted), in pixels from the left edge.
    pub x: f64,
    /// Centroid row as evalglare prints it: height − (row counted from the bottom).
    pub y: f64,
    /// The pixel at the truncated centroid, (column, row from the top): the pixel
    /// whose direction and position index stand for the source.
    pub pixel: (usize, usize),
    /// ω-weighted mean luminance (cd/m²).
    pub luminance: f64,
    /// Solid angle (sr).
    pub omega: f64,
    pub position_index: f64,
    /// Unit direction of `pixel`.
    pub direction: [f64; 3],
    /// Angle from the line of sight (degrees), as in the `-d` Sigma column.
    pub sigma_deg: f64,
    /// Same angle from the cached pixel direction (the `teta` column).
    pub teta_deg: f64,
    /// Σ L·cosθ·ω of the source's pixels (lux).
    pub e_glare: f64,
    /// CIE veiling luminance 10·E_glare/θ² (cd/m²), 0 below the `-k` threshold.
    pub lveil_cie: f64,
    /// Share of this source in the DGP glare term (`r_contrast`).
    pub r_contrast: f64,
    /// This source's glare term over DGP (`r_dgp`).
    pub r_dgp: f64,
    pub lum_min: f64,
    pub lum_max: f64,
}

/// Result of [`evaluate`].
#[derive(Clone, Debug, PartialEq)]
pub struct GlareResult {
    /// Vertical illuminance at the eye Σ L·cosθ·ω (lux).
    pub ev: f64,
    /// ω-weighted mean luminance of the image (cd/m²).
    pub avlum: f64,
    /// Background luminance L_b (per [`GlareOptions::background`]).
    pub lum_backg: f64,
    /// Direct vertical illuminance from the glare sources (lux).
    pub e_dir: f64,
    /// Task luminance (image average or task area), f32 as in evalglare.
    pub lum_task: f64,
    /// Luminance above which a pixel is a glare pixel (cd/m²).
    pub threshold: f64,
    /// Largest pixel luminance (cd/m²).
    pub abs_max: f64,
    /// Total solid angle of the valid pixels (sr).
    pub omega_total: f64,
    /// ω-weighted mean luminance and total solid angle of the sources.
    pub lum_sources: f64,
    pub omega_sources: f64,
    pub dgp: f64,
    /// Simplified DGP, 6.22e-5·E_v + 0.184 (Wienold 2009; not an evalglare output).
    pub dgps: f64,
    pub dgi: f64,
    pub dgi_mod: f64,
    pub ugr: f64,
    pub ugr_exp: f64,
    pub ugp: f64,
    pub ugp2: f64,
    pub vcp: f64,
    pub cgi: f64,
    pub dgr: f64,
    /// Poynter's disability glare (veiling luminance).
    pub lveil: f64,
    /// CIE veiling luminance, summed over the sources.
    pub lveil_cie: f64,
    /// ω-weighted means of L/P and L/P² over the image (`-d` av_lum_pos, and
    /// av_lum_pos2 including evalglare's extra division by the solid angle).
    pub av_lum_pos: f64,
    pub av_lum_pos2: f64,
    /// Medians of L, L/P, L/P² over the valid pixels (with
    /// [`GlareOptions::pixel_statistics`]).
    pub med_lum: Option<f64>,
    pub med_lum_pos: Option<f64>,
    pub med_lum_pos2: Option<f64>,
    pub sources: Vec<GlareSource>,
    /// For each pixel (row-major from the top), the index in `sources` of the source it
    /// belongs to, or -1: lets a renderer attach its per-pixel noise to each source.
    pub pixel_source: Vec<i32>,
    /// evalglare's warnings and notices for this image (low illuminance, search
    /// radius below 3 pixels, perspective view, …).
    pub notices: Vec<String>,
}

impl GlareResult {
    /// The line evalglare prints by default:
    /// `dgp,dgi,ugr,vcp,cgi,Lveil: 0.xxxxxx …` (with its two trailing spaces, without
    /// the newline).
    pub fn evalglare_line(&self) -> String {
        format!(
            "dgp,dgi,ugr,vcp,cgi,Lveil: {} {} {} {} {} {}  ",
            c_f(self.dgp),
            c_f(self.dgi),
            c_f(self.ugr),
            c_f(self.vcp),
            c_f(self.cgi),
            c_f(self.lveil)
        )
    }

    /// What `evalglare -d` prints: the source table (header, one line per source)
    /// and the detailed summary line, each ending in a newline. Medians print as
    /// `nan` unless [`GlareOptions::pixel_statistics`] was set.
    pub fn evalglare_detailed(&self) -> String {
        let mut s = format!(
            "{} No pixels x-pos y-pos L_s Omega_s Posindx L_b L_t E_v Edir Max_Lum Sigma xdir ydir zdir Eglare Lveil_cie teta glare_zone r_contrast r_dgp\n",
            self.sources.len()
        );
        if self.sources.is_empty() {
            let mut v = [0.0; 22];
            v[6] = self.lum_backg;
            v[7] = self.lum_task;
            v[8] = self.ev;
            v[9] = self.e_dir;
            v[10] = self.abs_max;
            s.push('0');
            for (j, x) in v.iter().enumerate() {
                s.push(' ');
                s.push_str(&if j == 4 { c_fixed(*x, 10) } else { c_f(*x) });
            }
            s.push('\n');
        } else {
            for (i, g) in self.sources.iter().enumerate() {
                let fields = [
                    c_f(g.npix as f64),
                    c_f(g.x),
                    c_f(g.y),
                    c_f(g.luminance),
                    c_fixed(g.omega, 10),
                    c_f(g.position_index),
                    c_f(self.lum_backg),
                    c_f(self.lum_task),
                    c_f(self.ev),
                    c_f(self.e_dir),
                    c_f(self.abs_max),
                    c_f(g.sigma_deg),
                    c_f(g.direction[0]),
                    c_f(g.direction[1]),
                    c_f(g.direction[2]),
                    c_f(g.e_glare),
                    c_f(g.lveil_cie),
                    c_f(g.teta_deg),
                    "0".to_string(),
                    c_f(g.r_contrast),
                    c_f(g.r_dgp),
                ];
                s.push_str(&format!("{} {} \n", i + 1, fields.join(" ")));
            }
        }
        let med = |m: Option<f64>| c_f(m.unwrap_or(f64::NAN));
        let vals = [
            c_f(self.dgp),
            c_f(self.avlum),
            c_f(self.ev),
            c_f(self.lum_backg),
            c_f(self.e_dir),
            c_f(self.dgi),
            c_f(self.ugr),
            c_f(self.vcp),
            c_f(self.cgi),
            c_f(self.lum_sources),
            c_f(self.omega_sources),
            c_f(self.lveil),
            c_f(self.lveil_cie),
            c_f(self.dgr),
            c_f(self.ugp),
            c_f(self.ugr_exp),
            c_f(self.dgi_mod),
            c_f(self.av_lum_pos),
            c_f(self.av_lum_pos2),
            med(self.med_lum),
            med(self.med_lum_pos),
            med(self.med_lum_pos2),
            c_f(self.ugp2),
        ];
        s.push_str(&format!(
            "dgp,av_lum,E_v,lum_backg,E_v_dir,dgi,ugr,vcp,cgi,lum_sources,omega_sources,Lveil,Lveil_cie,dgr,ugp,ugr_exp,dgi_mod,av_lum_pos,av_lum_pos2,med_lum,med_lum_pos,med_lum_pos2,ugp2: {}\n",
            vals.join(" ")
        ));
        s
    }
}

/// A glare source with its position index, as the metric functions see it.
struct Src {
    stats: SourceStats,
    p: f64,
}

/// evalglare's `(int)` of a centroid coordinate, kept inside the picture.
fn trunc_index(v: f64, n: usize) -> usize {
    if v.is_finite() && v > 0.0 { (v as usize).min(n - 1) } else { 0 }
}

/// Median of a sample as muc_rvar computes it (mean of the two middle values for an
/// even count).
fn median(mut v: Vec<f64>) -> Option<f64> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    let cmp = |a: &f64, b: &f64| a.total_cmp(b);
    let (lo, mid, _) = v.select_nth_unstable_by(n / 2, cmp);
    let mid = *mid;
    if n.is_multiple_of(2) {
        let below = lo.iter().copied().max_by(cmp).unwrap_or(mid);
        Some((mid + below) / 2.0)
    } else {
        Some(mid)
    }
}

/// Evaluate glare in `img` with the precomputed geometry `geom` (built for the same
/// view and size). Errors when the geometry does not match, for NaN, infinite or
/// negative luminance in a pixel the evaluation uses (pixels outside the view are
/// ignored whatever they hold), for invalid options, and for perspective images with
/// black corners (unless [`GlareOptions::force`]), as evalglare stops there.
pub fn evaluate(img: &LuminanceImage, geom: &PixelGeometry, opts: &GlareOptions) -> Result<GlareResult> {
    let (w, h) = (geom.width, geom.height);
    if img.width != w || img.height != h || img.lum.len() != w * h {
        return Err(Error::invalid(format!(
            "pixel geometry is for {w}x{h}, image is {}x{} with {} values",
            img.width,
            img.height,
            img.lum.len()
        )));
    }
    if img.view != geom.frame {
        return Err(Error::invalid("pixel geometry was built for a different view than the image's"));
    }
    check_options(opts, w, h)?;
    let view = &geom.view;
    let mut notices = Vec::new();
    if view.kind == ViewType::Perspective {
        notices.push("warning: image has perspective view type specified in header !".into());
    }

    // luminance in evalglare's pixel order (columns, rows from the bottom), 0 where
    // unused
    let n = w * h;
    let mut lum = vec![0.0f64; n];
    // transpose in strips of columns, so that reads and writes stay in cache
    for x0 in (0..w).step_by(32) {
        for y in 0..h {
            let row0 = (h - 1 - y) * w;
            for x in x0..(x0 + 32).min(w) {
                let k = geom.idx(x, y);
                if geom.has_ray[k] && geom.valid[k] {
                    let l = img.luminance_f64(row0 + x);
                    if !l.is_finite() || l < 0.0 {
                        return Err(Error::invalid(format!(
                            "luminance {l} at pixel ({x}, {}) (column, row from the top) is not a finite non-negative number",
                            h - 1 - y
                        )));
                    }
                    lum[k] = l;
                }
            }
        }
    }

    // whole-image sums, in evalglare's order (columns, then rows from the bottom)
    let model = opts.position_index;
    let (rmx, rmy) = ((w / 2) as i64, (h / 2) as i64);
    let (mut n_corner, mut zero_corner) = (0.0f64, 0.0f64);
    let check_corners = view.kind == ViewType::Perspective;
    let (mut sang, mut e_v, mut avlum, mut abs_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut lum_pos_mean, mut lum_pos2_mean) = (0.0f64, 0.0f64);
    let mut samples: [Vec<f64>; 3] = Default::default();
    for x in 0..w {
        for y in 0..h {
            let k = geom.idx(x, y);
            if check_corners {
                let (dx, dy) = (x as i64 - rmx, y as i64 - rmy);
                if ((dx * dx + dy * dy) as f64).sqrt() > ((rmx + rmy) / 2) as f64 {
                    n_corner += 1.0;
                    let raw = img.luminance_f64((h - 1 - y) * w + x);
                    if raw.is_nan() || raw < 7.0 {
                        zero_corner += 1.0;
                    }
                }
            }
            if !(geom.has_ray[k] && geom.valid[k]) {
                continue;
            }
            let l = lum[k];
            if l > abs_max {
                abs_max = l;
            }
            let om = geom.omega[k];
            sang += om;
            e_v += geom.cos_omega[k] * l;
            avlum += om * l;
            let pos = geom.posindex(k, model) as f64;
            let lp = l / pos;
            lum_pos_mean += lp * om;
            let lp2 = lp / pos;
            lum_pos2_mean += lp2 * om;
            if opts.pixel_statistics {
                samples[0].push(l);
                samples[1].push(lp);
                samples[2].push(lp2);
            }
        }
    }
    if check_corners && zero_corner / n_corner > 0.70 && !opts.force {
        return Err(Error::invalid(format!(
            "corner pixels are {:.6} % black: the image has black corners AND a perspective view type (-vtv); evaluate with force (-f) if intended",
            zero_corner / n_corner * 100.0
        )));
    }
    lum_pos_mean /= sang;
    lum_pos2_mean /= sang;
    avlum /= sang;

    let mut lum_task = avlum as f32;
    if let Some(t) = opts.task {
        lum_task = task_luminance(geom, &lum, t) as f32;
    }
    let lum_thres: f32 = opts.threshold.unwrap_or(if opts.task.is_some() { 5.0 } else { 2000.0 });
    let lum_source = if lum_thres > 100.0 { lum_thres as f64 } else { (lum_thres * lum_task) as f64 };

    // search radius in pixels at the image centre
    let max_angle = opts.search_radius;
    let dir_at = |x: usize, y: usize| geom.dir[geom.idx(x.min(w - 1), y.min(h - 1))];
    let r_center = dot(&dir_at(w / 2, h / 2), &dir_at(w / 2 + 10, h / 2 + 10)).acos() * 2.0 / 10.0;
    let search_pix = max_angle / r_center;
    let mut peak = opts.peak_extraction;
    if search_pix < 1.0 {
        notices.push("warning: search radius less than 1 pixel! deactivating smoothing and peak extraction...".into());
        peak = None;
    } else if search_pix < 3.0 {
        notices.push(format!("warning: search radius less than 3 pixels! -> {search_pix:.6} "));
    }

    // glare sources
    let rad = Radius::new(max_angle as f32 as f64);
    let mut det = Detector::new(geom, &lum);
    let lum_total_max = det.first_scan(&rad, lum_source, search_pix);
    if search_pix > 1.0 || search_pix.is_nan() {
        det.merge_scan(&rad);
    }
    if let Some(limit) = peak
        && lum_total_max > limit as f64
    {
        det.extract_peaks(&rad, &Radius::new(max_angle / 2.0), limit as f64);
    }
    let e_dir = det.direct_illuminance();
    let lum_backg_cos = (e_v - e_dir) / EG_PI;
    let igs = det.igs();

    // sources in evalglare's numbering, with their position indices
    let pos_of = |s: &SourceStats| -> f64 {
        let px = trunc_index(s.av_posx as f32 as f64, w);
        let py = trunc_index(s.av_posy as f32 as f64, h);
        geom.posindex(geom.idx(px, py), model) as f64
    };
    let srcs: Vec<Src> = det.src.iter().filter(|s| s.npix > 0.0).map(|s| Src { stats: *s, p: pos_of(s) }).collect();
    let c = &opts.dgp_coefficients;
    let (mut sum_glare, mut lum_sources, mut omega_sources) = (0.0f64, 0.0f64, 0.0f64);
    for s in &srcs {
        sum_glare += s.stats.av_lum.powf(2.0) * s.stats.av_omega / s.p.powf(2.0);
        lum_sources += s.stats.av_lum * s.stats.av_omega;
        omega_sources += s.stats.av_omega;
    }
    let sum_glare = c.c2 * (1.0 + sum_glare / e_v.powf(c.a3)).log10();
    let mut lum_backg =
        if sang == omega_sources { avlum } else { (sang * avlum - lum_sources) / (sang - omega_sources) };
    lum_sources = if srcs.is_empty() { 0.0 } else { lum_sources / omega_sources };
    match opts.background {
        BackgroundMode::Cie => lum_backg = lum_backg_cos,
        BackgroundMode::Ev => lum_backg = e_v / EG_PI,
        BackgroundMode::Mean => {}
    }

    // which reported source each pixel belongs to (row-major from the top, -1 for none)
    let mut out_index = vec![-1i32; det.src.len()];
    let mut next = 0;
    for (i, s) in det.src.iter().enumerate() {
        if s.npix > 0.0 {
            out_index[i] = next;
            next += 1;
        }
    }
    let mut pixel_source = vec![-1i32; w * h];
    for x in 0..w {
        for y in 0..h {
            let label = det.gsn[geom.idx(x, y)];
            if label > 0 {
                pixel_source[(h - 1 - y) * w + x] = out_index.get(label as usize).copied().unwrap_or(-1);
            }
        }
    }

    // per-source details (the -d table)
    let dgp_plain = dgp_of(&srcs, igs, e_v, c);
    let mut sources = Vec::with_capacity(srcs.len());
    let mut lveil_cie_sum = 0.0;
    let mut sigma = std::f64::consts::FRAC_PI_2;
    for s in &srcs {
        let st = &s.stats;
        let x2 = trunc_index(st.av_posx, w);
        let y2 = trunc_index(st.av_posy, h);
        let k2 = geom.idx(x2, y2);
        sigma = sigma_at(geom, x2, y2).unwrap_or(sigma);
        let cached = geom.dir[k2];
        let teta = 180.0 / EG_PI * dot(&geom.vdir_pos, &cached).acos();
        let mut lveil_cie = 10.0 * st.e_glare / (teta * teta + 0.0000000000000001);
        if let Some(t) = opts.disability_threshold
            && lveil_cie <= t
        {
            lveil_cie = 0.0;
        }
        lveil_cie_sum += lveil_cie;
        let r_glare = c.c2 * (1.0 + st.av_lum.powi(2) * st.av_omega / s.p.powf(2.0) / e_v.powf(c.a3)).log10();
        let mut unit = cached;
        super::geometry::normalize(&mut unit);
        sources.push(GlareSource {
            npix: st.npix as usize,
            x: st.av_posx,
            y: h as f64 - st.av_posy,
            pixel: (x2, h - 1 - y2),
            luminance: st.av_lum,
            omega: st.av_omega,
            position_index: s.p,
            direction: unit,
            sigma_deg: sigma * 180.0 / EG_PI,
            teta_deg: teta,
            e_glare: st.e_glare,
            lveil_cie,
            r_contrast: r_glare / sum_glare,
            r_dgp: r_glare / dgp_plain,
            lum_min: st.lum_min,
            lum_max: st.lum_max,
        });
    }

    // indices
    if e_v < 100.0 {
        notices.push("Notice: Vertical illuminance is below 100 lux !!".into());
    }
    let low_light = |ev: f64| -> f64 {
        if opts.low_light_correction && ev < 1000.0 {
            (0.024 * ev - 4.0).exp() / (1.0 + (0.024 * ev - 4.0).exp())
        } else {
            1.0
        }
    };
    let mut dgp = dgp_plain * low_light(e_v);
    let lum_a = e_v / EG_PI;
    let none = srcs.is_empty();
    let dgi = if none { 0.0 } else { dgi_of(&srcs, lum_backg as f32) };
    let ugr = if none { 0.0 } else { ugr_of(&srcs, lum_backg) };
    let ugp = if none { 0.0 } else { ugp_of(&srcs, lum_backg) };
    let ugp2 = if none { 0.0 } else { ugp2_of(&srcs, lum_backg) };
    let ugr_exp = if none { 0.0 } else { ugr_exp_of(&srcs, lum_backg_cos, lum_a) };
    let dgi_mod = if none { 0.0 } else { dgi_mod_of(&srcs, lum_a as f32) };
    let cgi = if none { 0.0 } else { cgi_of(&srcs, e_v, e_dir) };
    let dgr = if none { 0.0 } else { dgr_of(&srcs, avlum) };
    let vcp = if none { 100.0 } else { vcp_of(dgr as f32) as f64 };
    let lveil = disability_of(geom, &srcs, w, h) as f64;
    if dgp <= 0.2 {
        notices.push("Notice: Low brightness scene. dgp below 0.2! dgp might underestimate glare sources".into());
    }
    if e_v < 380.0 {
        notices.push("Notice: Low brightness scene. Vertical illuminance less than 380 lux! dgp might underestimate glare sources".into());
    }
    if let Some(ev_ext) = opts.external_ev {
        if ev_ext < 100.0 {
            notices.push("Notice: Vertical illuminance is below 100 lux !!".into());
        }
        dgp = low_light(ev_ext) * dgp_of(&srcs, igs, ev_ext, c);
    }

    Ok(GlareResult {
        ev: e_v,
        avlum,
        lum_backg,
        e_dir,
        lum_task: lum_task as f64,
        threshold: lum_source,
        abs_max,
        omega_total: sang,
        lum_sources,
        omega_sources,
        dgp,
        dgps: 6.22e-5 * e_v + 0.184,
        dgi,
        dgi_mod,
        ugr,
        ugr_exp,
        ugp,
        ugp2,
        vcp,
        cgi,
        dgr,
        lveil,
        lveil_cie: lveil_cie_sum,
        av_lum_pos: lum_pos_mean,
        av_lum_pos2: lum_pos2_mean / sang,
        med_lum: median(std::mem::take(&mut samples[0])),
        med_lum_pos: median(std::mem::take(&mut samples[1])),
        med_lum_pos2: median(std::mem::take(&mut samples[2])),
        sources,
        pixel_source,
        notices,
    })
}

fn check_options(o: &GlareOptions, w: usize, h: usize) -> Result<()> {
    let finite = |v: f64, what: &str| {
        if v.is_finite() { Ok(()) } else { Err(Error::invalid(format!("glare option {what} must be finite, got {v}"))) }
    };
    finite(o.search_radius, "search_radius (-r)")?;
    if let Some(t) = o.threshold {
        finite(t as f64, "threshold (-b)")?;
    }
    if let Some(p) = o.peak_extraction {
        finite(p as f64, "peak_extraction (-Y)")?;
    }
    if let Some(e) = o.external_ev {
        finite(e, "external_ev (-i)")?;
    }
    if let Some(t) = o.task {
        finite(t.angle as f64, "task angle (-t)")?;
        if t.x < 0 || t.y < 0 || t.x as usize >= w || t.y as usize >= h {
            return Err(Error::invalid(format!("task position ({}, {}) outside the {w}x{h} picture", t.x, t.y)));
        }
    }
    let c = &o.dgp_coefficients;
    for (v, n) in
        [(c.a1, "a1"), (c.a2, "a2"), (c.a3, "a3"), (c.a4, "a4"), (c.a5, "a5"), (c.c1, "c1"), (c.c2, "c2"), (c.c3, "c3")]
    {
        finite(v, &format!("DGP coefficient {n} (-w)"))?;
    }
    Ok(())
}

/// `get_task_lum`: ω-weighted mean luminance within the task cone (all pixels, in
/// row order; unused pixels count with luminance 0, as evalglare has zeroed them).
fn task_luminance(g: &PixelGeometry, lum: &[f64], t: TaskArea) -> f64 {
    let rad = Radius::new(t.angle as f64);
    let d0 = g.dir[g.idx(t.x as usize, t.y as usize)];
    let (mut av, mut om) = (0.0, 0.0);
    for y in 0..g.height {
        for x in 0..g.width {
            let k = g.idx(x, y);
            if rad.contains(dot(&d0, &g.dir[k])) {
                av += g.omega[k] * lum[k];
                om += g.omega[k];
            }
        }
    }
    av / om
}

/// `pict_get_sigma` at pixel (x, y from the bottom): angle of its ray from the view
/// direction (with the renormalised view vectors evalglare has at that point), or
/// `None` when the pixel has no ray. evalglare then leaves its variable as it was, so
/// the callers reuse the previous source's angle (π/2 for the first, where evalglare
/// reads an uninitialised variable). This happens when a centroid rounds down onto a
/// pixel just outside a fisheye's circle.
fn sigma_at(g: &PixelGeometry, x: usize, y: usize) -> Option<f64> {
    let v = super::geometry::EgView { vdir: g.vdir_pos, vup: g.vup_pos, ..g.view };
    v.pixel_dir(x, y, g.width, g.height).map(|d| dot(&g.vdir_pos, &d).acos())
}

// The metric functions below evaluate their expressions in the order the evalglare
// binary does (it was compiled with -ffast-math, which reassociated some of them).

/// `get_dgp` (without the low-light correction).
fn dgp_of(srcs: &[Src], igs: i32, e_v: f64, c: &DgpCoefficients) -> f64 {
    let dgp = if igs > 0 {
        let mut sum = 0.0;
        for s in srcs {
            sum += (s.stats.av_lum.powf(c.a1) * s.p.powf(-c.a4)) * s.stats.av_omega.powf(c.a2);
        }
        (e_v.powf(c.a5) * c.c1 + (e_v.powf(-c.a3) * sum + 1.0).log10() * c.c2) + c.c3
    } else {
        e_v.powf(c.a5) * c.c1 + c.c3
    };
    dgp.min(1.0)
}

/// `get_dgi` (float accumulation as in evalglare).
fn dgi_of(srcs: &[Src], lum_backg: f32) -> f64 {
    let mut sum = 0.0f32;
    for s in srcs {
        let (l, om) = (s.stats.av_lum, s.stats.av_omega);
        let omega_s = (om / (s.p * s.p)) as f32;
        let num = 0.478 * (l.powf(1.6) * (omega_s as f64).powf(0.8));
        sum = (num / ((om.sqrt() * 0.07) * l + lum_backg as f64) + sum as f64) as f32;
    }
    (10.0 * (sum as f64).log10()) as f32 as f64
}

/// `get_dgi_mod`: DGI with L_a^0.85 (L_a = E_v/π) for the background.
fn dgi_mod_of(srcs: &[Src], lum_a: f32) -> f64 {
    let mut sum = 0.0f32;
    for s in srcs {
        let (l, om) = (s.stats.av_lum, s.stats.av_omega);
        let omega_s = (om / (s.p * s.p)) as f32;
        let num = 0.478 * (l.powf(1.6) * (omega_s as f64).powf(0.8));
        sum = (num / ((om.sqrt() * 0.07) * l + (lum_a as f64).powf(0.85)) + sum as f64) as f32;
    }
    (10.0 * (sum as f64).log10()) as f32 as f64
}

/// Σ (L/P)²·ω, the sum shared by UGR, UGP and CGI.
fn sum_l2_omega(srcs: &[Src]) -> f64 {
    let mut sum = 0.0;
    for s in srcs {
        let x = s.stats.av_lum / s.p;
        sum += (x * x) * s.stats.av_omega;
    }
    sum
}

fn ugr_of(srcs: &[Src], lum_backg: f64) -> f64 {
    let sum = sum_l2_omega(srcs);
    let mut ugr = (8.0 * (0.25 / lum_backg * sum).log10()) as f32;
    if sum == 0.0 {
        ugr = 0.0;
    }
    if lum_backg <= 0.0 {
        ugr = -99.0;
    }
    ugr as f64
}

fn ugr_exp_of(srcs: &[Src], lum_backg: f64, lum_a: f64) -> f64 {
    let mut sum = 0.0;
    for s in srcs {
        // 1/P is a float division in evalglare
        let q = (1.0f32 / s.p as f32) as f64;
        sum += (q * q) * (s.stats.av_lum * s.stats.av_omega);
    }
    (((sum / lum_backg).log10() + lum_a.log10()) * 8.0) as f32 as f64
}

fn ugp_of(srcs: &[Src], lum_backg: f64) -> f64 {
    ((sum_l2_omega(srcs) * (0.25 / lum_backg)).log10() * 0.26) as f32 as f64
}

fn ugp2_of(srcs: &[Src], lum_backg: f64) -> f64 {
    let sum = sum_l2_omega(srcs);
    let a = (sum / lum_backg).powf(-0.2) * (2.0 / 7.0) + 1.0;
    let a2 = a * a;
    let a5 = (a2 * a2) * a;
    (1.0 / (a5 * a5)) as f32 as f64
}

fn cgi_of(srcs: &[Src], e_v: f64, e_dir: f64) -> f64 {
    let f = (e_dir * 0.002 + 1.0) * 2.0 / e_v;
    let sum = sum_l2_omega(srcs);
    ((sum * f).log10() * 8.0) as f32 as f64
}

fn dgr_of(srcs: &[Src], avlum: f64) -> f64 {
    let mut sum = 0.0;
    for s in srcs {
        let (l, om) = (s.stats.av_lum, s.stats.av_omega);
        sum += (((1.52 * om.powf(0.2) - 0.075) + 20.4 * om) * (l * 0.5)) / (s.p * avlum.powf(0.44));
    }
    sum.powf((srcs.len() as f64).powf(-0.0914)) as f32 as f64
}

fn vcp_of(dgr: f32) -> f32 {
    let x = (6.374 - 1.3227 * (dgr as f64).ln()) * f64::from_bits(0x3fe6a09e667f3d78); // 1/1.414213562373
    let mut vcp = ((erf(x) + 1.0) * 50.0) as f32;
    if dgr > 750.0 {
        vcp = 0.0;
    }
    if dgr < 20.0 {
        vcp = 100.0;
    }
    vcp
}

/// `get_disability`: Poynter's veiling luminance 5·Σ L·cos σ·ω/σ_deg.
fn disability_of(g: &PixelGeometry, srcs: &[Src], w: usize, h: usize) -> f32 {
    let mut sum = 0.0;
    let mut sigma = std::f64::consts::FRAC_PI_2;
    for s in srcs {
        let st = &s.stats;
        sigma = sigma_at(g, trunc_index(st.av_posx, w), trunc_index(st.av_posy, h)).unwrap_or(sigma);
        sum += ((st.av_lum * st.av_omega) * (sigma + 0.00000000001).cos()) / (EG_DEG * sigma + 0.00000000001);
    }
    (5.0 * sum) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_source(l: f64, om: f64, p: f64) -> Vec<Src> {
        vec![Src { stats: SourceStats { npix: 1.0, av_lum: l, av_omega: om, ..Default::default() }, p }]
    }

    #[test]
    fn dgp_sanity_example() {
        // reference §8.4: E_v = 2000, L = 1e4, ω = 0.01, P = 1 → 0.29693
        let dgp = dgp_of(&one_source(1e4, 0.01, 1.0), 1, 2000.0, &DgpCoefficients::default());
        assert!((dgp - 0.29693).abs() < 5e-6, "{dgp}");
        // no sources
        let d0 = dgp_of(&[], 0, 2000.0, &DgpCoefficients::default());
        assert!((d0 - (0.159 + 5.87e-5 * 2000.0)).abs() < 1e-15);
        assert_eq!(dgp_of(&[], 0, 1e6, &DgpCoefficients::default()), 1.0);
    }

    #[test]
    fn defaults_are_evalglare_defaults() {
        let o = GlareOptions::default();
        assert_eq!(o.threshold, None);
        assert_eq!(o.search_radius, 0.2);
        assert_eq!(o.peak_extraction, Some(50000.0));
        assert!(!o.low_light_correction);
        assert_eq!(o.background, BackgroundMode::Cie);
        let p = GlareOptions::from_evalglare_args(&["-b", "5", "-x", "-C", "l+", "-q", "1"]).unwrap();
        assert_eq!(p.threshold, Some(5.0));
        assert_eq!(p.peak_extraction, None);
        assert!(p.low_light_correction);
        assert_eq!(p.background, BackgroundMode::Mean);
        assert!(GlareOptions::from_evalglare_args(&["-z", "3", "1"]).is_err());
    }

    #[test]
    fn ugr_and_vcp_edge_cases() {
        let s = one_source(1e4, 0.01, 1.0);
        let u = ugr_of(&s, 100.0);
        assert!((u - 8.0 * (0.25 / 100.0 * 1e6_f64).log10()).abs() < 1e-5);
        assert_eq!(ugr_of(&s, 0.0), -99.0);
        assert_eq!(vcp_of(10.0), 100.0);
        assert_eq!(vcp_of(800.0), 0.0);
        assert!(vcp_of(100.0) > 0.0 && vcp_of(100.0) < 100.0);
    }

    #[test]
    fn median_like_muc_rvar() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(vec![]), None);
    }

    #[test]
    fn c_line_format() {
        let r = GlareResult {
            ev: 0.0,
            avlum: 0.0,
            lum_backg: 0.0,
            e_dir: 0.0,
            lum_task: 0.0,
            threshold: 2000.0,
            abs_max: 0.0,
            omega_total: 0.0,
            lum_sources: 0.0,
            omega_sources: 0.0,
            dgp: 0.5,
            dgps: 0.0,
            dgi: 1.0,
            dgi_mod: 0.0,
            ugr: 2.0,
            ugr_exp: 0.0,
            ugp: 0.0,
            ugp2: 0.0,
            vcp: 100.0,
            cgi: 3.0,
            dgr: 0.0,
            lveil: 4.0,
            lveil_cie: 0.0,
            av_lum_pos: 0.0,
            av_lum_pos2: 0.0,
            med_lum: None,
            med_lum_pos: None,
            med_lum_pos2: None,
            sources: vec![],
            pixel_source: vec![],
            notices: vec![],
        };
        assert_eq!(
            r.evalglare_line(),
            "dgp,dgi,ugr,vcp,cgi,Lveil: 0.500000 1.000000 2.000000 100.000000 3.000000 4.000000  "
        );
    }
}
