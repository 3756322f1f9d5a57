//! The daylight-coefficient product C = DC · S (sensors × patches times patches × hours), blocked
//! and parallel, in single precision; whole or streamed in hour blocks.
//!
//! # What is multiplied
//!
//! dctimestep multiplies channel by channel: `C[s,h,c] = Σ_p DC[s,p,c] · S[p,h,c]` (§5.5 of the
//! reference), and Honeybee then turns RGB into lux with `rmtxop -c 47.4 119.9 11.6`. The annual
//! metrics only need that lux value, so [`PhotopicSky`] folds the weights into the sky side
//! *before* the product:
//!
//! ```text
//! E[s,h] = Σ_c w_c Σ_p DC[s,p,c] S[p,h,c] = Σ_(p,c) DC[s,(p,c)] · (w_c S[p,h,c])
//! ```
//!
//! A DC row stored RGB-interleaved (`p0R p0G p0B p1R …`, as rcontrib writes it) is then already
//! one row of a sensors × 3P matrix, and the weighted sky is a 3P × hours matrix: one ordinary
//! matrix product with inner dimension 3P replaces three products and the colour conversion.
//! It costs the same multiply-adds as one RGB product, writes a third of the output, and never
//! builds the RGB result. For a 1-component (grey) DC the sky is reduced to its photopic value
//! per patch instead (inner dimension P), which is exact because a grey coefficient multiplies
//! all three channels alike. A 1-component matrix is always read as grey (R = G = B).
//! The weights are RADIANCE's exact 179 · (0.265074126, 0.670114631, 0.064811243) =
//! (47.448, 119.951, 11.601); Honeybee's rounded 47.4 119.9 11.6 are 0.1 % lower.
//!
//! [`multiply`] keeps dctimestep's channel-wise meaning for callers that want RGB out, as three
//! products with inner dimension P.
//!
//! # How
//!
//! The classic blocked GEMM layout (Goto & van de Geijn): the sky is packed once into strips of
//! `NR` = 16 hours, `k`-major, in blocks of `KC` rows of the inner dimension, and the DC rows
//! once into strips of MR sensors (the same size as the DC). Rayon tasks take blocks of sensors;
//! for each hour block and `KC` block a register micro-kernel accumulates MR × 16 tiles with
//! the sky strip in L1 and the DC strips in L2. The kernel is plain Rust over fixed-size arrays
//! that LLVM vectorises (see `strips_kernel!` for the two things that takes); on x86-64 it is
//! compiled twice more, with AVX2 + FMA and with AVX-512, and picked at run time, so a portable
//! build still uses the wide units.
//!
//! Hours whose sky column is all zero (night; half of a year) are dropped before packing, as
//! dctimestep's zero-column check does, and come back as exact zeros. Sums are in `f32`
//! (dctimestep sums in `f64` and stores `f32`): with 146 or 438 non-negative terms the results
//! differ by at most about 2·10⁻⁶ relative (measured against dctimestep on a Greensboro year).

use super::matrix::Matrix;
use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::ops::Range;

/// RGB irradiance (W/m²) to illuminance (lux): `179 · bright()` (RADIANCE's WHTEFFICACY and
/// CIE_rf/gf/bf; `rmtxop -c 47.4 119.9 11.6` rounded).
pub const PHOTOPIC_WEIGHTS: [f32; 3] = [
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[0]) as f32,
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[1]) as f32,
    (WHITE_EFFICACY * LUMINANCE_WEIGHTS[2]) as f32,
];

/// Hours per micro-tile column strip: one AVX-512 or two AVX2 registers of `f32`.
const NR: usize = 16;
/// Inner-dimension block: a packed 16-hour strip of `KC` rows is 16 KiB, sized for L1.
const KC: usize = 256;
/// Hours per packed block of the whole-matrix products; only sets the tile size.
const FULL_BLOCK_HOURS: usize = 512;
/// Most sensors per rayon task; 64 × KC packed DC values (64 KiB) stay in L2.
const MAX_TASK_ROWS: usize = 64;

