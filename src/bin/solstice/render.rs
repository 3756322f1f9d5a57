//! `solstice render`: a picture of a view by progressive path tracing.

use crate::args::{HoneybeeArgs, Opts, ignored_radiance_option, load_scene, scene_files, set_threads, trace_option};
use solstice::error::{Error, Result};
use solstice::gpu::Engine;
use solstice::image::display::{FalseColorScale, falsecolor_with_legend, tonemap_rgba8, write_png};
use solstice::image::{PictureFile, View, write_picture};
use solstice::render::{Budget, Camera, render_on_with_cache};
use solstice::trace::PreparedScene;
use solstice::trace::integrator::TraceSettings;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Passes rendered when neither --passes nor --time is given.
const DEFAULT_PASSES: u32 = 64;

pub fn cmd_render(args: &[String]) -> Result<()> {
    let mut trace = TraceSettings::default();
    let mut view = View::default();
    let mut view_given = false;
    let mut files = Vec::new();
    let (mut width, mut height) = (512usize, 512usize);
    let mut out: Option<String> = None;
    let mut falsecolor: Option<String> = None;
    let mut tonemap: Option<String> = None;
    let mut scale = FalseColorScale::default();
    let mut budget = Budget::default();
    let mut seed = 1u32;
    let mut threads = None;
    let mut metrics = false;
    let mut request = crate::glare::MetricsRequest::new();
    let mut evalglare_opts: Vec<String> = Vec::new();
    let mut quiet = false;
    let mut checkpoints: Vec<u32> = Vec::new();
    let mut honeybee = HoneybeeArgs::default();
    // The view options as given, re-applied on top of a Honeybee folder's --view.
    let mut view_args: Vec<String> = Vec::new();
    let mut engine = Engine::Cpu;
    let mut cache_arg: Option<String> = None;
    let mut cache_options = solstice::cache::CacheOptions::default();
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        if a.starts_with("-v") && a.len() >= 3 {
            let n = view.apply_args(&args[o.i..])?;
            if n > 0 {
                view_given = true;
                view_args.extend_from_slice(&args[o.i..o.i + n]);
                o.i += n;
                continue;
            }
        }
        match a {
            "-x" => width = o.number(a, "a width in pixels")?,
            "-y" => height = o.number(a, "a height in pixels")?,
            "-o" => out = Some(o.value(a)?.to_string()),
            "--falsecolor" => falsecolor = Some(o.value(a)?.to_string()),
            "--tonemap" => tonemap = Some(o.value(a)?.to_string()),
            "--scale" => {
                scale.min = o.positive(a)?;
                scale.max = o.positive(a)?;
            }
            "--linear" => scale.log = false,
            "--passes" => {
                let n: u32 = o.number(a, "a number of passes")?;
                if n == 0 {
                    return Err(Error::invalid("option --passes must be at least 1"));
                }
                budget.passes = Some(n);
            }
            "--time" => budget.time = Some(Duration::from_secs_f64(o.positive(a)?)),
            "--seed" => seed = o.number(a, "an integer seed")?,
            "--engine" => engine = Engine::parse(o.value(a)?).map_err(|e| e.at(a))?,
            "--cache" => cache_arg = Some(o.value(a)?.to_string()),
            _ if crate::cache::cache_option(&mut o, &mut cache_options)? => {}
            "--threads" | "-n" => threads = Some(o.number(a, "a thread count")?),
            "--metrics" => metrics = true,
            "--quiet" => quiet = true,
            "--save-passes" => {
                let v = o.value(a)?;
                for t in v.split(',') {
                    let n: u32 = t.trim().parse().map_err(|_| {
                        Error::invalid(format!("option --save-passes expects pass counts like 1,4,16, got '{v}'"))
                    })?;
                    checkpoints.push(n);
                }
            }
            _ if honeybee.option(&mut o, true)? => {}
            _ if trace_option(&mut o, &mut trace)? || ignored_radiance_option(&mut o)? => {}
            _ if crate::glare::metrics_option(args, &mut o.i, &mut request, &mut evalglare_opts)? => {}
            _ if a.starts_with('-') && a.len() > 1 => {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice render'")));
            }
            _ => files.push(PathBuf::from(a)),
        }
        o.i += 1;
    }
    let folder = honeybee.open()?;
    if let (Some(f), Some(name)) = (&folder, &honeybee.view) {
        // The folder's view first; view options given on the command line adjust it.
        view = View::default();
        view.apply_view_file(&f.view_file(name)?.display().to_string())?;
        view.apply_args(&view_args)?;
        view_given = true;
    }
    if !view_given {
        let views = match &folder {
            Some(f) if !f.views.is_empty() => format!(
                ", or --view NAME (the Honeybee folder's views: {})",
                f.views.iter().map(|v| v.identifier.as_str()).collect::<Vec<_>>().join(", ")
            ),
            _ => String::new(),
        };
        return Err(Error::invalid(format!(
            "no view given: use view options (-vt? -vp -vd -vu -vh -vv …) or -vf FILE{views}"
        )));
    }
    view.validate()?;
    let out = out.ok_or_else(|| Error::invalid("no output picture given: use -o OUT.hdr or -o OUT.exr"))?;
    PictureFile::from_path(&out)?;
    scale.validate()?;
    if budget.passes.is_none() && budget.time.is_none() {
        budget.passes = Some(DEFAULT_PASSES);
    }
    set_threads(threads)?;
    let camera = Camera::new(&view, width, height)?;
    let t0 = Instant::now();
    let scene = load_scene(&scene_files(folder.as_ref(), &files))?;
    let prepared = PreparedScene::new(&scene);
    let t_prepared = t0.elapsed();
    let mut last_report = Instant::now();
    // Cached frames (`--cache FILE|auto`): passes read the cache at their primary surfaces; its
    // error in this view's Ev is measured and reported (as sessions do).
    if cache_arg.is_some() && engine == Engine::Gpu {
        return Err(Error::invalid(
            "--cache: the GPU engine does not read irradiance caches (use --engine cpu or auto)",
        ));
    }
    let cache = match &cache_arg {
        Some(spec) => {
            Some(crate::cache::view_cache(spec, &scene, &prepared, std::slice::from_ref(&view), &cache_options)?)
        }
        None => None,
    };
    let lookup = cache.as_ref().map(|c| solstice::cache::CacheLookup { cache: c, accel: &prepared.accel });
    if let Some(c) = &cache {
        let geom = solstice::metrics::PixelGeometry::new(&camera.frame, camera.width, camera.height)?;
        let e = solstice::session::cached::view_cache_error(
            &prepared,
            c,
            &camera,
            &geom,
            &trace,
            seed,
            solstice::session::cached::DEFAULT_VALIDATION_PIXELS,
        );
        eprintln!(
            "solstice render: the cache's error in this view's Ev: {:+.1} ± {:.1} lux ({} of {} validation pixels read it)",
            e.ev_bias, e.ev_bias_std_error, e.pixels_cached, e.pixels
        );
    }
    let lookup_dyn = lookup.as_ref().map(|l| l as &dyn solstice::trace::integrator::IndirectLookup);
    let done =
        render_on_with_cache(engine, &prepared, &camera, &trace, seed, lookup_dyn, budget, |passes, elapsed| {
            let n = passes.passes();
            if checkpoints.contains(&n) {
                // OUT with the pass count before the extension, and the time to that pass.
                let path = checkpoint_path(&out, n);
                let mut pic = passes.accumulation()?.picture();
                pic.view = Some(view.to_options_string());
                pic.header = vec![format!("PASSES={n}"), format!("RENDER_SECONDS={:.4}", elapsed.as_secs_f64())];
                write_picture(&path, &pic)?;
                println!("checkpoint {n} {:.4} {path}", elapsed.as_secs_f64());
            }
            if !quiet && last_report.elapsed() >= Duration::from_secs(1) {
                eprint!("\rsolstice render: pass {n} ({:.1} s)", elapsed.as_secs_f64());
                last_report = Instant::now();
            }
            Ok(())
        })?;
    let acc = done.acc;
    let t_render = t0.elapsed() - t_prepared;
    if let Some(why) = &done.fallback {
        eprintln!("solstice render: engine auto: the CPU engine rendered this ({why})");
    }
    if !quiet {
        eprintln!(
            "\rsolstice render: {}×{}, {} passes in {:.2} s (scene {:.2} s), engine {}",
            camera.width,
            camera.height,
            acc.passes,
            t_render.as_secs_f64(),
            t_prepared.as_secs_f64(),
            done.device
        );
    }
    let mut pic = acc.picture();
    pic.view = Some(view.to_options_string());
    pic.header = vec![
        format!("solstice render {}", args.join(" ")),
        format!("PASSES={}", acc.passes),
        format!("RENDER_SECONDS={:.4}", t_render.as_secs_f64()),
        format!("ENGINE={}", done.device),
    ];
    write_picture(&out, &pic)?;
    if let Some(path) = &tonemap {
        write_png(path, camera.width, camera.height, &tonemap_rgba8(&pic.pixels))?;
    }
    if let Some(path) = &falsecolor {
        let lum = acc.luminance_image();
        let valid: Vec<bool> = (0..lum.len())
            .map(|k| camera.frame.pixel_ray(k % camera.width, k / camera.width, camera.width, camera.height).is_some())
            .collect();
        let (rgba, w) = falsecolor_with_legend(&lum, Some(&valid), camera.width, camera.height, &scale, 6);
        write_png(path, w, camera.height, &rgba)?;
    }
    if metrics {
        crate::glare::print_render_metrics(&acc, &camera, &mut request, &evalglare_opts)?;
    }
    Ok(())
}

/// `out.hdr` → `out_p16.hdr` for pass 16.
fn checkpoint_path(out: &str, passes: u32) -> String {
    match out.rfind('.') {
        Some(dot) if !out[dot..].contains('/') => format!("{}_p{passes}{}", &out[..dot], &out[dot..]),
        _ => format!("{out}_p{passes}"),
    }
}
