//! Development aid for tuning a session's path settings: renders the sample office's two glare
//! views for a few passes and reports, per setting, the time per pass and the variance per pass
//! of Ev (from the per-pixel variances, so it is precise after a few passes) and of the image
//! (mean relative per-pixel variance), with the efficiency 1 / (variance × time) of each.
//!
//!     cargo run --release --example session_efficiency -- [PASSES] [pd=N] [db=N] [ds=X] [ab=N]
//!
//! pd: sunlit_patch_depth, db/ds: deep_bounces/deep_survival, ab: max_diffuse_bounces; the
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
        for p in 0..passes {
            let t = Instant::now();
            let pass = renderer.pass(p);
            times.push(t.elapsed().as_secs_f64());
            acc.add_pass(&pass);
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