/// Hourly illuminance in lux, `sensors × hours` with one component: `179 · bright(DC · S)`.
pub fn illuminance(dc: &Matrix, sky: &Matrix) -> Result<Matrix> {
    PhotopicSky::new(sky, dc.ncomp(), FULL_BLOCK_HOURS)?.illuminance(dc)
}

/// Stream hourly illuminance in blocks of `block_hours` hours (the last may be shorter) without
/// ever holding sensors × hours: see [`PhotopicSky::for_each_block`].
pub fn for_each_hour_block<F>(dc: &Matrix, sky: &Matrix, block_hours: usize, visit: F) -> Result<()>
where
    F: FnMut(Range<usize>, Range<usize>, &[f32]) -> Result<()>,
{
    PhotopicSky::new(sky, dc.ncomp(), block_hours)?.for_each_block(dc, None, visit)
}

/// dctimestep's product, channel by channel: `C[s,h,c] = Σ_p DC[s,p,c] · S[p,h,c]`, with
/// `max(ncomp)` components (a 1-component operand is grey).
pub fn multiply(dc: &Matrix, sky: &Matrix) -> Result<Matrix> {
    check_shapes(dc, sky)?;
    let (sensors, patches, hours) = (dc.rows(), dc.cols(), sky.cols());
    let ncomp = dc.ncomp().max(sky.ncomp());
    let mut out = Matrix::zeros(sensors, hours, ncomp)?;
    let lit = lit_hours(sky);
    for c in 0..ncomp {
        let (snc, sc) = (sky.ncomp(), c.min(sky.ncomp() - 1));
        let s = sky.data();
        let packed = PackedSky::new(patches, &lit, FULL_BLOCK_HOURS, |k, h| s[(k * hours + h) * snc + sc]);
        let a = DcView {
            data: dc.data(),
            row_stride: patches * dc.ncomp(),
            k_stride: dc.ncomp(),
            offset: c.min(dc.ncomp() - 1),
        };
        packed.run_full(&a, sensors, out.data_mut(), ncomp, c);
    }
    Ok(out)
}

/// A sky matrix prepared for `E = DC · S` in lux (see the module notes): photopic weights
/// folded in, night hours dropped, packed for the kernel in hour blocks. Prepare it once and
/// use it for every DC of the same kind (total and direct-only, many grids).
pub struct PhotopicSky {
    packed: PackedSky,
    dc_ncomp: usize,
    patches: usize,
}

impl PhotopicSky {
    /// Prepare `sky` (patches × hours, 1 or 3 components) for DC matrices with `dc_ncomp`
    /// components, in blocks of `block_hours` hours for [`Self::for_each_block`].
    pub fn new(sky: &Matrix, dc_ncomp: usize, block_hours: usize) -> Result<PhotopicSky> {
        if dc_ncomp != 1 && dc_ncomp != 3 {
            return Err(Error::invalid(format!("daylight coefficients need 1 or 3 components, not {dc_ncomp}")));
        }
        if block_hours == 0 {
            return Err(Error::invalid("block_hours must be at least 1"));
        }
        let (patches, hours, snc) = (sky.rows(), sky.cols(), sky.ncomp());
        let s = sky.data();
        let lit = lit_hours(sky);
        let w = PHOTOPIC_WEIGHTS;
        let packed = if dc_ncomp == 3 {
            // Row k = 3p + c of the weighted sky is w_c · S[p, ·, c].
            PackedSky::new(3 * patches, &lit, block_hours, |k, h| {
                let (p, c) = (k / 3, k % 3);
                w[c] * s[(p * hours + h) * snc + c.min(snc - 1)]
            })
        } else if snc == 3 {
            PackedSky::new(patches, &lit, block_hours, |p, h| {
                let v = &s[(p * hours + h) * 3..][..3];
                w[0] * v[0] + w[1] * v[1] + w[2] * v[2]
            })
        } else {
            let white = w[0] + w[1] + w[2];
            PackedSky::new(patches, &lit, block_hours, |p, h| white * s[p * hours + h])
        };
        Ok(PhotopicSky { packed, dc_ncomp, patches })
    }

    /// Time steps (columns of the sky matrix).
    pub fn hours(&self) -> usize {
        self.packed.hours
    }

    /// Hours whose sky column is not all zero: the ones that cost any work.
    pub fn lit_hours(&self) -> usize {
        self.packed.blocks.iter().map(|b| b.lit).sum()
    }

