//! `solstice sensors`: rtrace -I style illuminance at points; with `--luminance`, luminance along
//! rays (rtrace -ov without -I).

use crate::args::{Opts, ignored_radiance_option, load_scene, set_threads, trace_option};
use solstice::error::{Error, Result};
use solstice::points::parse_points;
use solstice::trace::PreparedScene;
use solstice::trace::sensors::{SensorOptions, compute_luminance, compute_sensors};
use std::io::{Read, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub fn cmd_sensors(args: &[String]) -> Result<()> {
    let mut options = SensorOptions::default();
    let mut files = Vec::new();
    let mut points_file: Option<PathBuf> = None;
    let mut irradiance = false;
    let mut luminance = false;
    let mut stats = false;
    let mut threads: Option<usize> = None;
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        match a {
            "--points" => points_file = Some(PathBuf::from(o.value(a)?)),
            "--irradiance" => irradiance = true,
            "--luminance" => luminance = true,
            "--stats" => stats = true,
            "--target-error" => options.target_error = o.positive(a)?,
            "--time" => options.time_budget = Some(Duration::from_secs_f64(o.positive(a)?)),
            "--seed" => options.seed = o.number(a, "an integer seed")?,
            "--engine" => options.engine = solstice::gpu::Engine::parse(o.value(a)?).map_err(|e| e.at(a))?,
            "--threads" | "-n" => threads = Some(o.number(a, "a thread count")?),
            "-ad" => options.min_samples = o.number::<u32>(a, "an integer")?.max(2),
            "-I" | "-I+" | "-h" | "-h-" | "-h+" => {}
            _ if trace_option(&mut o, &mut options.trace)? || ignored_radiance_option(&mut o)? => {}
            _ if a.starts_with('-') && a.len() > 1 => {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice sensors'")));
            }
            _ => files.push(PathBuf::from(a)),
        }
        o.i += 1;
    }
    set_threads(threads)?;
    let (text, source) = match &points_file {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| Error::io(format!("{}: cannot read points: {e}", p.display())))?,
            p.display().to_string(),
        ),
        None => {
            let mut s = String::new();
            std::io::stdin().read_to_string(&mut s).map_err(|e| Error::io(format!("standard input: {e}")))?;
            (s, "standard input".to_string())
        }
    };
    let sensors = parse_points(&text, &source)?;
    let t0 = Instant::now();
    let scene = load_scene(&files)?;
    let t1 = Instant::now();
    let prepared = PreparedScene::new(&scene);
    let t2 = Instant::now();
    // Per point: (RGB mean, lux or cd/m², its standard error, samples).
    let results: Vec<([f64; 3], f64, f64, u32)> = if luminance {
        compute_luminance(&prepared, &sensors, &options)?
            .into_iter()
            .map(|r| (r.radiance, r.luminance, r.std_error, r.samples))
            .collect()
    } else {
        compute_sensors(&prepared, &sensors, &options)?
            .into_iter()
            .map(|r| (r.irradiance, r.lux, r.std_error_lux, r.samples))
            .collect()
    };
    if stats {
        let samples: u64 = results.iter().map(|r| r.3 as u64).sum();
        eprintln!(
            "solstice: {} triangles, {} meshes; read {:.3} s, prepare {:.3} s, trace {:.3} s, {} samples, engine {:?}",
            scene.triangle_count(),
            scene.meshes.len(),
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            t2.elapsed().as_secs_f64(),
            samples,
            options.engine
        );
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (rgb, value, std_error, samples) in &results {
        let line =
            if irradiance { format!("{:.6e}\t{:.6e}\t{:.6e}", rgb[0], rgb[1], rgb[2]) } else { format!("{value:.6}") };
        if stats { writeln!(out, "{line}\t{std_error:.6}\t{samples}") } else { writeln!(out, "{line}") }
            .map_err(|e| Error::io(format!("standard output: {e}")))?;
    }
    Ok(())
}
