//! RADIANCE picture (RGBE / XYZE) reading and writing (RADIANCE's `common/color.c`,
//! `header.c`, `resolu.c`): header, `-Y H +X W` resolution string in all 8
//! orientations, new-style (per-channel RLE), old-style (repeat quads) and flat
//! scanlines.

use crate::error::{Error, Result};

/// Largest accepted width or height.
pub const MAX_DIM: usize = 32768;
/// Largest accepted pixel count (≈ 3 GiB of f32 RGB).
pub const MAX_PIXELS: usize = 1 << 28;
/// Narrowest width written with new-style RLE (RADIANCE 6 writers use 17; 5.x used 8).
pub const MIN_RLE_WIDTH: usize = 17;
pub const MAX_RLE_WIDTH: usize = 0x7fff;

/// Pixel colour space, from the `FORMAT=` header line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    #[default]
    Rgbe,
    Xyze,
}

/// A RADIANCE picture. `pixels` are the stored values (not divided by `exposure`),
/// row-major from the top row, left to right.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Picture {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[f32; 3]>,
    /// Product of all `EXPOSURE=` lines (1 if none); true value = pixel / exposure.
    pub exposure: f64,
    /// The `VIEW=` options (several lines are joined with a space, later ones override).
    pub view: Option<String>,
    /// All header lines after the `#?` magic line, without the line ends.
    pub header: Vec<String>,
    pub format: Format,
}

impl Picture {
    /// A black picture.
    pub fn new(width: usize, height: usize) -> Picture {
        Picture { width, height, pixels: vec![[0.0; 3]; width * height], exposure: 1.0, ..Default::default() }
    }

    /// Pixel at column x, row y (from the top).
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.pixels[y * self.width + x]
    }
}

/// C's `frexp` for finite positive x: x = f·2^e, f ∈ [0.5, 1).
fn frexp(x: f64) -> (f64, i32) {
    if x == 0.0 || !x.is_finite() {
        return (x, 0);
    }
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    if exp == 0 {
        // subnormal: scale up first
        let (f, e) = frexp(x * (1u64 << 54) as f64);
        return (f, e - 54);
    }
    let e = exp - 1022;
    let f = f64::from_bits((bits & !(0x7ffu64 << 52)) | (1022u64 << 52));
    (f, e)
}

/// Encode a colour as RGBE (RADIANCE's `setcolr`).
pub fn encode_rgbe(c: [f32; 3]) -> [u8; 4] {
    let ch = |v: f32| -> f64 { if v.is_nan() { 0.0 } else { (v as f64).min(f32::MAX as f64) } };
    let (r, g, b) = (ch(c[0]), ch(c[1]), ch(c[2]));
    let m = r.max(g).max(b);
    if m <= 1e-32 {
        return [0; 4];
    }
    let (f, e) = frexp(m);
    if e + 128 > 255 {
        return [255, 255, 255, 255]; // beyond the RGBE range: clamp
    }
    let d = f * 256.0 / m;
    let q = |v: f64| {
        if v > 0.0 { ((v * d) as i64).clamp(0, 255) as u8 } else { 0 }
    };
    [q(r), q(g), q(b), (e + 128) as u8]
}

/// Decode RGBE (RADIANCE's `colr_color`): (byte + ½)·2^(E−136), E = 0 is black.
pub fn decode_rgbe(p: [u8; 4]) -> [f32; 3] {
    if p[3] == 0 {
        return [0.0; 3];
    }
    let f = 2f64.powi(p[3] as i32 - 136);
    [((p[0] as f64 + 0.5) * f) as f32, ((p[1] as f64 + 0.5) * f) as f32, ((p[2] as f64 + 0.5) * f) as f32]
}

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Cursor<'_> {
    fn byte(&mut self) -> Result<u8> {
        let v = *self
            .b
            .get(self.pos)
            .ok_or_else(|| Error::parse(format!("truncated picture data at byte {}", self.pos)))?;
        self.pos += 1;
        Ok(v)
    }
    fn line(&mut self) -> Option<&[u8]> {
        if self.pos >= self.b.len() {
            return None;
        }
        let rest = &self.b[self.pos..];
        let n = rest.iter().position(|&c| c == b'\n');
        let (line, adv) = match n {
            Some(n) => (&rest[..n], n + 1),
            None => (rest, rest.len()),
        };
        self.pos += adv;
        Some(line.strip_suffix(b"\r").unwrap_or(line))
    }
}

