//! The display filter: an edge-preserving, variance-guided smoothing of a progressive image's
//! mean radiance, for the viewport only (metrics and pictures always read the unfiltered mean).
//!
//! Two passes, both driven by each pixel's standard error of the mean (SE), so that what is
//! certain is never touched and the filter fades out by itself as the image converges:
//!
//! 1. **Outlier clamp.** A pixel brighter (darker) than 7 of its 8 neighbours by more than
//!    [`CLAMP_KEEP_SE`] of its neighbours' standard errors is pulled towards them, by at most
//!    [`CLAMP_SE`] of its standard errors: an isolated firefly (SE about its own value) goes, an
//!    isolated pixel that is certain (the sun disc, SE ≈ 0) stays.
//! 2. **Edge-avoiding à-trous wavelet filter** (Dammertz, Sewtz, Hanika and Lensch 2010) with the
//!    luminance edge-stopping function of SVGF (Schied et al. 2017): [`LEVELS`] passes of a 3×3
//!    B-spline kernel with holes 1, 2, 4, … pixels apart, each tap weighted by
//!    exp(−|ΔL| / (σ_L · SE_p)), |ΔL| a colour difference in cd/m² and SE_p the centre's standard
//!    error; the variance is filtered along with the image (Σw²·var / (Σw)²), so each pass trusts
//!    the smoother estimate of the one before. A difference of many standard errors (a window
//!    edge, a sun patch's boundary) stops the filter; one within the noise is smoothed.
//!
//! The per-pixel variance of an image of few passes is itself noisy (from 2 passes a pixel whose
//! two samples agree by chance claims SE ≈ 0), so the filter is guided by the 5×5 neighbourhood's
//! mean variance; with a single pass (no per-pixel variance) the guide is the spatial variance of
//! the luminance over 5×5 pixels, as SVGF does on a short history. As SE → 0 every weight but the
//! centre's and those of identical neighbours vanishes: a converged image is shown unfiltered.

use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use rayon::prelude::*;

/// Edge-stopping width in standard errors (SVGF's σ_l; 3 rather than SVGF's 4 keeps the sample
/// office's sun-patch boundary sharper at the same freedom from specks, tests/display.rs).
pub const SIGMA_L: f32 = 3.0;
/// The most an isolated pixel is moved by the outlier clamp, in its standard errors. Generous
/// because path-tracing noise is far from Gaussian: a pixel behind glass that reflects in 17 %
/// of its paths shows black in both of its first two passes one time in 35, 4 SE off.
pub const CLAMP_SE: f32 = 6.0;
/// Excess (in the guide's standard errors) beyond its neighbours' range that an isolated pixel
/// keeps: ordinary noise maxima and minima (2 pixels in 9 of a noise field) are left to the
/// wavelet filter, only outliers are clamped (clamping every local extreme darkens noisy
/// regions, as noise is skewed towards rare bright samples).
pub const CLAMP_KEEP_SE: f32 = 2.0;
/// The variance guide is the mean over (2r+1)² pixels (r = 2: 25 pixels, so that one pixel's
/// two-sample variance can neither hide nor dominate the noise of its neighbourhood).
pub const GUIDE_RADIUS: usize = 2;
/// À-trous passes (holes 1, 2, 4, 8, 16 pixels: a 63-pixel footprint).
pub const LEVELS: usize = 5;

/// The colour-difference weights: luminance weights in cd/m² per W/sr/m², applied to the
/// absolute channel differences, so that a grey change reads as its luminance change and two
/// colours of equal luminance still differ (they are not blended once their noise is gone).
const DIFF_WEIGHTS: [f32; 3] = [
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[0]) as f32,
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[1]) as f32,
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[2]) as f32,
];

/// The 3×3 B-spline kernel's 1-D weights at offsets −1, 0, 1.
const KERNEL: [f32; 3] = [0.25, 0.5, 0.25];

#[inline]
fn luminance(c: [f32; 3]) -> f32 {
    DIFF_WEIGHTS[0] * c[0] + DIFF_WEIGHTS[1] * c[1] + DIFF_WEIGHTS[2] * c[2]
}

#[inline]
fn difference(a: [f32; 3], b: [f32; 3]) -> f32 {
    DIFF_WEIGHTS[0] * (a[0] - b[0]).abs()
        + DIFF_WEIGHTS[1] * (a[1] - b[1]).abs()
        + DIFF_WEIGHTS[2] * (a[2] - b[2]).abs()
}

/// e^(−x) for 0 ≤ x ≤ 20 to 0.03 % (2^t as 2^⌈t⌉ by its exponent bits times a 5th-order Taylor
/// polynomial of 2^f, f ∈ (−1, 0]): the wavelet's weights need no more, and it spares a libm
/// call per tap (up to 12 million per 512² image). ⌈t⌉ comes from adding 1.5·2²³ (the sum's
/// low mantissa bits are t rounded to an integer) rather than a float-to-int conversion, so that
/// the à-trous loop vectorises: that made a pass 2× faster.
#[inline]
fn exp_neg(x: f32) -> f32 {
    const ROUND: f32 = 12_582_912.0; // 1.5·2²³
    let t = -x * std::f32::consts::LOG2_E;
    let big = t + ROUND;
    let rounded = big - ROUND;
    // ⌈t⌉ = round(t), plus 1 where rounding went down.
    let up = rounded < t;
    let i = (big.to_bits() as i32 - ROUND.to_bits() as i32) + up as i32;
    let f = t - (rounded + if up { 1.0 } else { 0.0 });
    let p = 1.0
        + f * (std::f32::consts::LN_2 + f * (0.240_226_5 + f * (0.055_504_1 + f * (0.009_618_13 + f * 0.001_333_36))));
    f32::from_bits(((i + 127) as u32) << 23) * p
}

