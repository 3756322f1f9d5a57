//! Development aid for tuning the sampling strategies: per-sample relative standard deviation of
//! one sensor of the sample office, and (with `--features count-rays`) closest-hit rays per sample,
//! giving the cost of reaching 1 % standard error in millions of rays.
//!
//!     cargo run --release --example sensor_variance --features count-rays -- SENSOR_INDEX [AB]
//!     SKY=samples/office/sky_overcast.rad cargo run --release --example sensor_variance -- 155
use solstice::scene::Scene;
use solstice::trace::rng::Sampler;
use solstice::trace::{PreparedScene, TraceSettings, Tracer};
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let index: usize = args.get(1).and_then(|a| a.parse().ok()).expect("usage: sensor_variance SENSOR_INDEX [AB]");
    let sky = std::env::var("SKY").unwrap_or_else(|_| "samples/office/sky_clear.rad".into());
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", sky.as_str()] {
        scene.load(Path::new(f)).expect("sample office");
    }
    let grid = std::fs::read_to_string("samples/office/grid.pts").expect("grid.pts");
    let sensors = solstice::points::parse_points(&grid, "grid.pts").expect("grid.pts");
    let prepared = PreparedScene::new(&scene);
    let mut settings = TraceSettings::default();
    if let Some(ab) = args.get(2).and_then(|a| a.parse().ok()) {
        settings.max_diffuse_bounces = ab;
    }
    let tracer = Tracer::new(&prepared, &settings);
    let s = sensors[index];
    let (p, n) = (prepared.accel.to_frame(s.position), s.direction.as_vec3());
    const N: u32 = 20000;
    let values: Vec<f64> = (0..N)
        .map(|i| {
            let e = tracer.irradiance_sample(p, n, &mut Sampler::new(1, index as u32, i));
            179.0 * solstice::color::bright([e.x as f64, e.y as f64, e.z as f64])
        })
        .collect();
    let mean = values.iter().sum::<f64>() / N as f64;
    let var = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / N as f64;
    #[cfg(feature = "count-rays")]
    let rays = solstice::accel::RAYS.load(std::sync::atomic::Ordering::Relaxed) as f64 / N as f64;
    #[cfg(not(feature = "count-rays"))]
    let rays = f64::NAN;
    println!(
        "sensor {index}: mean {mean:.1} lux, relative std per sample {:.2}, closest-hit rays per sample {rays:.1}, Mrays to 1 % SE {:.2}",
        var.sqrt() / mean,
        var / (mean * mean) * 1e4 * rays / 1e6
    );
}
