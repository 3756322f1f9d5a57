//! RADIANCE view parameters (`-vt? -vp -vd -vu -vh -vv -vo -va -vs -vl -vf`), as in
//! RADIANCE's `common/image.c`: parsing, validation (`setview`), the `VIEW=` text
//! (`fprintview`), per-image-coordinate rays (`viewray`) and the per-pixel solid angle
//! evalglare uses (`pict_get_sangle`: the spherical quadrilateral of the 4 corner rays).
//!
//! Image coordinates x, y are in [0, 1], x to the right and y upwards (y = 0 is the
//! bottom of the picture), pixel centres at (i + ½)/xres.

use std::f64::consts::PI;

use glam::DVec3;

use crate::error::{Error, Result};

/// RADIANCE's FTINY (double precision build).
const FTINY: f64 = 1e-6;

/// Projection type, the letter after `-vt`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ViewType {
    /// `-vtv` perspective.
    #[default]
    Perspective,
    /// `-vtl` parallel (orthographic); vh, vv are world sizes.
    Parallel,
    /// `-vth` hemispherical (orthographic) fisheye.
    Hemispherical,
    /// `-vta` angular (equidistant) fisheye.
    Angular,
    /// `-vts` planisphere (stereographic) fisheye.
    Planisphere,
    /// `-vtc` cylindrical panorama.
    Cylindrical,
}

impl ViewType {
    /// The option letter (`v`, `l`, `h`, `a`, `s`, `c`).
    pub fn letter(self) -> char {
        match self {
            ViewType::Perspective => 'v',
            ViewType::Parallel => 'l',
            ViewType::Hemispherical => 'h',
            ViewType::Angular => 'a',
            ViewType::Planisphere => 's',
            ViewType::Cylindrical => 'c',
        }
    }

    /// The type for an option letter, if known.
    pub fn from_letter(c: char) -> Option<ViewType> {
        Some(match c {
            'v' => ViewType::Perspective,
            'l' => ViewType::Parallel,
            'h' => ViewType::Hemispherical,
            'a' => ViewType::Angular,
            's' => ViewType::Planisphere,
            'c' => ViewType::Cylindrical,
            _ => return None,
        })
    }
}

/// A RADIANCE view. `vd` is kept as given (RADIANCE keeps its length as the view
/// distance); `vu` is normalised on output, as RADIANCE does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub kind: ViewType,
    /// View point.
    pub vp: DVec3,
    /// View direction (any non-zero length).
    pub vd: DVec3,
    /// View up vector.
    pub vu: DVec3,
    /// Horizontal size: degrees, or world width for `-vtl`.
    pub vh: f64,
    /// Vertical size: degrees, or world height for `-vtl`.
    pub vv: f64,
    /// Fore clipping distance.
    pub vo: f64,
    /// Aft clipping distance (0 = none).
    pub va: f64,
    /// Horizontal shift in image widths.
    pub vs: f64,
    /// Vertical lift in image heights.
    pub vl: f64,
}

impl Default for View {
    /// RADIANCE's `STDVIEW`: `-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 45 -vo 0 -va 0 -vs 0 -vl 0`.
    fn default() -> Self {
        View {
            kind: ViewType::Perspective,
            vp: DVec3::ZERO,
            vd: DVec3::Y,
            vu: DVec3::Z,
            vh: 45.0,
            vv: 45.0,
            vo: 0.0,
            va: 0.0,
            vs: 0.0,
            vl: 0.0,
        }
    }
}

/// Program names (and `VIEW=`) that mark a view line in a view file or header, as in
/// RADIANCE's `isview`.
const VIEW_LINE_NAMES: [&str; 6] = ["VIEW=", "rpict", "rview", "rvu", "rpiece", "pinterp"];

fn parse_num(opt: &str, s: Option<&str>) -> Result<f64> {
    let s = s.ok_or_else(|| Error::invalid(format!("view option {opt}: missing numeric argument")))?;
    let v: f64 =
        s.trim().parse().map_err(|_| Error::invalid(format!("view option {opt}: expected a number, got '{s}'")))?;
    if !v.is_finite() {
        return Err(Error::invalid(format!("view option {opt}: value '{s}' is not finite")));
    }
    Ok(v)
}

