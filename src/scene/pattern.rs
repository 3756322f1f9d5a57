//! Patterns: what modifies a material's colour per ray. The two sky functions are native
//! ([`Pattern::Sky`]); `brightfunc`, `colorfunc`, `brightdata` and `colordata` with any `.cal`
//! file are [`CalPattern`]s, evaluated by [`crate::cal`] as RADIANCE's p_func.c and p_data.c do.
//!
//! A pattern sees the ray as a [`PatternContext`]: its direction, the point and the surface's own
//! normal (not turned toward the ray: RADIANCE evaluates patterns before it flips a back face)
//! and the distance travelled. A computation error (sqrt of a negative, division by zero, runaway
//! recursion) leaves the colour unchanged for that ray, as RADIANCE's "compute error" does.

use crate::cal::flat::{FlatCode, FlatError, Flattener};
use crate::cal::{self, CalFile, DataArray, Frame, Program, Root};
use crate::error::{Error, Result};
use crate::sky::SkyFunction;
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// RADIANCE's FHUGE: the distance at which a distant source is met.
const FAR: f32 = 1e10;

/// The ray a pattern is evaluated for.
#[derive(Clone, Copy, Debug)]
pub struct PatternContext {
    /// Unit direction the ray travels in (from the eye or the shaded point toward the surface).
    pub dir: Vec3,
    /// Where it met the surface.
    pub point: Vec3,
    /// The surface's geometric normal, as the surface defines it.
    pub normal: Vec3,
    /// Distance from the ray's origin.
    pub dist: f32,
}

impl PatternContext {
    /// A ray reaching a surface.
    #[inline]
    pub fn hit(dir: Vec3, point: Vec3, normal: Vec3, dist: f32) -> Self {
        PatternContext { dir, point, normal, dist }
    }

    /// A ray reaching a distant source (`source` primitive): met far away, facing the ray.
    #[inline]
    pub fn distant(dir: Vec3) -> Self {
        PatternContext { dir, point: dir * FAR, normal: -dir, dist: FAR }
    }
}

/// A pattern that modifies a material's colour per ray.
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// `brightfunc` with gensky's `skybr skybright.cal` or gendaylit's `skybright perezlum.cal`.
    Sky(SkyFunction),
    /// Any other function or data pattern.
    Cal(Arc<CalPattern>),
}

impl Pattern {
    /// The factor for each colour channel.
    pub fn eval(&self, ctx: &PatternContext) -> DVec3 {
        match self {
            Pattern::Sky(f) => DVec3::splat(f.eval(ctx.dir.as_dvec3())),
            Pattern::Cal(p) => p.eval(ctx),
        }
    }
}

/// Which RADIANCE pattern type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CalKind {
    BrightFunc,
    ColorFunc,
    BrightData,
    ColorData,
}

impl CalKind {
    pub fn from_type(kind: &str) -> Option<CalKind> {
        Some(match kind {
            "brightfunc" => CalKind::BrightFunc,
            "colorfunc" => CalKind::ColorFunc,
            "brightdata" => CalKind::BrightData,
            "colordata" => CalKind::ColorData,
            _ => return None,
        })
    }

    /// (functions or expressions, data files) before the `.cal` file among the string arguments.
    fn layout(self) -> (usize, usize) {
        match self {
            CalKind::BrightFunc => (1, 0),
            CalKind::ColorFunc => (3, 0),
            CalKind::BrightData => (1, 1),
            CalKind::ColorData => (3, 3),
        }
    }

    /// The RADIANCE type's name.
    pub fn type_name(self) -> &'static str {
        match self {
            CalKind::BrightFunc => "brightfunc",
            CalKind::ColorFunc => "colorfunc",
            CalKind::BrightData => "brightdata",
            CalKind::ColorData => "colordata",
        }
    }

    fn usage(self) -> &'static str {
        match self {
            CalKind::BrightFunc => "brightfunc: expression file.cal [transform]",
            CalKind::ColorFunc => "colorfunc: red green blue file.cal [transform]",
            CalKind::BrightData => "brightdata: function data.dat file.cal x1 .. xN [transform]",
            CalKind::ColorData => "colordata: rfunc gfunc bfunc rdata gdata bdata file.cal x1 .. xN [transform]",
        }
    }
}

