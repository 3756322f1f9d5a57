//! Development aid for tuning a session's path settings: renders the sample office's two glare
//! views for a few passes and reports, per setting, the time per pass and the variance per pass
//! of Ev (from the per-pixel variances, so it is precise after a few passes) and of the image
//! (mean relative per-pixel variance), with the efficiency 1 / (variance × time) of each.
//!
//!     cargo run --release --example session_efficiency -- [PASSES] [pd=N] [db=N] [ds=X] [ab=N] [lw=X]
//!
//! pd: sunlit_patch_depth, db/ds: deep_bounces/deep_survival, ab: max_diffuse_bounces, lw: min_weight; the
//! default is the session's own settings.
use solstice::image::View;
use solstice::metrics::PixelGeometry;
use solstice::metrics::uncertainty::ev_std_error;
use solstice::render::{Accumulation, Camera, Renderer};
use solstice::scene::Scene;
use solstice::session::session_trace;
use solstice::trace::PreparedScene;
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let passes: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(6);
    let mut trace = session_trace();
    for a in &args {
        let Some((k, v)) = a.split_once('=') else { continue };
        match k {
            "pd" => trace.sunlit_patch_depth = v.parse().unwrap(),
            "db" => trace.deep_bounces = v.parse().unwrap(),
            "ds" => trace.deep_survival = v.parse().unwrap(),
            "ab" => trace.max_diffuse_bounces = v.parse().unwrap(),
            "lw" => trace.min_weight = v.parse().unwrap(),
            _ => panic!("unknown setting {k}"),
        }
    }
    let sky = std::env::var("SKY").unwrap_or_else(|_| "samples/office/sky_clear.rad".into());
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", sky.as_str()] {
        scene.load(Path::new(f)).expect("sample office");
    }
    let prepared = PreparedScene::new(&scene);
    for vf in ["sunlit.vf", "fisheye.vf"] {
        let mut view = View::default();
        view.apply_view_file(&format!("samples/office/views/{vf}")).unwrap();
        let camera = Camera::new(&view, 512, 512).unwrap();
        let geom = PixelGeometry::new(&camera.frame, camera.width, camera.height).unwrap();
        let renderer = Renderer::new(&prepared, camera, &trace, 1);
        let mut acc = Accumulation::new(camera.width, camera.height);
        let mut times = Vec::new();
        // Ev of each pass, for its pass-to-pass variance (which, unlike the per-pixel
        // variances, counts any correlation between the pixels of a pass).
        let vd = geom.view().vdir;
        let ev_weight: Vec<f64> = (0..camera.width * camera.height)
            .map(|k| {
                let (x, row) = (k % camera.width, k / camera.width);
                let d = geom.direction(x, row).unwrap_or([0.0; 3]);
                let cos = d[0] * vd.x + d[1] * vd.y + d[2] * vd.z;
                if geom.is_valid(x, row) && cos > 0.0 { cos * geom.omega(x, row) } else { 0.0 }
            })
            .collect();
        let mut ev_passes = Vec::new();
        #[cfg(feature = "count-rays")]
        let rays0 = solstice::accel::ray_counts();
        for p in 0..passes {
            let t = Instant::now();
            let pass = renderer.pass(p);
            times.push(t.elapsed().as_secs_f64());
            ev_passes.push(
                pass.iter()
                    .zip(&ev_weight)
                    .map(|(c, w)| w * solstice::image::display::luminance(*c) as f64)
                    .sum::<f64>(),
            );
            acc.add_pass(&pass);
        }
        #[cfg(feature = "count-rays")]
        {
            let (c, s) = solstice::accel::ray_counts();
            let per = (passes as usize * camera.width * camera.height) as f64;
            println!(
                "{vf:11} rays/px/pass: {:.2} closest-hit + {:.2} shadow",
                (c - rays0.0) as f64 / per,
                (s - rays0.1) as f64 / per
            );
        }
        times.sort_by(f64::total_cmp);
        let time = times[times.len() / 2];
        let var = acc.variance_image();
        let n = passes as f64;
        let ev_var = ev_std_error(&geom, &var).powi(2) * n;
        let (mut rel, mut count) = (0.0, 0usize);
        for (i, v) in var.iter().enumerate() {
            let m = acc.mean_luminance(i);
            if m > 1e-3 {
                rel += *v as f64 * n / (m * m);
                count += 1;
            }
        }
        let rel = rel / count.max(1) as f64;
        let ev_mean = ev_passes.iter().sum::<f64>() / n;
        let ev_var_passes = ev_passes.iter().map(|e| (e - ev_mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        println!("{vf:11} Ev {ev_mean:.1} lx, pass-to-pass variance {ev_var_passes:.1} lx² ({} passes)", passes);
        println!(
            "{vf:11} pass {:6.1} ms  Ev var/pass {:9.1} lx²  eff {:8.3}  image rel var/pass {:.4}  eff {:8.3}",
            time * 1e3,
            ev_var,
            1e6 / (ev_var * time),
            rel,
            1.0 / (rel * time)
        );
    }
}