fn parse_vec(opt: &str, args: &[&str]) -> Result<DVec3> {
    if args.len() < 3 {
        return Err(Error::invalid(format!("view option {opt}: expected 3 numbers, got {}", args.len())));
    }
    Ok(DVec3::new(parse_num(opt, Some(args[0]))?, parse_num(opt, Some(args[1]))?, parse_num(opt, Some(args[2]))?))
}

/// Is `s` a view option name (`-vt?`, `-vp`, ..., not `-vf`)?
fn is_view_opt(s: &str) -> bool {
    let b = s.as_bytes();
    if b.len() < 3 || b[0] != b'-' || b[1] != b'v' {
        return false;
    }
    match b[2] {
        b't' => b.len() >= 4,
        b'p' | b'd' | b'u' | b'h' | b'v' | b'o' | b'a' | b's' | b'l' => b.len() == 3,
        _ => false,
    }
}

/// Does this line (from a view file or picture header) hold a view?
fn is_view_line(line: &str) -> bool {
    let first = line.split_whitespace().next().unwrap_or("");
    // skip a leading path, as RADIANCE does
    let base = first.rsplit(['/', '\\']).next().unwrap_or(first);
    VIEW_LINE_NAMES.iter().any(|n| base.starts_with(n)) || line.starts_with("VIEW=")
}

