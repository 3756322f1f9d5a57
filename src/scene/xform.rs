//! `!` commands of RADIANCE scene files evaluated natively: `xform` (after RADIANCE's xform.c and
//! xf.c: `-t`, `-rx/-ry/-rz`, `-s`, `-mx/-my/-mz`, `-i N`, `-a N` arrays, `-n` prefixes, `-m`, `-I`,
//! `-e`/`-c`), `genbox`, `genprism`, `gensky` and `gendaylit`. Each gives the RADIANCE text the real
//! program prints (xform: the same primitives and `%18.12g` numbers; comments are not copied).
//! A pipeline whose later stages are `xform`s without files (`!genbox m b 1 1 1 | xform -rz 90`)
//! gives what the shell's pipe gives; any other stage after a `|` is refused.
//!
//! Files named by `xform` are found relative to the file that names them (xform changes to a file's
//! directory before it runs that file's commands). Commands are always expanded (`-c` only changes how
//! RADIANCE's xform prints them, not the scene). Guards: nesting deeper than [`MAX_DEPTH`], arrays of
//! more than [`MAX_ARRAY`] copies, more than [`MAX_GENERATED`] primitives generated in one scene,
//! curved surfaces that the reader could not tessellate within its triangle budget, and a file
//! that includes itself (directly or through others) are refused with a message, while the text
//! is generated. Array copies reuse what the copy before them computed: the parsed input text and
//! the `-i` products ([`PowerMemo`]), so an array costs what its output costs.

use super::generators::{c_g, genbox, genprism, push_c_g, put_word};
use super::rad::{Item, Lexer, Primitive, Token, read_primitive};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Deepest nesting of commands (a command's output or file running further commands).
pub const MAX_DEPTH: usize = 64;
/// Most copies one `xform` may make (the product of its nested `-a` counts).
pub const MAX_ARRAY: u64 = 100_000;
/// Most primitives (and array repetitions) commands may generate while one scene is read.
pub const MAX_GENERATED: usize = 1_000_000;
/// The most triangles the reader tessellates curved surfaces into (at its coarsest).
const MAX_CURVED_TRIANGLES: usize = 4 * super::rad::CURVED_TRIANGLE_BUDGET;

/// A 4×4 transform in RADIANCE's convention (row vectors: p' = p·M) and its scale (negative when mirrored).
#[derive(Clone, Copy, Debug)]
pub struct Xf {
    pub m: [[f64; 4]; 4],
    pub sca: f64,
}

const IDENT: [[f64; 4]; 4] = [[1., 0., 0., 0.], [0., 1., 0., 0.], [0., 0., 1., 0.], [0., 0., 0., 1.]];

/// RADIANCE's multmat4: a·b, summed in its order.
fn mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
        }
    }
    r
}

impl Xf {
    /// multv3: a direction (no translation).
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        [
            v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0],
            v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1],
            v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2],
        ]
    }

    /// multp3: a point.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        let v = self.vector(p);
        [v[0] + self.m[3][0], v[1] + self.m[3][1], v[2] + self.m[3][2]]
    }
}

fn is_float(s: &str) -> bool {
    s.parse::<f64>().is_ok_and(f64::is_finite)
}

/// RADIANCE's `xf`: the transform given by the leading options of `av`, and how many words it used.
pub fn parse_xf(av: &[String]) -> (Xf, usize) {
    parse_xf_memo(av, &mut PowerMemo::default())
}

/// Repeated products `ret·X·X·…` that `xf` computed for earlier words, so that copy `i` of an
/// `xform -a N` array (whose words say `-i i`) extends copy `i − 1`'s product by one factor
/// instead of multiplying `i` times: the same products in the same order (bit-identical to
/// xform's), but N multiplications for the array instead of N²/2 (an `-a 100000` took minutes).
#[derive(Default)]
pub struct PowerMemo {
    /// (start, factor, factor's scale) → (factors applied, product): a few segments, most recent last.
    entries: Vec<(PowerKey, i64, Xf)>,
}

type PowerKey = ([u64; 16], [u64; 16], u64, u64);

const MEMO_ENTRIES: usize = 8;

fn bits(m: &[[f64; 4]; 4]) -> [u64; 16] {
    std::array::from_fn(|k| m[k / 4][k % 4].to_bits())
}