#[inline]
fn finite(c: [f32; 3]) -> bool {
    c[0].is_finite() && c[1].is_finite() && c[2].is_finite()
}

/// The display filter of a `width`×`height` mean radiance image (W/sr/m² RGB, rows from the top),
/// given the per-pixel variance of its mean luminance (cd/m²)² and the number of passes averaged.
/// With no passes (a preview without variance) the image is returned as is. Non-finite pixels
/// are left as they are and never spread to their neighbours; non-finite or negative variances
/// count as unknown (0). The output is finite wherever the input is.
pub fn filter_display(
    width: usize,
    height: usize,
    radiance: &[[f32; 3]],
    variance_of_mean: &[f32],
    passes: u32,
) -> Vec<[f32; 3]> {
    assert!(radiance.len() == width * height && variance_of_mean.len() == width * height, "image sizes must match");
    if passes == 0 || width == 0 || height == 0 {
        return radiance.to_vec();
    }
    let grid = Grid { width, height };
    // Luminance once per pixel (every pass below reads it), NaN where the colour is not finite.
    let lum: Vec<f32> = radiance.iter().map(|&c| if finite(c) { luminance(c) } else { f32::NAN }).collect();
    let (guide, others) = if passes >= 2 {
        grid.mean_variance(&lum, variance_of_mean)
    } else {
        let g = grid.spatial_variance(&lum, 2);
        (g.clone(), g)
    };
    let clamped = grid.clamp_outliers(radiance, &lum, variance_of_mean, &guide, &others);
    let mut planes = Planes::new(grid, &clamped, &guide);
    // Two buffers taking turns (a fresh 4 MB one per pass costs its page faults).
    let mut spare = planes.data.clone();
    for level in 0..LEVELS {
        planes.a_trous(1 << level, &mut spare);
        std::mem::swap(&mut planes.data, &mut spare);
    }
    grid.limit_change(radiance, &lum, variance_of_mean, &planes)
}

#[derive(Clone, Copy)]
struct Grid {
    width: usize,
    height: usize,
}

/// The most a pixel's displayed luminance may move, in standard errors of its 3×3 neighbourhood
/// (see [`Grid::limit_change`]). The bound raises the overcast fisheye view's salt-and-pepper at
/// 1 s from 0.26 % to 0.58 % (the same with 4 or 10): pixels of a certain neighbourhood stay raw.
pub const CHANGE_SE: f32 = 10.0;

impl Grid {
    /// Bound each pixel's change by CHANGE_SE × the local uncertainty: the largest per-pixel
    /// variance of the mean in its 3×3 neighbourhood, or the neighbourhood's spatial variance if
    /// larger. Where that is 0 — a region certain around the pixel, like the inside of a black
    /// box next to a noisy edge — the pixel is shown unfiltered, so the à-trous passes (whose
    /// guide is averaged over 5×5 pixels) cannot carry an uncertain edge's light into it.
    fn limit_change(&self, raw: &[[f32; 3]], lum: &[f32], var: &[f32], filtered: &Planes) -> Vec<[f32; 3]> {
        let spatial = self.spatial_variance(lum, 1);
        // The 3×3 maximum of the finite variances (max is exact in any order: separable).
        let known: Vec<f32> = var.iter().map(|&v| if v.is_finite() { v.max(0.0) } else { 0.0 }).collect();
        let largest = self.box_max(&known);
        let mut out = vec![[0.0f32; 3]; self.width * self.height];
        out.par_chunks_mut(self.width).enumerate().for_each(|(y, row)| {
            let f_row = filtered.row(y);
            for (x, o) in row.iter_mut().enumerate() {
                let p = y * self.width + x;
                let r = raw[p];
                let f = [f_row[x], f_row[filtered.stride + x], f_row[2 * filtered.stride + x]];
                *o = if !finite(r) || !finite(f) {
                    r
                } else {
                    let limit = CHANGE_SE * largest[p].max(spatial[p]).sqrt();
                    let change = (luminance(f) - lum[p]).abs();
                    if change <= limit {
                        f
                    } else {
                        let k = limit / change;
                        [r[0] + (f[0] - r[0]) * k, r[1] + (f[1] - r[1]) * k, r[2] + (f[2] - r[2]) * k]
                    }
                };
            }
        });
        out
    }

    /// Map every pixel (in parallel over rows) from its coordinates.
    fn map<T: Send + Default + Clone>(&self, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
        let mut out = vec![T::default(); self.width * self.height];
        out.par_chunks_mut(self.width).enumerate().for_each(|(y, row)| {
            for (x, o) in row.iter_mut().enumerate() {
                *o = f(x, y);
            }
        });
        out
    }