/// A function or data pattern, linked for evaluation.
pub struct CalPattern {
    pub kind: CalKind,
    /// Roots: brightfunc 1 expression, colorfunc 3; data patterns their N coordinates, then the
    /// function applied to the interpolated value (1 root, or 3 for colordata).
    program: Program,
    /// The data arrays (1, or 3 for colordata), all of `ndim` dimensions.
    data: Vec<Arc<DataArray>>,
    ndim: usize,
    /// What the pattern is made of (type, arguments and the files' checksums): equality and the
    /// cache's scene fingerprint use it.
    identity: String,
}

impl PartialEq for CalPattern {
    fn eq(&self, other: &Self) -> bool {
        self.identity == other.identity
    }
}

impl fmt::Debug for CalPattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CalPattern({})", self.identity)
    }
}

impl CalPattern {
    /// The factor for each channel; 1 where the computation fails (RADIANCE's compute error).
    pub fn eval(&self, ctx: &PatternContext) -> DVec3 {
        self.eval_channels(&self.channels(ctx)).unwrap_or(DVec3::ONE)
    }

    /// The pattern's coordinate frame.
    pub fn frame(&self) -> &Frame {
        &self.program.frame
    }

    /// The modifier's real arguments.
    pub fn args(&self) -> &[f64] {
        self.program.args()
    }

    /// Its data arrays (none for function patterns; 1, or 3 for colordata).
    pub fn data(&self) -> &[Arc<DataArray>] {
        &self.data
    }

    /// The pattern as straight-line code (`cal::flat`) computing what [`CalPattern::eval`] does,
    /// laid out as `eval_channels` evaluates: the data coordinates, the interpolated values,
    /// then the functions.
    pub fn flatten(&self) -> std::result::Result<FlatCode, FlatError> {
        let p = &self.program;
        let mut f = Flattener::new(p);
        match self.kind {
            CalKind::BrightFunc => {
                let out = f.reserve(1)?;
                f.root(0, out, &[])?;
                Ok(f.finish([out; 3]))
            }
            CalKind::ColorFunc => {
                let out = f.reserve(3)?;
                for i in 0..3 {
                    f.root(i, out + i as u16, &[])?;
                }
                Ok(f.finish([out, out + 1, out + 2]))
            }
            CalKind::BrightData | CalKind::ColorData => {
                let coords = f.reserve(self.ndim)?;
                for i in 0..self.ndim {
                    f.root(i, coords + i as u16, &[])?;
                }
                let n = self.data.len();
                let values = f.reserve(n)?;
                for a in 0..n {
                    f.data(values + a as u16, a as u8, coords)?;
                }
                let out = f.reserve(n)?;
                for i in 0..n {
                    let params: Vec<u16> = if n == 1 || p.param_count(self.ndim + i) == 1 {
                        vec![values + i as u16]
                    } else {
                        (values..values + 3).collect()
                    };
                    f.root(self.ndim + i, out + i as u16, &params)?;
                }
                Ok(f.finish(if n == 1 { [out; 3] } else { [out, out + 1, out + 2] }))
            }
        }
    }

    /// The channels a ray gives this pattern.
    pub fn channels(&self, ctx: &PatternContext) -> [f64; cal::program::NCHAN] {
        self.program.frame.channels(
            ctx.dir.as_dvec3().to_array(),
            ctx.normal.as_dvec3().to_array(),
            ctx.point.as_dvec3().to_array(),
            ctx.dist as f64,
        )
    }

    fn eval_channels(&self, ch: &[f64; cal::program::NCHAN]) -> std::result::Result<DVec3, cal::Fault> {
        let p = &self.program;
        match self.kind {
            CalKind::BrightFunc => Ok(DVec3::splat(p.eval(0, ch, &[])?)),
            CalKind::ColorFunc => Ok(DVec3::new(p.eval(0, ch, &[])?, p.eval(1, ch, &[])?, p.eval(2, ch, &[])?)),
            CalKind::BrightData | CalKind::ColorData => {
                let mut pt = [0.0; cal::data::MAX_DIMENSIONS];
                for (i, x) in pt.iter_mut().enumerate().take(self.ndim) {
                    *x = p.eval(i, ch, &[])?;
                }
                let pt = &pt[..self.ndim];
                // Extrapolating huge values can overflow: an error like any other.
                let value = |d: &DataArray| Some(d.value(pt)).filter(|v| v.is_finite()).ok_or(cal::Fault::Domain);
                if self.kind == CalKind::BrightData {
                    let v = value(&self.data[0])?;
                    return Ok(DVec3::splat(p.eval(self.ndim, ch, &[v])?));
                }
                let col = [value(&self.data[0])?, value(&self.data[1])?, value(&self.data[2])?];
                let mut out = [0.0; 3];
                for (i, o) in out.iter_mut().enumerate() {
                    // p_cdata: the red function gets (r, g, b); green and blue their own channel
                    // unless their function takes three arguments.
                    let params: &[f64] = if p.param_count(self.ndim + i) == 1 { &col[i..i + 1] } else { &col };
                    *o = p.eval(self.ndim + i, ch, params)?;
                }
                Ok(DVec3::from_array(out))
            }
        }
    }
}