impl PowerMemo {
    /// `start · factor^count` (each step `mul(ret, factor)`, scale times `sca` each step).
    fn power(&mut self, start: Xf, factor: &[[f64; 4]; 4], sca: f64, count: i64) -> Xf {
        let key = (bits(&start.m), bits(factor), start.sca.to_bits(), sca.to_bits());
        let (mut done, mut ret) = (0, start);
        if let Some(k) = self.entries.iter().position(|(kk, n, _)| *kk == key && *n <= count) {
            let (_, n, x) = self.entries.remove(k);
            (done, ret) = (n, x);
        }
        if count - done > MAX_ARRAY as i64 {
            // A count no array makes (`-i 1000000000` by hand): by squaring, within rounding of xform's.
            let (mut base, mut left) = ((*factor, sca), count - done);
            while left > 0 {
                if left & 1 == 1 {
                    ret.m = mul(&ret.m, &base.0);
                    ret.sca *= base.1;
                }
                base = (mul(&base.0, &base.0), base.1 * base.1);
                left >>= 1;
            }
            done = count;
        }
        while done < count {
            ret.m = mul(&ret.m, factor);
            ret.sca *= sca;
            done += 1;
        }
        if count > 1 {
            if self.entries.len() >= MEMO_ENTRIES {
                self.entries.remove(0);
            }
            self.entries.push((key, count, ret));
        }
        ret
    }
}

/// [`parse_xf`] with the repeated products of `memo` reused.
pub fn parse_xf_memo(av: &[String], memo: &mut PowerMemo) -> (Xf, usize) {
    let mut ret = Xf { m: IDENT, sca: 1.0 };
    let mut icnt: i64 = 1;
    let mut xfmat = IDENT;
    let mut xfsca = 1.0;
    let f = |s: &String| s.parse::<f64>().unwrap_or(0.0);
    let d2r = |a: f64| (std::f64::consts::PI / 180.0) * a;
    let mut i = 0;
    // `checkarg`: the option is exactly `len` characters and followed by `kinds` valid numbers.
    let ok = |i: usize, len: usize, kinds: &str| -> bool {
        av[i].len() == len
            && av.len() > i + kinds.len()
            && kinds.chars().enumerate().all(|(k, c)| {
                let w = &av[i + 1 + k];
                if c == 'i' { w.parse::<i64>().is_ok() } else { is_float(w) }
            })
    };
    while i < av.len() && av[i].starts_with('-') {
        let mut m4 = IDENT;
        let b = av[i].as_bytes();
        match b.get(1) {
            Some(b't') => {
                if !ok(i, 2, "fff") {
                    break;
                }
                m4[3] = [f(&av[i + 1]), f(&av[i + 2]), f(&av[i + 3]), 1.0];
                i += 3;
            }
            Some(b'r') => {
                if !matches!(b.get(2), Some(b'x' | b'y' | b'z')) || !ok(i, 3, "f") {
                    break;
                }
                let t = d2r(f(&av[i + 1]));
                i += 1;
                let (c, s) = (t.cos(), t.sin());
                match b[2] {
                    b'x' => {
                        m4[1][1] = c;
                        m4[2][2] = c;
                        m4[1][2] = s;
                        m4[2][1] = -s;
                    }
                    b'y' => {
                        m4[0][0] = c;
                        m4[2][2] = c;
                        m4[2][0] = s;
                        m4[0][2] = -s;
                    }
                    _ => {
                        m4[0][0] = c;
                        m4[1][1] = c;
                        m4[0][1] = s;
                        m4[1][0] = -s;
                    }
                }
            }
            Some(b's') => {
                if !ok(i, 2, "f") {
                    break;
                }
                let d = f(&av[i + 1]);
                if d == 0.0 {
                    break;
                }
                i += 1;
                xfsca *= d;
                m4[0][0] = d;
                m4[1][1] = d;
                m4[2][2] = d;
            }
            Some(b'm') => {
                let k = match b.get(2) {
                    Some(b'x') => 0,
                    Some(b'y') => 1,
                    Some(b'z') => 2,
                    _ => break,
                };
                if av[i].len() != 3 {
                    break;
                }
                xfsca *= -1.0;
                m4[k][k] = -1.0;
            }
            Some(b'i') => {
                if !ok(i, 2, "i") {
                    break;
                }
                ret = memo.power(ret, &xfmat, xfsca, icnt);
                icnt = av[i + 1].parse().unwrap_or(0);
                i += 2;
                xfmat = IDENT;
                xfsca = 1.0;
                continue;
            }
            _ => break,
        }
        xfmat = mul(&xfmat, &m4);
        i += 1;
    }
    (memo.power(ret, &xfmat, xfsca, icnt), i)
}

