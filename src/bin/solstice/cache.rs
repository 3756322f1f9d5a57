//! `solstice cache build`: an irradiance cache for the sensors and views that will read it,
//! saved to a file that `solstice sensors --cache FILE` reads.

use crate::args::{Opts, load_scene, set_threads, trace_option};
use solstice::cache::fingerprint::scene_fingerprint;
use solstice::cache::placement::view_rays;
use solstice::cache::{CacheOptions, IrradianceCache, RadiusRule, build_cache, file};
use solstice::error::{Error, Result};
use solstice::image::view::View;
use solstice::points::parse_points;
use solstice::scene::Scene;
use solstice::trace::PreparedScene;
use solstice::trace::sensors::Sensor;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// A cache option (`-aa`, `-ar`, `-ad`, `--bounces`, ...) at `o`: true if it was one.
pub fn cache_option(o: &mut Opts, c: &mut CacheOptions) -> Result<bool> {
    let a = o.args[o.i].as_str();
    match a {
        "-aa" | "--accuracy" => c.accuracy = o.positive(a)? as f32,
        "-ar" | "--resolution" => c.resolution = o.positive(a)? as f32,
        "-ad" | "--gather-samples" => c.gather_samples = o.number(a, "an integer")?,
        "--bounces" => c.bounces = o.number(a, "an integer")?,
        "--placement-rays" => c.placement_rays = o.number(a, "an integer")?,
        "--view-resolution" => c.view_resolution = o.number(a, "an integer")?,
        "--cache-seed" => c.seed = o.number(a, "an integer seed")?,
        "--fixed-records" => c.fixed_records = Some(o.number(a, "a record count per level")?),
        "--radii" => c.radii = RadiusRule::parse(o.value(a)?).map_err(|e| e.at(a))?,
        _ => return Ok(false),
    }
    Ok(true)
}

/// Build a cache and report its figures on standard error.
pub fn build_and_report(
    scene: &Scene,
    prepared: &PreparedScene,
    sensors: &[Sensor],
    rays: &[(glam::DVec3, glam::DVec3)],
    options: &CacheOptions,
) -> Result<IrradianceCache> {
    let cache =
        build_cache(prepared, scene_fingerprint(scene), sensors, rays, options, &mut |_| {}, &AtomicBool::new(false))?;
    let info = cache.info();
    eprintln!(
        "solstice: cache of {} records (per level {:?}), built in {:.2} s",
        info.records,
        info.records_per_level,
        info.build_time.as_secs_f64()
    );
    Ok(cache)
}

/// The cache `--cache FILE|auto` names for renders of `views` of `scene` (prepared as
/// `prepared`): a file (refused if it was built for another scene), or `auto`: one built for the
/// views now.
pub fn view_cache(
    spec: &str,
    scene: &Scene,
    prepared: &PreparedScene,
    views: &[View],
    options: &CacheOptions,
) -> Result<IrradianceCache> {
    if spec == "auto" {
        let mut rays = Vec::new();
        for v in views {
            rays.extend(view_rays(v, options.view_resolution)?);
        }
        build_and_report(scene, prepared, &[], &rays, options)
    } else {
        file::load(std::path::Path::new(spec), Some(scene_fingerprint(scene)))
    }
}

pub fn cmd_cache(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        Some("build") => cmd_build(&args[1..]),
        _ => Err(Error::invalid(
            "usage: solstice cache build [settings] SCENE... [--points GRID] [--view VIEWFILE]... -o FILE",
        )),
    }
}

fn cmd_build(args: &[String]) -> Result<()> {
    let mut c = CacheOptions::default();
    let mut files = Vec::new();
    let mut points: Option<PathBuf> = None;
    let mut views: Vec<String> = Vec::new();
    let mut out: Option<PathBuf> = None;
    let mut threads: Option<usize> = None;
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        match a {
            "--points" => points = Some(PathBuf::from(o.value(a)?)),
            "--view" => views.push(o.value(a)?.to_string()),
            "-o" => out = Some(PathBuf::from(o.value(a)?)),
            "--seed" => c.seed = o.number(a, "an integer seed")?,
            "--threads" | "-n" => threads = Some(o.number(a, "a thread count")?),
            _ if cache_option(&mut o, &mut c)? || trace_option(&mut o, &mut c.trace)? => {}
            _ if a.starts_with('-') && a.len() > 1 => {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice cache build'")));
            }
            _ => files.push(PathBuf::from(a)),
        }
        o.i += 1;
    }
    let out = out.ok_or_else(|| Error::invalid("solstice cache build: -o FILE is required"))?;
    if points.is_none() && views.is_empty() {
        return Err(Error::invalid("solstice cache build: give --points GRID and/or --view VIEWFILE"));
    }
    set_threads(threads)?;
    let sensors = match &points {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Error::io(format!("{}: cannot read points: {e}", p.display())))?;
            parse_points(&text, &p.display().to_string())?
        }
        None => Vec::new(),
    };
    let mut rays = Vec::new();
    for v in &views {
        let mut view = View::default();
        view.apply_view_file(v)?;
        rays.extend(view_rays(&view, c.view_resolution).map_err(|e| e.at(v))?);
    }
    let scene = load_scene(&files)?;
    let prepared = PreparedScene::new(&scene);
    let cache = build_and_report(&scene, &prepared, &sensors, &rays, &c)?;
    file::save(&cache, &out)
}
