//! RADIANCE matrix files (`rcontrib`, `gendaymtx`, `dctimestep`, `rmtxop`): a rows × cols matrix
//! of 1- or 3-component elements, stored row-major as `f32`.
//!
//! # File format (RADIANCE `cmatrix.c`, `rmatrix.c`, `header.c`)
//!
//! ```text
//! #?RADIANCE
//! <free text: the commands that made it, LATLONG=, …>
//! NROWS=146
//! NCOLS=8760
//! NCOMP=3
//! BigEndian=0            (binary formats only)
//! FORMAT=float           (ascii | float | double; padded so binary data is aligned)
//! <blank line>
//! <data: row-major, each element's components consecutive>
//! ```
//!
//! Reading follows `cm_load`/`rmx_load`: a missing `NCOMP=` means 3, a missing `NROWS=` is inferred
//! from the data length, `BigEndian=` decides whether binary values are byte-swapped (absent means
//! the writer's, i.e. this machine's, order), trailing spaces on the `FORMAT=` line (RADIANCE's
//! alignment padding) are ignored, and ASCII values may be separated by any white space (rcontrib
//! writes tabs, gendaymtx spaces and blank lines). `EXPOSURE=` is kept as an info line but not
//! applied: `cm_load` only applies it to RGBE pictures, never to ascii/float/double data.
//!
//! Unlike RADIANCE, which warns and carries on, every count mismatch is an error here: too few
//! or too many values, a binary length that is not a whole number of rows. Messages say where:
//! `file:line` for text, the byte offset for binary data.
//!
//! Writing follows `cm_write`/`rmx_write`: ASCII elements are separated by a tab, components by
//! a space, rows end with a newline; binary data is written in native byte order with the
//! matching `BigEndian=` line and the `FORMAT=` line padded like `fputformat` does. ASCII values
//! use the shortest decimal that reads back to the same `f32` (RADIANCE's `%.6e` loses the
//! last bits), so every format round-trips exactly.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// How the data part of a matrix file is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MatrixFormat {
    /// White-space separated decimal numbers.
    #[default]
    Ascii,
    /// 32-bit IEEE floats.
    Float,
    /// 64-bit IEEE floats (read into `f32`, as dctimestep's COLORV does).
    Double,
}

impl MatrixFormat {
    /// The `FORMAT=` value.
    pub fn name(self) -> &'static str {
        match self {
            MatrixFormat::Ascii => "ascii",
            MatrixFormat::Float => "float",
            MatrixFormat::Double => "double",
        }
    }

    /// Parse a `FORMAT=` value (or a command-line name); `None` if it is not a matrix format.
    pub fn from_name(name: &str) -> Option<MatrixFormat> {
        match name {
            "ascii" => Some(MatrixFormat::Ascii),
            "float" => Some(MatrixFormat::Float),
            "double" => Some(MatrixFormat::Double),
            _ => None,
        }
    }

    /// Bytes per value in binary formats (0 for ASCII).
    fn value_size(self) -> usize {
        match self {
            MatrixFormat::Ascii => 0,
            MatrixFormat::Float => 4,
            MatrixFormat::Double => 8,
        }
    }
}

/// What a reader knows or expects before looking at the file. Every `Some` must agree with the
/// header if there is one; for a file without header (`rcontrib -h`, `dctimestep -h`) `cols` is
/// required, `rows` may be inferred from the data length, `ncomp` defaults to 3 and `format` to
/// ASCII.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    pub rows: Option<usize>,
    pub cols: Option<usize>,
    pub ncomp: Option<usize>,
    pub format: Option<MatrixFormat>,
}

/// How to write a matrix. The default is what RADIANCE's tools write: a header, native byte order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteOptions {
    pub format: MatrixFormat,
    /// Write the `#?RADIANCE` header (RADIANCE's `-h` turns it off).
    pub header: bool,
    /// Byte order of binary data; RADIANCE always writes native order, which is the default.
    pub big_endian: bool,
}

impl WriteOptions {
    /// A header and native byte order, in `format`.
    pub fn new(format: MatrixFormat) -> WriteOptions {
        WriteOptions { format, header: true, big_endian: cfg!(target_endian = "big") }
    }
}