/// One `xform` invocation's settings (what xform.c keeps in globals).
struct XfState {
    tot: Xf,
    reverse: bool,
    invert: bool,
    newmod: Option<String>,
    prefix: Option<String>,
    /// The transform words (`xav[xfa..xac]`), appended to patterns' string arguments.
    xf_words: Vec<String>,
}

/// Surface types (the rest are modifiers), as RADIANCE's otypes.
fn is_surface(kind: &str) -> bool {
    matches!(
        kind,
        "source"
            | "sphere"
            | "bubble"
            | "polygon"
            | "cone"
            | "cup"
            | "cylinder"
            | "tube"
            | "ring"
            | "instance"
            | "mesh"
    )
}

fn is_modifier(kind: &str) -> bool {
    matches!(
        kind,
        "plastic"
            | "metal"
            | "trans"
            | "glass"
            | "mirror"
            | "light"
            | "glow"
            | "illum"
            | "spotlight"
            | "dielectric"
            | "interface"
            | "mist"
            | "prism1"
            | "prism2"
            | "plastic2"
            | "metal2"
            | "trans2"
            | "antimatter"
            | "BRTDfunc"
            | "plasfunc"
            | "metfunc"
            | "transfunc"
            | "plasdata"
            | "metdata"
            | "transdata"
            | "BSDF"
            | "aBSDF"
            | "ashik2"
            | "WGMDfunc"
            | "texfunc"
            | "texdata"
            | "colorfunc"
            | "brightfunc"
            | "colordata"
            | "brightdata"
            | "colorpict"
            | "colortext"
            | "brighttext"
            | "specfunc"
            | "specdata"
            | "specpict"
            | "mixfunc"
            | "mixdata"
            | "mixpict"
            | "mixtext"
            | "alias"
    )
}

/// Types whose string arguments get the transform appended (functions and their files).
fn has_func(kind: &str) -> bool {
    matches!(
        kind,
        "plasfunc"
            | "metfunc"
            | "transfunc"
            | "BRTDfunc"
            | "plasdata"
            | "metdata"
            | "transdata"
            | "prism1"
            | "prism2"
            | "texfunc"
            | "texdata"
            | "colorfunc"
            | "brightfunc"
            | "colordata"
            | "brightdata"
            | "colorpict"
            | "mixfunc"
            | "mixdata"
            | "mixpict"
            | "BSDF"
            | "aBSDF"
            | "WGMDfunc"
            | "specfunc"
            | "specdata"
            | "specpict"
            | "instance"
            | "mesh"
    )
}

/// The surface type xform -I turns each into.
fn inverse_type(kind: &str) -> &str {
    match kind {
        "cone" => "cup",
        "cup" => "cone",
        "sphere" => "bubble",
        "bubble" => "sphere",
        "cylinder" => "tube",
        "tube" => "cylinder",
        k => k,
    }
}

fn g18(x: f64) -> String {
    c_g(x, 18, 12)
}

/// " x y z\n" as xform prints a point or direction.
fn line3(out: &mut String, v: [f64; 3]) {
    for x in v {
        out.push(' ');
        push_c_g(out, x, 18, 12);
    }
    out.push('\n');
}

fn g12(x: f64) -> String {
    c_g(x, 12, 6)
}

fn strings_line(strings: &[String]) -> String {
    let mut s = strings.len().to_string();
    for w in strings {
        s.push(' ');
        s.push_str(&put_word(w));
    }
    s.push('\n');
    s
}

fn v3(r: &[f64], i: usize) -> [f64; 3] {
    [r[i], r[i + 1], r[i + 2]]
}

