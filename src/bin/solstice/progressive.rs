//! `solstice session`: a progressive session as a CAD host would run it — frames stepped by a
//! time budget, glare metrics with standard errors after every frame.

use crate::args::{Opts, trace_option};
use crate::cache::{cache_option, view_cache};
use solstice::cache::CacheOptions;
use solstice::error::{Error, Result};
use solstice::image::View;
use solstice::session::{CacheState, LiveScene, Session, SessionOptions};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a progressive run reports.
pub struct Report {
    /// Print one line per frame (else one per second).
    pub every_frame: bool,
}

/// Step `session` for `seconds`, printing frame times and glare figures.
pub fn run(session: &Session, seconds: f64, report: &Report) -> Result<()> {
    let start = Instant::now();
    let mut next_print = 1.0;
    println!(
        "{:>6} {:>9} {:>9} {:>16} {:>16} {:>8} {:>8} {:>16}",
        "frame", "ms", "t (s)", "Ev (lux)", "DGP", "sources", "image", "cache bias (Ev)"
    );
    loop {
        let t = Instant::now();
        let info = session.step(Duration::ZERO)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let g = session.glare()?;
        let elapsed = start.elapsed().as_secs_f64();
        if report.every_frame || elapsed >= next_print || info.converged {
            // The image: path-traced, cached frames (with the cache's stated Ev error), the
            // unbiased frames after the cache, or path-traced because the cache is not this scene's.
            let (image, bias) = match info.cache_state {
                CacheState::None => ("traced", String::new()),
                CacheState::Cached => ("cached", format!("{:+.0} ± {:.0}", g.ev_cache_bias, g.ev_cache_bias_std_error)),
                CacheState::Refined => ("refined", String::new()),
                CacheState::Stale => ("stale", String::new()),
            };
            println!(
                "{:>6} {:>9.1} {:>9.2} {:>8.0} ± {:<5.0} {:>7.4} ± {:<6.4} {:>8} {:>8} {:>16}",
                info.frames_total - 1,
                ms,
                elapsed,
                g.ev,
                g.ev_se,
                g.dgp,
                g.dgp_se,
                g.sources,
                image,
                bias
            );
            while next_print <= elapsed {
                next_print += 1.0;
            }
        }
        if elapsed >= seconds || info.converged {
            return Ok(());
        }
    }
}

