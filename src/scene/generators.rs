//! RADIANCE's `genbox` and `genprism` evaluated natively, printing the text the real tools print
//! (RADIANCE 6.0a: the same primitives, names, order and `%18.12g` numbers), and C's `%g` formatting
//! that these generators and `xform` use.

use crate::error::{Error, Result};
use std::path::Path;

/// C's `printf("%W.Pg", x)`: `precision` significant digits, trailing zeros removed, right-aligned
/// in `width` characters.
pub fn c_g(x: f64, width: usize, precision: usize) -> String {
    let mut s = String::new();
    push_c_g(&mut s, x, width, precision);
    s
}

/// [`c_g`] appended to `out` (generators and xform print millions of numbers: one formatting of
/// the digits and no allocation per number).
pub fn push_c_g(out: &mut String, x: f64, width: usize, precision: usize) {
    use std::fmt::Write;
    let mut num = StackText::default();
    if x.is_nan() {
        num.push(if x.is_sign_negative() { "-nan" } else { "nan" });
    } else if x.is_infinite() {
        num.push(if x < 0.0 { "-inf" } else { "inf" });
    } else if x == 0.0 {
        num.push(if x.is_sign_negative() { "-0" } else { "0" });
    } else {
        let p = precision.clamp(1, 17);
        // The p significant digits and the exponent that %e prints (after rounding). The shortest
        // digits that read back as x are those digits when there are at most p of them (x lies
        // within half an f64 ulp of them, far inside the p-digit rounding interval), and are
        // much cheaper to find than an exact rounding.
        let mut e_form = StackText::default();
        let _ = write!(e_form, "{:e}", x.abs());
        if e_form.as_str().bytes().filter(u8::is_ascii_digit).count() > p + e_form.exponent_digits() {
            e_form = StackText::default();
            let _ = write!(e_form, "{:.*e}", p - 1, x.abs());
        }
        let text = e_form.as_str();
        let (mantissa, exp) = text.split_once('e').unwrap_or((text, "0"));
        let exp: i32 = exp.parse().unwrap_or(0);
        if x < 0.0 {
            num.push("-");
        }
        if exp < -4 || exp >= p as i32 {
            num.push(strip_zeros(mantissa));
            let _ = write!(num, "e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.unsigned_abs());
        } else {
            // %f with p − 1 − exp decimals shows the same p digits, placed by the exponent.
            let digits: StackText = mantissa.chars().filter(|c| *c != '.').collect();
            let digits = digits.as_str();
            let mut fixed = StackText::default();
            if exp >= 0 {
                let whole = exp as usize + 1;
                let (int, frac) = digits.split_at(whole.min(digits.len()));
                fixed.push(int);
                for _ in digits.len()..whole {
                    fixed.push("0");
                }
                fixed.push(".");
                fixed.push(frac);
            } else {
                fixed.push("0.");
                for _ in 0..(-exp - 1) {
                    fixed.push("0");
                }
                fixed.push(digits);
            }
            num.push(strip_zeros(fixed.as_str()));
        }
    }
    for _ in num.len..width {
        out.push(' ');
    }
    out.push_str(num.as_str());
}

/// A short text on the stack (a number's digits), so that formatting one allocates nothing.
struct StackText {
    bytes: [u8; 48],
    len: usize,
}

impl Default for StackText {
    fn default() -> Self {
        StackText { bytes: [0; 48], len: 0 }
    }
}

impl StackText {
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }

    fn push(&mut self, s: &str) {
        use std::fmt::Write;
        let _ = self.write_str(s);
    }

    /// How many digits the exponent after `e` holds (they are not significant digits).
    fn exponent_digits(&self) -> usize {
        let text = self.as_str();
        text.split_once('e').map_or(0, |(_, e)| e.bytes().filter(u8::is_ascii_digit).count())
    }
}

impl std::fmt::Write for StackText {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl FromIterator<char> for StackText {
    fn from_iter<I: IntoIterator<Item = char>>(chars: I) -> Self {
        use std::fmt::Write;
        let mut t = StackText::default();
        for c in chars {
            let _ = t.write_char(c);
        }
        t
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s }
}

/// RADIANCE's `printargs`: the words separated by spaces, quoted where they hold white space.
pub fn print_args(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| put_word(w)).collect();
    quoted.join(" ")
}

/// RADIANCE's `fputword`: a word, quoted if it is empty or holds white space or quotes.
pub fn put_word(w: &str) -> String {
    if !w.is_empty() && !w.chars().any(|c| c.is_whitespace() || c == '"' || c == '\'') {
        return w.to_string();
    }
    let q = if w.contains('"') { '\'' } else { '"' };
    format!("{q}{w}{q}")
}