/// xform.c's xfobject and the per-type functions: one transformed primitive, as text.
fn emit(p: &Primitive, st: &XfState, out: &mut String) -> Result<()> {
    let kind = p.kind.as_str();
    let surface = is_surface(kind);
    if !surface && !is_modifier(kind) {
        return Err(Error::parse(format!("xform: unknown object type '{kind}'")));
    }
    let bad = || Error::parse(format!("xform: bad {kind} '{}'", p.name));
    out.push('\n');
    if surface {
        out.push_str(&put_word(st.newmod.as_deref().unwrap_or(&p.modifier)));
        out.push(' ');
        out.push_str(if st.invert { inverse_type(kind) } else { kind });
        out.push(' ');
        match &st.prefix {
            Some(pre) => out.push_str(&put_word(&format!("{pre}.{}", p.name))),
            None => out.push_str(&put_word(&p.name)),
        }
    } else {
        out.push_str(&put_word(&p.modifier));
        out.push_str(&format!(" {kind} "));
        out.push_str(&put_word(&p.name));
    }
    out.push('\n');
    let r = &p.reals;
    let tot = &st.tot;
    let sca = tot.sca;
    let no_strings = p.strings.is_empty();
    match kind {
        "alias" => out.push_str(&format!("\t{}\n", p.strings.first().map(String::as_str).unwrap_or(""))),
        "source" => {
            if !no_strings || r.len() != 4 {
                return Err(bad());
            }
            let d = tot.vector(v3(r, 0));
            out.push_str(&format!("0\n0\n4 {} {} {} {}\n", g18(d[0]), g18(d[1]), g18(d[2]), g18(r[3])));
        }
        "sphere" | "bubble" => {
            if !no_strings || r.len() != 4 {
                return Err(bad());
            }
            let c = tot.point(v3(r, 0));
            out.push_str(&format!("0\n0\n4 {} {} {} {}\n", g18(c[0]), g18(c[1]), g18(c[2]), g18(r[3] * sca)));
        }
        "polygon" => {
            if !no_strings || !r.len().is_multiple_of(3) {
                return Err(bad());
            }
            let n = r.len();
            out.push_str(&format!("0\n0\n{n}\n"));
            for i in (0..n).step_by(3) {
                let at = if st.reverse { n - i - 3 } else { i };
                line3(out, tot.point(v3(r, at)));
            }
        }
        "cone" | "cup" | "cylinder" | "tube" => {
            let cone = kind == "cone" || kind == "cup";
            if !no_strings || r.len() != if cone { 8 } else { 7 } {
                return Err(bad());
            }
            out.push_str(if cone { "0\n0\n8\n" } else { "0\n0\n7\n" });
            line3(out, tot.point(v3(r, 0)));
            line3(out, tot.point(v3(r, 3)));
            if cone {
                out.push_str(&format!(" {} {}\n", g18(r[6] * sca), g18(r[7] * sca)));
            } else {
                out.push_str(&format!(" {}\n", g18(r[6] * sca)));
            }
        }
        "ring" => {
            if !no_strings || r.len() != 8 {
                return Err(bad());
            }
            out.push_str("0\n0\n8\n");
            line3(out, tot.point(v3(r, 0)));
            let mut d = tot.vector(v3(r, 3));
            if st.invert {
                d = [-d[0], -d[1], -d[2]];
            }
            line3(out, d);
            out.push_str(&format!(" {} {}\n", g18(r[6] * sca), g18(r[7] * sca)));
        }
        "glow" => {
            if !no_strings || r.len() != 4 {
                return Err(bad());
            }
            out.push_str(&format!("0\n0\n4 {} {} {} {}\n", g18(r[0]), g18(r[1]), g18(r[2]), g18(r[3] * sca)));
        }
        "spotlight" => {
            if !no_strings || r.len() != 7 {
                return Err(bad());
            }
            out.push_str(&format!("0\n0\n7 {} {} {} {}\n", g18(r[0]), g18(r[1]), g18(r[2]), g18(r[3])));
            let d = tot.vector(v3(r, 4));
            out.push_str(&format!("\t{} {} {}\n", g18(d[0]), g18(d[1]), g18(d[2])));
        }
        "dielectric" => {
            if !no_strings || r.len() != 5 {
                return Err(bad());
            }
            let t = |x: f64| g12(x.powf(1.0 / sca));
            out.push_str(&format!("0\n0\n5 {} {} {} {} {}\n", t(r[0]), t(r[1]), t(r[2]), g12(r[3]), g12(r[4])));
        }
        "interface" => {
            if !no_strings || r.len() != 8 {
                return Err(bad());
            }
            let t = |x: f64| g12(x.powf(1.0 / sca));
            out.push_str(&format!("0\n0\n8\n{} {} {} {}\n", t(r[0]), t(r[1]), t(r[2]), g12(r[3])));
            out.push_str(&format!("{} {} {} {}\n", t(r[4]), t(r[5]), t(r[6]), g12(r[7])));
        }
        "mist" => {
            if r.len() > 7 {
                return Err(bad());
            }
            out.push_str(&p.strings.len().to_string());
            for s in &p.strings {
                out.push(' ');
                match &st.prefix {
                    None => out.push_str(s),
                    Some(pre) => {
                        let parts: Vec<String> = s.split_inclusive('>').map(|seg| format!("{pre}.{seg}")).collect();
                        out.push_str(&parts.concat());
                    }
                }
            }
            out.push_str(&format!("\n0\n{}", r.len()));
            if r.len() > 2 {
                out.push_str(&format!(" {} {} {}", g12(r[0] / sca), g12(r[1] / sca), g12(r[2] / sca)));
            }
            for &x in r.iter().skip(3) {
                out.push_str(&format!(" {}", g12(x)));
            }
            out.push('\n');
        }
        "colortext" | "brighttext" | "mixtext" => {
            if r.len() < 9 {
                return Err(bad());
            }
            out.push_str(&strings_line(&p.strings));
            out.push_str(&format!("0\n{}\n", r.len()));
            let a = tot.point(v3(r, 0));
            line3(out, a);
            line3(out, tot.vector(v3(r, 3)));
            let d = tot.vector(v3(r, 6));
            out.push_str(&format!(" {} {} {}", g18(d[0]), g18(d[1]), g18(d[2])));
            for (i, &x) in r.iter().enumerate().skip(9) {
                if i % 3 == 0 {
                    out.push('\n');
                }
                out.push_str(&format!(" {}", g18(x)));
            }
            out.push('\n');
        }
        k if has_func(k) => {
            // addxform: the transform words go to the string arguments (with `-i 1` first unless they start with -i).
            let reset = !st.xf_words.is_empty() && st.xf_words[0] != "-i";
            let n = p.strings.len() + if reset { 2 } else { 0 } + st.xf_words.len();
            out.push_str(&n.to_string());
            for w in &p.strings {
                out.push(' ');
                out.push_str(&put_word(w));
            }
            if reset {
                out.push_str(" -i 1");
            }
            for w in &st.xf_words {
                out.push(' ');
                out.push_str(w);
            }
            out.push('\n');
            default_numbers(r, out);
        }
        _ => {
            out.push_str(&strings_line(&p.strings));
            default_numbers(r, out);
        }
    }
    Ok(())
}

