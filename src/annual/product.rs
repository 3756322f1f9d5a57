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
//! [`NR`] = 16 hours, `k`-major, in blocks of [`KC`] rows of the inner dimension; each rayon
//! task takes a block of sensors, packs its DC rows into strips of MR sensors, and a register
//! micro-kernel accumulates an MR × 16 tile over one `KC` block with the B strip in L1 and the A
//! block in L2. The kernel is plain Rust over fixed-size arrays that LLVM vectorises; on x86-64
//! it is compiled a second time with AVX2 + FMA (and AVX-512 where present) and picked at run
//! time, so a portable build still uses the wide units.
//!
//! Hours whose sky column is all zero (night; half of a year) are dropped before packing, as
//! dctimestep's zero-column check does, and come back as exact zeros. Sums are in `f32`
//! (dctimestep sums in `f64` and stores `f32`): with 438 non-negative terms the difference is a
//! few units in the last place of the result.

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
pub const NR: usize = 16;
/// Inner-dimension block: a packed 16-hour strip of `KC` rows is 16 KiB, sized for L1.
pub const KC: usize = 256;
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
    for c in 0..ncomp {
        let (snc, sc) = (sky.ncomp(), c.min(sky.ncomp() - 1));
        let s = sky.data();
        let packed = PackedSky::new(patches, hours, FULL_BLOCK_HOURS, |k, h| s[(k * hours + h) * snc + sc]);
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
        let w = PHOTOPIC_WEIGHTS;
        let packed = if dc_ncomp == 3 {
            // Row k = 3p + c of the weighted sky is w_c · S[p, ·, c].
            PackedSky::new(3 * patches, hours, block_hours, |k, h| {
                let (p, c) = (k / 3, k % 3);
                w[c] * s[(p * hours + h) * snc + c.min(snc - 1)]
            })
        } else if snc == 3 {
            PackedSky::new(patches, hours, block_hours, |p, h| {
                let v = &s[(p * hours + h) * 3..][..3];
                w[0] * v[0] + w[1] * v[1] + w[2] * v[2]
            })
        } else {
            let white = w[0] + w[1] + w[2];
            PackedSky::new(patches, hours, block_hours, |p, h| white * s[p * hours + h])
        };
        Ok(PhotopicSky { packed, dc_ncomp, patches })
    }

    /// Time steps (columns of the sky matrix).
    pub fn hours(&self) -> usize {
        self.packed.hours
    }

    /// Hours whose sky column is not all zero: the ones that cost any work.
    pub fn lit_hours(&self) -> usize {
        self.packed.blocks.iter().map(|b| b.lit.len()).sum()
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
            for block in &self.packed.blocks {
                let width = block.hours.len();
                buf.clear();
                buf.resize(rows.len() * width, 0.0);
                let task_rows = task_rows(rows.len(), kernel.mr());
                buf.par_chunks_mut(task_rows * width).enumerate().for_each_init(Scratch::default, |scratch, (t, out)| {
                    let r0 = rows.start + t * task_rows;
                    let n = out.len() / width;
                    self.packed.tile(kernel, &a, r0..r0 + n, block, scratch);
                    scratch.scatter(block, n, out, width, 1, 0);
                });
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
    /// Lit hours of the block, relative to `hours.start`, in packed-column order.
    lit: Vec<u32>,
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
    /// Pack `value(k, hour)` for `k < k_dim`; hours where every value is zero are left out.
    fn new(k_dim: usize, hours: usize, block_hours: usize, value: impl Fn(usize, usize) -> f32 + Sync) -> PackedSky {
        let starts: Vec<usize> = (0..hours).step_by(block_hours).collect();
        let blocks = starts
            .into_par_iter()
            .map(|h0| {
                let range = h0..(h0 + block_hours).min(hours);
                let lit: Vec<u32> =
                    range.clone().filter(|&h| (0..k_dim).any(|k| value(k, h) != 0.0)).map(|h| (h - h0) as u32).collect();
                let strips = lit.len().div_ceil(NR);
                let mut data = vec![0.0f32; k_dim * strips * NR];
                for k0 in (0..k_dim).step_by(KC) {
                    let kl = KC.min(k_dim - k0);
                    let base = k0 * strips * NR;
                    for (s, cols) in lit.chunks(NR).enumerate() {
                        let strip = &mut data[base + s * kl * NR..][..kl * NR];
                        for (kk, row) in strip.chunks_exact_mut(NR).enumerate() {
                            for (slot, &h) in row.iter_mut().zip(cols) {
                                *slot = value(k0 + kk, h0 + h as usize);
                            }
                        }
                    }
                }
                PackedBlock { hours: range, lit, strips, data }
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
        let task_rows = task_rows(sensors, kernel.mr());
        out.par_chunks_mut(task_rows * row_len).enumerate().for_each_init(Scratch::default, |scratch, (t, rows_out)| {
            let r0 = t * task_rows;
            let n = rows_out.len() / row_len;
            for block in &self.blocks {
                if block.lit.is_empty() {
                    continue;
                }
                self.tile(kernel, a, r0..r0 + n, block, scratch);
                let dst = &mut rows_out[block.hours.start * ncomp..];
                scratch.scatter(block, n, dst, row_len, ncomp, comp);
            }
        });
    }

    /// Compute `scratch.tile` = DC[rows] · block (padded to whole micro-tiles).
    fn tile(&self, kernel: Kernel, a: &DcView, rows: Range<usize>, block: &PackedBlock, scratch: &mut Scratch) {
        let mr = kernel.mr();
        let row_strips = rows.len().div_ceil(mr);
        let ldt = block.strips * NR;
        scratch.tile.clear();
        scratch.tile.resize(row_strips * mr * ldt, 0.0);
        if block.strips == 0 {
            return;
        }
        for k0 in (0..self.k).step_by(KC) {
            let kl = KC.min(self.k - k0);
            pack_dc(a, rows.clone(), k0..k0 + kl, mr, &mut scratch.apack);
            let b = &block.data[k0 * ldt..][..kl * ldt];
            kernel.run(kl, row_strips, block.strips, &scratch.apack, b, &mut scratch.tile, ldt, k0 > 0);
        }
    }
}

/// Per-task buffers, reused across the blocks a task computes.
#[derive(Default)]
struct Scratch {
    apack: Vec<f32>,
    tile: Vec<f32>,
}

impl Scratch {
    /// Copy the first `rows` rows of the tile's lit columns to their hours: `dst[i·stride +
    /// hour·ncomp + comp]`, hours relative to the block start.
    fn scatter(&self, block: &PackedBlock, rows: usize, dst: &mut [f32], stride: usize, ncomp: usize, comp: usize) {
        let ldt = block.strips * NR;
        for i in 0..rows {
            let src = &self.tile[i * ldt..][..block.lit.len()];
            let row = &mut dst[i * stride..];
            for (&v, &h) in src.iter().zip(&block.lit) {
                row[h as usize * ncomp + comp] = v;
            }
        }
    }
}

/// Pack DC rows `rows` × inner indices `ks` into strips of `mr` rows, `k`-major
/// (`out[strip][k][i]`), zero-padding the last strip.
fn pack_dc(a: &DcView, rows: Range<usize>, ks: Range<usize>, mr: usize, out: &mut Vec<f32>) {
    let kl = ks.len();
    let strips = rows.len().div_ceil(mr);
    out.clear();
    out.resize(strips * kl * mr, 0.0);
    for (s, strip) in out.chunks_exact_mut(kl * mr).enumerate() {
        for i in 0..mr {
            let r = rows.start + s * mr + i;
            if r >= rows.end {
                break;
            }
            let base = r * a.row_stride + a.offset + ks.start * a.k_stride;
            if a.k_stride == 1 {
                let src = &a.data[base..base + kl];
                for (kk, &v) in src.iter().enumerate() {
                    strip[kk * mr + i] = v;
                }
            } else {
                for kk in 0..kl {
                    strip[kk * mr + i] = a.data[base + kk * a.k_stride];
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
    #[allow(clippy::too_many_arguments)]
    fn run(self, kl: usize, row_strips: usize, col_strips: usize, a: &[f32], b: &[f32], tile: &mut [f32], ldt: usize, add: bool) {
        match self {
            Kernel::Portable => strips::<MR_PORTABLE, false>(kl, row_strips, col_strips, a, b, tile, ldt, add),
            // SAFETY: `detect` chose these only after checking the CPU has the features.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2Fma => unsafe { strips_avx2(kl, row_strips, col_strips, a, b, tile, ldt, add) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { strips_avx512(kl, row_strips, col_strips, a, b, tile, ldt, add) },
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
fn strips_avx2(kl: usize, row_strips: usize, col_strips: usize, a: &[f32], b: &[f32], tile: &mut [f32], ldt: usize, add: bool) {
    strips::<MR_AVX2, true>(kl, row_strips, col_strips, a, b, tile, ldt, add)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
#[allow(clippy::too_many_arguments)]
fn strips_avx512(kl: usize, row_strips: usize, col_strips: usize, a: &[f32], b: &[f32], tile: &mut [f32], ldt: usize, add: bool) {
    strips::<MR_AVX512, true>(kl, row_strips, col_strips, a, b, tile, ldt, add)
}

/// Loop over the micro-tiles of one `KC` block: B strip outer (it stays in L1), DC strips inner.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn strips<const MR: usize, const FMA: bool>(
    kl: usize,
    row_strips: usize,
    col_strips: usize,
    a: &[f32],
    b: &[f32],
    tile: &mut [f32],
    ldt: usize,
    add: bool,
) {
    for j in 0..col_strips {
        let bs = &b[j * kl * NR..][..kl * NR];
        for i in 0..row_strips {
            let as_ = &a[i * kl * MR..][..kl * MR];
            let acc = micro::<MR, FMA>(as_, bs);
            let c = &mut tile[i * MR * ldt + j * NR..];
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
    }
}

/// The register tile: `acc[i][j] = Σ_k a[k][i] · b[k][j]` over packed strips. Fixed-size arrays
/// let LLVM keep `acc` in vector registers and unroll `i` and `j`.
#[inline(always)]
fn micro<const MR: usize, const FMA: bool>(a: &[f32], b: &[f32]) -> [[f32; NR]; MR] {
    let mut acc = [[0.0f32; NR]; MR];
    for (ak, bk) in a.chunks_exact(MR).zip(b.chunks_exact(NR)) {
        let ak: &[f32; MR] = ak.try_into().unwrap();
        let bk: &[f32; NR] = bk.try_into().unwrap();
        for i in 0..MR {
            for j in 0..NR {
                // mul_add is one instruction only where FMA is enabled; elsewhere it would be a
                // libm call, so the portable kernel multiplies and adds.
                acc[i][j] = if FMA { ak[i].mul_add(bk[j], acc[i][j]) } else { acc[i][j] + ak[i] * bk[j] };
            }
        }
    }
    acc
}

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
            for block in &prepared.packed.blocks {
                prepared.packed.tile(kernel, &a, 2..13, block, &mut scratch);
                let ldt = block.strips * NR;
                for i in 0..11 {
                    for (j, &h) in block.lit.iter().enumerate() {
                        let t = block.hours.start + h as usize;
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
