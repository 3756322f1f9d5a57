//! `solstice`: the command-line tool over the library, for batch runs, benchmarks and tests.
//!
//! Subcommands: `sensors` (rtrace -I style illuminance), `sky gensky|gendaylit …`, `demo`,
//! `bench trace` (raw ray throughput). Run `solstice help` for the options.

use solstice::error::{Error, Result};
use solstice::points::parse_points;
use solstice::scene::Scene;
use solstice::trace::sensors::{SensorOptions, compute_sensors};
use solstice::trace::PreparedScene;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const HELP: &str = "\
solstice — daylight and glare simulation with RADIANCE-compatible physics

USAGE:
  solstice sensors [options] SCENE_FILE... [< points]
      Illuminance (lux) at rtrace-style points 'x y z dx dy dz', one per line, in input order.
      --points FILE       read points from FILE instead of standard input
      --irradiance        print R G B irradiance (W/m²) instead of lux
      --target-error X    relative standard error to reach per sensor (default 0.03)
      --time S            time budget in seconds (stops refining when spent)
      --seed N            random seed (default 1): the same seed gives the same numbers
      --threads N         worker threads (default: all cores)
      --stats             also print each sensor's standard error and sample count
      --no-portals        do not sample glazing as portals for sky light
      RADIANCE names accepted: -ab N (max diffuse bounces), -lw X (roulette weight),
      -lr N (depth cap), -st X (specular threshold), -ad N (minimum samples per sensor),
      -n N (threads), -I (always on). Options about RADIANCE's irradiance cache or its
      direct-source heuristics (-aa -ar -as -av -aw -dt -dc -dj -ds -dr -dp -ss -h) are
      accepted and ignored: Solstice computes without those approximations.
  solstice sky gensky ARGS...       print a gensky-compatible sky (.rad text)
  solstice sky gendaylit ARGS...    print a gendaylit-compatible sky (.rad text)
  solstice demo [--samples DIR]     run the bundled sample office and print sensor illuminance
  solstice bench trace MESH.obj [--rays N] [--seed N]   closest-hit throughput on random rays
  solstice version
";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = match run(&args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("solstice: {e}");
            2
        }
    };
    std::process::exit(code);
}

fn run(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        None | Some("help") | Some("--help") | Some("-h") => {
            print!("{HELP}");
            Ok(())
        }
        Some("version") | Some("--version") => {
            println!("solstice {}", solstice::VERSION);
            Ok(())
        }
        Some("sensors") => cmd_sensors(&args[1..]),
        Some("sky") => cmd_sky(&args[1..]),
        Some("demo") => cmd_demo(&args[1..]),
        Some("bench") => cmd_bench(&args[1..]),
        Some(other) => Err(Error::invalid(format!("unknown command '{other}' (try 'solstice help')"))),
    }
}

/// Option values with the option's name in every message.
struct Opts<'a> {
    args: &'a [String],
    i: usize,
}

impl<'a> Opts<'a> {
    fn value(&mut self, opt: &str) -> Result<&'a str> {
        self.i += 1;
        self.args
            .get(self.i)
            .map(String::as_str)
            .ok_or_else(|| Error::invalid(format!("option {opt} needs a value")))
    }
    fn number<T: std::str::FromStr>(&mut self, opt: &str, what: &str) -> Result<T> {
        let v = self.value(opt)?;
        v.parse::<T>().map_err(|_| Error::invalid(format!("option {opt} expects {what}, got '{v}'")))
    }
    fn positive(&mut self, opt: &str) -> Result<f64> {
        let v: f64 = self.number(opt, "a number")?;
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(format!("option {opt} must be a positive number, got {v}")));
        }
        Ok(v)
    }
}

fn load_scene(files: &[PathBuf]) -> Result<Scene> {
    if files.is_empty() {
        return Err(Error::invalid("no SCENE_FILE given"));
    }
    let mut scene = Scene::new();
    for f in files {
        scene.load(f)?;
    }
    for w in &scene.warnings {
        eprintln!("solstice: warning: {w}");
    }
    Ok(scene)
}