/// Orientation of the stored scanlines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Resolu {
    y_major: bool,
    x_decr: bool,
    y_decr: bool,
    xr: usize,
    yr: usize,
}

fn parse_resolu(line: &str) -> Result<Resolu> {
    let t: Vec<&str> = line.split_whitespace().collect();
    let bad = || Error::parse(format!("bad resolution line '{}' (expected e.g. '-Y 480 +X 640')", line.trim()));
    if t.len() != 4 {
        return Err(bad());
    }
    let axis = |s: &str| -> Result<(bool, char)> {
        let b = s.as_bytes();
        if b.len() != 2 || !(b[0] == b'+' || b[0] == b'-') || !(b[1] == b'X' || b[1] == b'Y') {
            return Err(bad());
        }
        Ok((b[0] == b'-', b[1] as char))
    };
    let num = |s: &str| -> Result<usize> {
        let n: i64 = s.parse().map_err(|_| bad())?;
        if n <= 0 {
            return Err(Error::parse(format!("resolution line '{}': size must be positive", line.trim())));
        }
        if n as u64 > MAX_DIM as u64 {
            return Err(Error::parse(format!("resolution line '{}': size {n} exceeds {MAX_DIM}", line.trim())));
        }
        Ok(n as usize)
    };
    let (d1, a1) = axis(t[0])?;
    let (d2, a2) = axis(t[2])?;
    if a1 == a2 {
        return Err(bad());
    }
    let (n1, n2) = (num(t[1])?, num(t[3])?);
    let y_major = a1 == 'Y';
    let (xr, yr, x_decr, y_decr) = if y_major { (n2, n1, d2, d1) } else { (n1, n2, d1, d2) };
    if xr.checked_mul(yr).is_none_or(|p| p > MAX_PIXELS) {
        return Err(Error::parse(format!("picture {xr}x{yr} is too large (limit {MAX_PIXELS} pixels)")));
    }
    Ok(Resolu { y_major, x_decr, y_decr, xr, yr })
}

/// Read one scanline of `len` RGBE quads into `out` (RADIANCE's `freadcolrs`).
fn read_scanline(cur: &mut Cursor, len: usize, out: &mut Vec<[u8; 4]>) -> Result<()> {
    out.clear();
    let first = [cur.byte()?, cur.byte()?, cur.byte()?, cur.byte()?];
    if first[0] != 2 || first[1] != 2 || first[2] & 0x80 != 0 {
        // old-style / flat scanline
        out.push(first);
        let mut shift = 0u32;
        while out.len() < len {
            let p = [cur.byte()?, cur.byte()?, cur.byte()?, cur.byte()?];
            if p[0] == 1 && p[1] == 1 && p[2] == 1 {
                let count = if shift >= 40 { u64::MAX } else { (p[3] as u64) << shift };
                let last = *out.last().unwrap();
                let n = (count.min((len - out.len()) as u64)) as usize; // overrun: ignored, as RADIANCE does
                out.extend(std::iter::repeat_n(last, n));
                shift += 8;
            } else {
                out.push(p);
                shift = 0;
            }
        }
        return Ok(());
    }
    let w = ((first[2] as usize) << 8) | first[3] as usize;
    if w != len {
        return Err(Error::parse(format!("RLE scanline length {w} does not match picture width {len}")));
    }
    out.resize(len, [0; 4]);
    for ch in 0..4 {
        let mut j = 0;
        while j < len {
            let code = cur.byte()? as usize;
            if code > 128 {
                let n = code & 127;
                let v = cur.byte()?;
                if j + n > len {
                    return Err(Error::parse(format!(
                        "RLE run overruns scanline (at pixel {j}, run {n}, width {len})"
                    )));
                }
                for p in &mut out[j..j + n] {
                    p[ch] = v;
                }
                j += n;
            } else {
                if j + code > len {
                    return Err(Error::parse(format!(
                        "RLE literal overruns scanline (at pixel {j}, count {code}, width {len})"
                    )));
                }
                for p in &mut out[j..j + code] {
                    p[ch] = cur.byte()?;
                }
                j += code;
            }
        }
    }
    Ok(())
}

