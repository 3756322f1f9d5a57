//! `solstice sensors`: rtrace -I style illuminance at points; with `--luminance`, luminance along
//! rays (rtrace -ov without -I).

use crate::args::{HoneybeeArgs, Opts, ignored_radiance_option, load_scene, scene_files, set_threads, trace_option};
use crate::cache::{build_and_report, cache_option};
use solstice::cache::fingerprint::scene_fingerprint;
use solstice::cache::sensors::compute_sensors_cached;
use solstice::cache::{CacheOptions, file};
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
    let mut cache_arg: Option<String> = None;
    let mut errors = false;
    let mut validation = 24usize;
    let mut cache_options = CacheOptions::default();
    let mut honeybee = HoneybeeArgs::default();
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        match a {
            "--points" => points_file = Some(PathBuf::from(o.value(a)?)),
            "--irradiance" => irradiance = true,
            "--luminance" => luminance = true,
            "--stats" => stats = true,
            "--cache" => cache_arg = Some(o.value(a)?.to_string()),
            "--errors" => errors = true,
            "--validation" => validation = o.number(a, "a sensor count")?,
            "--target-error" => options.target_error = o.positive(a)?,
            "--time" => options.time_budget = Some(Duration::from_secs_f64(o.positive(a)?)),
            "--seed" => options.seed = o.number(a, "an integer seed")?,
            "--engine" => options.engine = solstice::gpu::Engine::parse(o.value(a)?).map_err(|e| e.at(a))?,
            "--threads" | "-n" => threads = Some(o.number(a, "a thread count")?),
            "-ad" => options.min_samples = o.number::<u32>(a, "an integer")?.max(2),
            "-I" | "-I+" | "-h" | "-h-" | "-h+" => {}
            _ if cache_option(&mut o, &mut cache_options)? => {}
            _ if honeybee.option(&mut o, false)? => {}
            _ if trace_option(&mut o, &mut options.trace)? || ignored_radiance_option(&mut o)? => {}
            _ if a.starts_with('-') && a.len() > 1 => {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice sensors'")));
            }
            _ => files.push(PathBuf::from(a)),
        }
        o.i += 1;
    }
    set_threads(threads)?;
    let folder = honeybee.open()?;
    let sensors = match &folder {
        Some(f) => honeybee.sensors(f, points_file.as_ref())?,
        None => {
            let (text, source) = match &points_file {
                Some(p) => (
                    std::fs::read_to_string(p)
                        .map_err(|e| Error::io(format!("{}: cannot read points: {e}", p.display())))?,
                    p.display().to_string(),
                ),
                None => {
                    let mut s = String::new();
                    std::io::stdin().read_to_string(&mut s).map_err(|e| Error::io(format!("standard input: {e}")))?;
                    (s, "standard input".to_string())
                }
            };
            parse_points(&text, &source)?
        }
    };
    let files = scene_files(folder.as_ref(), &files);
    let t0 = Instant::now();
    let scene = load_scene(&files)?;
    let t1 = Instant::now();
    let prepared = PreparedScene::new(&scene);
    let t2 = Instant::now();
    // Per sensor: result, cache bias and its standard error (0 without a cache).
    let rows: Vec<(solstice::trace::sensors::SensorResult, f64, f64)> = match cache_arg.as_deref() {
        // Luminance along rays: the row's "irradiance" and "lux" hold radiance and cd/m².
        _ if luminance => {
            if cache_arg.is_some() {
                return Err(Error::invalid("--luminance and --cache: a cache holds irradiance, not luminance"));
            }
            compute_luminance(&prepared, &sensors, &options)?
                .into_iter()
                .map(|r| {
                    let v = solstice::trace::sensors::SensorResult {
                        irradiance: r.radiance,
                        lux: r.luminance,
                        std_error_lux: r.std_error,
                        samples: r.samples,
                    };
                    (v, 0.0, 0.0)
                })
                .collect()
        }
        None => compute_sensors(&prepared, &sensors, &options)?.into_iter().map(|r| (r, 0.0, 0.0)).collect(),
        Some(c) => {
            let fp = scene_fingerprint(&scene);
            let cache = if c == "auto" {
                cache_options.trace = options.trace.clone();
                build_and_report(&scene, &prepared, &sensors, &[], &cache_options)?
            } else {
                file::load(std::path::Path::new(c), Some(fp))?
            };
            let (res, v) = compute_sensors_cached(&prepared, fp, &cache, &sensors, &options, validation)?;
            eprintln!(
                "solstice: cache bias {:+.2} % (standard error {:.2} %, per-sensor scatter {:.2} %) from {} of {} \
                 validation sensors traced without the cache",
                100.0 * v.relative_bias,
                100.0 * v.relative_bias_std_error,
                100.0 * v.relative_scatter,
                v.used,
                v.drawn
            );
            res.into_iter().map(|r| (r.result, r.cache_bias, r.cache_bias_std_error)).collect()
        }
    };
    let results: Vec<_> = rows.iter().map(|r| r.0.clone()).collect();
    if stats {
        let samples: u64 = results.iter().map(|r| r.samples as u64).sum();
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
    for (r, bias, bias_se) in &rows {
        let mut line = if irradiance {
            format!("{:.6e}\t{:.6e}\t{:.6e}", r.irradiance[0], r.irradiance[1], r.irradiance[2])
        } else {
            format!("{:.6}", r.lux)
        };
        if errors {
            line = format!("{line}\t{:.6}\t{bias:.6}\t{bias_se:.6}", r.std_error_lux);
        }
        if stats { writeln!(out, "{line}\t{:.6}\t{}", r.std_error_lux, r.samples) } else { writeln!(out, "{line}") }
            .map_err(|e| Error::io(format!("standard output: {e}")))?;
    }
    Ok(())
}
