//! Command-line parsing shared by the subcommands: option values with their names in every
//! message, RADIANCE's tracing options, and scene loading.

use solstice::error::{Error, Result};
use solstice::scene::Scene;
use solstice::trace::integrator::TraceSettings;
use std::path::PathBuf;

/// Option values with the option's name in every message.
pub struct Opts<'a> {
    pub args: &'a [String],
    pub i: usize,
}

impl<'a> Opts<'a> {
    pub fn value(&mut self, opt: &str) -> Result<&'a str> {
        self.i += 1;
        self.args.get(self.i).map(String::as_str).ok_or_else(|| Error::invalid(format!("option {opt} needs a value")))
    }
    pub fn number<T: std::str::FromStr>(&mut self, opt: &str, what: &str) -> Result<T> {
        let v = self.value(opt)?;
        v.parse::<T>().map_err(|_| Error::invalid(format!("option {opt} expects {what}, got '{v}'")))
    }
    pub fn positive(&mut self, opt: &str) -> Result<f64> {
        let v: f64 = self.number(opt, "a number")?;
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(format!("option {opt} must be a positive number, got {v}")));
        }
        Ok(v)
    }
}

pub fn load_scene(files: &[PathBuf]) -> Result<Scene> {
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

/// Apply one of RADIANCE's path options (-ab -lw -lr -st) at the current argument; false if
/// the argument is not one of them.
pub fn trace_option(o: &mut Opts, trace: &mut TraceSettings) -> Result<bool> {
    let a = o.args[o.i].as_str();
    match a {
        "-ab" => {
            let n: i64 = o.number(a, "an integer")?;
            trace.max_diffuse_bounces = if n < 0 { u32::MAX } else { n as u32 };
        }
        "-lw" => {
            let v: f64 = o.number(a, "a number")?;
            trace.min_weight = v.max(0.0) as f32;
        }
        "-lr" => {
            let n: i64 = o.number(a, "an integer")?;
            trace.max_depth = if n == 0 { 64 } else { n.unsigned_abs() as u32 };
        }
        "-st" => trace.specular_threshold = o.number::<f64>(a, "a number")? as f32,
        "--no-portals" => trace.use_portals = false,
        _ => return Ok(false),
    }
    Ok(true)
}

/// Skip one of RADIANCE's irradiance-cache or direct-heuristic options (with its values) at
/// the current argument; false if it is not one of them.
pub fn ignored_radiance_option(o: &mut Opts) -> Result<bool> {
    let a = o.args[o.i].as_str();
    match a {
        "-aa" | "-ar" | "-as" | "-aw" | "-dt" | "-dc" | "-dj" | "-ds" | "-dr" | "-dp" | "-ss" | "-ps" | "-pt"
        | "-pj" | "-pm" | "-pd" => {
            o.value(a)?;
        }
        "-av" => {
            for _ in 0..3 {
                o.value(a)?;
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// Set the global worker count (0 is an error).
pub fn set_threads(n: Option<usize>) -> Result<()> {
    if let Some(n) = n {
        if n == 0 {
            return Err(Error::invalid("option --threads must be at least 1"));
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().ok();
    }
    Ok(())
}