/// `%.6g` formatting as C's printf does it.
pub(crate) fn fmt_g6(x: f64) -> String {
    if x == 0.0 {
        return if x.is_sign_negative() { "-0".into() } else { "0".into() };
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let sci = format!("{x:.5e}");
    let (mant, exp) = sci.split_once('e').unwrap();
    let exp: i32 = exp.parse().unwrap();
    if !(-4..6).contains(&exp) {
        let mant = strip_zeros(mant);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", exp.abs())
    } else {
        let decimals = (5 - exp).max(0) as usize;
        strip_zeros(&format!("{x:.decimals$}")).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s }
}

impl View {
    /// Apply one view option starting at `args[0]`; returns how many extra arguments it
    /// took, or `None` if `args[0]` is not a view option (`-vf` is handled by the callers).
    fn apply_opt(&mut self, args: &[&str]) -> Result<Option<usize>> {
        let opt = args[0];
        if !is_view_opt(opt) {
            return Ok(None);
        }
        let b = opt.as_bytes();
        let rest = &args[1..];
        let n = match b[2] {
            b't' => {
                let c = opt[3..].chars().next().unwrap();
                if opt[3..].chars().count() != 1 {
                    return Err(Error::invalid(format!("unknown view type in option '{opt}'")));
                }
                self.kind = ViewType::from_letter(c).ok_or_else(|| {
                    Error::invalid(format!(
                        "unknown view type '{c}' in option '{opt}' (expected -vtv, -vtl, -vth, -vta, -vts or -vtc)"
                    ))
                })?;
                0
            }
            b'p' => {
                self.vp = parse_vec(opt, rest)?;
                3
            }
            b'd' => {
                self.vd = parse_vec(opt, rest)?;
                3
            }
            b'u' => {
                self.vu = parse_vec(opt, rest)?;
                3
            }
            c => {
                let v = parse_num(opt, rest.first().copied())?;
                match c {
                    b'h' => self.vh = v,
                    b'v' => self.vv = v,
                    b'o' => self.vo = v,
                    b'a' => self.va = v,
                    b's' => self.vs = v,
                    b'l' => self.vl = v,
                    _ => unreachable!(),
                }
                1
            }
        };
        Ok(Some(n))
    }

    /// Apply the view options at the start of `args` to `self` (in order, so later
    /// options override earlier ones and `-vf file` loads a view file on top of the
    /// current view). Stops at the first argument that is not a view option and
    /// returns the number of arguments consumed. Does not validate.
    pub fn apply_args(&mut self, args: &[String]) -> Result<usize> {
        let strs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let mut i = 0;
        while i < strs.len() {
            if strs[i] == "-vf" {
                let file = strs.get(i + 1).ok_or_else(|| Error::invalid("view option -vf: missing file name"))?;
                self.apply_view_file(file)?;
                i += 2;
                continue;
            }
            match self.apply_opt(&strs[i..])? {
                Some(n) => i += 1 + n,
                None => break,
            }
        }
        Ok(i)
    }

    /// Parse view options from the start of `args`, starting from the default view,
    /// and validate the result. Returns the view and the number of arguments consumed.
    pub fn parse_args(args: &[String]) -> Result<(View, usize)> {
        let mut v = View::default();
        let n = v.apply_args(args)?;
        v.validate()?;
        Ok((v, n))
    }

    /// Apply the view options found anywhere in a string (RADIANCE's `sscanview`):
    /// tokens that are not view options are skipped; malformed view options are errors.
    /// Returns how many view options were applied.
    pub fn apply_options_str(&mut self, s: &str) -> Result<usize> {
        let toks: Vec<&str> = s.split_whitespace().collect();
        let mut i = 0;
        let mut count = 0;
        while i < toks.len() {
            match self.apply_opt(&toks[i..])? {
                Some(n) => {
                    i += 1 + n;
                    count += 1;
                }
                None => i += 1,
            }
        }
        Ok(count)
    }

    /// Parse a header line such as `VIEW= -vta -vp 1 2 3 ...` (or a view-file line
    /// `rvu -vtv ...`, or a bare option string) on top of the default view, and validate.
    pub fn parse_header_line(line: &str) -> Result<View> {
        let mut v = View::default();
        let s = line.trim();
        let s = s.strip_prefix("VIEW=").unwrap_or(s);
        v.apply_options_str(s)?;
        v.validate()?;
        Ok(v)
    }

    /// Read a view file (RADIANCE's `viewfile`): every line that starts with a program
    /// name such as `rvu`, `rview`, `rpict` or with `VIEW=` contributes its view
    /// options, up to the end of the file or the first empty line (a picture header).
    pub fn apply_view_file(&mut self, path: &str) -> Result<()> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(format!("cannot read view file '{path}': {e}")))?;
        let n = self.apply_view_text(&bytes).map_err(|e| e.at(path))?;
        if n == 0 {
            return Err(Error::parse(format!("no view found in view file '{path}'")));
        }
        Ok(())
    }

    /// Apply the view lines of a view file's (or picture header's) contents; returns the
    /// number of view lines found.
    pub fn apply_view_text(&mut self, bytes: &[u8]) -> Result<usize> {
        let mut found = 0;
        for (lineno, raw) in bytes.split(|&c| c == b'\n').enumerate() {
            let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
            if raw.is_empty() && lineno > 0 {
                break; // end of a picture header
            }
            let line = String::from_utf8_lossy(raw);
            if is_view_line(&line) {
                let body = line.strip_prefix("VIEW=").unwrap_or(&line);
                if self.apply_options_str(body).map_err(|e| e.at(&format!("line {}", lineno + 1)))? > 0 {
                    found += 1;
                }
            }
        }
        Ok(found)
    }

    /// The view as RADIANCE writes it after `VIEW=` (`fprintview`), with a leading space,
    /// e.g. ` -vta -vp 1 2 3 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180 -vo 0 -va 0 -vs 0 -vl 0`.
    pub fn to_options_string(&self) -> String {
        let g = fmt_g6;
        let vu = self.vu.try_normalize().unwrap_or(self.vu);
        format!(
            " -vt{} -vp {} {} {} -vd {} {} {} -vu {} {} {} -vh {} -vv {} -vo {} -va {} -vs {} -vl {}",
            self.kind.letter(),
            g(self.vp.x),
            g(self.vp.y),
            g(self.vp.z),
            g(self.vd.x),
            g(self.vd.y),
            g(self.vd.z),
            g(vu.x),
            g(vu.y),
            g(vu.z),
            g(self.vh),
            g(self.vv),
            g(self.vo),
            g(self.va),
            g(self.vs),
            g(self.vl)
        )
    }

    /// Check the view as RADIANCE's `setview` does.
    pub fn validate(&self) -> Result<()> {
        self.frame().map(|_| ())
    }

    /// Validate and precompute the image-plane vectors (RADIANCE's `setview`).
    pub fn frame(&self) -> Result<ViewFrame> {
        let finite = [self.vh, self.vv, self.vo, self.va, self.vs, self.vl].iter().all(|v| v.is_finite())
            && self.vp.is_finite()
            && self.vd.is_finite()
            && self.vu.is_finite();
        if !finite {
            return Err(Error::invalid("view parameters must be finite numbers"));
        }
        if self.vo < -FTINY || self.va < -FTINY || (self.va > FTINY && self.va <= self.vo) {
            return Err(Error::invalid(format!(
                "illegal fore/aft clipping plane (-vo {} -va {})",
                fmt_g6(self.vo),
                fmt_g6(self.va)
            )));
        }
        let vdist = self.vd.length();
        if vdist <= FTINY {
            return Err(Error::invalid("zero view direction (-vd)"));
        }
        let vdir = self.vd / vdist;
        let vup = self.vu.try_normalize().ok_or_else(|| Error::invalid("zero view up vector (-vu)"))?;
        let h = vdir.cross(vup);
        if h.length() <= FTINY {
            return Err(Error::invalid("view up (-vu) parallel to view direction (-vd)"));
        }
        let hvec = h.normalize();
        let vvec = hvec.cross(vdir);
        let ill_h =
            |why: &str| Err(Error::invalid(format!("illegal horizontal view size -vh {} ({why})", fmt_g6(self.vh))));
        let ill_v =
            |why: &str| Err(Error::invalid(format!("illegal vertical view size -vv {} ({why})", fmt_g6(self.vv))));
        if self.vh <= FTINY {
            return ill_h("must be positive");
        }
        if self.vv <= FTINY {
            return ill_v("must be positive");
        }
        let d2r = PI / 360.0; // half-angle in radians per degree
        let (hn, vn) = match self.kind {
            ViewType::Parallel => (self.vh, self.vv),
            ViewType::Perspective => {
                if self.vh >= 180.0 - FTINY {
                    return ill_h("perspective views need -vh < 180");
                }
                if self.vv >= 180.0 - FTINY {
                    return ill_v("perspective views need -vv < 180");
                }
                (2.0 * (self.vh * d2r).tan(), 2.0 * (self.vv * d2r).tan())
            }
            ViewType::Cylindrical => {
                if self.vh > 360.0 + FTINY {
                    return ill_h("cylindrical views need -vh <= 360");
                }
                if self.vv >= 180.0 - FTINY {
                    return ill_v("cylindrical views need -vv < 180");
                }
                (self.vh * (PI / 180.0), 2.0 * (self.vv * d2r).tan())
            }
            ViewType::Angular => {
                if self.vh > 360.0 + FTINY {
                    return ill_h("angular fisheye views need -vh <= 360");
                }
                if self.vv > 360.0 + FTINY {
                    return ill_v("angular fisheye views need -vv <= 360");
                }
                (self.vh * (PI / 180.0), self.vv * (PI / 180.0))
            }
            ViewType::Hemispherical => {
                if self.vh > 180.0 + FTINY {
                    return ill_h("hemispherical fisheye views need -vh <= 180");
                }
                if self.vv > 180.0 + FTINY {
                    return ill_v("hemispherical fisheye views need -vv <= 180");
                }
                (2.0 * (self.vh * d2r).sin(), 2.0 * (self.vv * d2r).sin())
            }
            ViewType::Planisphere => {
                if self.vh >= 360.0 - FTINY {
                    return ill_h("planisphere views need -vh < 360");
                }
                if self.vv >= 360.0 - FTINY {
                    return ill_v("planisphere views need -vv < 360");
                }
                let f = |a: f64| 2.0 * (a * d2r).sin() / (1.0 + (a * d2r).cos());
                (f(self.vh), f(self.vv))
            }
        };
        // RADIANCE scales hvec/vvec by hn/vn except for -vta and -vts (and hvec for -vtc).
        let (hs, vs) = match self.kind {
            ViewType::Angular | ViewType::Planisphere => (hvec, vvec),
            ViewType::Cylindrical => (hvec, vvec * vn),
            _ => (hvec * hn, vvec * vn),
        };
        Ok(ViewFrame { view: *self, vdir, hvec: hs, vvec: vs, hn2: hn * hn, vn2: vn * vn })
    }

    /// RADIANCE's `viewray` at image coordinates x, y ∈ [0, 1] (y = 0 at the bottom):
    /// `(origin, unit direction)`, or `None` outside a fisheye's circle or for an
    /// invalid view. For many rays use [`View::frame`] once and [`ViewFrame::ray`].
    pub fn ray(&self, x: f64, y: f64) -> Option<(DVec3, DVec3)> {
        self.frame().ok()?.ray(x, y)
    }

    /// Solid angle of the image rectangle [x0, x1] × [y0, y1] (image coordinates), as the
    /// spherical quadrilateral spanned by its 4 corner rays (evalglare's
    /// `pict_get_sangle`); 0 if a corner is outside the view or the view is invalid.
    pub fn pixel_solid_angle(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
        match self.frame() {
            Ok(f) => f.pixel_solid_angle(x0, y0, x1, y1),
            Err(_) => 0.0,
        }
    }
}