pub fn cmd_session(args: &[String]) -> Result<()> {
    let mut files = Vec::new();
    let mut view = View::default();
    let mut view_given = false;
    let mut opts = SessionOptions::default();
    let mut seconds = 5.0;
    let mut out: Option<String> = None;
    let mut png: Option<String> = None;
    let mut cache_arg: Option<String> = None;
    let mut cache_options = CacheOptions::default();
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        if trace_option(&mut o, &mut opts.trace)? || cache_option(&mut o, &mut cache_options)? {
        } else if a.starts_with("-v") && a.len() > 2 {
            let n = view.apply_args(&args[o.i..])?;
            if n == 0 {
                return Err(Error::invalid(format!("unknown view option '{a}'")));
            }
            view_given = true;
            o.i += n;
            continue;
        } else {
            match a {
                "-x" => opts.width = o.number(a, "a picture width")?,
                "-y" => opts.height = o.number(a, "a picture height")?,
                "--seconds" => seconds = o.positive(a)?,
                "--deep-bounces" => opts.trace.deep_bounces = o.number(a, "an integer")?,
                "--deep-survival" => opts.trace.deep_survival = o.positive(a)?.min(1.0) as f32,
                "--patch-depth" => opts.trace.sunlit_patch_depth = o.number(a, "an integer")?,
                "--seed" => opts.seed = o.number(a, "an integer")?,
                "--frames" => opts.max_frames = o.number::<u32>(a, "a frame count")?.saturating_add(1),
                "-o" => out = Some(o.value(a)?.to_string()),
                "--png" => png = Some(o.value(a)?.to_string()),
                "--display-filter" => {
                    opts.display_filter = match o.value(a)? {
                        "on" => true,
                        "off" => false,
                        v => return Err(Error::invalid(format!("option {a} expects 'on' or 'off', got '{v}'"))),
                    }
                }
                "--cache" => cache_arg = Some(o.value(a)?.to_string()),
                "--engine" => opts.engine = solstice::gpu::Engine::parse(o.value(a)?).map_err(|e| e.at(a))?,
                _ if a.starts_with('-') => {
                    return Err(Error::invalid(format!("unknown option '{a}' for 'solstice session'")));
                }
                _ => files.push(PathBuf::from(a)),
            }
        }
        o.i += 1;
    }
    if !view_given {
        return Err(Error::invalid("no view given: use view options (-vt? -vp -vd …) or -vf FILE"));
    }
    if files.is_empty() {
        return Err(Error::invalid("no SCENE_FILE given"));
    }
    let live = Arc::new(LiveScene::new());
    for f in &files {
        live.load(f, 0)?;
    }
    if let Some(spec) = &cache_arg {
        let prepared = live.snapshot().prepared;
        let cache = view_cache(spec, &live.read(), &prepared, std::slice::from_ref(&view), &cache_options)?;
        opts.cache = Some(Arc::new(cache));
    }
    let session = Session::new(live, view, opts)?;
    run(&session, seconds, &Report { every_frame: true })?;
    let info = session.info();
    eprintln!("solstice session: engine {}", engine_words(&info));
    if let Some(path) = out {
        solstice::image::write_picture(&path, &session.picture()?)?;
        eprintln!("solstice: wrote {path}");
    }
    // The viewport image, as a host shows it (tone-mapped, through the display filter unless
    // --display-filter off); -o above is the unfiltered radiance.
    if let Some(path) = png {
        let (w, h, rgba) = session.rgba8(false).ok_or_else(|| Error::invalid("no frame has been rendered"))?;
        solstice::image::display::write_png(&path, w, h, &rgba)?;
        eprintln!("solstice: wrote {path}");
    }
    Ok(())
}

/// The engine that rendered a session's latest frame, and why it is the CPU if it fell back.
fn engine_words(info: &solstice::session::FrameInfo) -> String {
    let name = match info.engine {
        solstice::gpu::Engine::Gpu => "gpu",
        _ => "cpu",
    };
    match &info.fallback {
        Some(why) => format!("{name} ({why})"),
        None => name.to_string(),
    }
}