    /// Indices of the pixels within `r` of (x, y) (the pixel itself included), clipped to the image.
    fn window(&self, x: usize, y: usize, r: usize) -> impl Iterator<Item = usize> + '_ {
        let (x0, x1) = (x.saturating_sub(r), (x + r).min(self.width - 1));
        let (y0, y1) = (y.saturating_sub(r), (y + r).min(self.height - 1));
        (y0..=y1).flat_map(move |j| (x0..=x1).map(move |i| j * self.width + i))
    }

    /// Sums over the (2r+1)² window of each pixel (clipped to the image) of `K` per-pixel
    /// quantities, in f64: a horizontal then a vertical running window, 2 × (2r+1) adds per
    /// pixel and quantity instead of (2r+1)².
    fn box_sums<const K: usize>(&self, values: &[[f64; K]], r: usize) -> Vec<[f64; K]> {
        let (w, h) = (self.width, self.height);
        let mut across = vec![[0.0f64; K]; w * h];
        across.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            let src = &values[y * w..(y + 1) * w];
            for (x, o) in row.iter_mut().enumerate() {
                for v in &src[x.saturating_sub(r)..=(x + r).min(w - 1)] {
                    for k in 0..K {
                        o[k] += v[k];
                    }
                }
            }
        });
        let mut out = vec![[0.0f64; K]; w * h];
        out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            for j in y.saturating_sub(r)..=(y + r).min(h - 1) {
                for (o, v) in row.iter_mut().zip(&across[j * w..(j + 1) * w]) {
                    for k in 0..K {
                        o[k] += v[k];
                    }
                }
            }
        });
        out
    }

    /// The largest value in each pixel's 3×3 window (clipped to the image), separably.
    fn box_max(&self, values: &[f32]) -> Vec<f32> {
        let (w, h) = (self.width, self.height);
        let across = self.map(|x, y| {
            values[y * w + x.saturating_sub(1)..=y * w + (x + 1).min(w - 1)].iter().fold(0.0f32, |a, &b| a.max(b))
        });
        self.map(|x, y| (y.saturating_sub(1)..=(y + 1).min(h - 1)).map(|j| across[j * w + x]).fold(0.0f32, f32::max))
    }

    /// The neighbourhood's mean of the known per-pixel variances (the guide of ≥ 2 passes), and
    /// the same mean without the pixel itself (its neighbours' noise, which the outlier clamp
    /// measures a candidate outlier against: a firefly's own variance must not excuse it).
    fn mean_variance(&self, lum: &[f32], var: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let known = |q: usize| var[q].is_finite() && var[q] >= 0.0 && lum[q].is_finite();
        let values: Vec<[f64; 2]> =
            (0..var.len()).map(|q| if known(q) { [var[q] as f64, 1.0] } else { [0.0, 0.0] }).collect();
        let sums = self.box_sums(&values, GUIDE_RADIUS);
        sums.iter()
            .enumerate()
            .map(|(p, &[sum, n])| {
                let mean = if n == 0.0 { 0.0 } else { sum / n };
                let others = if !known(p) {
                    mean
                } else if n <= 1.0 {
                    0.0
                } else {
                    ((sum - var[p] as f64) / (n - 1.0)).max(0.0)
                };
                (mean as f32, others as f32)
            })
            .unzip()
    }

    /// The spatial variance of the luminance within `r` pixels (5×5: the guide of a single pass;
    /// 3×3: [`Grid::limit_change`]'s local uncertainty).
    fn spatial_variance(&self, lum: &[f32], r: usize) -> Vec<f32> {
        let values: Vec<[f64; 3]> = lum
            .iter()
            .map(|&l| if l.is_finite() { [l as f64, (l as f64) * (l as f64), 1.0] } else { [0.0; 3] })
            .collect();
        self.box_sums(&values, r)
            .iter()
            .map(|&[s, s2, n]| {
                if n < 2.0 {
                    return 0.0;
                }
                let m = s / n;
                ((s2 / n - m * m) * n / (n - 1.0)).max(0.0) as f32
            })
            .collect()
    }

    /// Pull each isolated extreme pixel towards its neighbours' range: it keeps CLAMP_KEEP_SE of
    /// its neighbours' standard error (`others`) beyond that range and moves by at most CLAMP_SE
    /// of its own (the larger of its own and the guide's). "Isolated" is brighter (darker) than
    /// 7 of its 8 neighbours, so that two fireflies side by side count too, while a line one
    /// pixel wide (two neighbours along it) or a corner does not.
    fn clamp_outliers(
        &self,
        radiance: &[[f32; 3]],
        lum: &[f32],
        var: &[f32],
        guide: &[f32],
        others: &[f32],
    ) -> Vec<[f32; 3]> {
        self.map(|x, y| {
            let p = y * self.width + x;
            let c = radiance[p];
            let l = lum[p];
            if !l.is_finite() {
                return c;
            }
            // The two smallest and two largest neighbour luminances.
            let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
            let mut n = 0u32;
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(self.width - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(self.height - 1));
            for j in y0..=y1 {
                let row = &lum[j * self.width..(j + 1) * self.width];
                for (i, &lq) in row.iter().enumerate().take(x1 + 1).skip(x0) {
                    if (i, j) == (x, y) || !lq.is_finite() {
                        continue;
                    }
                    if lq < lo[0] {
                        lo = [lq, lo[0]];
                    } else if lq < lo[1] {
                        lo[1] = lq;
                    }
                    if lq > hi[0] {
                        hi = [lq, hi[0]];
                    } else if lq > hi[1] {
                        hi[1] = lq;
                    }
                    n += 1;
                }
            }
            if n < 3 || (lo[1]..=hi[1]).contains(&l) {
                return c;
            }
            let own = if var[p].is_finite() { var[p].max(0.0) } else { 0.0 };
            let reach = CLAMP_SE * own.max(guide[p]).sqrt();
            let keep = CLAMP_KEEP_SE * others[p].sqrt();
            let target = if l > hi[1] {
                l - reach.min((l - hi[1] - keep).max(0.0))
            } else {
                l + reach.min((lo[1] - l - keep).max(0.0))
            };
            if l > 0.0 {
                let f = target / l;
                [c[0] * f, c[1] * f, c[2] * f]
            } else {
                // A black pixel raised: it takes its neighbours' mean colour.
                let mut mean = [0.0f32; 3];
                for q in self.window(x, y, 1).filter(|&q| q != p && lum[q].is_finite()) {
                    for k in 0..3 {
                        mean[k] += radiance[q][k];
                    }
                }
                let lm = luminance(mean);
                let f = if lm > 0.0 { target / lm } else { 0.0 };
                [mean[0] * f, mean[1] * f, mean[2] * f]
            }
        })
    }
}