/// A validated view with its precomputed image-plane vectors (RADIANCE's `VIEW` after
/// `setview`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewFrame {
    pub view: View,
    /// Unit view direction.
    pub vdir: DVec3,
    /// Horizontal image vector (scaled by hn except for -vta, -vts, -vtc).
    pub hvec: DVec3,
    /// Vertical image vector (scaled by vn except for -vta, -vts).
    pub vvec: DVec3,
    /// hn².
    pub hn2: f64,
    /// vn².
    pub vn2: f64,
}

impl ViewFrame {
    /// RADIANCE's `viewray`: see [`View::ray`].
    pub fn ray(&self, x: f64, y: f64) -> Option<(DVec3, DVec3)> {
        let v = &self.view;
        let x = x + v.vs - 0.5;
        let y = y + v.vl - 0.5;
        let (hv, vv, vd) = (self.hvec, self.vvec, self.vdir);
        match v.kind {
            ViewType::Parallel => {
                let orig = v.vp + v.vo * vd + x * hv + y * vv;
                Some((orig, vd))
            }
            ViewType::Perspective => {
                let d = vd + x * hv + y * vv;
                Some((v.vp + v.vo * d, d.normalize()))
            }
            ViewType::Hemispherical => {
                let z = 1.0 - x * x * self.hn2 - y * y * self.vn2;
                if z < 0.0 {
                    return None;
                }
                let d = z.sqrt() * vd + x * hv + y * vv;
                Some((v.vp + v.vo * d, d))
            }
            ViewType::Cylindrical => {
                let a = x * v.vh * (PI / 180.0);
                let d = a.cos() * vd + a.sin() * hv + y * vv;
                Some((v.vp + v.vo * d, d.normalize()))
            }
            ViewType::Angular => {
                let x = x * v.vh / 180.0;
                let y = y * v.vv / 180.0;
                let r2 = x * x + y * y;
                if r2 > 1.0 {
                    return None;
                }
                let r = r2.sqrt();
                let z = (PI * r).cos();
                let s = if r <= FTINY { PI } else { (1.0 - z * z).sqrt() / r };
                let d = z * vd + (x * s) * hv + (y * s) * vv;
                Some((v.vp + v.vo * d, d))
            }
            ViewType::Planisphere => {
                let x = x * self.hn2.sqrt();
                let y = y * self.vn2.sqrt();
                let r2 = x * x + y * y;
                let z = (1.0 - r2) / (1.0 + r2);
                let d = z * vd + (x * (1.0 + z)) * hv + (y * (1.0 + z)) * vv;
                Some((v.vp + v.vo * d, d))
            }
        }
    }