/// A RADIANCE matrix: `rows × cols` elements of `ncomp` (1 or 3) components, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    rows: usize,
    cols: usize,
    ncomp: usize,
    data: Vec<f32>,
    /// Header lines other than the magic line and the ones this type writes itself (`NROWS=`,
    /// `NCOLS=`, `NCOMP=`, `FORMAT=`, `BigEndian=`): the commands that made the file,
    /// `LATLONG=`, … They are written back, so provenance survives a read–write cycle.
    pub info: Vec<String>,
}

/// Largest accepted element count (rows × cols × ncomp), 2³² values (16 GiB of `f32`): a guard
/// against absurd headers, far above 100,000 sensors × 8760 hours × 3.
pub const MAX_VALUES: usize = 1 << 32;

impl Matrix {
    /// A matrix of zeros; `ncomp` must be 1 or 3.
    pub fn zeros(rows: usize, cols: usize, ncomp: usize) -> Result<Matrix> {
        let n = checked_len(rows, cols, ncomp)?;
        Ok(Matrix { rows, cols, ncomp, data: vec![0.0; n], info: Vec::new() })
    }

    /// Wrap row-major data; `ncomp` must be 1 or 3 and `data.len()` must be
    /// `rows × cols × ncomp`.
    pub fn from_vec(rows: usize, cols: usize, ncomp: usize, data: Vec<f32>) -> Result<Matrix> {
        let n = checked_len(rows, cols, ncomp)?;
        if data.len() != n {
            return Err(Error::invalid(format!("matrix {rows}×{cols}×{ncomp} needs {n} values, got {}", data.len())));
        }
        Ok(Matrix { rows, cols, ncomp, data, info: Vec::new() })
    }

    /// From RGB triples (e.g. a [`super::skymtx::SkyMatrix`]'s `data`), row-major.
    pub fn from_rgb(rows: usize, cols: usize, data: &[[f32; 3]]) -> Result<Matrix> {
        Matrix::from_vec(rows, cols, 3, data.iter().flatten().copied().collect())
    }