fn default_numbers(r: &[f64], out: &mut String) {
    out.push_str("0\n");
    out.push_str(&r.len().to_string());
    for &x in r {
        out.push(' ');
        push_c_g(out, x, 18, 12);
    }
    out.push('\n');
}

/// Splits a command line into pipeline stages (at unquoted `|`) of words, as the shell would for
/// simple commands ('…' and "…" quoting).
fn split_pipeline(command: &str) -> Result<Vec<Vec<String>>> {
    let mut stages = Vec::new();
    let mut words = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    let mut quote: Option<char> = None;
    for c in command.chars() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => cur.push(c),
            None if c == '"' || c == '\'' => {
                quote = Some(c);
                in_word = true;
            }
            None if c.is_whitespace() || c == '|' => {
                if in_word {
                    words.push(std::mem::take(&mut cur));
                    in_word = false;
                }
                if c == '|' {
                    if words.is_empty() {
                        return Err(Error::parse(format!("empty pipeline stage in '!{}'", command.trim())));
                    }
                    stages.push(std::mem::take(&mut words));
                }
            }
            None if matches!(c, '<' | '>' | ';' | '&' | '`' | '$') => {
                return Err(Error::unsupported(format!(
                    "shell syntax '{c}' in '!{}' is not supported (only generator commands, piped into xform, are evaluated)",
                    command.trim()
                )));
            }
            None => {
                cur.push(c);
                in_word = true;
            }
        }
    }
    if quote.is_some() {
        return Err(Error::parse(format!("unterminated quote in '!{}'", command.trim())));
    }
    if in_word {
        words.push(cur);
    }
    if words.is_empty() && !stages.is_empty() {
        return Err(Error::parse(format!("empty pipeline stage in '!{}'", command.trim())));
    }
    stages.push(words);
    Ok(stages)
}

/// A command's program name without its folder and `.exe`.
fn program_name(word: &str) -> String {
    let base = word.rsplit(['/', '\\']).next().unwrap_or(word);
    base.strip_suffix(".exe").unwrap_or(base).to_string()
}

/// Evaluates `!` commands for one scene read, keeping the guards' counts.
#[derive(Default)]
pub struct Expander {
    depth: usize,
    files: Vec<PathBuf>,
    generated: usize,
    /// Products of `-i` counts kept from one array copy to the next.
    powers: PowerMemo,
    /// Texts that array copies transform again, parsed once (text, its items).
    parsed_texts: Vec<(String, Rc<Vec<Parsed>>)>,
    /// Whether the stage being run is the last of a top-level command (its output is the scene's).
    final_stage: bool,
    /// Fewest triangles the curved surfaces generated so far tessellate into (8 segments a circle).
    curved_triangles: usize,
    /// Whether the error being passed up already names the file:line it happened at.
    located: bool,
}