    /// Height/width of the view (RADIANCE's `viewaspect`).
    pub fn aspect(&self) -> f64 {
        (self.vn2 / self.hn2).sqrt()
    }

    /// The picture size rpict makes of a requested `x × y` with square pixels (-pa 1,
    /// RADIANCE's `normaspect`): the longer side is reduced to fit the view's aspect.
    pub fn fit_resolution(&self, x: usize, y: usize) -> (usize, usize) {
        let va = self.aspect();
        let round = |v: f64| ((v + 0.5) as usize).max(1);
        if va * x as f64 > y as f64 { (round(y as f64 / va), y) } else { (x, round(x as f64 * va)) }
    }

    /// Solid angle of the image rectangle [x0, x1] × [y0, y1]: see [`View::pixel_solid_angle`].
    pub fn pixel_solid_angle(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
        let corners = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)];
        let mut dirs = [DVec3::ZERO; 4];
        for (d, &(x, y)) in dirs.iter_mut().zip(corners.iter()) {
            match self.ray(x, y) {
                Some((_, dir)) => *d = dir,
                None => return 0.0,
            }
        }
        if self.view.kind == ViewType::Parallel {
            return 0.0; // all rays parallel: no solid angle
        }
        spherical_polygon_area(&dirs)
    }

    /// Like [`ViewFrame::pixel_solid_angle`], but a rectangle that straddles the edge of
    /// a fisheye's circle is clipped to the circle (edge crossings found by bisection)
    /// instead of counting 0, so that whole-image sums converge to the covered solid
    /// angle. Equals `pixel_solid_angle` for rectangles entirely inside the view.
    /// (evalglare itself uses the unclipped value.)
    pub fn pixel_solid_angle_clipped(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
        if self.view.kind == ViewType::Parallel {
            return 0.0;
        }
        let corners = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)];
        let inside: Vec<bool> = corners.iter().map(|&(x, y)| self.ray(x, y).is_some()).collect();
        if inside.iter().all(|&b| b) {
            return self.pixel_solid_angle(x0, y0, x1, y1);
        }
        let mut poly: Vec<(f64, f64)> = Vec::with_capacity(6);
        for k in 0..4 {
            let (p, q) = (corners[k], corners[(k + 1) % 4]);
            let (pin, qin) = (inside[k], inside[(k + 1) % 4]);
            if pin {
                poly.push(p);
            }
            if pin != qin {
                // bisect for the last inside point on the segment
                let (mut a, mut b) = if pin { (p, q) } else { (q, p) };
                for _ in 0..60 {
                    let m = ((a.0 + b.0) * 0.5, (a.1 + b.1) * 0.5);
                    if self.ray(m.0, m.1).is_some() { a = m } else { b = m }
                }
                poly.push(a);
            }
        }
        let mut dirs: Vec<DVec3> = Vec::with_capacity(poly.len());
        for &(x, y) in &poly {
            if let Some((_, d)) = self.ray(x, y) {
                let d = d.normalize();
                if dirs.last().is_none_or(|l: &DVec3| (*l - d).length_squared() > 1e-24) {
                    dirs.push(d);
                }
            }
        }
        while dirs.len() > 1 && (dirs[0] - dirs[dirs.len() - 1]).length_squared() <= 1e-24 {
            dirs.pop();
        }
        if dirs.len() < 3 {
            return 0.0;
        }
        spherical_polygon_area(&dirs)
    }

    /// Ray through the centre of pixel (i, j) of an xres × yres picture, where j counts
    /// rows from the **top** (the order of [`crate::image::Picture::pixels`]).
    pub fn pixel_ray(&self, i: usize, j: usize, xres: usize, yres: usize) -> Option<(DVec3, DVec3)> {
        let (x, y) = pixel_centre(i, j, xres, yres);
        self.ray(x, y)
    }

    /// Solid angle of pixel (i, j) (j from the top) of an xres × yres picture.
    pub fn pixel_omega(&self, i: usize, j: usize, xres: usize, yres: usize) -> f64 {
        let (x0, x1) = (i as f64 / xres as f64, (i + 1) as f64 / xres as f64);
        let jb = yres - 1 - j;
        let (y0, y1) = (jb as f64 / yres as f64, (jb + 1) as f64 / yres as f64);
        self.pixel_solid_angle(x0, y0, x1, y1)
    }

    /// Clipped solid angle of pixel (i, j) (j from the top): see
    /// [`ViewFrame::pixel_solid_angle_clipped`].
    pub fn pixel_omega_clipped(&self, i: usize, j: usize, xres: usize, yres: usize) -> f64 {
        let (x0, x1) = (i as f64 / xres as f64, (i + 1) as f64 / xres as f64);
        let jb = yres - 1 - j;
        let (y0, y1) = (jb as f64 / yres as f64, (jb + 1) as f64 / yres as f64);
        self.pixel_solid_angle_clipped(x0, y0, x1, y1)
    }
}