/// What a `.rad` reader keeps while it reads: files already loaded, by path.
#[derive(Default)]
pub struct PatternFiles {
    cal: HashMap<PathBuf, (Arc<CalFile>, u32)>,
    data: HashMap<PathBuf, (Arc<DataArray>, u32)>,
}

/// RADIANCE's isxfopt: does this string argument start the transform?
fn is_transform_option(s: &str) -> bool {
    matches!(s, "-t" | "-s" | "-i" | "-rx" | "-ry" | "-rz" | "-mx" | "-my" | "-mz")
}

fn invert(xf: &crate::scene::xform::Xf) -> Frame {
    let m = glam::DMat4::from_cols_array_2d(&xf.m).inverse();
    Frame { m: m.to_cols_array_2d(), sca: (1.0 / xf.sca).abs() }
}

impl PatternFiles {
    fn read(path: &Path, what: &str) -> Result<(String, u32)> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("cannot read {what} '{}': {e}", path.display())))?;
        let crc = crc32fast::hash(text.as_bytes());
        Ok((text, crc))
    }

    /// The `.cal` file `name` (None for `.`), with its checksum; `illum.cal` falls back to
    /// Solstice's own when no file is found.
    fn cal_file(&mut self, name: &str, scene_dir: Option<&Path>) -> Result<Option<(Arc<CalFile>, u32)>> {
        if name == "." {
            return Ok(None);
        }
        let Some(path) = cal::find_file(name, scene_dir) else {
            let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
            if base == "illum.cal" {
                let path = PathBuf::from("<built-in illum.cal>");
                if let Some(hit) = self.cal.get(&path) {
                    return Ok(Some(hit.clone()));
                }
                let file = CalFile::parse(cal::library::ILLUM_CAL, "built-in illum.cal")?;
                let entry = (Arc::new(file), crc32fast::hash(cal::library::ILLUM_CAL.as_bytes()));
                self.cal.insert(path, entry.clone());
                return Ok(Some(entry));
            }
            return Err(Error::io(format!("cannot find function file '{name}' ({})", searched(scene_dir))));
        };
        if let Some(hit) = self.cal.get(&path) {
            return Ok(Some(hit.clone()));
        }
        let (text, crc) = Self::read(&path, "function file")?;
        let entry = (Arc::new(CalFile::parse(&text, &path.display().to_string())?), crc);
        self.cal.insert(path, entry.clone());
        Ok(Some(entry))
    }

    fn data_file(&mut self, name: &str, scene_dir: Option<&Path>) -> Result<(Arc<DataArray>, u32)> {
        let path = cal::find_file(name, scene_dir)
            .ok_or_else(|| Error::io(format!("cannot find data file '{name}' ({})", searched(scene_dir))))?;
        if let Some(hit) = self.data.get(&path) {
            return Ok(hit.clone());
        }
        let (text, crc) = Self::read(&path, "data file")?;
        let entry = (Arc::new(DataArray::parse(&text, &path.display().to_string())?), crc);
        self.data.insert(path, entry.clone());
        Ok(entry)
    }
}

fn searched(scene_dir: Option<&Path>) -> String {
    let folders: Vec<String> = cal::search_folders(scene_dir).iter().map(|f| f.display().to_string()).collect();
    format!("looked in {}", folders.join(", "))
}

