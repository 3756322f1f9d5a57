//! Solstice's annual illuminance product `E = DC · (w ⊙ S)` (sensors × 3P times 3P × hours, night
//! hours dropped) against the same product through `matrixmultiply::sgemm` (threaded) and
//! `gemm::gemm` (rayon), each given what Solstice's product does: the photopic weights folded into
//! the lit hours' sky columns, then one product. Prints one JSON line with median seconds.
//! Usage: gemm_crate_bench SENSORS REPEATS

use solstice::annual::matrix::Matrix;
use solstice::annual::product::{self, PHOTOPIC_WEIGHTS};
use std::time::Instant;

/// A fixed xorshift sequence in [0, 1).
fn values(n: usize, mut x: u64) -> Vec<f32> {
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 40) as f32 / (1u64 << 24) as f32
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("SENSORS REPEATS")).collect();
    let (sensors, repeats) = (args.first().copied().unwrap_or(10_000), args.get(1).copied().unwrap_or(5));
    let (patches, hours) = (146, 8760);
    let dc = Matrix::from_vec(sensors, patches, 3, values(sensors * patches * 3, 7)).unwrap();
    // A sky whose night hours (every other 12-hour span) are zero, as a year has about half.
    let mut s = values(patches * hours * 3, 11);
    for p in 0..patches {
        for h in 0..hours {
            if (h / 12) % 2 == 1 {
                s[(p * hours + h) * 3..][..3].fill(0.0);
            }
        }
    }
    let sky = Matrix::from_vec(patches, hours, 3, s).unwrap();
    let threads = rayon::current_num_threads();

    // What the crates get: the weighted lit columns, k = 3P rows (p, c) × lit hours, row-major.
    let crate_product = |gemm_call: &dyn Fn(&[f32], &[f32], &mut [f32], usize, usize, usize)| -> (f64, Vec<f32>) {
        let t = Instant::now();
        let sd = sky.data();
        let lit: Vec<usize> = (0..hours)
            .filter(|&h| (0..patches).any(|p| sd[(p * hours + h) * 3..][..3].iter().any(|&v| v != 0.0)))
            .collect();
        let k = patches * 3;
        let mut b = vec![0f32; k * lit.len()];
        for p in 0..patches {
            for c in 0..3 {
                let row = &mut b[(p * 3 + c) * lit.len()..][..lit.len()];
                for (j, &h) in lit.iter().enumerate() {
                    row[j] = PHOTOPIC_WEIGHTS[c] * sd[(p * hours + h) * 3 + c];
                }
            }
        }
        let mut lit_out = vec![0f32; sensors * lit.len()];
        gemm_call(dc.data(), &b, &mut lit_out, sensors, k, lit.len());
        // Scatter back to all hours (zeros at night), as Solstice's result holds them.
        let mut out = vec![0f32; sensors * hours];
        for s in 0..sensors {
            for (j, &h) in lit.iter().enumerate() {
                out[s * hours + h] = lit_out[s * lit.len() + j];
            }
        }
        (t.elapsed().as_secs_f64(), out)
    };
    let mm = |a: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize| unsafe {
        matrixmultiply::sgemm(m, k, n, 1.0, a.as_ptr(), k as isize, 1, b.as_ptr(), n as isize, 1, 0.0, c.as_mut_ptr(), n as isize, 1);
    };
    let gm = |a: &[f32], b: &[f32], c: &mut [f32], m: usize, k: usize, n: usize| unsafe {
        gemm::gemm(
            m, n, k, c.as_mut_ptr(), 1, n as isize, false, a.as_ptr(), 1, k as isize, b.as_ptr(), 1, n as isize,
            0.0, 1.0, false, false, false, gemm::Parallelism::Rayon(threads),
        );
    };
    type Gemm<'a> = &'a dyn Fn(&[f32], &[f32], &mut [f32], usize, usize, usize);
    let crates: [(&str, Gemm); 2] = [("matrixmultiply", &mm), ("gemm", &gm)];
    // Interleaved rounds (Solstice, then each crate) so that a shared machine's load falls on all.
    let mut t_solstice = Vec::new();
    let mut t_crates = vec![Vec::new(); crates.len()];
    let mut worst = vec![0f64; crates.len()];
    for _ in 0..repeats {
        let t = Instant::now();
        let reference = product::illuminance(&dc, &sky).unwrap().into_data();
        t_solstice.push(t.elapsed().as_secs_f64());
        for (i, (_, f)) in crates.iter().enumerate() {
            let (t, out) = crate_product(*f);
            t_crates[i].push(t);
            for (x, y) in out.iter().zip(&reference) {
                worst[i] = worst[i].max(((x - y).abs() / y.abs().max(1e-3)) as f64);
            }
        }
    }
    let results: Vec<String> = crates
        .iter()
        .enumerate()
        .map(|(i, (name, _))| {
            format!("\"{name}_s\": {:.4}, \"{name}_max_rel_diff\": {:.2e}", median(t_crates[i].clone()), worst[i])
        })
        .collect();
    println!(
        "{{\"sensors\": {sensors}, \"patches\": {patches}, \"hours\": {hours}, \"threads\": {threads}, \"repeats\": {repeats}, \"solstice_s\": {:.4}, {}}}",
        median(t_solstice),
        results.join(", ")
    );
}
