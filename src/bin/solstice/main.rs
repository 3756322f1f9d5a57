//! `solstice`: the command-line tool over the library, for batch runs, benchmarks and tests.
//!
//! Subcommands: `sensors` (rtrace -I style illuminance), `sky gensky|gendaylit …`, `demo`,
//! `bench trace` (raw ray throughput), `session` (progressive glare), `skymtx`. Run `solstice help`
//! for the options.

mod annual;
mod args;
mod cache;
mod demo;
mod glare;
mod progressive;
mod render;
mod sensors;
mod skymtx;

use solstice::error::{Error, Result};
use std::path::Path;

const HELP: &str = "\
solstice — daylight and glare simulation with RADIANCE-compatible physics

USAGE:
  solstice gpu-info
      The engines and GPU adapters found: adapter, backend, driver, limits (\"no GPU adapter\"
      when there is none), and what --engine gpu and --engine auto would use.
  solstice sensors [options] SCENE_FILE... [< points]
      Illuminance (lux) at rtrace-style points 'x y z dx dy dz', one per line, in input order.
      --points FILE       read points from FILE instead of standard input
      --honeybee DIR      a Honeybee model folder (honeybee-radiance translate model-to-rad-folder):
                          its scene as Honeybee's recipes trace it, before the SCENE_FILEs (the sky);
      --grid NAME         with --honeybee: the sensors of its grid NAME (grid/_info.json identifier)
      --state GROUP=STATE with --honeybee (repeatable): dynamic group GROUP in state STATE (index in its
                          states.json from 0, or identifier) instead of black (aperture groups) or
                          its first state (shade groups)
      --irradiance        print R G B irradiance (W/m²) instead of lux
      --luminance         luminance (cd/m²) along each ray instead, as rtrace -ov without -I:
                          'x y z dx dy dz' is a point luminance meter's origin and view
                          direction (with --irradiance: R G B radiance, W/sr/m²)
      --target-error X    relative standard error to reach per sensor (default 0.03)
      --time S            time budget in seconds (stops refining when spent)
      --seed N            random seed (default 1): the same seed gives the same numbers
      --threads N         worker threads (default: all cores)
      --stats             also print each sensor's standard error and sample count
      --no-portals        do not sample glazing as portals for sky light
      --engine E          cpu (default), gpu (the GPU engine; any Vulkan/Metal/DX12 adapter,
                          lavapipe included; fails if there is none) or auto (a discrete or
                          integrated GPU if there is one, else the CPU)
      RADIANCE names accepted: -ab N (max diffuse bounces), -lw X (roulette weight),
      -lr N (depth cap), -st X (specular threshold), -ad N (minimum samples per sensor),
      -n N (threads), -I (always on). Options about RADIANCE's irradiance cache or its
      direct-source heuristics (-aa -ar -as -av -aw -dt -dc -dj -ds -dr -dp -ss -h) are
      accepted and ignored: Solstice computes without those approximations (planar mirrors
      always give each sun a virtual image, as -dr 1 does).
      --cache FILE|auto   read indirect light from an irradiance cache (solstice cache build), or
                          build one for these sensors ('auto'; -aa -ar -ad --bounces then set it);
                          the cache's bias is measured on --validation N sensors (default 24)
                          traced without it and printed on standard error
      --errors            add columns: standard error, cache bias, cache bias standard error (lux)
  solstice cache build [settings] SCENE_FILE... [--points GRID] [--view VIEWFILE]... -o FILE
      an irradiance cache (records at what the sensors and views see and down their bounce tree,
      irradiance in reverse bounce order): -aa X accuracy (0.15), -ar N radius resolution (256),
      -ad N hemisphere samples of a first-level record (512), --bounces N cached levels (4),
      --placement-rays N, --view-resolution N, --seed N, --threads N, path tracing settings as above;
      --fixed-records N: the fixed-size comparison mode, N records per level by k-means (as
      Accelerad's -ac) instead of the dynamic placement (also with --cache auto);
      --radii split-sphere|hessian|radiometric: record radii from Ward's split sphere (default),
      the geometric Hessian bound or the radiometric one (elliptical records; also with --cache auto)
  solstice sky gensky ARGS...       print a gensky-compatible sky (.rad text)
  solstice sky gendaylit ARGS...    print a gendaylit-compatible sky (.rad text)
  solstice skymtx [-m N] [-O0|-O1] [-d|-s] [-r deg] [-g r g b] [-c r g b] [-h] [-u] [-5 deg] WEATHER
      gendaymtx-compatible sky matrix (ASCII, ground patch first) of an EPW or .wea file ('-' reads
      standard input): -m Reinhart subdivision (1 = Tregenza), -O0 visible / -O1 solar radiance,
      -d sun only, -s sky only, -r rotation (degrees), -g ground reflectance, -c sky colour,
      -h no header, -u sun-up steps only, -5 one sun patch with a disc of the given diameter
  solstice render [settings] SCENE_FILE... VIEW -o OUT.hdr|OUT.exr [-x W] [-y H]
      a picture of a view (RADIANCE view options -vt? -vp -vd -vu -vh -vv … or -vf FILE) by
      progressive path tracing, written as a RADIANCE picture or OpenEXR (512² by default)
      --passes N / --time S  passes to render (default 64) or a time budget
      --save-passes 1,4,16   also write the picture after these passes (OUT_pN.hdr), printed
                          as 'checkpoint N SECONDS PATH'
      --metrics           glare metrics of the finished picture (the evalglare line; with --json,
                          --task X Y DEG, --region NAME rect|cone …, as for glare below)
      --tonemap PNG, --falsecolor PNG [--scale MIN MAX] [--linear]  display images
      --cache FILE|auto   passes read an irradiance cache at their primary surfaces; the cache's
                          error in the view's Ev is measured and printed; --seed N, --threads N,
                          --engine E, --honeybee DIR --view NAME, path tracing settings as for sensors
  solstice glare IMAGE [view options] [--json] [--detailed] [--task X Y DEG] [--region NAME …]
      evalglare 3.06's metrics of a RADIANCE picture (DGP, DGI, UGR, VCP, CGI, Ev …); evalglare's
      own options are accepted; view options override the picture's VIEW
  solstice session [settings] SCENE_FILE... VIEW [-x W] [-y H] [--seconds S] [--frames N] [-o OUT.hdr]
      [--png OUT.png] [--display-filter on|off]
      a progressive session as a CAD host runs it: frame 0 (direct and specular light, one path
      per 2x2 pixels) then full frames; prints each frame's time, Ev and DGP with standard errors;
      -o writes the (unfiltered) radiance, --png the viewport image a host shows (tone-mapped,
      through the display filter unless --display-filter off)
      --engine E          cpu (default), gpu or auto, as for sensors (a GPU error at a frame
                          moves the session to the CPU engine, said at the end; --cache frames
                          render on the CPU)
  solstice annual [settings] SCENE_FILE... --points GRID --weather FILE [--out DIR] [--hourly]
      (or --honeybee DIR --grid NAME instead of --points GRID, as for sensors)
      climate-based daylight metrics for a year: writes DIR/metrics.json (sda, ase, da_mean, udi,
      cda_mean...), DIR/sensors.csv (per sensor: da, cda, ase_hours, udi bins) and with --hourly
      DIR/illuminance.mtx (sensors x hours, lux, RADIANCE matrix); daylight coefficients by path
      tracing (--samples N per sensor, -m MF patches) plus the sun at its true position each hour
      (--sun-rays N); --occupancy CSV, --da LUX, --ase LUX, --ase-hours N, --udi LOW HIGH, -g RHO;
      --engine cpu|gpu|auto traces the coefficients (as for sensors; the direct sun stays on the CPU)
  solstice demo [--samples DIR]     the bundled sample office: sensor illuminance under a clear and
      an overcast sky, then the glare view rendered progressively (DGP every second) into target/demo
  solstice bench trace MESH.obj [--rays N] [--seed N]   closest-hit throughput on random rays
  solstice bench session [--samples DIR] [--frames N] [--size N] [--engine E] [--views fisheye,sunlit]
      session frame times, DGP by frame, edit-to-frame times (512² by default, on the CPU engine)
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
        Some("sensors") => sensors::cmd_sensors(&args[1..]),
        Some("gpu-info") => {
            print!("{}", solstice::gpu::engine_info());
            Ok(())
        }
        Some("cache") => cache::cmd_cache(&args[1..]),
        Some("sky") => cmd_sky(&args[1..]),
        Some("demo") => demo::cmd_demo(&args[1..]),
        Some("bench") => cmd_bench(&args[1..]),
        Some("render") => render::cmd_render(&args[1..]),
        Some("glare") => glare::cmd_glare(&args[1..]),
        Some("skymtx") => skymtx::cmd_skymtx(&args[1..]),
        Some("session") => progressive::cmd_session(&args[1..]),
        Some("annual") => annual::cmd_annual(&args[1..]),
        Some(other) => Err(Error::invalid(format!("unknown command '{other}' (try 'solstice help')"))),
    }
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

fn cmd_bench(args: &[String]) -> Result<()> {
    match args.first().map(String::as_str) {
        Some("trace") => solstice_bench_trace(&args[1..]),
        Some("session") => progressive::cmd_bench_session(&args[1..]),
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
        Some("--repeats") => args
            .get(3)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| Error::invalid("option --repeats expects an integer"))?,
        _ => 5,
    };
    solstice::bench::trace_benchmark(Path::new(mesh), Path::new(rays), repeats)
}
