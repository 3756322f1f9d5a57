//! One timed pass of Solstice's daylight-coefficient product on RADIANCE matrix files, for
//! `bench/annual/product_bench.py` (which builds this against the release rlib and runs
//! dctimestep on the same files).
//!
//! Usage: product_bench DC.mtx SKY.mtx OUT.mtx
//! Prints one JSON object of phase times in seconds:
//! - read_dc, read_sky: `Matrix::read` (the format comes from the header);
//! - multiply_rgb: `product::multiply`, dctimestep's channel-wise RGB product;
//! - write_rgb: saving that result as `FORMAT=float` (dctimestep `-of`);
//! - illuminance: `product::illuminance`, the photopic sensors × hours matrix in lux;
//! - stream_metrics: `PhotopicSky::new` + `for_each_block` (256-hour blocks) into a
//!   `MetricsAccumulator` with the default schedule, the annual pipeline's path.

use solstice::annual::matrix::{Matrix, MatrixFormat};
use solstice::annual::metrics::{MetricsAccumulator, MetricsOptions, Occupancy};
use solstice::annual::product::{self, PhotopicSky};
use std::time::Instant;

fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let v = f();
    (v, t.elapsed().as_secs_f64())
}

/// Worker threads rayon will use: RAYON_NUM_THREADS if set, else one per CPU.
fn threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: product_bench DC.mtx SKY.mtx OUT.mtx");
        std::process::exit(2);
    }
    let fail = |e: solstice::Error| -> ! {
        eprintln!("product_bench: {e}");
        std::process::exit(1)
    };
    let (dc, read_dc) = timed(|| Matrix::read(&args[1]));
    let dc = dc.unwrap_or_else(|e| fail(e));
    let (sky, read_sky) = timed(|| Matrix::read(&args[2]));
    let sky = sky.unwrap_or_else(|e| fail(e));
    let (rgb, multiply_rgb) = timed(|| product::multiply(&dc, &sky));
    let rgb = rgb.unwrap_or_else(|e| fail(e));
    let (saved, write_rgb) = timed(|| rgb.save(&args[3], MatrixFormat::Float));
    saved.unwrap_or_else(|e| fail(e));
    drop(rgb);
    let (lux, illuminance) = timed(|| product::illuminance(&dc, &sky));
    let lux = lux.unwrap_or_else(|e| fail(e));
    drop(lux);
    let (sda, stream_metrics) = timed(|| -> solstice::Result<f64> {
        let occupancy = Occupancy::office_hours();
        let prepared = PhotopicSky::new(&sky, dc.ncomp(), 256)?;
        let mut acc = MetricsAccumulator::new(dc.rows(), &occupancy, MetricsOptions::default())?;
        prepared.for_each_block(&dc, None, |s, h, v| acc.add_total(s, h, v))?;
        Ok(acc.finish()?.spatial(None)?.sda)
    });
    let sda = sda.unwrap_or_else(|e| fail(e));
    println!(
        "{{\"sensors\":{},\"patches\":{},\"hours\":{},\"threads\":{},\"read_dc\":{read_dc:.6},\"read_sky\":{read_sky:.6},\
         \"multiply_rgb\":{multiply_rgb:.6},\"write_rgb\":{write_rgb:.6},\"illuminance\":{illuminance:.6},\
         \"stream_metrics\":{stream_metrics:.6},\"sda\":{sda}}}",
        dc.rows(),
        dc.cols(),
        sky.cols(),
        threads()
    );
}