    fn view<'a>(&self, dc: &'a Matrix) -> Result<DcView<'a>> {
        if dc.cols() != self.patches {
            return Err(Error::invalid(format!(
                "the DC matrix has {} columns (sky patches) but the sky matrix has {} rows",
                dc.cols(),
                self.patches
            )));
        }
        if dc.ncomp() != self.dc_ncomp {
            return Err(Error::invalid(format!(
                "the sky was prepared for {}-component coefficients, this DC matrix has {}",
                self.dc_ncomp,
                dc.ncomp()
            )));
        }
        Ok(DcView { data: dc.data(), row_stride: self.packed.k, k_stride: 1, offset: 0 })
    }

    /// The whole hourly illuminance matrix, sensors × hours (one component).
    pub fn illuminance(&self, dc: &Matrix) -> Result<Matrix> {
        let a = self.view(dc)?;
        let mut out = Matrix::zeros(dc.rows(), self.hours(), 1)?;
        self.packed.run_full(&a, dc.rows(), out.data_mut(), 1, 0);
        Ok(out)
    }

    /// Compute the illuminance one hour block at a time and hand each to
    /// `visit(sensor_range, hour_range, values)`, where `values` is row-major
    /// `sensor_range.len() × hour_range.len()`. Blocks come in order: for each chunk of at most
    /// `max_sensors` sensors (all of them if `None`), every hour block from the first hour to the
    /// last. The product of a block runs in parallel; `visit` runs on the calling thread between
    /// blocks (it may parallelise itself). Memory: the packed sky plus one block,
    /// `min(sensors, max_sensors) × block_hours` values. An error from `visit` stops the stream.
    pub fn for_each_block<F>(&self, dc: &Matrix, max_sensors: Option<usize>, mut visit: F) -> Result<()>
    where
        F: FnMut(Range<usize>, Range<usize>, &[f32]) -> Result<()>,
    {
        let a = self.view(dc)?;
        let sensors = dc.rows();
        let chunk = max_sensors.unwrap_or(sensors).clamp(1, sensors.max(1));
        let kernel = Kernel::detect();
        let mut buf = Vec::new();
        for s0 in (0..sensors).step_by(chunk) {
            let rows = s0..(s0 + chunk).min(sensors);
            let packed_dc = PackedDc::new(&a, rows.clone(), self.packed.k, kernel.mr());
            for block in &self.packed.blocks {
                let width = block.hours.len();
                buf.clear();
                buf.resize(rows.len() * width, 0.0);
                let task_rows = task_rows(rows.len(), kernel.mr());
                buf.par_chunks_mut(task_rows * width).enumerate().for_each_init(
                    Scratch::default,
                    |scratch, (t, out)| {
                        let r0 = t * task_rows;
                        let n = out.len() / width;
                        self.packed.tile(kernel, &packed_dc, r0..r0 + n, block, scratch);
                        scratch.scatter(block, n, out, width, 1, 0);
                    },
                );
                visit(rows.clone(), block.hours.clone(), &buf)?;
            }
        }
        Ok(())
    }
}

fn check_shapes(dc: &Matrix, sky: &Matrix) -> Result<()> {
    if dc.cols() != sky.rows() {
        return Err(Error::invalid(format!(
            "the DC matrix has {} columns (sky patches) but the sky matrix has {} rows",
            dc.cols(),
            sky.rows()
        )));
    }
    Ok(())
}

/// Whether each sky column has any non-zero value, scanning the matrix in storage order (a
/// column-wise scan would miss the cache on every value). Weighting never turns an all-zero
/// column into a non-zero one, so this serves every product of the sky.
fn lit_hours(sky: &Matrix) -> Vec<bool> {
    let mut lit = vec![false; sky.cols()];
    for p in 0..sky.rows() {
        for (flag, v) in lit.iter_mut().zip(sky.row(p).chunks_exact(sky.ncomp())) {
            *flag |= v.iter().any(|&x| x != 0.0);
        }
    }
    lit
}