/// Read a RADIANCE picture from bytes.
pub fn read(bytes: &[u8]) -> Result<Picture> {
    let mut cur = Cursor { b: bytes, pos: 0 };
    let magic = cur.line().ok_or_else(|| Error::parse("empty file: not a RADIANCE picture"))?;
    if !magic.starts_with(b"#?") {
        return Err(Error::parse("not a RADIANCE picture (no '#?' first line)"));
    }
    let mut pic = Picture { exposure: 1.0, ..Default::default() };
    let mut ended = false;
    let mut lineno = 1;
    while let Some(raw) = cur.line() {
        lineno += 1;
        if raw.is_empty() {
            ended = true;
            break;
        }
        let line = String::from_utf8_lossy(raw).into_owned();
        let at = format!("header line {lineno}");
        if let Some(v) = line.strip_prefix("FORMAT=") {
            pic.format = match v.trim() {
                "32-bit_rle_rgbe" => Format::Rgbe,
                "32-bit_rle_xyze" => Format::Xyze,
                other => {
                    return Err(Error::unsupported(format!("unsupported picture format '{other}'")).at(&at));
                }
            };
        } else if let Some(v) = line.strip_prefix("EXPOSURE=") {
            let e: f64 =
                v.trim().parse().map_err(|_| Error::parse(format!("bad EXPOSURE value '{}'", v.trim())).at(&at))?;
            if !(e.is_finite() && e > 0.0) {
                return Err(Error::parse(format!("EXPOSURE must be positive, got '{}'", v.trim())).at(&at));
            }
            pic.exposure *= e;
        } else if let Some(v) = line.strip_prefix("VIEW=") {
            pic.view = Some(match pic.view.take() {
                Some(prev) => format!("{prev} {}", v.trim()),
                None => v.trim().to_string(),
            });
        }
        pic.header.push(line);
        if pic.header.len() > 100_000 {
            return Err(Error::parse("picture header too long"));
        }
    }
    if !ended {
        return Err(Error::parse("truncated picture: header has no terminating empty line"));
    }
    let rline = cur.line().ok_or_else(|| Error::parse("truncated picture: no resolution line"))?;
    let res = parse_resolu(&String::from_utf8_lossy(rline))?;
    let (w, h) = (res.xr, res.yr);
    let (sl_len, n_sl) = if res.y_major { (w, h) } else { (h, w) };
    pic.width = w;
    pic.height = h;
    pic.pixels = Vec::new();
    let mut scan = Vec::with_capacity(sl_len);
    let standard = res.y_major && res.y_decr && !res.x_decr;
    if !standard {
        pic.pixels = vec![[0.0; 3]; w * h];
    }
    for s in 0..n_sl {
        read_scanline(&mut cur, sl_len, &mut scan).map_err(|e| e.at(&format!("scanline {s}")))?;
        if standard {
            pic.pixels.extend(scan.iter().map(|&p| decode_rgbe(p)));
            continue;
        }
        for (k, &p) in scan.iter().enumerate() {
            // (a, b) = (major, minor) indices; x from left, yb from bottom
            let (xa, ya) = if res.y_major { (k, s) } else { (s, k) };
            let x = if res.x_decr { w - 1 - xa } else { xa };
            let yb = if res.y_decr { h - 1 - ya } else { ya };
            pic.pixels[(h - 1 - yb) * w + x] = decode_rgbe(p);
        }
    }
    Ok(pic)
}