impl Expander {
    pub fn new() -> Self {
        Self::default()
    }

    /// Note the top-level file being read, so that a file it includes cannot include it again.
    pub fn enter_file(&mut self, path: &Path) {
        self.files.push(path.canonicalize().unwrap_or_else(|_| path.to_path_buf()));
    }

    /// Evaluate the command line `command` (without its `!`) run in directory `dir`: RADIANCE text
    /// with no further commands in it. Messages of nested files name their own file:line; the caller
    /// prefixes its own location.
    ///
    /// A pipeline `first | xform … | xform …` runs its first stage as a command of its own and
    /// each later stage, which must be an `xform` without files, on the previous stage's output
    /// (xform's standard input).
    pub fn command(&mut self, command: &str, dir: &Path) -> Result<String> {
        let stages = split_pipeline(command)?;
        let top = self.depth == 0;
        self.final_stage = top && stages.len() == 1;
        let mut text = self.stage(&stages[0], dir, None)?;
        for (k, words) in stages.iter().enumerate().skip(1) {
            if top {
                self.final_stage = k + 1 == stages.len();
            }
            let what = format!("pipeline stage {} '{}'", k + 1, words.join(" "));
            if program_name(&words[0]) != "xform" {
                return Err(Error::unsupported(format!(
                    "{what}: only xform can read a previous stage's output (one command, or one piped into xform, is evaluated)"
                )));
            }
            text = self
                .stage(words, dir, Some(&text))
                .map_err(|e| Error::new(e.kind, format!("{what}: {}", e.message)))?;
        }
        Ok(text)
    }

    /// One command (a pipeline's stage): `input` is its standard input, for xform only.
    fn stage(&mut self, words: &[String], dir: &Path, input: Option<&str>) -> Result<String> {
        let Some(program) = words.first() else {
            return Err(Error::parse("empty '!' command"));
        };
        let base = program_name(program);
        if self.depth == 0 {
            self.located = false;
        }
        if self.depth >= MAX_DEPTH {
            return Err(Error::unsupported(format!(
                "'!{base}': commands nested more than {MAX_DEPTH} levels deep are refused"
            )));
        }
        self.depth += 1;
        let result = self.run(&base, words, dir, input);
        self.depth -= 1;
        result
    }

    fn run(&mut self, program: &str, words: &[String], dir: &Path, input: Option<&str>) -> Result<String> {
        let args: Vec<&str> = words[1..].iter().map(String::as_str).collect();
        let text = match program {
            "gensky" | "gendaylit" => crate::sky::run_sky_command(program, &words[1..]).map_err(Error::parse)?.to_rad(),
            "genbox" => genbox(&args)?,
            "genprism" => genprism(&args, dir)?,
            "xform" => {
                let mut argv = words.to_vec();
                argv[0] = "xform".into();
                let mut out = String::new();
                self.xform_main(&argv, dir, &mut out, 1, input)?;
                out
            }
            other => {
                return Err(Error::unsupported(format!(
                    "command '!{other}' is not supported (!xform, !genbox, !genprism, !gensky and !gendaylit are evaluated)"
                )));
            }
        };
        if program != "xform" {
            self.count(text.matches("\n\n").count())?;
        }
        Ok(text)
    }

    /// Refuses, while it is being generated, a scene whose curved surfaces the reader would refuse
    /// (`rad.rs`'s budget, at its coarsest tessellation) instead of after seconds of generating it.
    fn count_triangles(&mut self, kind: &str) -> Result<()> {
        self.curved_triangles += match kind {
            "sphere" | "bubble" => 2 * 8 * 4,
            "cone" | "cup" | "cylinder" | "tube" | "ring" => 2 * 8,
            _ => return Ok(()),
        };
        if self.curved_triangles > MAX_CURVED_TRIANGLES {
            return Err(Error::unsupported(format!(
                "commands generate spheres, cones, cylinders and rings that would make more than \
                 {MAX_CURVED_TRIANGLES} triangles even at 8 segments a circle; refused"
            )));
        }
        Ok(())
    }

    fn count(&mut self, n: usize) -> Result<()> {
        self.generated += n;
        if self.generated > MAX_GENERATED {
            return Err(Error::unsupported(format!(
                "commands generate more than {MAX_GENERATED} primitives (or array copies); refused"
            )));
        }
        Ok(())
    }