/// Parse a number as C's `atof` does for a well-formed argument; anything else is an error.
fn number(program: &str, word: &str) -> Result<f64> {
    match word.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Error::parse(format!("{program}: '{word}' is not a number"))),
    }
}

/// genbox's vertex names: `let[v]` is the character naming vertex code `v`.
const LETTERS: &[u8] = b"0123456789._ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";

/// Faces, bevels, corners, edges and spheres as genbox names them (each name spells its vertex codes).
const BOX_MAJOR: [&str; 6] = ["1540", "4620", "2310", "3267", "5137", "6457"];
const BOX_MINOR: [&str; 6] = ["dhgc", "oqmk", "OPNM", "feij", "plnr", "SQRT"];
const BOX_BEVEL: [&str; 12] =
    ["NdcM", "kmOM", "cgok", "QSqo", "TjiS", "emqi", "efPO", "jrnf", "lNPn", "prTR", "hdlp", "QghR"];
const BOX_CORNER: [&str; 8] = ["Mck", "dNl", "Ome", "ogQ", "Siq", "pRh", "fnP", "Trj"];
const BOX_EDGE: [&str; 12] = ["st", "sw", "su", "vt", "vu", "vz", "xt", "xw", "xz", "yu", "yw", "yz"];
const BOX_BALL: [&str; 8] = ["s", "t", "u", "v", "w", "x", "y", "z"];

fn code(c: u8) -> u32 {
    LETTERS.iter().position(|&l| l == c).unwrap_or(0) as u32
}

/// `genbox material name xsize ysize zsize [-i] [-b bevel | -r round]`: `args` without the program name.
pub fn genbox(args: &[&str]) -> Result<String> {
    let usage = || {
        Error::parse(
            "genbox: usage: genbox material name xsize ysize zsize [-i] [-b bevel | -r round] \
             (-n, -s and -o are not supported)",
        )
    };
    if args.len() < 5 {
        return Err(usage());
    }
    let (material, name) = (args[0], args[1]);
    let size = [number("genbox", args[2])?, number("genbox", args[3])?, number("genbox", args[4])?];
    if size.iter().any(|&s| s <= 0.0) {
        return Err(Error::parse(format!("genbox: sizes must be positive, got {} {} {}", args[2], args[3], args[4])));
    }
    let (mut reverse, mut round, mut bevel) = (false, false, 0.0);
    let mut i = 5;
    while i < args.len() {
        match args[i] {
            "-i" => reverse = true,
            "-r" | "-b" => {
                round |= args[i] == "-r";
                let v = args.get(i + 1).ok_or_else(usage)?;
                bevel = number("genbox", v)?;
                if bevel <= 0.0 {
                    return Err(Error::parse(format!("genbox: {} needs a positive size, got {v}", args[i])));
                }
                i += 1;
            }
            _ => return Err(usage()),
        }
        i += 1;
    }
    if round && reverse {
        return Err(Error::unsupported(
            "genbox: -r with -i (RADIANCE 6.0a then builds a polygon mesh) is not supported",
        ));
    }
    let vertex = |v: u32| -> String {
        // -i in RADIANCE 6.0a: every vertex replaced by its opposite one, which reverses each face.
        let v = if reverse { v ^ 0o7 } else { v };
        let mut s = String::new();
        for (k, &sz) in size.iter().enumerate() {
            let value = if v & (0o10 << k) != 0 {
                if v & (1 << k) != 0 { sz - bevel } else { bevel }
            } else if v & (1 << k) != 0 {
                sz
            } else {
                0.0
            };
            s.push('\t');
            s.push_str(&c_g(value, 18, 12));
        }
        s.push('\n');
        s
    };
    let mut out = format!("# genbox {}\n", print_args(args));
    let polygon = |out: &mut String, letters: &str| {
        let n = letters.len();
        out.push_str(&format!("\n{material} polygon {name}.{letters}\n0\n0\n{}\n", 3 * n));
        for &c in letters.as_bytes() {
            out.push_str(&vertex(code(c)));
        }
    };
    if bevel > 0.0 {
        BOX_MINOR.iter().for_each(|f| polygon(&mut out, f));
    }
    if bevel > 0.0 && !round {
        BOX_BEVEL.iter().for_each(|f| polygon(&mut out, f));
        BOX_CORNER.iter().for_each(|f| polygon(&mut out, f));
    } else if bevel > 0.0 {
        for e in BOX_EDGE {
            let b = e.as_bytes();
            out.push_str(&format!("\n{material} cylinder {name}.{e}\n0\n0\n7\n"));
            out.push_str(&vertex(code(b[0])));
            out.push_str(&vertex(code(b[1])));
            out.push_str(&format!("\t{}\n", c_g(bevel, 18, 12)));
        }
        for s in BOX_BALL {
            out.push_str(&format!("\n{material} sphere {name}.{s}\n0\n0\n4\n"));
            out.push_str(&vertex(code(s.as_bytes()[0])));
            out.push_str(&format!("\t{}\n", c_g(bevel, 18, 12)));
        }
    } else {
        BOX_MAJOR.iter().for_each(|f| polygon(&mut out, f));
    }
    Ok(out)
}