/// The image and its variance as planes for the à-trous passes: per row, R, G, B and variance,
/// each [`Planes::PAD`] pixels wider on either side than the image, plus a weight (1 where the
/// pixel is finite, 0 where it is not or lies in the padding, whose values are 0). Padding and
/// weights let a pass run its taps over a whole row without bounds or finiteness tests, so
/// that the compiler vectorises them (4 pixels at a time with SSE2).
struct Planes {
    grid: Grid,
    /// Floats per plane row: the width rounded up to whole [`LANES`], + 2 PAD.
    stride: usize,
    /// Row y's R, G, B and variance planes at `data[4 y stride ..]`, one after the other.
    data: Vec<f32>,
    /// 1 or 0 per padded pixel (`weight[y stride + PAD + x]`), the same for every pass.
    weight: Vec<f32>,
}

impl Planes {
    /// The largest hole: every tap of every pass lands in the row or its padding.
    const PAD: usize = 1 << (LEVELS - 1);

    fn new(grid: Grid, image: &[[f32; 3]], var: &[f32]) -> Planes {
        let stride = grid.width.div_ceil(LANES) * LANES + 2 * Self::PAD;
        let mut data = vec![0.0f32; 4 * stride * grid.height];
        let mut weight = vec![0.0f32; stride * grid.height];
        for y in 0..grid.height {
            let block = &mut data[4 * stride * y..4 * stride * (y + 1)];
            for x in 0..grid.width {
                let (c, v) = (image[y * grid.width + x], var[y * grid.width + x]);
                if finite(c) {
                    for (k, &ck) in c.iter().enumerate() {
                        block[k * stride + Self::PAD + x] = ck;
                    }
                    block[3 * stride + Self::PAD + x] = v;
                    weight[y * stride + Self::PAD + x] = 1.0;
                }
            }
        }
        Planes { grid, stride, data, weight }
    }

    /// Row y's block (R, G, B, variance planes), starting at pixel 0 of the image (not the padding).
    fn row(&self, y: usize) -> &[f32] {
        &self.data[4 * self.stride * y + Self::PAD..4 * self.stride * (y + 1)]
    }

    /// One à-trous pass with holes `step` pixels apart: the filtered image and its variance,
    /// written into `out` (planes of the same layout whose padding and non-finite pixels hold
    /// 0: they are not written). The taps are visited in the same order (rows, then columns of
    /// the kernel) and summed with the same operations as per pixel, so padding and weights
    /// change nothing: a tap of weight 0 adds exactly 0.
    fn a_trous(&self, step: usize, out: &mut [f32]) {
        let (h, stride, wl) = (self.grid.height, self.stride, self.lanes_width());
        out.par_chunks_mut(4 * stride).enumerate().for_each(|(y, out)| {
            let centre = &self.data[4 * stride * y..4 * stride * (y + 1)];
            let plane = |k: usize| &centre[k * stride + Self::PAD..][..wl];
            let (cr, cg, cb, cv) = (plane(0), plane(1), plane(2), plane(3));
            // 1/(σ_L·SE); an SE of 0 (certain, or no noise seen) keeps only identical neighbours.
            let inv_width: Vec<f32> = cv
                .iter()
                .map(|&v| {
                    let se = v.max(0.0).sqrt();
                    if se > 0.0 { 1.0 / (SIGMA_L * se) } else { f32::INFINITY }
                })
                .collect();
            // Σw·R, Σw·G, Σw·B, Σw, Σw²·var per pixel of the row.
            let mut sums = [vec![0.0f32; wl], vec![0.0f32; wl], vec![0.0f32; wl], vec![0.0f32; wl], vec![0.0f32; wl]];
            for (dy, ky) in KERNEL.iter().enumerate() {
                let Some(j) = (y + dy * step).checked_sub(step).filter(|&j| j < h) else { continue };
                let block = &self.data[4 * stride * j..4 * stride * (j + 1)];
                for (dx, kx) in KERNEL.iter().enumerate() {
                    // Column x + (dx − 1)·step of row j, in the padded planes.
                    let at = Self::PAD + dx * step - step;
                    let q = [
                        &block[at..][..wl],
                        &block[stride + at..][..wl],
                        &block[2 * stride + at..][..wl],
                        &block[3 * stride + at..][..wl],
                        &self.weight[j * stride + at..][..wl],
                    ];
                    let [sr, sg, sb, sw, sv] = &mut sums;
                    for x0 in (0..wl).step_by(LANES) {
                        tap_lanes(
                            ky * kx,
                            [lanes(cr, x0), lanes(cg, x0), lanes(cb, x0), lanes(&inv_width, x0)],
                            q.map(|p| lanes(p, x0)),
                            [
                                lanes_mut(sr, x0),
                                lanes_mut(sg, x0),
                                lanes_mut(sb, x0),
                                lanes_mut(sw, x0),
                                lanes_mut(sv, x0),
                            ],
                        );
                    }
                }
            }
            let cw = &self.weight[y * stride + Self::PAD..][..wl];
            let (or, rest) = out.split_at_mut(stride);
            let (og, rest) = rest.split_at_mut(stride);
            let (ob, ov) = rest.split_at_mut(stride);
            let [sr, sg, sb, sw, sv] = &sums;
            for x in 0..wl {
                let o = Self::PAD + x;
                if cw[x] == 0.0 {
                    // Not finite, or past the row's end: kept out of every sum (its planes hold 0).
                    continue;
                }
                // Σw ≥ the centre's own weight (1/4) > 0.
                let inv = 1.0 / sw[x];
                (or[o], og[o], ob[o], ov[o]) = (sr[x] * inv, sg[x] * inv, sb[x] * inv, sv[x] * inv * inv);
            }
        });
    }

