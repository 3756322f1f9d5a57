//! Command-line parsing shared by the subcommands: option values with their names in every
//! message, RADIANCE's tracing options, and scene loading.

use solstice::error::{Error, Result};
use solstice::scene::Scene;
use solstice::scene::honeybee::HoneybeeFolder;
use solstice::trace::integrator::TraceSettings;
use solstice::trace::sensors::Sensor;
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

/// `--honeybee DIR` (a Honeybee model folder, src/scene/honeybee.rs) with `--grid NAME`, for
/// `render` `--view NAME`, and `--state GROUP=STATE` for dynamic groups: the folder's scene files
/// load before the SCENE_FILEs given.
#[derive(Default)]
pub struct HoneybeeArgs {
    pub dir: Option<PathBuf>,
    pub grid: Option<String>,
    pub view: Option<String>,
    /// `--state GROUP=STATE` (repeatable): dynamic groups in a chosen state.
    pub states: Vec<(String, String)>,
}

impl HoneybeeArgs {
    /// Take `--honeybee` or `--grid` (and `--view` when `views` is true) at the current argument;
    /// false if it is neither.
    pub fn option(&mut self, o: &mut Opts, views: bool) -> Result<bool> {
        let a = o.args[o.i].as_str();
        match a {
            "--honeybee" => self.dir = Some(PathBuf::from(o.value(a)?)),
            "--grid" => self.grid = Some(o.value(a)?.to_string()),
            "--view" if views => self.view = Some(o.value(a)?.to_string()),
            "--state" => {
                let v = o.value(a)?;
                let Some((group, state)) = v.split_once('=').filter(|(g, s)| !g.is_empty() && !s.is_empty()) else {
                    return Err(Error::invalid(format!(
                        "option --state expects GROUP=STATE (a dynamic group of --honeybee DIR and its state's \
                         index or identifier), got '{v}'"
                    )));
                };
                if self.states.iter().any(|(g, _)| g == group) {
                    return Err(Error::invalid(format!("option --state names group '{group}' twice")));
                }
                self.states.push((group.to_string(), state.to_string()));
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// Read the folder (None without `--honeybee`); `--grid`/`--view` without it is an error.
    /// Its notes (blacked-out aperture groups and the like) go to standard error.
    pub fn open(&self) -> Result<Option<HoneybeeFolder>> {
        let Some(dir) = &self.dir else {
            for (opt, given) in
                [("--grid", self.grid.is_some()), ("--view", self.view.is_some()), ("--state", !self.states.is_empty())]
            {
                if given {
                    return Err(Error::invalid(format!(
                        "option {opt} names a sensor grid or view of --honeybee DIR, which is missing"
                    )));
                }
            }
            return Ok(None);
        };
        let folder = HoneybeeFolder::open_in_states(dir, &self.states)?;
        for n in &folder.notes {
            eprintln!("solstice: honeybee: {n}");
        }
        Ok(Some(folder))
    }

    /// The sensors: `--points FILE` if given, else the folder's `--grid NAME`.
    pub fn sensors(&self, folder: &HoneybeeFolder, points: Option<&PathBuf>) -> Result<Vec<Sensor>> {
        match (&self.grid, points) {
            (Some(_), Some(_)) => Err(Error::invalid("give --grid NAME or --points FILE, not both")),
            (Some(g), None) => folder.grid_sensors(g),
            (None, Some(p)) => read_points(p),
            (None, None) => Err(Error::invalid(format!(
                "--honeybee needs --grid NAME (the folder's grids: {}) or --points FILE",
                if folder.grids.is_empty() {
                    "none".to_string()
                } else {
                    folder.grids.iter().map(|g| g.full_id.as_str()).collect::<Vec<_>>().join(", ")
                }
            ))),
        }
    }
}

/// Sensors from an rtrace-style points file.
pub fn read_points(path: &PathBuf) -> Result<Vec<Sensor>> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::io(format!("{}: cannot read points: {e}", path.display())))?;
    solstice::points::parse_points(&text, &path.display().to_string())
}

/// The scene files to load: the Honeybee folder's (if any), then the ones given.
pub fn scene_files(folder: Option<&HoneybeeFolder>, files: &[PathBuf]) -> Vec<PathBuf> {
    folder.map(|f| f.scene_files.clone()).unwrap_or_default().into_iter().chain(files.iter().cloned()).collect()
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
