//! RADIANCE data files (the arrays of `brightdata` and `colordata`), read and interpolated as
//! RADIANCE's common/data.c does:
//!
//! ```text
//! N                         number of dimensions, 1 to 6
//! begin end n               per dimension: n evenly spaced points from begin to end, or
//! 0 0 n p1 … pn             n uneven points (monotonic)
//! values …                  n1·n2·…·nN values, the last dimension changing fastest
//! ```
//! `#` starts a comment to the end of the line (RADIANCE's fgetval).
//! Interpolation is multilinear. Outside the points it extrapolates linearly for one division and
//! then tapers harmonically to zero, as data.c's `data_interp` does (no clamping).

use crate::error::{Error, Result};

/// data.c's MAXDDIM.
pub const MAX_DIMENSIONS: usize = 6;
const FTINY: f64 = 1e-7;

#[derive(Clone, Debug, PartialEq)]
struct Dim {
    /// First point and span (last − first, negative for decreasing points).
    org: f64,
    siz: f64,
    ne: usize,
    /// The points of an uneven dimension.
    points: Option<Vec<f64>>,
}

/// One data array.
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    dims: Vec<Dim>,
    values: Vec<f64>,
}

/// Whitespace-separated words with their line numbers.
struct Words<'a> {
    words: Vec<(&'a str, usize)>,
    next: usize,
    source: &'a str,
}

impl<'a> Words<'a> {
    fn new(text: &'a str, source: &'a str) -> Self {
        let mut words = Vec::new();
        for (i, line) in text.lines().enumerate() {
            // fgetval's comments: `#` to the end of the line.
            let line = line.split('#').next().unwrap_or("");
            words.extend(line.split_whitespace().map(|w| (w, i + 1)));
        }
        Words { words, next: 0, source }
    }

    fn left(&self) -> usize {
        self.words.len() - self.next
    }

    fn take(&mut self, what: &str) -> Result<(&'a str, usize)> {
        let w = self.words.get(self.next).copied().ok_or_else(|| {
            let line = self.words.last().map_or(1, |w| w.1);
            Error::parse(format!("{}:{line}: data file ends where {what} was expected", self.source))
        })?;
        self.next += 1;
        Ok(w)
    }

    fn real(&mut self, what: &str) -> Result<f64> {
        let (w, line) = self.take(what)?;
        match w.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Error::parse(format!("{}:{line}: {what}: '{w}' is not a finite number", self.source))),
        }
    }

    fn count(&mut self, what: &str) -> Result<(usize, usize)> {
        let (w, line) = self.take(what)?;
        let n = w
            .parse::<usize>()
            .map_err(|_| Error::parse(format!("{}:{line}: {what}: '{w}' is not a whole number", self.source)))?;
        Ok((n, line))
    }
}