    /// xform.c's main (and doarray for `-a`), writing the transformed text to `out`.
    /// `input`: xform's standard input (the previous stage of a pipeline), read instead of files;
    /// every array copy reads it again, as xform does (it keeps a copy of its standard input).
    fn xform_main(
        &mut self,
        av: &[String],
        dir: &Path,
        out: &mut String,
        copies: u64,
        input: Option<&str>,
    ) -> Result<()> {
        if av.iter().any(|a| a == "-f") {
            return Err(Error::unsupported("xform -f (argument files) is not supported"));
        }
        if let Some(ai) = av.iter().position(|a| a == "-a") {
            let n: i64 = av.get(ai + 1).and_then(|w| w.parse().ok()).unwrap_or(0);
            if n <= 0 {
                return Err(Error::parse("xform: missing count for -a option"));
            }
            let total = copies.saturating_mul(n as u64);
            if total > MAX_ARRAY {
                return Err(Error::unsupported(format!(
                    "xform -a {n}: {total} copies in all, more than the {MAX_ARRAY} allowed; refused"
                )));
            }
            let mut oldid: Option<String> = None;
            let mut slots = Vec::new();
            let mut avp: Vec<String> = av.to_vec();
            for i in 1..av.len() {
                if av[i - 1] == "-n" {
                    oldid = Some(av[i].clone());
                    slots.push(i);
                }
            }
            avp[ai] = "-i".into();
            if oldid.is_none() {
                avp.splice(1..1, ["-n".to_string(), String::new()]);
                slots.push(2);
                avp[ai + 3] = String::new();
            }
            let count_slot = if oldid.is_none() { ai + 3 } else { ai + 1 };
            for i in 0..n {
                self.count(1)?;
                let id = match &oldid {
                    None => format!("a{i}"),
                    Some(old) => format!("{old}.{i}"),
                };
                for &s in &slots {
                    avp[s] = id.clone();
                }
                avp[count_slot] = i.to_string();
                self.xform_main(&avp, dir, out, total, input)?;
            }
            return Ok(());
        }
        let (mut invert, mut newmod, mut prefix) = (false, None::<String>, None::<String>);
        let mut a = 1;
        while a < av.len() {
            let w = av[a].as_str();
            match w {
                "-m" if a + 1 < av.len() => {
                    a += 1;
                    newmod.get_or_insert_with(|| av[a].clone());
                }
                "-n" if a + 1 < av.len() => {
                    a += 1;
                    prefix = Some(match prefix {
                        None => av[a].clone(),
                        Some(p) => format!("{p}.{}", av[a]),
                    });
                }
                "-c" | "-e" => {}
                "-I" => invert = !invert,
                _ => break,
            }
            a += 1;
        }
        let xfa = a;
        let (mut tot, used) = parse_xf_memo(&av[a..], &mut self.powers);
        a += used;
        let mut reverse = tot.sca < 0.0;
        if reverse {
            tot.sca = -tot.sca;
        }
        if invert {
            reverse = !reverse;
        }
        if a < av.len() && av[a].starts_with('-') {
            return Err(Error::parse(format!("xform: command line error at '{}'", av[a])));
        }
        match input {
            None if a == av.len() => {
                return Err(Error::unsupported(
                    "xform without a file (standard input) is supported only after a pipe ('!genbox … | xform …')",
                ));
            }
            Some(_) if a < av.len() => {
                return Err(Error::unsupported(format!(
                    "xform reads the file '{}' and so would drop the piped input; refused",
                    av[a]
                )));
            }
            _ => {}
        }
        let st = XfState { tot, reverse, invert, newmod, prefix, xf_words: av[xfa..a].to_vec() };
        out.push('#');
        for w in &av[..a] {
            out.push(' ');
            out.push_str(w);
        }
        out.push('\n');
        if let Some(text) = input {
            return self.transform_text(text, "standard input", dir, &st, out);
        }
        for file in &av[a..] {
            let path = dir.join(file);
            let key = path.canonicalize().unwrap_or_else(|_| path.clone());
            if let Some(first) = self.files.iter().position(|f| *f == key) {
                let chain: Vec<String> =
                    self.files[first..].iter().chain([&key]).map(|p| p.display().to_string()).collect();
                return Err(Error::unsupported(format!(
                    "xform: cyclic file inclusion refused: {}",
                    chain.join(" -> ")
                )));
            }
            let text = std::fs::read_to_string(&path)
                .map_err(|e| Error::io(format!("xform: cannot read file '{}': {e}", path.display())))?;
            let file_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            self.files.push(key);
            let r = self.transform_text(&text, &path.display().to_string(), &file_dir, &st, out);
            self.files.pop();
            r?;
        }
        Ok(())
    }