    /// The row width the passes run over: the image's, rounded up to whole [`LANES`].
    fn lanes_width(&self) -> usize {
        self.grid.width.div_ceil(LANES) * LANES
    }
}

/// Pixels one call of [`tap_lanes`] filters: fixed-size arrays the compiler maps onto SIMD
/// registers (two SSE2 registers; the per-pixel loop of the same arithmetic did not vectorise).
const LANES: usize = 8;

fn lanes(s: &[f32], x0: usize) -> &[f32; LANES] {
    s[x0..x0 + LANES].try_into().expect("LANES floats")
}

fn lanes_mut(s: &mut [f32], x0: usize) -> &mut [f32; LANES] {
    (&mut s[x0..x0 + LANES]).try_into().expect("LANES floats")
}

/// One à-trous tap of kernel weight `k` for LANES pixels: centre R, G, B and 1/(σ_L·SE)
/// (`c`), the tapped neighbours' R, G, B, variance and weight (`q`), added to the sums Σw·R,
/// Σw·G, Σw·B, Σw and Σw²·var (`acc`) in the per-pixel filter's order of operations.
#[inline(always)]
fn tap_lanes(k: f32, c: [&[f32; LANES]; 4], q: [&[f32; LANES]; 5], acc: [&mut [f32; LANES]; 5]) {
    // Copies: references inside arrays carry no no-alias promise, and without one the compiler
    // does not vectorise (the sums could alias the inputs).
    let [cr, cg, cb, inv_width] = c.map(|a| *a);
    let [qr, qg, qb, qv, qw] = q.map(|a| *a);
    let [ar, ag, ab, aw, av] = acc;
    let (mut sr, mut sg, mut sb, mut sw, mut sv) = (*ar, *ag, *ab, *aw, *av);
    for x in 0..LANES {
        let d = difference([cr[x], cg[x], cb[x]], [qr[x], qg[x], qb[x]]);
        let t = if d == 0.0 { 0.0 } else { d * inv_width[x] };
        // Beyond 20 widths a weight (< 2e-9) changes nothing: 0.
        let e = exp_neg(t.min(20.0));
        let edge = if t < 20.0 { e } else { 0.0 };
        let wt = k * edge * qw[x];
        sr[x] += wt * qr[x];
        sg[x] += wt * qg[x];
        sb[x] += wt * qb[x];
        sw[x] += wt;
        sv[x] += wt * wt * qv[x];
    }
    (*ar, *ag, *ab, *aw, *av) = (sr, sg, sb, sw, sv);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filter as first written, pixel by pixel (the specification the planes and box sums
    /// above must reproduce; about 3× slower).
    mod straightforward {
        use super::super::*;

        /// The display filter of a `width`×`height` mean radiance image (W/sr/m² RGB, rows from the top),
        /// given the per-pixel variance of its mean luminance (cd/m²)² and the number of passes averaged.
        /// With no passes (a preview without variance) the image is returned as is. Non-finite pixels
        /// are left as they are and never spread to their neighbours; non-finite or negative variances
        /// count as unknown (0). The output is finite wherever the input is.
        pub fn filter_display(
            width: usize,
            height: usize,
            radiance: &[[f32; 3]],
            variance_of_mean: &[f32],
            passes: u32,
        ) -> Vec<[f32; 3]> {
            assert!(
                radiance.len() == width * height && variance_of_mean.len() == width * height,
                "image sizes must match"
            );
            if passes == 0 || width == 0 || height == 0 {
                return radiance.to_vec();
            }
            let grid = Grid { width, height };
            let (guide, others) = if passes >= 2 {
                grid.mean_variance(radiance, variance_of_mean)
            } else {
                let g = grid.spatial_variance(radiance, 2);
                (g.clone(), g)
            };
            let clamped = grid.clamp_outliers(radiance, variance_of_mean, &guide, &others);
            let (mut image, mut variance) = (clamped, guide);
            for level in 0..LEVELS {
                (image, variance) = grid.a_trous(&image, &variance, 1 << level);
            }
            grid.limit_change(radiance, variance_of_mean, &grid.spatial_variance(radiance, 1), &image)
        }

        struct Grid {
            width: usize,
            height: usize,
        }

        impl Grid {
            /// Bound each pixel's change by CHANGE_SE × the local uncertainty: the largest per-pixel
            /// variance of the mean in its 3×3 neighbourhood, or the neighbourhood's spatial variance if
            /// larger. Where that is 0 — a region certain around the pixel, like the inside of a black
            /// box next to a noisy edge — the pixel is shown unfiltered, so the à-trous passes (whose
            /// guide is averaged over 5×5 pixels) cannot carry an uncertain edge's light into it.
            fn limit_change(
                &self,
                raw: &[[f32; 3]],
                var: &[f32],
                spatial: &[f32],
                filtered: &[[f32; 3]],
            ) -> Vec<[f32; 3]> {
                self.map(|x, y| {
                    let p = y * self.width + x;
                    let (r, f) = (raw[p], filtered[p]);
                    if !finite(r) || !finite(f) {
                        return r;
                    }
                    let largest = self.window(x, y, 1).map(|q| var[q]).filter(|v| v.is_finite()).fold(0.0f32, f32::max);
                    let v = largest.max(spatial[p]);
                    let limit = CHANGE_SE * v.sqrt();
                    let change = (luminance(f) - luminance(r)).abs();
                    if change <= limit {
                        return f;
                    }
                    let k = limit / change;
                    [r[0] + (f[0] - r[0]) * k, r[1] + (f[1] - r[1]) * k, r[2] + (f[2] - r[2]) * k]
                })
            }

            /// Map every pixel (in parallel over rows) from its coordinates.
            fn map<T: Send + Default + Clone>(&self, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
                let mut out = vec![T::default(); self.width * self.height];
                out.par_chunks_mut(self.width).enumerate().for_each(|(y, row)| {
                    for (x, o) in row.iter_mut().enumerate() {
                        *o = f(x, y);
                    }
                });
                out
            }

            /// Indices of the pixels within `r` of (x, y) (the pixel itself included), clipped to the image.
            fn window(&self, x: usize, y: usize, r: usize) -> impl Iterator<Item = usize> + '_ {
                let (x0, x1) = (x.saturating_sub(r), (x + r).min(self.width - 1));
                let (y0, y1) = (y.saturating_sub(r), (y + r).min(self.height - 1));
                (y0..=y1).flat_map(move |j| (x0..=x1).map(move |i| j * self.width + i))
            }

            /// The neighbourhood's mean of the known per-pixel variances (the guide of ≥ 2 passes), and
            /// the same mean without the pixel itself (its neighbours' noise, which the outlier clamp
            /// measures a candidate outlier against: a firefly's own variance must not excuse it).
            fn mean_variance(&self, radiance: &[[f32; 3]], var: &[f32]) -> (Vec<f32>, Vec<f32>) {
                let both = self.map(|x, y| {
                    let p = y * self.width + x;
                    let known = |q: usize| var[q].is_finite() && var[q] >= 0.0 && finite(radiance[q]);
                    let (mut sum, mut n) = (0.0f64, 0u32);
                    for q in self.window(x, y, GUIDE_RADIUS).filter(|&q| known(q)) {
                        sum += var[q] as f64;
                        n += 1;
                    }
                    let mean = if n == 0 { 0.0 } else { sum / n as f64 };
                    let others = match (known(p), n) {
                        (true, 1) => 0.0,
                        (true, _) => ((sum - var[p] as f64) / (n - 1) as f64).max(0.0),
                        (false, _) => mean,
                    };
                    (mean as f32, others as f32)
                });
                both.into_iter().unzip()
            }

            /// The spatial variance of the luminance within `r` pixels (5×5: the guide of a single pass;
            /// 3×3: [`Grid::limit_change`]'s local uncertainty).
            fn spatial_variance(&self, radiance: &[[f32; 3]], r: usize) -> Vec<f32> {
                self.map(|x, y| {
                    let (mut s, mut s2, mut n) = (0.0f64, 0.0f64, 0u32);
                    for q in self.window(x, y, r) {
                        if finite(radiance[q]) {
                            let l = luminance(radiance[q]) as f64;
                            s += l;
                            s2 += l * l;
                            n += 1;
                        }
                    }
                    if n < 2 {
                        return 0.0;
                    }
                    let m = s / n as f64;
                    ((s2 / n as f64 - m * m) * n as f64 / (n - 1) as f64).max(0.0) as f32
                })
            }

            /// Pull each isolated extreme pixel towards its neighbours' range: it keeps CLAMP_KEEP_SE of
            /// its neighbours' standard error (`others`) beyond that range and moves by at most CLAMP_SE
            /// of its own (the larger of its own and the guide's). "Isolated" is brighter (darker) than
            /// 7 of its 8 neighbours, so that two fireflies side by side count too, while a line one
            /// pixel wide (two neighbours along it) or a corner does not.
            fn clamp_outliers(
                &self,
                radiance: &[[f32; 3]],
                var: &[f32],
                guide: &[f32],
                others: &[f32],
            ) -> Vec<[f32; 3]> {
                self.map(|x, y| {
                    let p = y * self.width + x;
                    let c = radiance[p];
                    if !finite(c) {
                        return c;
                    }
                    let l = luminance(c);
                    // The two smallest and two largest neighbour luminances.
                    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
                    let (mut mean, mut n) = ([0.0f32; 3], 0u32);
                    for q in self.window(x, y, 1).filter(|&q| q != p && finite(radiance[q])) {
                        let lq = luminance(radiance[q]);
                        if lq < lo[0] {
                            lo = [lq, lo[0]];
                        } else if lq < lo[1] {
                            lo[1] = lq;
                        }
                        if lq > hi[0] {
                            hi = [lq, hi[0]];
                        } else if lq > hi[1] {
                            hi[1] = lq;
                        }
                        for k in 0..3 {
                            mean[k] += radiance[q][k];
                        }
                        n += 1;
                    }
                    if n < 3 || (lo[1]..=hi[1]).contains(&l) {
                        return c;
                    }
                    let own = if var[p].is_finite() { var[p].max(0.0) } else { 0.0 };
                    let reach = CLAMP_SE * own.max(guide[p]).sqrt();
                    let keep = CLAMP_KEEP_SE * others[p].sqrt();
                    let target = if l > hi[1] {
                        l - reach.min((l - hi[1] - keep).max(0.0))
                    } else {
                        l + reach.min((lo[1] - l - keep).max(0.0))
                    };
                    if l > 0.0 {
                        let f = target / l;
                        [c[0] * f, c[1] * f, c[2] * f]
                    } else {
                        // A black pixel raised: it takes its neighbours' mean colour.
                        let lm = luminance(mean);
                        let f = if lm > 0.0 { target / lm } else { 0.0 };
                        [mean[0] * f, mean[1] * f, mean[2] * f]
                    }
                })
            }

            /// One à-trous pass with holes `step` pixels apart: the filtered image and its variance.
            fn a_trous(&self, image: &[[f32; 3]], var: &[f32], step: usize) -> (Vec<[f32; 3]>, Vec<f32>) {
                let out = self.map(|x, y| {
                    let p = y * self.width + x;
                    let c = image[p];
                    if !finite(c) {
                        return (c, var[p]);
                    }
                    // 1/(σ_L·SE); an SE of 0 (certain, or no noise seen) keeps only identical neighbours.
                    let se = var[p].max(0.0).sqrt();
                    let inv_width = if se > 0.0 { 1.0 / (SIGMA_L * se) } else { f32::INFINITY };
                    let (mut sum, mut w_sum, mut v_sum) = ([0.0f32; 3], 0.0f32, 0.0f32);
                    for (dy, ky) in KERNEL.iter().enumerate() {
                        let Some(j) = (y + dy * step).checked_sub(step).filter(|&j| j < self.height) else { continue };
                        for (dx, kx) in KERNEL.iter().enumerate() {
                            let Some(i) = (x + dx * step).checked_sub(step).filter(|&i| i < self.width) else {
                                continue;
                            };
                            let q = j * self.width + i;
                            let cq = image[q];
                            if !finite(cq) {
                                continue;
                            }
                            let d = difference(c, cq);
                            let x = d * inv_width;
                            // Beyond 20 widths a weight (< 2e-9) changes nothing: skip the exp.
                            let edge = if d == 0.0 {
                                1.0
                            } else if x < 20.0 {
                                exp_neg(x)
                            } else {
                                continue;
                            };
                            let w = ky * kx * edge;
                            for k in 0..3 {
                                sum[k] += w * cq[k];
                            }
                            w_sum += w;
                            v_sum += w * w * var[q];
                        }
                    }
                    // w_sum ≥ the centre's own weight (1/4) > 0.
                    let inv = 1.0 / w_sum;
                    ([sum[0] * inv, sum[1] * inv, sum[2] * inv], v_sum * inv * inv)
                });
                out.into_iter().unzip()
            }
        }
    }

    /// A deterministic noise in [−1, 1) (a hash of the index).
    fn noise(i: usize) -> f32 {
        let mut h = (i as u32).wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
        h ^= h >> 15;
        h = h.wrapping_mul(0x2c1b_3c6d);
        h ^= h >> 12;
        (h as f32 / u32::MAX as f32) * 2.0 - 1.0
    }

    fn grey(v: f32) -> [f32; 3] {
        [v, v, v]
    }

    #[test]
    fn a_flat_noisy_field_with_a_firefly_is_cleaned() {
        let (w, h) = (48, 48);
        // Mean 1 W/sr/m² (179 cd/m²) ± 10 %, standard error 10 % of the mean; a firefly of 100×
        // at the centre whose standard error is its own size (one hit in two passes).
        let se = 0.1 * 179.0f32;
        let mut rgb: Vec<[f32; 3]> = (0..w * h).map(|i| grey(1.0 + 0.1 * noise(i))).collect();
        let mut var = vec![se * se; w * h];
        let spike = 24 * w + 24;
        rgb[spike] = grey(100.0);
        var[spike] = (100.0 * 179.0f32).powi(2);
        let out = filter_display(w, h, &rgb, &var, 2);
        assert!(out.iter().all(|c| finite(*c)));
        assert!((out[spike][0] - 1.0).abs() < 0.1, "firefly left at {}", out[spike][0]);
        let max = out.iter().map(|c| c[0]).fold(0.0, f32::max);
        assert!(max < 1.2, "the firefly spread into a blob of {max}");
        // The noise (std 0.058 before) is reduced several times (away from the spike).
        let rms = |img: &[[f32; 3]]| {
            let d: Vec<f32> = (0..w * h).filter(|&i| i != spike).map(|i| img[i][0] - 1.0).collect();
            (d.iter().map(|x| x * x).sum::<f32>() / d.len() as f32).sqrt()
        };
        let (before, after) = (rms(&rgb), rms(&out));
        assert!(after < before / 3.0, "noise {before} → {after}");
    }

    #[test]
    fn a_sharp_certain_edge_and_a_certain_spike_are_kept() {
        let (w, h) = (32, 32);
        // Left half 0.2, right half 5 W/sr/m² (a window edge), a single certain bright pixel.
        let mut rgb: Vec<[f32; 3]> = (0..w * h).map(|i| grey(if i % w < w / 2 { 0.2 } else { 5.0 })).collect();
        rgb[8 * w + 4] = grey(1000.0);
        // Certain: tiny standard errors (1e-4 of the value).
        let var: Vec<f32> = rgb.iter().map(|c| (1e-4 * luminance(*c)).powi(2)).collect();
        let out = filter_display(w, h, &rgb, &var, 64);
        for (a, b) in rgb.iter().zip(&out) {
            assert!((a[0] - b[0]).abs() <= 1e-3 * a[0], "{} → {}", a[0], b[0]);
        }
    }

    #[test]
    fn a_noisy_side_is_smoothed_without_crossing_a_strong_edge() {
        let (w, h) = (32, 32);
        // Noisy dark half (0.2 ± 20 %, SE 20 %) beside a certain bright half (5): the edge holds.
        let rgb: Vec<[f32; 3]> =
            (0..w * h).map(|i| if i % w < w / 2 { grey(0.2 * (1.0 + 0.2 * noise(i))) } else { grey(5.0) }).collect();
        let var: Vec<f32> =
            (0..w * h).map(|i| if i % w < w / 2 { (0.2f32 * 0.2 * 179.0).powi(2) } else { 0.0 }).collect();
        let out = filter_display(w, h, &rgb, &var, 2);
        for y in 0..h {
            // The last dark column stays dark, the first bright one bright.
            assert!(out[y * w + w / 2 - 1][0] < 0.3, "{}", out[y * w + w / 2 - 1][0]);
            assert!((out[y * w + w / 2][0] - 5.0).abs() < 0.05, "{}", out[y * w + w / 2][0]);
        }
    }

    #[test]
    fn the_filter_fades_with_the_standard_error() {
        // A field whose noise is its standard error, as an image converging: ±10 %, ±1 % and
        // ±0.1 % of its mean. The filter's largest change follows the standard error (bounded by
        // about a dozen of them: ≤ CLAMP_SE from the clamp, ≤ σ_L/e per wavelet pass), so a
        // converged image is shown as it is, within display precision.
        let (w, h) = (32, 32);
        let change = |rel: f32| {
            let rgb: Vec<[f32; 3]> = (0..w * h).map(|i| grey(1.0 + rel * noise(i))).collect();
            let var = vec![(rel * 179.0).powi(2); w * h];
            let out = filter_display(w, h, &rgb, &var, 16);
            rgb.iter().zip(&out).map(|(a, b)| (a[0] - b[0]).abs()).fold(0.0, f32::max)
        };
        let (noisy, fair, converged) = (change(0.1), change(0.01), change(0.001));
        assert!(noisy > 0.03, "the noise (±0.1) is smoothed: largest change {noisy}");
        assert!(fair <= 12.0 * 0.01 && converged <= 12.0 * 0.001, "changes {fair}, {converged}");
        assert!(converged < noisy / 50.0, "the change {noisy} → {converged} does not fade");
    }

    /// The row planes and box sums give the straightforward filter's image: a noisy field with
    /// fireflies, black specks, a strong edge, non-finite pixels and unknown variances, on an
    /// image narrower than the largest hole, for 1, 2 and 16 passes (the box sums add in another
    /// order, in f64: equal to rounding).
    #[test]
    fn the_planes_reproduce_the_straightforward_filter() {
        for (w, h) in [(61, 47), (9, 40)] {
            let mut rgb: Vec<[f32; 3]> = (0..w * h)
                .map(|i| {
                    let base = if i % w < w / 2 { 0.3 } else { 4.0 };
                    [
                        base * (1.0 + 0.3 * noise(i)),
                        base * (1.0 + 0.3 * noise(i + 7)),
                        base * (1.0 + 0.3 * noise(i + 13)),
                    ]
                })
                .collect();
            let mut var: Vec<f32> = (0..w * h).map(|i| (0.2 * 179.0 * (1.5 + noise(i + 99))).powi(2)).collect();
            for k in (0..w * h).step_by(29) {
                rgb[k] = grey(80.0);
                var[k] = (80.0f32 * 179.0).powi(2);
            }
            for k in (5..w * h).step_by(31) {
                rgb[k] = grey(0.0);
            }
            rgb[3 * w + 2] = [f32::NAN, 1.0, 1.0];
            rgb[h / 2 * w + w / 2] = [f32::INFINITY, 0.0, 0.0];
            var[2 * w + 3] = f32::NAN;
            var[4 * w + 5] = -1.0;
            var[6 * w + 1] = f32::INFINITY;
            for region in 0..w {
                var[(h - 1) * w + region] = 0.0; // a certain bottom row
            }
            for passes in [1, 2, 16] {
                let fast = filter_display(w, h, &rgb, &var, passes);
                let slow = straightforward::filter_display(w, h, &rgb, &var, passes);
                let mut changed = 0;
                for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
                    for k in 0..3 {
                        let same = (a[k].is_nan() && b[k].is_nan()) || a[k] == b[k];
                        assert!(
                            same || (a[k] - b[k]).abs() <= 1e-5 * b[k].abs(),
                            "{w}x{h}, {passes} passes, pixel {i}: {a:?} vs {b:?}"
                        );
                    }
                    changed += (a != b && finite(*a)) as usize;
                    assert!(finite(*a) || !finite(rgb[i]), "pixel {i} became {a:?}");
                }
                let moved = fast.iter().zip(&rgb).filter(|(a, b)| a != b && finite(**b)).count();
                assert!(moved > w * h / 2, "{passes} passes: the filter moved only {moved} pixels");
                assert!(changed <= w * h / 20, "{changed} pixels differ from the straightforward filter by rounding");
            }
        }
    }

    #[test]
    fn fast_exponential() {
        for k in 0..2000 {
            let x = k as f32 * 0.01;
            let (a, b) = (exp_neg(x), (-x).exp());
            assert!((a - b).abs() <= 4e-4 * b, "e^-{x}: {a} vs {b}");
        }
    }

    #[test]
    fn zero_passes_pass_through_and_nothing_becomes_nan() {
        let rgb = vec![grey(1.0), [f32::NAN, 0.0, 0.0], grey(0.0), grey(3.0)];
        let var = vec![f32::NAN, 1.0, f32::INFINITY, -1.0];
        assert_eq!(filter_display(2, 2, &rgb, &var, 0)[3], grey(3.0));
        for passes in [1, 2, 100] {
            let out = filter_display(2, 2, &rgb, &var, passes);
            assert!(out[1][0].is_nan(), "a NaN input stays where it is");
            for k in [0, 2, 3] {
                assert!(finite(out[k]), "{passes} passes: pixel {k} {:?}", out[k]);
            }
        }
    }
}