/// Sensors per rayon task: at most [`MAX_TASK_ROWS`], fewer when that would leave threads idle,
/// a multiple of the micro-kernel height.
fn task_rows(sensors: usize, mr: usize) -> usize {
    let want = sensors.div_ceil(4 * rayon::current_num_threads()).clamp(1, MAX_TASK_ROWS);
    want.div_ceil(mr) * mr
}

/// The DC side: element (sensor i, inner index k) is `data[i·row_stride + k·k_stride + offset]`.
struct DcView<'a> {
    data: &'a [f32],
    row_stride: usize,
    k_stride: usize,
    offset: usize,
}

/// One hour block of the sky side, packed: `data` is `[KC block][strip][k][j]`, the block of
/// rows `k0..k0+kl` starting at `k0 · strips · NR`, strips of `NR` lit hours zero-padded.
struct PackedBlock {
    /// The hours (sky columns) this block covers, night ones included.
    hours: Range<usize>,
    /// Number of lit hours, i.e. packed columns.
    lit: usize,
    /// Runs of consecutive lit hours (daylight is a run per day): `(first packed column, first
    /// hour relative to hours.start, length)`, so results are copied back run by run.
    runs: Vec<(usize, usize, usize)>,
    strips: usize,
    data: Vec<f32>,
}

/// The sky side of a product: `k` × `hours`, packed by hour blocks.
struct PackedSky {
    k: usize,
    hours: usize,
    blocks: Vec<PackedBlock>,
}

impl PackedSky {
    /// Pack `value(k, hour)` for `k < k_dim` and the hours where `lit` is true (the others are
    /// all zero and left out).
    fn new(k_dim: usize, lit: &[bool], block_hours: usize, value: impl Fn(usize, usize) -> f32 + Sync) -> PackedSky {
        let hours = lit.len();
        let starts: Vec<usize> = (0..hours).step_by(block_hours).collect();
        let blocks = starts
            .into_par_iter()
            .map(|h0| {
                let range = h0..(h0 + block_hours).min(hours);
                let lit: Vec<usize> = range.clone().filter(|&h| lit[h]).map(|h| h - h0).collect();
                let mut runs: Vec<(usize, usize, usize)> = Vec::new();
                for (col, &h) in lit.iter().enumerate() {
                    match runs.last_mut() {
                        Some((_, start, len)) if *start + *len == h => *len += 1,
                        _ => runs.push((col, h, 1)),
                    }
                }
                let strips = lit.len().div_ceil(NR);
                let mut data = vec![0.0f32; k_dim * strips * NR];
                for k0 in (0..k_dim).step_by(KC) {
                    let kl = KC.min(k_dim - k0);
                    let base = k0 * strips * NR;
                    for (s, cols) in lit.chunks(NR).enumerate() {
                        let strip = &mut data[base + s * kl * NR..][..kl * NR];
                        for (kk, row) in strip.chunks_exact_mut(NR).enumerate() {
                            for (slot, &h) in row.iter_mut().zip(cols) {
                                *slot = value(k0 + kk, h0 + h);
                            }
                        }
                    }
                }
                PackedBlock { hours: range, lit: lit.len(), runs, strips, data }
            })
            .collect();
        PackedSky { k: k_dim, hours, blocks }
    }

    /// Compute the whole product into `out` (sensors × hours × `ncomp`, component `comp`).
    fn run_full(&self, a: &DcView, sensors: usize, out: &mut [f32], ncomp: usize, comp: usize) {
        let kernel = Kernel::detect();
        let row_len = self.hours * ncomp;
        if sensors == 0 || row_len == 0 {
            return;
        }
        let dc = PackedDc::new(a, 0..sensors, self.k, kernel.mr());
        let task_rows = task_rows(sensors, kernel.mr());
        out.par_chunks_mut(task_rows * row_len).enumerate().for_each_init(
            Scratch::default,
            |scratch, (t, rows_out)| {
                let r0 = t * task_rows;
                let n = rows_out.len() / row_len;
                for block in &self.blocks {
                    if block.lit == 0 {
                        continue;
                    }
                    self.tile(kernel, &dc, r0..r0 + n, block, scratch);
                    let dst = &mut rows_out[block.hours.start * ncomp..];
                    scratch.scatter(block, n, dst, row_len, ncomp, comp);
                }
            },
        );
    }