    /// Name `loc` in an error unless a deeper level named its own location already.
    fn locate(&mut self, e: Error, loc: &str) -> Error {
        if self.located {
            return e;
        }
        self.located = true;
        e.at(loc)
    }

    /// `text` read into primitives and commands, once however many array copies transform it.
    fn parsed(&mut self, text: &str, name: &str) -> Rc<Vec<Parsed>> {
        if let Some((_, items)) = self.parsed_texts.iter().find(|(t, _)| t.as_str() == text) {
            return items.clone();
        }
        let mut items = Vec::new();
        let mut lex = Lexer::new(text);
        while let Some(item) = lex.next_at_start() {
            match item {
                Item::Command(cmd) => items.push(Parsed::Command(cmd)),
                Item::Word(modifier) => match read_primitive(&mut lex, modifier, name) {
                    Ok(prim) => items.push(Parsed::Primitive(prim)),
                    Err(e) => {
                        // Reported when the copy reaches it, after what comes before it.
                        items.push(Parsed::Error(e));
                        break;
                    }
                },
            }
        }
        let items = Rc::new(items);
        if self.parsed_texts.len() >= PARSED_TEXTS {
            self.parsed_texts.remove(0);
        }
        self.parsed_texts.push((text.to_string(), items.clone()));
        items
    }

    /// xform.c's xform(): every primitive of `text` (and of its commands' output) transformed by `st`.
    fn transform_text(&mut self, text: &str, name: &str, dir: &Path, st: &XfState, out: &mut String) -> Result<()> {
        let items = self.parsed(text, name);
        for item in items.iter() {
            match item {
                Parsed::Command(cmd) => {
                    let loc = format!("{name}:{}", cmd.line);
                    let inner = self.command(&cmd.text, dir).map_err(|e| self.locate(e, &loc))?;
                    let program = cmd.text.split_whitespace().next().unwrap_or("").to_string();
                    self.transform_text(&inner, &format!("{loc} (!{program} output)"), dir, st, out)?;
                }
                Parsed::Primitive(prim) => {
                    self.count(1).map_err(|e| self.locate(e, &format!("{name}:{}", prim.line)))?;
                    if self.depth == 1 && self.final_stage {
                        self.count_triangles(&prim.kind)
                            .map_err(|e| self.locate(e, &format!("{name}:{}", prim.line)))?;
                    }
                    emit(prim, st, out).map_err(|e| self.locate(e, &format!("{name}:{}", prim.line)))?;
                }
                Parsed::Error(e) => {
                    self.located = true;
                    return Err(e.clone());
                }
            }
        }
        Ok(())
    }
}

/// A text's items as [`Expander::parsed`] keeps them.
enum Parsed {
    Command(Token),
    Primitive(Primitive),
    Error(Error),
}

/// Texts kept parsed (the inputs of the arrays being expanded, innermost to outermost).
const PARSED_TEXTS: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn xf_composes_like_radiance() {
        let (x, n) = parse_xf(&words("-t 1 0 0 -rz 90 -s 2 file"));
        assert_eq!(n, 8);
        let p = x.point([1.0, 0.0, 0.0]);
        // (1,0,0) + t → (2,0,0), rz 90 → (0,2,0), s 2 → (0,4,0)
        assert!((p[0]).abs() < 1e-12 && (p[1] - 4.0).abs() < 1e-12, "{p:?}");
        assert_eq!(x.sca, 2.0);
        let (x, _) = parse_xf(&words("-mx -my -mz"));
        assert_eq!(x.sca, -1.0);
        let (x, n) = parse_xf(&words("-i 3 -t 1 0 0"));
        assert_eq!(n, 6);
        assert_eq!(x.point([0.0; 3])[0], 3.0);
    }

    #[test]
    fn shell_syntax_is_refused() {
        assert!(split_pipeline("genbox m b 1 1 1 > x.rad").is_err());
        assert!(split_pipeline("genbox m b 1 1 1 | | xform").is_err());
        assert!(split_pipeline("genbox m b 1 1 1 |").is_err());
        assert_eq!(split_pipeline("genbox 'a b' c").unwrap(), vec![vec!["genbox", "a b", "c"]]);
        assert_eq!(
            split_pipeline("genbox m 'b|c' 1 1 1|xform -t 1 0 0").unwrap(),
            vec![vec!["genbox", "m", "b|c", "1", "1", "1"], vec!["xform", "-t", "1", "0", "0"]]
        );
    }
}
