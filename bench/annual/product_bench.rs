//! One timed pass of Solstice's daylight-coefficient product on RADIANCE matrix files, for
//! `bench/annual/product_bench.py` (which builds this against the release rlib and runs
//! dctimestep on the same files).
//!
//! Usage: product_bench DC.mtx SKY.mtx OUT.mtx [all|rgb]
//! `rgb` stops after writing, so the process does what `dctimestep -of DC SKY > OUT` does and the
//! two can be compared by process CPU time. Prints one JSON object of phase times in seconds:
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

/// CPU time (user + system, all threads) of this process so far, from /proc/self/stat in
/// USER_HZ = 100 ticks: 10 ms resolution, enough for phases of 0.1 s and more. On a shared
/// machine CPU time is steadier than wall time. 0 where /proc is missing.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|v| v.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

/// Run `f`, returning its value, wall seconds and CPU seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let (c, t) = (cpu_seconds(), Instant::now());
    let v = f();
    (v, t.elapsed().as_secs_f64(), cpu_seconds() - c)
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
    let usage = || -> ! {
        eprintln!("usage: product_bench DC.mtx SKY.mtx OUT.mtx [all|rgb]");
        std::process::exit(2)
    };
    if !(4..=5).contains(&args.len()) {
        usage();
    }
    let rgb_only = match args.get(4).map(String::as_str) {
        None | Some("all") => false,
        Some("rgb") => true,
        _ => usage(),
    };
    let fail = |e: solstice::Error| -> ! {
        eprintln!("product_bench: {e}");
        std::process::exit(1)
    };
    let (dc, read_dc, read_dc_cpu) = timed(|| Matrix::read(&args[1]));
    let dc = dc.unwrap_or_else(|e| fail(e));
    let (sky, read_sky, read_sky_cpu) = timed(|| Matrix::read(&args[2]));
    let sky = sky.unwrap_or_else(|e| fail(e));
    let (rgb, multiply_rgb, multiply_rgb_cpu) = timed(|| product::multiply(&dc, &sky));
    let rgb = rgb.unwrap_or_else(|e| fail(e));
    let (saved, write_rgb, write_rgb_cpu) = timed(|| rgb.save(&args[3], MatrixFormat::Float));
    saved.unwrap_or_else(|e| fail(e));
    drop(rgb);
    let mut json = format!(
        "\"read_dc\":{read_dc:.6},\"read_sky\":{read_sky:.6},\"multiply_rgb\":{multiply_rgb:.6},\"write_rgb\":{write_rgb:.6},\
         \"read_dc_cpu\":{read_dc_cpu:.2},\"read_sky_cpu\":{read_sky_cpu:.2},\"multiply_rgb_cpu\":{multiply_rgb_cpu:.2},\
         \"write_rgb_cpu\":{write_rgb_cpu:.2}"
    );
    if rgb_only {
        println!("{{{json}}}");
        return;
    }
    let (lux, illuminance, illuminance_cpu) = timed(|| product::illuminance(&dc, &sky));
    let lux = lux.unwrap_or_else(|e| fail(e));
    drop(lux);
    let (sda, stream_metrics, stream_metrics_cpu) = timed(|| -> solstice::Result<f64> {
        let occupancy = Occupancy::office_hours();
        let prepared = PhotopicSky::new(&sky, dc.ncomp(), 256)?;
        let mut acc = MetricsAccumulator::new(dc.rows(), &occupancy, MetricsOptions::default())?;
        prepared.for_each_block(&dc, None, |s, h, v| acc.add_total(s, h, v))?;
        Ok(acc.finish()?.spatial(None)?.sda)
    });
    let sda = sda.unwrap_or_else(|e| fail(e));
    json += &format!(
        ",\"sensors\":{},\"patches\":{},\"hours\":{},\"threads\":{},\"illuminance\":{illuminance:.6},\
         \"stream_metrics\":{stream_metrics:.6},\"illuminance_cpu\":{illuminance_cpu:.2},\
         \"stream_metrics_cpu\":{stream_metrics_cpu:.2},\"sda\":{sda}",
        dc.rows(),
        dc.cols(),
        sky.cols(),
        threads()
    );
    println!("{{{json}}}");
}