    /// Compute `scratch.tile` = DC[rows] · block (padded to whole micro-tiles); `rows` are
    /// relative to the packed DC and start at a multiple of its strip height.
    fn tile(&self, kernel: Kernel, dc: &PackedDc, rows: Range<usize>, block: &PackedBlock, scratch: &mut Scratch) {
        let mr = kernel.mr();
        debug_assert!(dc.mr == mr && rows.start.is_multiple_of(mr) && rows.end <= dc.rows);
        let row_strips = rows.len().div_ceil(mr);
        let ldt = block.strips * NR;
        if block.strips == 0 {
            return;
        }
        // No need to clear: the first KC block stores every element of the padded tile.
        let len = row_strips * mr * ldt;
        if scratch.tile.len() < len {
            scratch.tile.resize(len, 0.0);
        }
        let strip_len = self.k * mr;
        let first = rows.start / mr * strip_len;
        let a = &dc.data[first..first + row_strips * strip_len];
        for k0 in (0..self.k).step_by(KC) {
            let kl = KC.min(self.k - k0);
            let b = &block.data[k0 * ldt..][..kl * ldt];
            let panel = Panels { a: &a[k0 * mr..], lda: strip_len, b, kl };
            kernel.run(&panel, row_strips, block.strips, &mut scratch.tile, ldt, k0 > 0);
        }
    }
}

/// The DC rows of a product packed once into strips of `mr` sensors, `k`-major
/// (`data[strip][k][i]`, the last strip zero-padded), so the kernel reads each KC block of a
/// strip as one contiguous run. The same size as the DC rows themselves, and packed once per
/// product instead of once per hour block.
struct PackedDc {
    data: Vec<f32>,
    rows: usize,
    mr: usize,
}

impl PackedDc {
    fn new(a: &DcView, rows: Range<usize>, k: usize, mr: usize) -> PackedDc {
        let n = rows.len();
        let mut data = vec![0.0f32; n.div_ceil(mr) * k * mr];
        data.par_chunks_mut(k * mr).enumerate().for_each(|(s, strip)| {
            for i in 0..mr {
                let r = rows.start + s * mr + i;
                if r >= rows.end {
                    break;
                }
                let base = r * a.row_stride + a.offset;
                for (kk, slot) in strip.iter_mut().skip(i).step_by(mr).enumerate() {
                    *slot = a.data[base + kk * a.k_stride];
                }
            }
        });
        PackedDc { data, rows: n, mr }
    }
}

/// The operands of one KC block for the kernel: DC strips of `kl · MR` values, `lda` apart,
/// and sky strips of `kl · NR` values, back to back.
struct Panels<'a> {
    a: &'a [f32],
    lda: usize,
    b: &'a [f32],
    kl: usize,
}

/// Per-task buffer, reused across the blocks a task computes.
#[derive(Default)]
struct Scratch {
    tile: Vec<f32>,
}

impl Scratch {
    /// Copy the first `rows` rows of the tile's lit columns to their hours: `dst[i·stride +
    /// hour·ncomp + comp]`, hours relative to the block start.
    fn scatter(&self, block: &PackedBlock, rows: usize, dst: &mut [f32], stride: usize, ncomp: usize, comp: usize) {
        let ldt = block.strips * NR;
        for i in 0..rows {
            let src = &self.tile[i * ldt..][..block.lit];
            let row = &mut dst[i * stride..];
            for &(col, hour, len) in &block.runs {
                let from = &src[col..col + len];
                if ncomp == 1 {
                    row[hour..hour + len].copy_from_slice(from);
                } else {
                    let to = &mut row[hour * ncomp..(hour + len) * ncomp];
                    for (d, &v) in to.chunks_exact_mut(ncomp).zip(from) {
                        d[comp] = v;
                    }
                }
            }
        }
    }
}

/// Which compiled copy of the micro-kernel to use, decided once per product by CPU detection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kernel {
    /// Portable build (SSE2 on x86-64, NEON on aarch64): separate multiply and add.
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx2Fma,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