    pub fn rows(&self) -> usize {
        self.rows
    }
    pub fn cols(&self) -> usize {
        self.cols
    }
    /// Components per element: 1 (luminance, illuminance) or 3 (RGB).
    pub fn ncomp(&self) -> usize {
        self.ncomp
    }
    /// `(rows, cols, ncomp)`, for the C ABI's shape query.
    pub fn shape(&self) -> (usize, usize, usize) {
        (self.rows, self.cols, self.ncomp)
    }
    /// All values, row-major, components consecutive.
    pub fn data(&self) -> &[f32] {
        &self.data
    }
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }
    pub fn into_data(self) -> Vec<f32> {
        self.data
    }
    /// One row: `cols × ncomp` values.
    pub fn row(&self, r: usize) -> &[f32] {
        let w = self.cols * self.ncomp;
        &self.data[r * w..(r + 1) * w]
    }
    /// One element's components.
    pub fn get(&self, r: usize, c: usize) -> &[f32] {
        let i = (r * self.cols + c) * self.ncomp;
        &self.data[i..i + self.ncomp]
    }

    /// Copy all values into a caller's buffer (the C ABI's `sol_matrix_copy`); its length must
    /// be exactly `rows × cols × ncomp`, so a caller that got the shape wrong hears about it.
    pub fn copy_to(&self, out: &mut [f32]) -> Result<()> {
        if out.len() != self.data.len() {
            return Err(Error::invalid(format!(
                "buffer holds {} values, the {}×{}×{} matrix has {}",
                out.len(),
                self.rows,
                self.cols,
                self.ncomp,
                self.data.len()
            )));
        }
        out.copy_from_slice(&self.data);
        Ok(())
    }

    /// Read a matrix file with a header.
    pub fn read(path: impl AsRef<Path>) -> Result<Matrix> {
        Matrix::read_with(path, &ReadOptions::default())
    }

    /// Read a matrix file, with or without a header (see [`ReadOptions`]).
    pub fn read_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Matrix> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| Error::io(format!("cannot read matrix '{name}': {e}")))?;
        Matrix::parse(&bytes, &name, options)
    }

    /// Parse a matrix from memory; `source` names it in error messages.
    pub fn parse(bytes: &[u8], source: &str, options: &ReadOptions) -> Result<Matrix> {
        let header = if bytes.starts_with(b"#?") { parse_header(bytes, source)? } else { Header::default() };
        let ncomp = agree(source, "NCOMP", header.ncomp, options.ncomp)?.unwrap_or(3);
        if ncomp != 1 && ncomp != 3 {
            return Err(Error::unsupported(format!("{source}: NCOMP={ncomp}; only 1 or 3 components are supported")));
        }
        let cols = agree(source, "NCOLS", header.cols, options.cols)?.ok_or_else(|| {
            Error::parse(format!("{source}: the number of columns is unknown (no NCOLS= in the header)"))
        })?;
        let rows = agree(source, "NROWS", header.rows, options.rows)?;
        let format = match (header.format, options.format) {
            (Some(h), Some(o)) if h != o => {
                return Err(Error::parse(format!("{source}: header says FORMAT={}, expected {}", h.name(), o.name())));
            }
            (h, o) => h.or(o).unwrap_or(MatrixFormat::Ascii),
        };
        if cols == 0 || rows == Some(0) {
            return Err(Error::parse(format!("{source}: empty matrix ({} rows, {cols} columns)", rows.unwrap_or(0))));
        }
        let body = &bytes[header.data_start..];
        let row_values = cols.checked_mul(ncomp).filter(|&n| n <= MAX_VALUES).ok_or_else(|| too_big(source))?;
        let expected = match rows {
            Some(r) => Some(checked_len(r, cols, ncomp).map_err(|e| e.at(source))?),
            None => None,
        };
        let (rows, data) = match format {
            MatrixFormat::Ascii => {
                let data = parse_ascii(body, source, header.lines + 1, expected, row_values)?;
                (data.len() / row_values, data)
            }
            MatrixFormat::Float | MatrixFormat::Double => {
                let swap = header.big_endian.is_some_and(|be| be != cfg!(target_endian = "big"));
                parse_binary(body, source, header.data_start, format, rows, row_values, swap)?
            }
        };
        checked_len(rows, cols, ncomp).map_err(|e| e.at(source))?;
        Ok(Matrix { rows, cols, ncomp, data, info: header.info })
    }

    /// Write to a file (the C ABI's `sol_matrix_save`).
    pub fn save(&self, path: impl AsRef<Path>, format: MatrixFormat) -> Result<()> {
        self.save_with(path, &WriteOptions::new(format))
    }

    /// Write to a file with explicit options.
    pub fn save_with(&self, path: impl AsRef<Path>, options: &WriteOptions) -> Result<()> {
        let path = path.as_ref();
        let err = |e: std::io::Error| Error::io(format!("cannot write matrix '{}': {e}", path.display()));
        crate::atomic::write_with(path, |w| self.write(w, options).map_err(err))
    }

    /// Write to any stream.
    pub fn write(&self, w: &mut impl Write, options: &WriteOptions) -> std::io::Result<()> {
        if options.header {
            w.write_all(self.header_text(options).as_bytes())?;
        }
        match options.format {
            MatrixFormat::Ascii => self.write_ascii(w),
            MatrixFormat::Float => write_binary(w, &self.data, 4, |v, out| {
                out.copy_from_slice(&if options.big_endian { v.to_be_bytes() } else { v.to_le_bytes() })
            }),
            MatrixFormat::Double => write_binary(w, &self.data, 8, |v, out| {
                let d = f64::from(v);
                out.copy_from_slice(&if options.big_endian { d.to_be_bytes() } else { d.to_le_bytes() })
            }),
        }
    }

    /// The header, ending in the blank line, with the `FORMAT=` line padded so that binary data
    /// starts at a multiple of the value size (RADIANCE's `fputformat`, which lets readers mmap).
    fn header_text(&self, options: &WriteOptions) -> String {
        let mut h = String::from("#?RADIANCE\n");
        for line in &self.info {
            // A line break inside an info line would end the header early.
            h.push_str(&line.replace(['\n', '\r'], " "));
            h.push('\n');
        }
        h.push_str(&format!("NROWS={}\nNCOLS={}\nNCOMP={}\n", self.rows, self.cols, self.ncomp));
        let align = options.format.value_size();
        if align > 0 {
            h.push_str(if options.big_endian { "BigEndian=1\n" } else { "BigEndian=0\n" });
        }
        h.push_str("FORMAT=");
        h.push_str(options.format.name());
        if align > 0 {
            let rem = (h.len() + 2) % align;
            if rem != 0 {
                h.extend(std::iter::repeat_n(' ', align - rem));
            }
        }
        h.push_str("\n\n");
        h
    }

    fn write_ascii(&self, w: &mut impl Write) -> std::io::Result<()> {
        use std::fmt::Write as _;
        let mut line = String::new();
        for r in 0..self.rows {
            line.clear();
            for (c, elem) in self.row(r).chunks_exact(self.ncomp).enumerate() {
                if c > 0 {
                    line.push('\t');
                }
                for (k, v) in elem.iter().enumerate() {
                    if k > 0 {
                        line.push(' ');
                    }
                    // Rust's `{:e}` is the shortest representation that parses back to `v`.
                    let _ = write!(line, "{v:e}");
                }
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

fn too_big(source: &str) -> Error {
    Error::parse(format!("{source}: matrix too large (more than {MAX_VALUES} values)"))
}

fn checked_len(rows: usize, cols: usize, ncomp: usize) -> Result<usize> {
    if ncomp != 1 && ncomp != 3 {
        return Err(Error::invalid(format!("a matrix has 1 or 3 components, not {ncomp}")));
    }
    rows.checked_mul(cols)
        .and_then(|n| n.checked_mul(ncomp))
        .filter(|&n| n <= MAX_VALUES)
        .ok_or_else(|| Error::invalid(format!("matrix {rows}×{cols}×{ncomp} is too large")))
}

/// The header value if any, else the caller's; an error if both are given and differ.
fn agree(source: &str, key: &str, header: Option<usize>, expected: Option<usize>) -> Result<Option<usize>> {
    match (header, expected) {
        (Some(h), Some(e)) if h != e => Err(Error::parse(format!("{source}: header says {key}={h}, expected {e}"))),
        (h, e) => Ok(h.or(e)),
    }
}

#[derive(Default)]
struct Header {
    rows: Option<usize>,
    cols: Option<usize>,
    ncomp: Option<usize>,
    format: Option<MatrixFormat>,
    big_endian: Option<bool>,
    info: Vec<String>,
    /// Number of lines up to and including the blank line (0 without header).
    lines: usize,
    /// Byte offset of the first data byte.
    data_start: usize,
}

/// Parse the header: lines up to the first empty one (`\n` or `\r\n`), as `getheader` does.
fn parse_header(bytes: &[u8], source: &str) -> Result<Header> {
    let mut h = Header::default();
    let mut pos = 0;
    loop {
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(Error::parse(format!(
                "{source}: the header does not end (no blank line after line {})",
                h.lines.max(1)
            )));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        h.lines += 1;
        let where_ = format!("{source}:{}", h.lines);
        let line = std::str::from_utf8(raw)
            .map_err(|_| Error::parse(format!("{where_}: header line is not text")))?
            .trim_end_matches('\r');
        if line.is_empty() {
            break;
        }
        if h.lines == 1 {
            continue; // `#?RADIANCE` (or another `#?` identifier)
        }
        let value = |key: &str| line.strip_prefix(key).map(str::trim);
        let count = |v: &str, key: &str| -> Result<usize> {
            v.parse::<usize>().map_err(|_| Error::parse(format!("{where_}: bad {key} value '{v}'")))
        };
        if let Some(v) = value("NROWS=") {
            h.rows = Some(count(v, "NROWS=")?);
        } else if let Some(v) = value("NCOLS=") {
            h.cols = Some(count(v, "NCOLS=")?);
        } else if let Some(v) = value("NCOMP=") {
            h.ncomp = Some(count(v, "NCOMP=")?);
        } else if let Some(v) = value("FORMAT=") {
            h.format = Some(MatrixFormat::from_name(v).ok_or_else(|| {
                Error::unsupported(format!(
                    "{where_}: FORMAT={v} is not a matrix format this reader supports (ascii, float, double)"
                ))
            })?);
        } else if let Some(v) = value("BigEndian=") {
            // header.c `isbigendian`: "1" means big-endian, anything else little.
            h.big_endian = Some(v.starts_with('1'));
        } else {
            h.info.push(line.to_string());
        }
    }
    h.data_start = pos;
    Ok(h)
}

/// Parse white-space separated values. `expected` is the total count if known; otherwise the
/// count must be a whole number of rows of `row_values`.
fn parse_ascii(
    body: &[u8],
    source: &str,
    first_line: usize,
    expected: Option<usize>,
    row_values: usize,
) -> Result<Vec<f32>> {
    // Each value needs at least two bytes ("0 "), which bounds the allocation on bad headers.
    let cap = expected.unwrap_or(usize::MAX).min(body.len() / 2 + 1);
    let mut data = Vec::with_capacity(cap);
    let mut line = first_line;
    let mut i = 0;
    while i < body.len() {
        let b = body[i];
        if b == b'\n' {
            line += 1;
            i += 1;
            continue;
        }
        if b.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        while i < body.len() && !body[i].is_ascii_whitespace() {
            i += 1;
        }
        let token = &body[start..i];
        let text = std::str::from_utf8(token).unwrap_or("<not text>");
        if expected.is_some_and(|n| data.len() == n) {
            return Err(Error::parse(format!(
                "{source}:{line}: more values than the {} the header announces (extra '{text}')",
                data.len()
            )));
        }
        let v: f32 = text.parse().map_err(|_| Error::parse(format!("{source}:{line}: '{text}' is not a number")))?;
        data.push(v);
    }
    match expected {
        Some(n) if data.len() != n => Err(Error::parse(format!(
            "{source}:{line}: truncated: expected {n} values, found {} (ends in row {} of {})",
            data.len(),
            data.len() / row_values + 1,
            n / row_values
        ))),
        None if data.is_empty() || data.len() % row_values != 0 => Err(Error::parse(format!(
            "{source}:{line}: {} values are not a whole number of rows of {row_values}",
            data.len()
        ))),
        _ => Ok(data),
    }
}

/// Decode float/double data; `offset` is where `body` starts in the file, for messages.
fn parse_binary(
    body: &[u8],
    source: &str,
    offset: usize,
    format: MatrixFormat,
    rows: Option<usize>,
    row_values: usize,
    swap: bool,
) -> Result<(usize, Vec<f32>)> {
    let size = format.value_size();
    let row_bytes = row_values * size;
    let rows = match rows {
        Some(r) => {
            let need = r.checked_mul(row_bytes).ok_or_else(|| too_big(source))?;
            if body.len() < need {
                let got = body.len() / size;
                return Err(Error::parse(format!(
                    "{source}: truncated {} data: expected {need} bytes ({r} rows) from byte offset {offset}, \
                     the file ends at byte {} (in row {}, value {got} of {})",
                    format.name(),
                    offset + body.len(),
                    body.len() / row_bytes + 1,
                    r * row_values
                )));
            }
            if body.len() > need {
                return Err(Error::parse(format!(
                    "{source}: {} bytes after the {r} rows of {} data that end at byte offset {}",
                    body.len() - need,
                    format.name(),
                    offset + need
                )));
            }
            r
        }
        None => {
            if body.is_empty() || !body.len().is_multiple_of(row_bytes) {
                return Err(Error::parse(format!(
                    "{source}: {} bytes of {} data from byte offset {offset} are not a whole number of rows of {row_bytes} bytes",
                    body.len(),
                    format.name()
                )));
            }
            body.len() / row_bytes
        }
    };
    let data = match format {
        MatrixFormat::Float => body
            .chunks_exact(4)
            .map(|b| {
                let b = [b[0], b[1], b[2], b[3]];
                if swap { f32::from_bits(u32::from_ne_bytes(b).swap_bytes()) } else { f32::from_ne_bytes(b) }
            })
            .collect(),
        _ => body
            .chunks_exact(8)
            .map(|b| {
                let b: [u8; 8] = b.try_into().unwrap();
                let d = if swap { f64::from_bits(u64::from_ne_bytes(b).swap_bytes()) } else { f64::from_ne_bytes(b) };
                d as f32
            })
            .collect(),
    };
    Ok((rows, data))
}

/// Write values through `encode` in chunks (a 1 GB matrix need not be copied whole).
fn write_binary(w: &mut impl Write, data: &[f32], size: usize, encode: impl Fn(f32, &mut [u8])) -> std::io::Result<()> {
    let mut buf = vec![0u8; 1 << 16];
    for chunk in data.chunks(buf.len() / size) {
        let out = &mut buf[..chunk.len() * size];
        for (v, o) in chunk.iter().zip(out.chunks_exact_mut(size)) {
            encode(*v, o);
        }
        w.write_all(out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(ncomp: usize) -> Matrix {
        let data = (0..2 * 3 * ncomp).map(|i| (i as f32 * 0.37 - 1.0) / 3.0).collect();
        Matrix::from_vec(2, 3, ncomp, data).unwrap()
    }

    fn bytes(m: &Matrix, options: &WriteOptions) -> Vec<u8> {
        let mut out = Vec::new();
        m.write(&mut out, options).unwrap();
        out
    }

    #[test]
    fn binary_data_is_aligned_after_padded_format_line() {
        for format in [MatrixFormat::Float, MatrixFormat::Double] {
            let mut m = sample(3);
            m.info.push("rcontrib -I+ -ab 2".into());
            let b = bytes(&m, &WriteOptions::new(format));
            let start = b.windows(2).position(|w| w == b"\n\n").unwrap() + 2;
            assert_eq!(start % format.value_size(), 0, "{}", String::from_utf8_lossy(&b[..start]));
            let back = Matrix::parse(&b, "t", &ReadOptions::default()).unwrap();
            assert_eq!(back, m);
        }
    }

    #[test]
    fn ascii_layout_is_tab_between_elements_space_between_components() {
        let m = Matrix::from_vec(1, 2, 3, vec![1.0, 0.5, 0.25, 2.0, 3.0, 4.0]).unwrap();
        let b = bytes(&m, &WriteOptions::new(MatrixFormat::Ascii));
        let text = String::from_utf8(b).unwrap();
        assert!(text.ends_with("\n\n1e0 5e-1 2.5e-1\t2e0 3e0 4e0\n"), "{text}");
        assert!(text.contains("NROWS=1\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n"), "{text}");
    }

    #[test]
    fn big_endian_header_is_honoured() {
        let m = sample(1);
        let mut options = WriteOptions::new(MatrixFormat::Float);
        options.big_endian = !cfg!(target_endian = "big");
        let b = bytes(&m, &options);
        assert_eq!(Matrix::parse(&b, "t", &ReadOptions::default()).unwrap(), m);
    }

    #[test]
    fn gendaymtx_style_ascii_with_blank_lines_and_crlf_header() {
        let text = "#?RADIANCE\r\ngendaymtx -m 1 x.wea\r\nNROWS=2\r\nNCOLS=2\r\nNCOMP=3\r\nFORMAT=ascii\r\n\r\n\
                    0 0 0\n1 2 3\n\n4 5 6\n7 8 9\n\n";
        let m = Matrix::parse(text.as_bytes(), "t", &ReadOptions::default()).unwrap();
        assert_eq!(m.shape(), (2, 2, 3));
        assert_eq!(m.get(1, 1), &[7.0, 8.0, 9.0]);
        assert_eq!(m.info, vec!["gendaymtx -m 1 x.wea".to_string()]);
    }

    #[test]
    fn missing_nrows_is_inferred_and_headerless_needs_columns() {
        let text = "#?RADIANCE\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4\n5 6\n";
        assert_eq!(Matrix::parse(text.as_bytes(), "t", &ReadOptions::default()).unwrap().shape(), (3, 2, 1));
        let err = Matrix::parse(b"1 2 3", "t", &ReadOptions::default()).unwrap_err();
        assert!(err.message.contains("number of columns is unknown"), "{err}");
    }

    #[test]
    fn errors_say_where() {
        let text = "#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 x\n";
        let err = Matrix::parse(text.as_bytes(), "m.mtx", &ReadOptions::default()).unwrap_err();
        assert_eq!(err.message, "m.mtx:8: 'x' is not a number");
        let text = "#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 4 5\n";
        let err = Matrix::parse(text.as_bytes(), "m.mtx", &ReadOptions::default()).unwrap_err();
        assert!(err.message.starts_with("m.mtx:8: more values"), "{err}");
        let err = Matrix::parse(b"#?RADIANCE\nNROWS=2\n", "m.mtx", &ReadOptions::default()).unwrap_err();
        assert!(err.message.contains("header does not end"), "{err}");
        let err = Matrix::parse(b"#?RADIANCE\nNROWS=two\n\n", "m.mtx", &ReadOptions::default()).unwrap_err();
        assert_eq!(err.message, "m.mtx:2: bad NROWS= value 'two'");
        let text = "#?RADIANCE\nNCOLS=2\nNCOMP=2\nFORMAT=ascii\n\n1 2\n";
        let err = Matrix::parse(text.as_bytes(), "m.mtx", &ReadOptions::default()).unwrap_err();
        assert_eq!(err.kind, crate::ErrorKind::Unsupported);
    }

    #[test]
    fn copy_to_checks_the_length() {
        let m = sample(3);
        let mut buf = vec![0.0; m.data().len()];
        m.copy_to(&mut buf).unwrap();
        assert_eq!(buf, m.data());
        assert!(m.copy_to(&mut buf[1..]).is_err());
    }
}