/// Encode one scanline with new-style RLE (runs of ≥ 4 equal bytes up to 127,
/// literal blocks up to 128), as RADIANCE's `fwritecolrs`.
#[allow(clippy::needless_range_loop)]
fn write_rle_scanline(scan: &[[u8; 4]], out: &mut Vec<u8>) {
    let len = scan.len();
    out.extend_from_slice(&[2, 2, (len >> 8) as u8, (len & 0xff) as u8]);
    for ch in 0..4 {
        let b = |i: usize| scan[i][ch];
        let mut j = 0;
        while j < len {
            // find the next run of ≥ 4
            let mut beg = j;
            let mut cnt = 0;
            while beg < len {
                cnt = 1;
                while cnt < 127 && beg + cnt < len && b(beg + cnt) == b(beg) {
                    cnt += 1;
                }
                if cnt >= 4 {
                    break;
                }
                beg += cnt;
            }
            if cnt < 4 {
                beg = len;
                cnt = 0;
            }
            // a short run of 2-3 equal bytes before the long run
            if beg - j > 1 && beg - j < 4 && (j + 1..beg).all(|i| b(i) == b(j)) {
                out.push((128 + beg - j) as u8);
                out.push(b(j));
                j = beg;
            }
            while j < beg {
                let n = (beg - j).min(128);
                out.push(n as u8);
                out.extend((j..j + n).map(b));
                j += n;
            }
            if cnt >= 4 {
                out.push((128 + cnt) as u8);
                out.push(b(beg));
                j = beg + cnt;
            }
        }
    }
}

/// Write a RADIANCE picture (standard `-Y H +X W` order).
pub fn write(pic: &Picture) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 + pic.pixels.len() * 4);
    out.extend_from_slice(format!("#?RADIANCE\nSOFTWARE=solstice {}\n", crate::VERSION).as_bytes());
    // Other header lines are kept (the lines this writer makes itself are written anew).
    for line in &pic.header {
        let own = ["VIEW=", "EXPOSURE=", "FORMAT=", "SOFTWARE="].iter().any(|k| line.starts_with(k));
        if !own && !line.contains('\n') && !line.is_empty() {
            out.extend_from_slice(line.as_bytes());
            out.push(b'\n');
        }
    }
    if let Some(v) = &pic.view {
        let v = v.trim();
        out.extend_from_slice(format!("VIEW= {v}\n").as_bytes());
    }
    // Always stated, so that tools that scale by it (evalglare, pvalue -o) agree.
    out.extend_from_slice(format!("EXPOSURE={}\n", super::view::fmt_g6(pic.exposure)).as_bytes());
    let fmt = match pic.format {
        Format::Rgbe => "32-bit_rle_rgbe",
        Format::Xyze => "32-bit_rle_xyze",
    };
    out.extend_from_slice(format!("FORMAT={fmt}\n\n-Y {} +X {}\n", pic.height, pic.width).as_bytes());
    let w = pic.width;
    let mut scan = Vec::with_capacity(w);
    for row in 0..pic.height {
        scan.clear();
        scan.extend(pic.pixels[row * w..(row + 1) * w].iter().map(|&c| encode_rgbe(c)));
        if (MIN_RLE_WIDTH..=MAX_RLE_WIDTH).contains(&w) {
            write_rle_scanline(&scan, &mut out);
        } else {
            for p in &scan {
                out.extend_from_slice(p);
            }
        }
    }
    out
}

/// Read a picture file.
pub fn read_file(path: &str) -> Result<Picture> {
    let b = std::fs::read(path).map_err(|e| Error::io(format!("cannot read picture '{path}': {e}")))?;
    read(&b).map_err(|e| e.at(path))
}

/// Write a picture file.
pub fn write_file(path: &str, pic: &Picture) -> Result<()> {
    crate::atomic::write(path, &write(pic)).map_err(|e| Error::io(format!("cannot write picture: {}", e.message)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frexp_matches_c() {
        assert_eq!(frexp(1.0), (0.5, 1));
        assert_eq!(frexp(0.75), (0.75, 0));
        assert_eq!(frexp(3.0), (0.75, 2));
        assert_eq!(encode_rgbe([1.0, 0.5, 0.0]), [128, 64, 0, 129]);
        assert_eq!(decode_rgbe([128, 64, 0, 129]), [128.5 / 128.0, 64.5 / 128.0, 0.5 / 128.0]);
    }
}