/// Micro-tile heights: enough accumulators to hide FMA latency, few enough to stay in registers
/// (16 × 256-bit registers for AVX2: 6 rows × 2 + 2 loads + 1 broadcast; 32 × 512-bit for
/// AVX-512: 12 rows × 1 + loads).
const MR_PORTABLE: usize = 4;
#[cfg(target_arch = "x86_64")]
const MR_AVX2: usize = 6;
#[cfg(target_arch = "x86_64")]
const MR_AVX512: usize = 12;

impl Kernel {
    fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return Kernel::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                return Kernel::Avx2Fma;
            }
        }
        Kernel::Portable
    }

    fn mr(self) -> usize {
        match self {
            Kernel::Portable => MR_PORTABLE,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Fma => MR_AVX2,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => MR_AVX512,
        }
    }

    /// tile[strip_i·mr.., strip_j·NR..] (+)= Σ_k A[strip_i][k] ⊗ B[strip_j][k] for all strips.
    fn run(self, p: &Panels, row_strips: usize, col_strips: usize, tile: &mut [f32], ldt: usize, add: bool) {
        match self {
            Kernel::Portable => strips_portable(p, row_strips, col_strips, tile, ldt, add),
            // SAFETY: `detect` chose these only after checking the CPU has the features.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Fma => unsafe { strips_avx2(p, row_strips, col_strips, tile, ldt, add) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { strips_avx512(p, row_strips, col_strips, tile, ldt, add) },
        }
    }
}

/// One row of the register tile: `acc += a · b` over 16 hours, which LLVM turns into one or two
/// vector multiply-adds. `mul_add` is a single instruction only where FMA is enabled; elsewhere
/// it would be a libm call, so the portable kernel multiplies and adds.
#[inline(always)]
fn row_update<const FMA: bool>(acc: &mut [f32; NR], a: f32, b: &[f32; NR]) {
    for (c, &bj) in acc.iter_mut().zip(b) {
        *c = if FMA { a.mul_add(bj, *c) } else { *c + a * bj };
    }
}

/// Store (or add) a finished register tile into the tile buffer, row stride `ldt`.
#[inline(always)]
fn store_tile<const MR: usize>(acc: &[[f32; NR]; MR], c: &mut [f32], ldt: usize, add: bool) {
    for (r, acc_row) in acc.iter().enumerate() {
        let dst: &mut [f32; NR] = (&mut c[r * ldt..r * ldt + NR]).try_into().unwrap();
        if add {
            for (d, v) in dst.iter_mut().zip(acc_row) {
                *d += v;
            }
        } else {
            *dst = *acc_row;
        }
    }
}

