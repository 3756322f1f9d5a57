//! Development aid for the session's cache mode: builds an irradiance cache for each glare view of
//! the sample office, renders cached frames and unbiased frames, and prints time per frame, Ev and
//! DGP of both and the cache's miss rate.
//!
//!     SKY=samples/office/sky_clear.rad cargo run --release --example cached_frames -- [FRAMES] [UNBIASED]
use solstice::cache::placement::view_rays;
use solstice::cache::{CacheLookup, CacheOptions, build_cache};
use solstice::image::View;
use solstice::metrics::PixelGeometry;
use solstice::render::{Accumulation, Camera, Renderer};
use solstice::scene::Scene;
use solstice::session::{glare, session_trace};
use solstice::trace::PreparedScene;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::time::Instant;

/// Counts the cache's look-ups and misses.
struct Counting<'a> {
    inner: CacheLookup<'a>,
    calls: AtomicU64,
    misses: AtomicU64,
}

impl solstice::trace::integrator::IndirectLookup for Counting<'_> {
    fn indirect(&self, p: glam::Vec3, n: glam::Vec3) -> Option<glam::Vec3> {
        self.calls.fetch_add(1, Relaxed);
        let r = self.inner.indirect(p, n);
        if r.is_none() {
            self.misses.fetch_add(1, Relaxed);
        }
        r
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frames: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(6);
    let unbiased: u32 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(16);
    let trace = session_trace();
    let sky = std::env::var("SKY").unwrap_or_else(|_| "samples/office/sky_clear.rad".into());
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", sky.as_str()] {
        scene.load(Path::new(f)).expect("sample office");
    }
    let prepared = PreparedScene::new(&scene);
    let fp = solstice::cache::fingerprint::scene_fingerprint(&scene);
    for vf in ["sunlit.vf", "fisheye.vf"] {
        let mut view = View::default();
        view.apply_view_file(&format!("samples/office/views/{vf}")).unwrap();
        let camera = Camera::new(&view, 512, 512).unwrap();
        let geom = PixelGeometry::new(&camera.frame, camera.width, camera.height).unwrap();
        let t = Instant::now();
        let options = CacheOptions { seed: 7, ..CacheOptions::default() };
        let rays = view_rays(&view, options.view_resolution).unwrap();
        // CACHE_DIR keeps the caches between runs (profiling the frames alone).
        let saved = std::env::var("CACHE_DIR").ok().map(|d| Path::new(&d).join(format!("{vf}.cache")));
        let cache = match saved.as_deref().filter(|p| p.exists()) {
            Some(p) => solstice::cache::file::load(p, Some(fp)).unwrap(),
            None => {
                let c = build_cache(&prepared, fp, &[], &rays, &options, &mut |_| {}, &AtomicBool::new(false)).unwrap();
                if let Some(p) = &saved {
                    solstice::cache::file::save(&c, p).unwrap();
                }
                c
            }
        };
        println!("{vf}: cache build {:.2} s, {} records", t.elapsed().as_secs_f64(), cache.records.len());
        let inner = CacheLookup { cache: &cache, accel: &prepared.accel };
        let lookup = Counting { inner, calls: Default::default(), misses: Default::default() };
        let figures = |acc: &Accumulation| {
            let g = glare::estimate(
                &acc.luminance_image(),
                &acc.variance_image(),
                acc.passes,
                &geom,
                &Default::default(),
                &[],
            )
            .unwrap();
            (g.ev, g.ev_se, g.dgp, g.dgp_se)
        };
        for (label, cached, n) in [("cached", true, frames), ("unbiased", false, unbiased)] {
            let seed: u32 = std::env::var("SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
            let r = Renderer::new(&prepared, camera, &trace, seed);
            let r = if cached { r.with_cache(Some(&lookup)) } else { r };
            let mut acc = Accumulation::new(camera.width, camera.height);
            let mut times = Vec::new();
            for p in 0..n {
                let t = Instant::now();
                let px = r.pass(p);
                times.push(t.elapsed().as_secs_f64() * 1e3);
                acc.add_pass(&px);
                if p == 0 || p + 1 == n {
                    let (ev, ev_se, dgp, dgp_se) = figures(&acc);
                    println!("  {label} frame {}: Ev {ev:.1} ± {ev_se:.1}, DGP {dgp:.4} ± {dgp_se:.4}", p + 1);
                }
            }
            if cached {
                let (c, m) = (lookup.calls.load(Relaxed), lookup.misses.load(Relaxed));
                println!("  lookups {c}, misses {m} ({:.1} %)", 100.0 * m as f64 / c.max(1) as f64);
            }
            times.sort_by(f64::total_cmp);
            println!("  {label}: median frame {:.0} ms (min {:.0})", times[times.len() / 2], times[0]);
        }
    }
}