/// Build a `brightfunc`/`colorfunc`/`brightdata`/`colordata` pattern from its arguments; `what`
/// names the primitive in messages, `warnings` collects what RADIANCE would skip silently.
pub fn cal_pattern(
    kind: CalKind,
    what: &str,
    strings: &[String],
    reals: &[f64],
    scene_dir: Option<&Path>,
    files: &mut PatternFiles,
    warnings: &mut Vec<String>,
) -> Result<CalPattern> {
    let (nfunc, ndata) = kind.layout();
    let file_at = nfunc + ndata;
    let needed = file_at + 1 + usize::from(ndata > 0);
    if strings.len() < needed {
        return Err(Error::parse(format!(
            "{what}: needs at least {needed} string arguments ({}), got {}",
            kind.usage(),
            strings.len()
        )));
    }
    let cal = files
        .cal_file(&strings[file_at], scene_dir)
        .map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
    let mut identity = format!("{kind:?} {strings:?} {reals:?}");
    if let Some((_, crc)) = &cal {
        identity += &format!(" cal={crc:08x}");
    }
    let mut data = Vec::new();
    for name in &strings[nfunc..file_at] {
        let (d, crc) =
            files.data_file(name, scene_dir).map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
        identity += &format!(" data={crc:08x}");
        data.push(d);
    }
    let ndim = data.first().map_or(0, |d| d.dimensions());
    if data.iter().any(|d| d.dimensions() != ndim) {
        return Err(Error::parse(format!("{what}: its data files have different numbers of dimensions")));
    }
    // The coordinates of data patterns follow the file; then (after any strings RADIANCE skips)
    // the transform.
    let coords_at = file_at + 1;
    if strings.len() < coords_at + ndim {
        return Err(Error::parse(format!(
            "{what}: the data has {ndim} dimensions but {} coordinate expressions follow the file ({})",
            strings.len() - coords_at,
            kind.usage()
        )));
    }
    let mut xf_at = coords_at + ndim;
    while xf_at < strings.len() && !is_transform_option(&strings[xf_at]) {
        warnings.push(format!("{what}: string argument '{}' ignored (as RADIANCE ignores it)", strings[xf_at]));
        xf_at += 1;
    }
    let frame = if xf_at < strings.len() {
        let (xf, used) = crate::scene::xform::parse_xf(&strings[xf_at..]);
        if used != strings.len() - xf_at {
            return Err(Error::parse(format!(
                "{what}: bad transform at '{}' (expected -t x y z, -rx/-ry/-rz deg, -s f, -mx/-my/-mz, -i n)",
                strings[xf_at + used]
            )));
        }
        invert(&xf)
    } else {
        Frame::IDENTITY
    };
    let mut roots = Vec::new();
    let expression =
        |k: usize| Root::expression(&strings[k], &format!("{what} string argument {} '{}'", k + 1, strings[k]));
    match kind {
        CalKind::BrightFunc | CalKind::ColorFunc => {
            for k in 0..nfunc {
                roots.push(expression(k)?);
            }
        }
        CalKind::BrightData | CalKind::ColorData => {
            for k in coords_at..coords_at + ndim {
                roots.push(expression(k)?);
            }
            for (i, name) in strings[..nfunc].iter().enumerate() {
                let takes =
                    cal.as_ref().and_then(|(f, _)| f.params(name)).or_else(|| cal::program::standard().params(name));
                let n = if kind == CalKind::ColorData && (i == 0 || takes.is_some_and(|n| n >= 3)) { 3 } else { 1 };
                roots.push(Root::call(name, n, &format!("{what} function '{name}'")));
            }
        }
    }
    let program = Program::link(cal.as_ref().map(|(f, _)| f.as_ref()), &roots, reals, frame)
        .map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
    let pattern = CalPattern { kind, program, data, ndim, identity };
    probe(&pattern, what)?;
    Ok(pattern)
}