const FTINY: f64 = 1e-6;
const MAX_PRISM_VERTICES: usize = 1024;

/// `genprism material name { N x1 y1 .. xN yN | vfile } [-l lx ly lz] [-r radius] [-c] [-e]`;
/// a vertex file is found relative to `dir`.
pub fn genprism(args: &[&str], dir: &Path) -> Result<String> {
    let usage = || {
        Error::parse("genprism: usage: genprism material name { N v1 v2 .. vN | vfile } [-l lvect][-r radius][-c][-e]")
    };
    if args.len() < 3 {
        return Err(usage());
    }
    let (material, name) = (args[0], args[1]);
    let mut vert: Vec<[f64; 2]> = Vec::new();
    let mut an;
    if args[2] == "-" {
        return Err(Error::unsupported("genprism: vertices from standard input ('-') are not supported"));
    } else if args[2].as_bytes()[0].is_ascii_digit() {
        let n: usize = args[2].parse().map_err(|_| usage())?;
        if n > MAX_PRISM_VERTICES {
            return Err(Error::parse(format!("genprism: at most {MAX_PRISM_VERTICES} vertices, got {n}")));
        }
        if args.len() < 3 + 2 * n {
            return Err(usage());
        }
        for k in 0..n {
            vert.push([number("genprism", args[3 + 2 * k])?, number("genprism", args[4 + 2 * k])?]);
        }
        an = 3 + 2 * n;
    } else {
        let path = dir.join(args[2]);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| Error::io(format!("genprism: cannot read vertex file {}: {e}", path.display())))?;
        let nums: Vec<f64> = text.split_whitespace().map_while(|w| w.parse::<f64>().ok()).collect();
        vert = nums.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        if vert.len() > MAX_PRISM_VERTICES {
            return Err(Error::parse(format!("genprism: at most {MAX_PRISM_VERTICES} vertices")));
        }
        an = 3;
    }
    if vert.len() < 3 {
        return Err(Error::parse("genprism: not enough vertices"));
    }
    let (mut lvect, mut lvdir, mut llen) = ([0.0, 0.0, 1.0], 1.0f64, 1.0f64);
    let (mut do_ends, mut complete, mut crad) = (true, false, 0.0f64);
    while an < args.len() {
        match args[an] {
            "-l" => {
                if an + 3 >= args.len() {
                    return Err(usage());
                }
                for k in 0..3 {
                    lvect[k] = number("genprism", args[an + 1 + k])?;
                }
                an += 3;
                lvdir = if lvect[2] < -FTINY {
                    -1.0
                } else if lvect[2] > FTINY {
                    1.0
                } else {
                    return Err(Error::parse("genprism: illegal extrusion vector"));
                };
                llen = (lvect[0] * lvect[0] + lvect[1] * lvect[1] + lvect[2] * lvect[2]).sqrt();
            }
            "-r" => {
                crad = number("genprism", args.get(an + 1).ok_or_else(usage)?)?;
                an += 1;
            }
            "-e" => do_ends = !do_ends,
            "-c" => complete = !complete,
            _ => return Err(usage()),
        }
        an += 1;
    }
    let g = |x: f64| c_g(x, 18, 12);
    let line3 = |x: f64, y: f64, z: f64| format!("\t{}\t{}\t{}\n", g(x), g(y), g(z));
    let nv = vert.len();
    let mut out = format!("# genprism {}\n", print_args(args));
    let pname = name;
    if crad > FTINY {
        if crad > lvdir * lvect[2] {
            return Err(Error::parse("genprism: rounding greater than height"));
        }
        crad *= lvdir;
        // compute_rounding
        let mut u = vec![[0.0f64; 2]; nv];
        let mut a = vec![0.0f64; nv];
        let mut v0 = vert[nv - 1];
        for i in 0..nv {
            let v1 = vert[i];
            u[i] = [v0[0] - v1[0], v0[1] - v1[1]];
            let l = (u[i][0] * u[i][0] + u[i][1] * u[i][1]).sqrt();
            if l <= FTINY {
                return Err(Error::parse("genprism: degenerate side in prism"));
            }
            u[i][0] /= l;
            u[i][1] /= l;
            v0 = v1;
        }
        let mut w1 = u[0];
        for i in (0..nv).rev() {
            let w0 = u[i];
            let l = w0[0] * w1[0] + w0[1] * w1[1];
            if 1.0 + l <= FTINY {
                return Err(Error::parse("genprism: overlapping sides in prism"));
            }
            if 1.0 - l <= 0.0 {
                a[i] = 0.0;
            } else {
                a[i] = ((1.0 - l) / (1.0 + l)).sqrt();
                let cross = w1[0] * w0[1] - w1[1] * w0[0];
                if cross < 0.0 {
                    a[i] = -a[i];
                }
            }
            w1 = w0;
        }
        let off =
            |i: usize| [vert[i][0] + crad * (a[i] * u[i][0] - u[i][1]), vert[i][1] + crad * (a[i] * u[i][1] + u[i][0])];
        let offl = |i: usize| {
            [
                vert[i][0] + lvect[0] + crad * (a[i] * u[i][0] - u[i][1]),
                vert[i][1] + lvect[1] + crad * (a[i] * u[i][1] + u[i][0]),
            ]
        };
        if do_ends {
            out.push_str(&format!("\n{material} polygon {pname}.b\n0\n0\n{}\n", nv * 3));
            for i in 0..nv {
                let p = off(i);
                out.push_str(&line3(p[0], p[1], 0.0));
            }
            out.push_str(&format!("\n{material} polygon {pname}.t\n0\n0\n{}\n", nv * 3));
            for i in (0..nv).rev() {
                let p = offl(i);
                out.push_str(&line3(p[0], p[1], lvect[2]));
            }
            for (tag, z, top) in [("b", crad, false), ("t", lvect[2] - crad, true)] {
                let at = |i: usize| if top { offl(i) } else { off(i) };
                let cl = at(nv - 1);
                let mut c0 = [cl[0], cl[1], z];
                for (i, &ai) in a.iter().enumerate() {
                    let c1 = if i < nv - 1 {
                        let p = at(i);
                        [p[0], p[1], z]
                    } else {
                        [cl[0], cl[1], z]
                    };
                    if lvdir * ai > 0.0 {
                        out.push_str(&format!(
                            "\n{material} sphere {pname}.{tag}c{}\n0\n0\n4 {} {} {} {}\n",
                            i + 1,
                            g(c1[0]),
                            g(c1[1]),
                            g(c1[2]),
                            g(lvdir * crad)
                        ));
                    }
                    out.push_str(&format!("\n{material} cylinder {pname}.{tag}e{}\n0\n0\n7\n", i + 1));
                    out.push_str(&line3(c0[0], c0[1], c0[2]));
                    out.push_str(&line3(c1[0], c1[1], c1[2]));
                    out.push_str(&format!("\t{}\n", g(lvdir * crad)));
                    c0 = c1;
                }
            }
        }
        let rside = |out: &mut String, n0: usize, n1: usize| {
            let s = lvdir * (lvect[1] * u[n1][0] - lvect[0] * u[n1][1]) / llen;
            let t = if !(-FTINY..=FTINY).contains(&s) {
                let c = (1.0 - s * s).sqrt();
                [(c - 1.0) * u[n1][1], (1.0 - c) * u[n1][0], s]
            } else {
                [0.0; 3]
            };
            out.push_str(&format!("\n{material} polygon {pname}.{}\n0\n0\n12\n", n0 + 1));
            out.push_str(&line3(
                vert[n0][0] + crad * (t[0] - a[n0] * u[n1][0]),
                vert[n0][1] + crad * (t[1] - a[n0] * u[n1][1]),
                crad * (t[2] + 1.0),
            ));
            out.push_str(&line3(
                vert[n0][0] + lvect[0] + crad * (t[0] - a[n0] * u[n1][0]),
                vert[n0][1] + lvect[1] + crad * (t[1] - a[n0] * u[n1][1]),
                lvect[2] + crad * (t[2] - 1.0),
            ));
            out.push_str(&line3(
                vert[n1][0] + lvect[0] + crad * (t[0] + a[n1] * u[n1][0]),
                vert[n1][1] + lvect[1] + crad * (t[1] + a[n1] * u[n1][1]),
                lvect[2] + crad * (t[2] - 1.0),
            ));
            out.push_str(&line3(
                vert[n1][0] + crad * (t[0] + a[n1] * u[n1][0]),
                vert[n1][1] + crad * (t[1] + a[n1] * u[n1][1]),
                crad * (t[2] + 1.0),
            ));
            if lvdir * a[n1] < 0.0 {
                return;
            }
            out.push_str(&format!("\n{material} cylinder {pname}.e{}\n0\n0\n7\n", n0 + 1));
            out.push_str(&line3(
                vert[n1][0] + crad * (a[n1] * u[n1][0] - u[n1][1]),
                vert[n1][1] + crad * (a[n1] * u[n1][1] + u[n1][0]),
                crad,
            ));
            out.push_str(&line3(
                vert[n1][0] + lvect[0] + crad * (a[n1] * u[n1][0] - u[n1][1]),
                vert[n1][1] + lvect[1] + crad * (a[n1] * u[n1][1] + u[n1][0]),
                lvect[2] - crad,
            ));
            out.push_str(&format!("\t{}\n", g(lvdir * crad)));
        };
        for i in 0..nv - 1 {
            rside(&mut out, i, i + 1);
        }
        if !complete {
            rside(&mut out, nv - 1, 0);
        }
    } else {
        if do_ends {
            out.push_str(&format!("\n{material} polygon {pname}.b\n0\n0\n{}\n", nv * 3));
            for v in &vert {
                out.push_str(&line3(v[0], v[1], 0.0));
            }
            out.push_str(&format!("\n{material} polygon {pname}.t\n0\n0\n{}\n", nv * 3));
            for v in vert.iter().rev() {
                out.push_str(&line3(v[0] + lvect[0], v[1] + lvect[1], lvect[2]));
            }
        }
        let side = |out: &mut String, n0: usize, n1: usize| {
            out.push_str(&format!("\n{material} polygon {pname}.{}\n0\n0\n12\n", n0 + 1));
            out.push_str(&line3(vert[n0][0], vert[n0][1], 0.0));
            out.push_str(&line3(vert[n0][0] + lvect[0], vert[n0][1] + lvect[1], lvect[2]));
            out.push_str(&line3(vert[n1][0] + lvect[0], vert[n1][1] + lvect[1], lvect[2]));
            out.push_str(&line3(vert[n1][0], vert[n1][1], 0.0));
        };
        for i in 0..nv - 1 {
            side(&mut out, i, i + 1);
        }
        if !complete {
            side(&mut out, nv - 1, 0);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_g_matches_printf() {
        assert_eq!(c_g(1.0, 18, 12), "                 1");
        assert_eq!(c_g(0.0, 4, 12), "   0");
        assert_eq!(c_g(3.123456789012345 - 1e-6, 0, 12), "3.12345578901");
        assert_eq!(c_g(9e-6, 0, 12), "9e-06");
        assert_eq!(c_g(1e-6, 0, 12), "1e-06");
        assert_eq!(c_g(2e12, 0, 12), "2e+12");
        assert_eq!(c_g(123456789012.0, 0, 12), "123456789012");
        assert_eq!(c_g(0.0001, 0, 12), "0.0001");
        assert_eq!(c_g(-1.7320508075688772, 0, 12), "-1.73205080757");
        assert_eq!(c_g(0.5, 0, 6), "0.5");
    }

    /// The C library's own printf on numbers of every magnitude, sign and rounding case.
    #[test]
    fn c_g_equals_the_c_library() {
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for k in 0..20_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let exp = (next() % 40) as i32 - 20;
            let x = match k % 4 {
                0 => (u - 0.5) * 10f64.powi(exp),
                // Round numbers and their neighbours (carries such as 9.99999999999 → 10).
                1 => (u * 1e4).round() / 1e4 * 10f64.powi(exp),
                2 => 10f64.powi(exp) * (1.0 - 1e-13),
                _ => f64::from_bits(next()),
            };
            for (width, precision) in [(18, 12), (12, 6), (0, 12)] {
                let mut buf = [0u8; 64];
                let format = std::ffi::CString::new(format!("%{width}.{precision}g")).unwrap();
                // SAFETY: buf is large enough for any %g output of these precisions, and NUL-terminated.
                let n = unsafe { libc::snprintf(buf.as_mut_ptr().cast(), buf.len(), format.as_ptr(), x) };
                let c = std::str::from_utf8(&buf[..n as usize]).unwrap();
                assert_eq!(c_g(x, width, precision), c, "{x:e} as %{width}.{precision}g");
            }
        }
    }
}