fn cmd_sensors(args: &[String]) -> Result<()> {
    let mut options = SensorOptions::default();
    let mut files = Vec::new();
    let mut points_file: Option<PathBuf> = None;
    let mut irradiance = false;
    let mut stats = false;
    let mut threads: Option<usize> = None;
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        match a {
            "--points" => points_file = Some(PathBuf::from(o.value(a)?)),
            "--irradiance" => irradiance = true,
            "--stats" => stats = true,
            "--no-portals" => options.trace.use_portals = false,
            "--target-error" => options.target_error = o.positive(a)?,
            "--time" => options.time_budget = Some(Duration::from_secs_f64(o.positive(a)?)),
            "--seed" => options.seed = o.number(a, "an integer seed")?,
            "--threads" | "-n" => threads = Some(o.number(a, "a thread count")?),
            "-ab" => {
                let n: i64 = o.number(a, "an integer")?;
                options.trace.max_diffuse_bounces = if n < 0 { u32::MAX } else { n as u32 };
            }
            "-lw" => {
                let v: f64 = o.number(a, "a number")?;
                options.trace.min_weight = v.max(0.0) as f32;
            }
            "-lr" => {
                let n: i64 = o.number(a, "an integer")?;
                options.trace.max_depth = if n == 0 { 64 } else { n.unsigned_abs() as u32 };
            }
            "-st" => options.trace.specular_threshold = o.number::<f64>(a, "a number")? as f32,
            "-ad" => options.min_samples = o.number::<u32>(a, "an integer")?.max(2),
            "-aa" | "-ar" | "-as" | "-aw" | "-dt" | "-dc" | "-dj" | "-ds" | "-dr" | "-dp" | "-ss" => {
                o.value(a)?;
            }
            "-av" => {
                for _ in 0..3 {
                    o.value(a)?;
                }
            }
            "-I" | "-I+" | "-h" | "-h-" | "-h+" => {}
            _ if a.starts_with('-') && a.len() > 1 => {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice sensors'")));
            }
            _ => files.push(PathBuf::from(a)),
        }
        o.i += 1;
    }
    if let Some(n) = threads {
        if n == 0 {
            return Err(Error::invalid("option --threads must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().ok();
    }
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
    let results = compute_sensors(&prepared, &sensors, &options)?;
    if stats {
        let samples: u64 = results.iter().map(|r| r.samples as u64).sum();
        eprintln!(
            "solstice: {} triangles, {} meshes; read {:.3} s, prepare {:.3} s, trace {:.3} s, {} samples",
            scene.triangle_count(),
            scene.meshes.len(),
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            t2.elapsed().as_secs_f64(),
            samples
        );
    }
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in &results {
        let line = if irradiance {
            format!("{:.6e}\t{:.6e}\t{:.6e}", r.irradiance[0], r.irradiance[1], r.irradiance[2])
        } else {
            format!("{:.6}", r.lux)
        };
        if stats {
            writeln!(out, "{line}\t{:.6}\t{}", r.std_error_lux, r.samples)
        } else {
            writeln!(out, "{line}")
        }
        .map_err(|e| Error::io(format!("standard output: {e}")))?;
    }
    Ok(())
}

fn cmd_sky(args: &[String]) -> Result<()> {
    let Some(program) = args.first() else {
        return Err(Error::invalid("usage: solstice sky gensky|gendaylit ARGS..."));
    };
    if program != "gensky" && program != "gendaylit" {
        return Err(Error::invalid(format!("unknown sky generator '{program}' (gensky or gendaylit)")));
    }
    let sky = solstice::sky::run_sky_command(program, &args[1..]).map_err(Error::invalid)?;
    print!("{}", sky.to_rad());
    Ok(())
}

fn samples_dir(args: &[String]) -> Result<PathBuf> {
    let mut dir = PathBuf::from("samples/office");
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--samples" => {
                dir = PathBuf::from(args.get(i + 1).ok_or_else(|| Error::invalid("option --samples needs a value"))?);
                i += 1;
            }
            other => return Err(Error::invalid(format!("unknown option '{other}' for 'solstice demo'"))),
        }
        i += 1;
    }
    if !dir.join("office.rad").exists() {
        return Err(Error::io(format!("{}: the sample office is not there (run from the repository root or pass --samples DIR)", dir.display())));
    }
    Ok(dir)
}

fn cmd_demo(args: &[String]) -> Result<()> {
    let dir = samples_dir(args)?;
    let grid = dir.join("grid.pts");
    let text = std::fs::read_to_string(&grid).map_err(|e| Error::io(format!("{}: {e}", grid.display())))?;
    let sensors = parse_points(&text, &grid.display().to_string())?;
    for sky in ["sky_clear.rad", "sky_overcast.rad"] {
        let t0 = Instant::now();
        let files = [dir.join("materials.rad"), dir.join("office.rad"), dir.join(sky)];
        let scene = load_scene(&files)?;
        let prepared = PreparedScene::new(&scene);
        let results = compute_sensors(&prepared, &sensors, &SensorOptions::default())?;
        let lux: Vec<f64> = results.iter().map(|r| r.lux).collect();
        let mean = lux.iter().sum::<f64>() / lux.len().max(1) as f64;
        let min = lux.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = lux.iter().cloned().fold(0.0, f64::max);
        println!(
            "{}: {} sensors, {} triangles, mean {:.0} lux, min {:.0}, max {:.0}, {:.2} s",
            Path::new(sky).display(),
            sensors.len(),
            scene.triangle_count(),
            mean,
            min,
            max,
            t0.elapsed().as_secs_f64()
        );
        for (i, (s, v)) in sensors.iter().zip(&lux).enumerate() {
            if i % 8 == 0 {
                println!("  sensor {:3} at ({:5.2}, {:5.2}, {:4.2}): {:8.1} lux", i + 1, s.position.x, s.position.y, s.position.z, v);
            }
        }
    }
    Ok(())
}

fn cmd_bench(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        Some("trace") => solstice_bench_trace(&args[1..]),
        _ => Err(Error::invalid("usage: solstice bench trace MESH.obj|MESH.tri RAYS.bin [--repeats N]")),
    }
}

/// Closest-hit throughput on the same binary inputs the Embree benchmark reads
/// (bench/embree/README.md): prints JSON with the checksum, so both tracers are seen to trace the
/// same rays.
fn solstice_bench_trace(args: &[String]) -> Result<()> {
    let (Some(mesh), Some(rays)) = (args.first(), args.get(1)) else {
        return Err(Error::invalid("usage: solstice bench trace MESH.tri RAYS.bin [--repeats N]"));
    };
    let repeats: usize = match args.get(2).map(String::as_str) {
        Some("--repeats") => args.get(3).and_then(|v| v.parse().ok()).ok_or_else(|| Error::invalid("option --repeats expects an integer"))?,
        _ => 5,
    };
    solstice::bench::trace_benchmark(Path::new(mesh), Path::new(rays), repeats)
}