/// Defines `fn $name(panels, row_strips, col_strips, tile, ldt, add)`: every micro-tile of one
/// `KC` block, B strip outer (it stays in L1), DC strips inner, each tile
/// `acc[i][j] = Σ_k a[k][i] · b[k][j]` held in registers.
///
/// Why a macro: the register tile has one *named* `[f32; NR]` accumulator per row. LLVM keeps
/// a `[[f32; NR]; MR]` indexed in a loop in registers only if it fully unrolls the row loop,
/// which it stops doing above about 6 rows, and the kernel then runs through memory with gathers
/// and scatters (measured: 0.5 instead of 17 GFMA/s for 12 rows with AVX-512). And everything
/// must be inlined into the function that carries `#[target_feature]`; a kernel passed as a
/// closure or function is compiled without the features (`mul_add` became a libm call).
macro_rules! strips_kernel {
    ($(#[$attr:meta])* $name:ident, $fma:literal, $mr:expr, [$($row:ident = $i:tt),*]) => {
        $(#[$attr])*
        fn $name(p: &Panels, row_strips: usize, col_strips: usize, tile: &mut [f32], ldt: usize, add: bool) {
            let kl = p.kl;
            for j in 0..col_strips {
                let bs = &p.b[j * kl * NR..][..kl * NR];
                for i in 0..row_strips {
                    let as_ = &p.a[i * p.lda..][..kl * $mr];
                    $(let mut $row = [0.0f32; NR];)*
                    for (ak, bk) in as_.chunks_exact($mr).zip(bs.chunks_exact(NR)) {
                        let ak: &[f32; $mr] = ak.try_into().unwrap();
                        let bk: &[f32; NR] = bk.try_into().unwrap();
                        $(row_update::<$fma>(&mut $row, ak[$i], bk);)*
                    }
                    store_tile(&[$($row),*], &mut tile[i * $mr * ldt + j * NR..], ldt, add);
                }
            }
        }
    };
}

strips_kernel!(strips_portable, false, MR_PORTABLE, [r0 = 0, r1 = 1, r2 = 2, r3 = 3]);
strips_kernel!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    strips_avx2,
    true,
    MR_AVX2,
    [r0 = 0, r1 = 1, r2 = 2, r3 = 3, r4 = 4, r5 = 5]
);
strips_kernel!(
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx2,fma")]
    strips_avx512,
    true,
    MR_AVX512,
    [r0 = 0, r1 = 1, r2 = 2, r3 = 3, r4 = 4, r5 = 5, r6 = 6, r7 = 7, r8 = 8, r9 = 9, r10 = 10, r11 = 11]
);

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), so tests need no crate.
    fn values(n: usize, seed: u64) -> Vec<f32> {
        let mut x = seed.max(1);
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 40) as f32 / (1u64 << 24) as f32
            })
            .collect()
    }

    fn naive_rgb(dc: &Matrix, sky: &Matrix) -> Vec<f64> {
        let (n, p, h) = (dc.rows(), dc.cols(), sky.cols());
        let mut out = vec![0.0; n * h * 3];
        for s in 0..n {
            for t in 0..h {
                for c in 0..3 {
                    out[(s * h + t) * 3 + c] =
                        (0..p).map(|k| f64::from(dc.get(s, k)[c]) * f64::from(sky.get(k, t)[c])).sum();
                }
            }
        }
        out
    }

    #[test]
    fn weights_are_radiance_photopic() {
        let sum: f32 = PHOTOPIC_WEIGHTS.iter().sum();
        assert!((sum - 179.0).abs() < 1e-4);
        assert!((PHOTOPIC_WEIGHTS[0] - 47.448).abs() < 1e-3 && (PHOTOPIC_WEIGHTS[1] - 119.95).abs() < 1e-3);
    }

    #[test]
    fn every_kernel_matches_the_reference_on_ragged_shapes() {
        // 13 sensors, 300 patches × 3 = 900 inner (four KC blocks, the last partial), 37 hours
        // with night columns: every edge of the blocking.
        let dc = Matrix::from_vec(13, 300, 3, values(13 * 300 * 3, 7)).unwrap();
        let mut s = values(300 * 37 * 3, 9);
        for h in [0, 5, 6, 36] {
            for p in 0..300 {
                s[(p * 37 + h) * 3..][..3].fill(0.0);
            }
        }
        let sky = Matrix::from_vec(300, 37, 3, s).unwrap();
        let reference = naive_rgb(&dc, &sky);
        let mut kernels = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                kernels.push(Kernel::Avx2Fma);
            }
            if std::is_x86_feature_detected!("avx512f") {
                kernels.push(Kernel::Avx512);
            }
        }
        let prepared = PhotopicSky::new(&sky, 3, 16).unwrap();
        let a = prepared.view(&dc).unwrap();
        for kernel in kernels {
            let mut scratch = Scratch::default();
            let packed_dc = PackedDc::new(&a, 2..13, prepared.packed.k, kernel.mr());
            for block in &prepared.packed.blocks {
                prepared.packed.tile(kernel, &packed_dc, 0..11, block, &mut scratch);
                let ldt = block.strips * NR;
                for i in 0..11 {
                    let lit = block.runs.iter().flat_map(|&(_, h, n)| h..h + n);
                    for (j, h) in lit.enumerate() {
                        let t = block.hours.start + h;
                        let e: f64 = (0..3)
                            .map(|c| f64::from(PHOTOPIC_WEIGHTS[c]) * reference[((i + 2) * 37 + t) * 3 + c])
                            .sum();
                        let got = f64::from(scratch.tile[i * ldt + j]);
                        assert!((got - e).abs() <= 1e-5 * e, "{kernel:?} sensor {} hour {t}: {got} vs {e}", i + 2);
                    }
                }
            }
        }
        assert_eq!(prepared.lit_hours(), 33);
    }
}