impl DataArray {
    /// Read a data file's text; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<DataArray> {
        let mut w = Words::new(text, source);
        let (nd, line) = w.count("the number of dimensions")?;
        if !(1..=MAX_DIMENSIONS).contains(&nd) {
            return Err(Error::parse(format!(
                "{source}:{line}: {nd} dimensions; a data file has 1 to {MAX_DIMENSIONS}"
            )));
        }
        let mut dims = Vec::with_capacity(nd);
        let mut total: usize = 1;
        for d in 1..=nd {
            let org = w.real(&format!("dimension {d}'s beginning"))?;
            let end = w.real(&format!("dimension {d}'s end"))?;
            let (ne, line) = w.count(&format!("dimension {d}'s number of points"))?;
            if ne < 2 {
                return Err(Error::parse(format!(
                    "{source}:{line}: dimension {d} has {ne} points; at least 2 are needed"
                )));
            }
            if ne > w.left() {
                return Err(Error::parse(format!(
                    "{source}:{line}: dimension {d} has {ne} points but the file has only {} more numbers",
                    w.left()
                )));
            }
            total = total.checked_mul(ne).filter(|&t| t <= w.left()).ok_or_else(|| {
                Error::parse(format!("{source}:{line}: the dimensions need more values than the file holds"))
            })?;
            let dim = if end - org == 0.0 {
                let mut points = Vec::with_capacity(ne);
                for k in 1..=ne {
                    points.push(w.real(&format!("dimension {d}'s point {k}"))?);
                }
                let rising = points[1] > points[0];
                if points.windows(2).any(|p| if rising { p[1] <= p[0] } else { p[1] >= p[0] }) {
                    return Err(Error::parse(format!(
                        "{source}:{line}: dimension {d}'s points are not strictly increasing or decreasing"
                    )));
                }
                Dim { org: points[0], siz: points[ne - 1] - points[0], ne, points: Some(points) }
            } else {
                Dim { org, siz: end - org, ne, points: None }
            };
            dims.push(dim);
        }
        if total > w.left() {
            return Err(Error::parse(format!(
                "{source}: {total} values are needed but the file has only {} more numbers",
                w.left()
            )));
        }
        let mut values = Vec::with_capacity(total);
        for k in 1..=total {
            values.push(w.real(&format!("value {k}"))?);
        }
        if w.left() > 0 {
            let (extra, line) = w.take("")?;
            return Err(Error::parse(format!(
                "{source}:{line}: '{extra}' after the {total} values the dimensions call for"
            )));
        }
        Ok(DataArray { dims, values })
    }

    pub fn dimensions(&self) -> usize {
        self.dims.len()
    }

    /// Each dimension as (first point, span, number of points, the points if uneven).
    pub fn dims(&self) -> impl Iterator<Item = (f64, f64, usize, Option<&[f64]>)> {
        self.dims.iter().map(|d| (d.org, d.siz, d.ne, d.points.as_deref()))
    }

    /// The values, the last dimension changing fastest.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The interpolated value at `pt` (one coordinate per dimension).
    pub fn value(&self, pt: &[f64]) -> f64 {
        debug_assert_eq!(pt.len(), self.dims.len());
        self.interp(0, 0, pt, 1.0)
    }

    /// data.c's `data_interp` for dimensions `d..` of the block starting at `offset`.
    fn interp(&self, d: usize, offset: usize, pt: &[f64], coef: f64) -> f64 {
        if (-FTINY..=FTINY).contains(&coef) {
            return 0.0;
        }
        let dim = &self.dims[d];
        let last = dim.ne - 2;
        let (i, x) = match &dim.points {
            None => {
                let x = (pt[0] - dim.org) / dim.siz * (dim.ne - 1) as f64;
                // C's truncation toward zero, then clamped to a division.
                let i = (x as i64).clamp(0, last as i64) as usize;
                (i, x)
            }
            Some(p) => {
                let (mut lower, mut upper) = if dim.siz > 0.0 { (0, dim.ne) } else { (dim.ne, 0) };
                let mut i;
                loop {
                    i = (lower + upper) >> 1;
                    if pt[0] >= p[i] {
                        lower = i;
                    } else {
                        upper = i;
                    }
                    if i == (lower + upper) >> 1 {
                        break;
                    }
                }
                let i = i.min(last);
                (i, i as f64 + (pt[0] - p[i]) / (p[i + 1] - p[i]))
            }
        };
        let fi = i as f64;
        let (c0, c1) = if x > fi + 2.0 {
            let c0 = 1.0 / (fi - 1.0 - x);
            (c0, -2.0 * c0)
        } else if x < fi - 1.0 {
            let c1 = 1.0 / (x - fi);
            (-2.0 * c1, c1)
        } else {
            (fi + 1.0 - x, x - fi)
        };
        let (c0, c1) = (c0 * coef, c1 * coef);
        if d + 1 < self.dims.len() {
            let stride: usize = self.dims[d + 1..].iter().map(|d| d.ne).product();
            let base = offset + i * stride;
            self.interp(d + 1, base, &pt[1..], c0) + self.interp(d + 1, base + stride, &pt[1..], c1)
        } else {
            c0 * self.values[offset + i] + c1 * self.values[offset + i + 1]
        }
    }
}
