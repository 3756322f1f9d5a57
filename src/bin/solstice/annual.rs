//! `solstice annual`: climate-based daylight metrics of a sensor grid for a year of weather.

use crate::args::{HoneybeeArgs, Opts, load_scene, read_points, scene_files, set_threads, trace_option};
use solstice::annual::matrix::MatrixFormat;
use solstice::annual::metrics::AnnualGlareOptions;
use solstice::annual::pipeline::{AnnualOptions, GlareViews, Stage, annual};
use solstice::error::{Error, Result};
use solstice::points::parse_points;
use solstice::trace::PreparedScene;
use solstice::weather::WeatherData;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

pub fn cmd_annual(args: &[String]) -> Result<()> {
    let mut files = Vec::new();
    let mut points: Option<PathBuf> = None;
    let mut weather: Option<PathBuf> = None;
    let mut out = PathBuf::from("annual");
    let mut opts = AnnualOptions::default();
    let mut quiet = false;
    // Annual glare: view sensors from a file, or horizontal directions at listed positions.
    let mut glare_views: Option<PathBuf> = None;
    let mut glare_positions: Option<PathBuf> = None;
    let mut glare_opts = AnnualGlareOptions::default();
    let mut honeybee = HoneybeeArgs::default();
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        if trace_option(&mut o, &mut opts.dc.trace)? || honeybee.option(&mut o, false)? {
        } else {
            match a {
                "--points" => points = Some(PathBuf::from(o.value(a)?)),
                "--weather" => weather = Some(PathBuf::from(o.value(a)?)),
                "--out" => out = PathBuf::from(o.value(a)?),
                "--hourly" => opts.hourly = true,
                "--engine" => opts.dc.engine = solstice::gpu::Engine::parse(o.value(a)?).map_err(|e| e.at(a))?,
                "--samples" | "-ad" => opts.dc.samples = o.number(a, "a sample count")?,
                "-m" | "--mf" => opts.dc.mf = o.number(a, "a Reinhart subdivision (1 = 145 patches)")?,
                "--sun-rays" => opts.sun.rays = o.number(a, "a ray count")?,
                "--seed" => {
                    opts.dc.seed = o.number(a, "an integer")?;
                    opts.sun.seed = opts.dc.seed;
                }
                "-g" => opts.ground_reflectance = o.number(a, "a reflectance")?,
                "--threads" | "-n" => set_threads(Some(o.number(a, "a thread count")?))?,
                "--occupancy" => {
                    let p = o.value(a)?;
                    opts.occupancy = Some(solstice::annual::metrics::Occupancy::read_csv(p)?);
                }
                "--da" => opts.metrics.da_threshold = o.positive(a)? as f32,
                "--ase" => opts.metrics.ase_threshold = o.positive(a)? as f32,
                "--ase-hours" => opts.metrics.ase_hours = o.number(a, "an hour count")?,
                "--udi" => {
                    opts.metrics.udi_low = o.positive(a)? as f32;
                    opts.metrics.udi_high = o.positive(a)? as f32;
                }
                "--glare-views" => glare_views = Some(PathBuf::from(o.value(a)?)),
                "--glare-positions" => glare_positions = Some(PathBuf::from(o.value(a)?)),
                "--glare-directions" => glare_opts.directions = o.number(a, "a direction count")?,
                "--glare-dgp" => glare_opts.dgp_threshold = o.positive(a)?,
                "--glare-max-percent" => glare_opts.max_percent = o.number(a, "a percentage")?,
                "--quiet" => quiet = true,
                _ if a.starts_with('-') => {
                    return Err(Error::invalid(format!("unknown option '{a}' for 'solstice annual'")));
                }
                _ => files.push(PathBuf::from(a)),
            }
        }
        o.i += 1;
    }
    let folder = honeybee.open()?;
    let sensors = match &folder {
        Some(f) => honeybee.sensors(f, points.as_ref())?,
        None => read_points(&points.ok_or_else(|| {
            Error::invalid("missing --points GRID (one 'x y z dx dy dz' sensor per line) or --honeybee DIR --grid NAME")
        })?)?,
    };
    let weather = weather.ok_or_else(|| Error::invalid("missing --weather FILE (.epw or .wea)"))?;
    opts.glare = match (glare_views, glare_positions) {
        (Some(_), Some(_)) => return Err(Error::invalid("give --glare-views or --glare-positions, not both")),
        (Some(p), None) => {
            let text = std::fs::read_to_string(&p).map_err(|e| Error::io(format!("{}: {e}", p.display())))?;
            Some(GlareViews { views: parse_points(&text, &p.display().to_string())?, options: glare_opts })
        }
        (None, Some(p)) => {
            let text = std::fs::read_to_string(&p).map_err(|e| Error::io(format!("{}: {e}", p.display())))?;
            let eyes: Vec<glam::DVec3> =
                parse_points(&text, &p.display().to_string())?.iter().map(|s| s.position).collect();
            Some(GlareViews::horizontal(&eyes, glare_opts)?)
        }
        (None, None) => None,
    };
    let weather = WeatherData::read(&weather)?;
    let scene = load_scene(&scene_files(folder.as_ref(), &files))?;
    let prepared = PreparedScene::new(&scene);
    let show = !quiet && std::io::stderr().is_terminal();
    let start = Instant::now();
    let mut last = (Stage::Coefficients, -1.0f64);
    let mut progress = |stage: Stage, f: f64| {
        if !show || (stage == last.0 && f - last.1 < 0.01 && f < 1.0) {
            return;
        }
        last = (stage, f);
        let name = match stage {
            Stage::Coefficients => "daylight coefficients",
            Stage::SunAndProduct => "sun + hourly product",
        };
        let bar = (f.clamp(0.0, 1.0) * 30.0) as usize;
        eprint!(
            "\r{name:<22} [{}{}] {:5.1} % {:7.1} s",
            "#".repeat(bar),
            " ".repeat(30 - bar),
            f * 100.0,
            start.elapsed().as_secs_f64()
        );
        if f >= 1.0 {
            eprintln!();
        }
        let _ = std::io::stderr().flush();
    };
    let cancel = AtomicBool::new(false);
    let result = annual(&prepared, &sensors, &weather, &opts, &mut progress, &cancel)?;
    std::fs::create_dir_all(&out).map_err(|e| Error::io(format!("{}: {e}", out.display())))?;
    let mut json = result.metrics.to_json(None)?;
    let t = result.timings;
    json["timings_s"] = serde_json::json!({
        "sky_matrices": t.sky.as_secs_f64(),
        "daylight_coefficients": t.coefficients.as_secs_f64(),
        "direct_sun": t.direct_sun.as_secs_f64(),
        "product_and_metrics": t.product.as_secs_f64(),
    });
    json["settings"] = serde_json::json!({
        "mf": opts.dc.mf, "samples_per_sensor": opts.dc.samples, "sun_rays": opts.sun.rays,
        "seed": opts.dc.seed, "ground_reflectance": opts.ground_reflectance,
        "engine": format!("{:?}", opts.dc.engine).to_lowercase(),
    });
    if let (Some(g), Some(views)) = (&result.glare, &opts.glare) {
        let positions = g.positions();
        let pct = g.glare_percent();
        json["glare"] = serde_json::json!({
            "views": pct.len(),
            "directions_per_position": g.options.directions,
            "dgps_threshold": g.options.dgp_threshold,
            "max_percent_of_hours": g.options.max_percent,
            "positions": positions.len(),
            "positions_exceeding_percent": g.positions_exceeding_percent(),
            "mean_glare_percent": pct.iter().sum::<f64>() / pct.len().max(1) as f64,
        });
        let mut csv = String::from(
            "position,direction,x,y,z,dx,dy,dz,glare_hours,glare_percent,position_worst_percent,position_exceeds\n",
        );
        for (k, (v, (&h, p))) in views.views.iter().zip(g.glare_hours.iter().zip(&pct)).enumerate() {
            let pos = &positions[k / g.options.directions];
            let (a, d) = (v.position, v.direction);
            csv += &format!(
                "{},{},{},{},{},{},{},{},{h},{p:.4},{:.4},{}\n",
                k / g.options.directions,
                k % g.options.directions,
                a.x,
                a.y,
                a.z,
                d.x,
                d.y,
                d.z,
                pos.worst_percent,
                u8::from(pos.exceeds)
            );
        }
        let path = out.join("glare.csv");
        solstice::atomic::write(&path, csv.as_bytes())?;
    }
    let metrics_path = out.join("metrics.json");
    solstice::atomic::write(&metrics_path, (serde_json::to_string_pretty(&json).expect("JSON") + "\n").as_bytes())?;
    let positions: Vec<[f64; 3]> = sensors.iter().map(|s| s.position.to_array()).collect();
    result.metrics.save_sensors_csv(out.join("sensors.csv"), Some(&positions))?;
    if let Some(h) = &result.hourly {
        h.save(out.join("illuminance.mtx"), MatrixFormat::Ascii)?;
    }
    println!("{}", serde_json::to_string(&json).expect("JSON"));
    Ok(())
}