/// Area of a spherical polygon with geodesic edges through unit-ish directions `dirs`
/// (in order), as evalglare computes it: with n_i the unit normal of the plane through
/// consecutive corners, area = Σ (π − acos(n_i·n_{i+1})) − (n − 2)π; 0 when degenerate
/// or out of range.
pub fn spherical_polygon_area(dirs: &[DVec3]) -> f64 {
    let n = dirs.len();
    if n < 3 {
        return 0.0;
    }
    let mut normals = Vec::with_capacity(n);
    for i in 0..n {
        let a = dirs[i];
        let c = a.cross(dirs[(i + 1) % n] - a);
        if c.length_squared() == 0.0 {
            return 0.0;
        }
        normals.push(c.normalize());
    }
    let mut ang = 0.0;
    for i in 0..n {
        let c = normals[i].dot(normals[(i + 1) % n]).clamp(-1.0, 1.0);
        ang += PI - c.acos().abs();
    }
    ang -= (n as f64 - 2.0) * PI;
    if !(0.0..=2.0 * PI).contains(&ang) { 0.0 } else { ang }
}

/// Image coordinates of the centre of pixel (i, j), j counted from the top row.
pub fn pixel_centre(i: usize, j: usize, xres: usize, yres: usize) -> (f64, f64) {
    ((i as f64 + 0.5) / xres as f64, ((yres - 1 - j) as f64 + 0.5) / yres as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    fn fisheye(kind: &str) -> ViewFrame {
        let (v, _) = View::parse_args(&args(&format!("-vt{kind} -vh 180 -vv 180"))).unwrap();
        v.frame().unwrap()
    }

    fn sums(f: &ViewFrame, n: usize, clipped: bool) -> (f64, f64) {
        let (mut s, mut sc) = (0.0, 0.0);
        for j in 0..n {
            for i in 0..n {
                let w = if clipped { f.pixel_omega_clipped(i, j, n, n) } else { f.pixel_omega(i, j, n, n) };
                let (_, d) = match f.pixel_ray(i, j, n, n) {
                    Some(r) => r,
                    None if clipped && w > 0.0 => {
                        // centre outside the circle: use the clipped part's boundary
                        s += w;
                        continue;
                    }
                    None => continue,
                };
                // evalglare's valid pixel: ω > 0, and for -vta also dir·vdir ≥ 0
                if w > 0.0 && d.dot(f.vdir) >= 0.0 {
                    s += w;
                    sc += w * d.dot(f.vdir).max(0.0);
                }
            }
        }
        (s, sc)
    }

    #[test]
    fn fisheye_solid_angles() {
        for k in ["a", "h"] {
            let (s, sc) = sums(&fisheye(k), 256, k == "h");
            let rel = (s - 2.0 * PI).abs() / (2.0 * PI);
            assert!(rel < 0.005, "-vt{k}: sum ω = {s}, rel err {rel}");
            {
                let relc = (sc - PI).abs() / PI;
                assert!(relc < 0.005, "-vt{k}: sum cosθ ω = {sc}, rel err {relc}");
            }
        }
    }

    #[test]
    fn central_and_edge_rays() {
        let v = View { vd: DVec3::new(1.0, 2.0, 0.5), ..View::default() };
        let (o, d) = v.ray(0.5, 0.5).unwrap();
        assert!((d - v.vd.normalize()).length() < 1e-12);
        assert_eq!(o, v.vp);
        let h = fisheye("h");
        let (_, d) = h.ray(1.0, 0.5).unwrap();
        assert!(d.dot(h.vdir).abs() < 1e-9, "edge ray of -vth 180 at 90°");
        assert!((d - DVec3::X).length() < 1e-9, "right edge points along vd × vu");
        assert!(h.ray(1.0, 1.0).is_none());
        let a = fisheye("a");
        let (_, d) = a.ray(0.5, 1.0).unwrap();
        assert!((d - DVec3::Z).length() < 1e-9);
    }

    #[test]
    fn g6() {
        assert_eq!(fmt_g6(1.0), "1");
        assert_eq!(fmt_g6(0.5), "0.5");
        assert_eq!(fmt_g6(123456.7), "123457");
        assert_eq!(fmt_g6(1234567.0), "1.23457e+06");
        assert_eq!(fmt_g6(0.0001), "0.0001");
        assert_eq!(fmt_g6(0.00001234), "1.234e-05");
        assert_eq!(fmt_g6(-2.5), "-2.5");
        assert_eq!(fmt_g6(1.0 / 3.0), "0.333333");
    }
}