/// Evaluate once for a few rays, so that a definition that recurses without end is refused when
/// the scene is read rather than ignored ray by ray.
fn probe(p: &CalPattern, what: &str) -> Result<()> {
    for dir in [Vec3::Z, -Vec3::Z, Vec3::X, Vec3::new(0.6, 0.0, 0.8)] {
        let ctx = PatternContext::hit(dir, Vec3::ZERO, -dir, 1.0);
        let ch = p.program.frame.channels(
            ctx.dir.as_dvec3().to_array(),
            ctx.normal.as_dvec3().to_array(),
            ctx.point.as_dvec3().to_array(),
            1.0,
        );
        match p.eval_channels(&ch) {
            Err(cal::Fault::Depth) => {
                return Err(Error::parse(format!(
                    "{what}: evaluation recurses more than {} levels deep (a definition that calls itself without end?)",
                    cal::program::MAX_STACK
                )));
            }
            Err(cal::Fault::Argument) => {
                return Err(Error::parse(format!(
                    "{what}: its expressions read a real argument (arg(n), An) beyond the {} it has",
                    p.program.arg_count()
                )));
            }
            Err(cal::Fault::Steps) => {
                return Err(Error::parse(format!(
                    "{what}: one evaluation takes more than {} calls (runaway recursion?)",
                    cal::program::MAX_STEPS
                )));
            }
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A pattern as a scene file's primitive would make it, its files found in `dir` (relative
    /// to the crate).
    pub(crate) fn pattern(kind: &str, strings: &str, reals: &[f64], dir: &str) -> CalPattern {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let strings: Vec<String> = strings.split_whitespace().map(String::from).collect();
        let kind = CalKind::from_type(kind).unwrap();
        cal_pattern(kind, "test", &strings, reals, Some(&dir), &mut PatternFiles::default(), &mut Vec::new()).unwrap()
    }

    /// Directions, points and normals spread over the sphere (fixed sequence).
    fn rays() -> Vec<PatternContext> {
        let mut out = Vec::new();
        let mut u = 0.123_f64;
        let mut next = || {
            u = (u * 7919.0 + 0.618).fract();
            u as f32
        };
        for _ in 0..400 {
            let mut v = || glam::Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 1.0);
            let (d, p, n) = (v().normalize_or(Vec3::Z), v() * 4.0, v().normalize_or(Vec3::X));
            out.push(PatternContext::hit(d, p, n, 1.0 + 3.0 * next()));
        }
        out
    }

    /// The flattened code gives exactly the tree walk's values and faults (both in f64).
    fn same_as_tree(p: &CalPattern) -> usize {
        let code = p.flatten().unwrap();
        let data: Vec<&DataArray> = p.data.iter().map(|d| d.as_ref()).collect();
        let mut faults = 0;
        for ctx in rays() {
            let ch = p.channels(&ctx);
            let tree = p.eval_channels(&ch);
            let flat = code.eval(&ch, p.args(), &data).map(DVec3::from_array);
            assert_eq!(tree, flat, "{p:?} at {ctx:?}");
            faults += tree.is_err() as usize;
        }
        faults
    }

    #[test]
    fn flattened_patterns_match_the_tree_walk() {
        // Data with an uneven dimension, a transform and a file function of the real arguments.
        same_as_tree(&pattern(
            "brightdata",
            "boost lamp.dat lamp.cal lamp_alt lamp_azi -rz 90",
            &[1.5],
            "tests/data/cal",
        ));
        // mkillum's distribution through the built-in illum.cal.
        same_as_tree(&pattern(
            "brightdata",
            "noneg illum_sun_dist.dat illum.cal il_alth il_azih",
            &[1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0],
            "tests/data/illum",
        ));
        same_as_tree(&pattern(
            "brightfunc",
            "if(Dz-.75,1,.5+.5*cos(40*(acos(Dz)-acos(.75)))) .",
            &[],
            "tests/data/cal",
        ));
        // Three channels: select with a ray-dependent index, min/max folds, atan2, a ray-dependent
        // arg(n), sqrt's domain faults on some rays.
        let faults = same_as_tree(&pattern(
            "colorfunc",
            "select(floor(1+3*abs(Dx)),A1,A2,A3,A4)+sqrt(Px) max(Dx,Dy,Dz,-1)*arg(1+floor(2*abs(Nz))) atan2(Py,Px)+min(T,2,Rdot)+Ts . -s 2 -t 1 0 0",
            &[0.5, 2.0, 3.0, 4.0],
            "tests/data/cal",
        ));
        assert!(faults > 50 && faults < 350, "sqrt(Px) faults on about half the rays: {faults}");
        // colordata: three arrays, the red function of all three values.
        same_as_tree(&pattern(
            "colordata",
            "boost boost boost lamp.dat lamp.dat lamp.dat lamp.cal lamp_alt lamp_azi",
            &[2.0],
            "tests/data/cal",
        ));
    }

    #[test]
    fn recursion_is_not_flattened() {
        let dir = std::env::temp_dir().join(format!("solstice-flat-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("fact.cal"), "fact(n) = if(n - 1.5, n*fact(n-1), 1);\nv = fact(3+floor(2*abs(Dz)));\n")
            .unwrap();
        let p = pattern("brightfunc", "v fact.cal", &[], dir.to_str().unwrap());
        assert_eq!(p.flatten(), Err(FlatError::Recursive));
        // The CPU engine still evaluates it: 5! straight up.
        let v = p.eval(&PatternContext::hit(Vec3::Z, Vec3::ZERO, -Vec3::Z, 1.0)).x;
        assert_eq!(v, 120.0);
        std::fs::remove_dir_all(&dir).ok();
    }
}