/// `solstice bench session [--samples DIR] [--frames N] [--size N] [--engine E] [--views A,B]`:
/// the sample office's two glare views at 512² (or N²) — frame 0 time, full-frame times, DGP and
/// Ev by frame — and the time from an edit (exterior blinds layer toggled, a host mesh moved) to
/// the first frame of the new state, on the engine E (cpu by default).
pub fn cmd_bench_session(args: &[String]) -> Result<()> {
    let mut dir = PathBuf::from("samples/office");
    let mut frames = 8u32;
    let mut size = 512usize;
    let mut engine = solstice::gpu::Engine::Cpu;
    let mut views = vec!["fisheye.vf".to_string(), "sunlit.vf".to_string()];
    let mut cache_arg: Option<String> = None;
    let mut sky = "sky_clear.rad".to_string();
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        match args[o.i].as_str() {
            "--samples" => dir = PathBuf::from(o.value("--samples")?),
            "--frames" => frames = o.number("--frames", "a frame count")?,
            "--cache" => cache_arg = Some(o.value("--cache")?.to_string()),
            "--sky" => sky = o.value("--sky")?.to_string(),
            "--size" => size = o.number("--size", "a picture side")?,
            "--engine" => engine = solstice::gpu::Engine::parse(o.value("--engine")?).map_err(|e| e.at("--engine"))?,
            "--views" => views = o.value("--views")?.split(',').map(|v| format!("{v}.vf")).collect(),
            other => return Err(Error::invalid(format!("unknown option '{other}' for 'solstice bench session'"))),
        }
        o.i += 1;
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for vf in views.iter().map(String::as_str) {
        let live = Arc::new(LiveScene::new());
        for f in ["materials.rad", "office.rad", sky.as_str()] {
            live.load(&dir.join(f), 0)?;
        }
        live.load(&dir.join("blinds.rad"), 1)?;
        live.edit(|s| {
            s.set_layer_visible(1, false);
            Ok(())
        })?;
        // A host object: a 0.5 m cube on the back desk, on its own layer.
        let grey = live.edit(|s| s.define_material_text("void plastic host_grey 0 0 5 .5 .5 .5 0 0"))?;
        let mut xyz = Vec::new();
        for k in 0..8 {
            xyz.extend([
                1.0 + 0.5 * (k & 1) as f64,
                6.4 + 0.5 * ((k >> 1) & 1) as f64,
                0.75 + 0.5 * ((k >> 2) & 1) as f64,
            ]);
        }
        let quads = [[0u32, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let tris: Vec<u32> = quads.iter().flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]]).collect();
        let cube = live.edit(|s| s.add_mesh("cube", &xyz, &tris, grey, 2))?;
        let mut view = View::default();
        view.apply_view_file(&dir.join("views").join(vf).display().to_string())?;
        // Preparing the loaded scene (every bottom-level BVH, the top level, source samplers)
        // happens once per load; frame 0 then renders from the prepared snapshot.
        let t = Instant::now();
        live.snapshot();
        let prepare = t.elapsed().as_secs_f64() * 1e3;
        let mut options = SessionOptions { width: size, height: size, engine, ..SessionOptions::default() };
        let t = Instant::now();
        if let Some(spec) = &cache_arg {
            let prepared = live.snapshot().prepared;
            let views = std::slice::from_ref(&view);
            let cache = view_cache(spec, &live.read(), &prepared, views, &CacheOptions::default())?;
            options.cache = Some(Arc::new(cache));
        }
        let cache_ms = t.elapsed().as_secs_f64() * 1e3;
        let session = Session::new(live.clone(), view, options)?;
        let t = Instant::now();
        session.step(Duration::ZERO)?;
        let first = t.elapsed().as_secs_f64() * 1e3;
        let mut frame_ms = Vec::new();
        let mut elapsed = 0.0;
        let mut dgp_2s = None;
        let mut first_cached: Option<solstice::session::GlareEstimate> = None;
        let mut cached_ms = Vec::new();
        // The glare figures after each frame (on the GPU engine: the mean and variance made on
        // the device and read back, then the host's glare-source search).
        let mut glare_ms = Vec::new();
        for _ in 0..frames {
            #[cfg(feature = "count-rays")]
            let rays0 = solstice::accel::ray_counts();
            let t = Instant::now();
            let before = session.info().cached_frames;
            let info = session.step(Duration::ZERO)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            elapsed += ms;
            frame_ms.push(ms);
            if info.cached_frames > before {
                cached_ms.push(ms);
            }
            #[cfg(feature = "count-rays")]
            {
                let (closest, shadow) = solstice::accel::ray_counts();
                let px = (session.size().0 * session.size().1) as f64;
                eprintln!(
                    "{vf}: rays per pixel: closest-hit {:.2}, shadow {:.2}",
                    (closest - rays0.0) as f64 / px,
                    (shadow - rays0.1) as f64 / px
                );
            }
            let t = Instant::now();
            let g = session.glare()?;
            glare_ms.push(t.elapsed().as_secs_f64() * 1e3);
            if elapsed <= 2000.0 {
                dgp_2s = Some(g.dgp);
            }
            if g.cached {
                first_cached.get_or_insert(g);
            }
        }
        let g = session.glare()?;
        // Cache mode: an edit, then frame 0 and the first cached frame of the new state (which
        // derives the edited scene's cache and measures its error in the view) and the next one.
        let round = |x: f64, digits: i32| {
            let k = 10f64.powi(digits);
            (x * k).round() / k
        };
        let mut edits = serde_json::Map::new();
        if cache_arg.is_some() {
            let steps: [(&str, Option<bool>, f64); 3] =
                [("toggle", Some(true), 0.0), ("toggle_back", Some(false), 0.0), ("transform", None, 0.3)];
            for (label, blinds, dx) in steps {
                let t = Instant::now();
                match blinds {
                    Some(on) => live.edit(|s| {
                        s.set_layer_visible(1, on);
                        Ok(())
                    })?,
                    None => live.edit(|s| {
                        s.set_mesh_transform(cube, glam::DMat4::from_translation(glam::DVec3::new(dx, 0.0, 0.0)))
                    })?,
                }
                let before = session.cache_update();
                session.step(Duration::ZERO)?;
                let frame0 = t.elapsed().as_secs_f64() * 1e3;
                let info = session.step(Duration::ZERO)?;
                let cached = t.elapsed().as_secs_f64() * 1e3;
                let t = Instant::now();
                session.step(Duration::ZERO)?;
                let next = t.elapsed().as_secs_f64() * 1e3;
                let gl = session.glare()?;
                let mut e = serde_json::json!({
                    "to_frame0_ms": round(frame0, 1),
                    "to_first_cached_frame_ms": round(cached, 1),
                    "next_cached_frame_ms": round(next, 1),
                    "cache_state": format!("{:?}", info.cache_state),
                    "ev": round(gl.ev, 1),
                    "ev_cache_bias": round(gl.ev_cache_bias, 1),
                    "ev_cache_bias_se": round(gl.ev_cache_bias_std_error, 1),
                });
                if let Some(u) = session.cache_update().filter(|u| Some(*u) != before) {
                    let m = e.as_object_mut().expect("an object");
                    m.insert("cache_update_ms".into(), round(u.elapsed.as_secs_f64() * 1e3, 1).into());
                    m.insert("records_before".into(), u.before.into());
                    m.insert("records_kept".into(), u.kept.into());
                    m.insert("records_resampled".into(), u.resampled.into());
                    m.insert("records_dropped".into(), u.dropped.into());
                    m.insert("records_kept_fraction".into(), round(u.kept_fraction(), 3).into());
                }
                edits.insert(label.into(), e);
            }
            live.edit(|s| s.set_mesh_transform(cube, glam::DMat4::IDENTITY))?;
        }
        // The viewport image: tone mapping with the display filter (what a host reads) against
        // tone mapping the unfiltered radiance; their difference is the filter's cost.
        let time_ms = |f: &dyn Fn()| {
            median(
                (0..5)
                    .map(|_| {
                        let t = Instant::now();
                        f();
                        t.elapsed().as_secs_f64() * 1e3
                    })
                    .collect(),
            )
        };
        let display_ms = time_ms(&|| {
            session.rgba8(false);
        });
        let unfiltered_ms = time_ms(&|| {
            let (_, _, rgb) = session.radiance().expect("frames were rendered");
            solstice::image::display::tonemap_rgba8(&rgb);
        });
        // Edits: each followed by the first frame of the new state.
        let info = session.info();
        let mut toggle = Vec::new();
        let mut moved = Vec::new();
        for k in 0..5 {
            let t = Instant::now();
            live.edit(|s| {
                s.set_layer_visible(1, k % 2 == 0);
                Ok(())
            })?;
            session.step(Duration::ZERO)?;
            toggle.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            live.edit(|s| {
                s.set_mesh_transform(cube, glam::DMat4::from_translation(glam::DVec3::new(0.05 * k as f64, 0.0, 0.0)))
            })?;
            session.step(Duration::ZERO)?;
            moved.push(t.elapsed().as_secs_f64() * 1e3);
        }
        // serde_json writes the line: the view path quoted and escaped, the size as [w, h], non-finite
        // values as null.
        let (w, h) = session.size();
        let line = serde_json::json!({
            "view": vf.to_string(),
            "size": [w, h],
            "prepare_scene_ms": round(prepare, 1),
            "first_frame0_ms": round(first, 1),
            "frame_ms_median": round(median(frame_ms.clone()), 1),
            "frames_per_s": round(1e3 / median(frame_ms), 2),
            "frames": frames,
            "dgp_at_2s": dgp_2s.map(|d| round(d, 4)),
            "dgp_final": round(g.dgp, 4),
            "dgp_final_se": round(g.dgp_se, 4),
            "ev_final": round(g.ev, 1),
            "ev_final_se": round(g.ev_se, 1),
            "toggle_to_frame0_ms_median": round(median(toggle), 1),
            "transform_to_frame0_ms_median": round(median(moved), 1),
            "engine": engine_words(&info),
            "display_rgba8_ms": round(display_ms, 1),
            "glare_ms_median": if glare_ms.is_empty() { None } else { Some(round(median(glare_ms), 1)) },
            "display_unfiltered_ms": round(unfiltered_ms, 1),
        });
        let mut line = line;
        if info.engine == solstice::gpu::Engine::Gpu {
            // What an edit costs on the GPU engine against what it avoids: compiling the render
            // stage afresh (done once per device; the session's was cached) and uploading the
            // scene snapshot (done once per edit).
            let gpu = solstice::gpu::Gpu::open(match engine {
                solstice::gpu::Engine::Auto => solstice::gpu::AdapterChoice::Hardware,
                _ => solstice::gpu::AdapterChoice::Any,
            })?;
            let snap = live.snapshot();
            let t = Instant::now();
            let scene =
                solstice::gpu::render::GpuScene::upload(gpu.clone(), &snap.prepared, &session.options().trace, 1)?;
            let upload = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            solstice::gpu::render::RenderPipelines::compile(&gpu, scene.specialization)?;
            let compile = t.elapsed().as_secs_f64() * 1e3;
            let m = line.as_object_mut().expect("an object");
            m.insert("gpu_compile_ms".into(), round(compile, 1).into());
            m.insert("gpu_scene_upload_ms".into(), round(upload, 1).into());
            m.insert("device".into(), gpu.describe().into());
        }
        if cache_arg.is_some() {
            // The first cached frame's figures with the cache's stated error, and how many of
            // the timed frames were cached ones (the rest refine without the cache).
            let c = first_cached.unwrap_or_default();
            let m = line.as_object_mut().expect("an object");
            m.insert("sky".into(), sky.clone().into());
            m.insert("cache_ms".into(), round(cache_ms, 0).into());
            m.insert("cached_frames".into(), cached_ms.len().into());
            // The first cached frame also measures the cache's error in the view (once per
            // image): timed apart from the others.
            if let Some(&first) = cached_ms.first() {
                m.insert("first_cached_frame_ms".into(), round(first, 1).into());
            }
            if cached_ms.len() > 1 {
                let med = median(cached_ms[1..].to_vec());
                m.insert("cached_frame_ms_median".into(), round(med, 1).into());
                m.insert("cached_frames_per_s".into(), round(1e3 / med, 2).into());
            }
            m.insert("first_cached_ev".into(), round(c.ev, 1).into());
            m.insert("first_cached_ev_se".into(), round(c.ev_se, 1).into());
            m.insert("first_cached_dgp".into(), round(c.dgp, 4).into());
            m.insert("ev_cache_bias".into(), round(c.ev_cache_bias, 1).into());
            m.insert("ev_cache_bias_se".into(), round(c.ev_cache_bias_std_error, 1).into());
            m.insert("dgp_cache_bias".into(), round(c.dgp_cache_bias, 4).into());
            m.insert("dgp_cache_bias_se".into(), round(c.dgp_cache_bias_std_error, 4).into());
            m.insert("cache_edits".into(), edits.into());
        }
        println!("{line}");
    }
    Ok(())
}
