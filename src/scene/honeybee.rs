//! Honeybee model folders: the folder that `honeybee-radiance translate model-to-rad-folder`
//! writes, read as the list of scene files its daylight recipes trace plus its sensor grids and
//! views.
//!
//! The scene is what `honeybee-radiance octree from-folder FOLDER` (its defaults, as the
//! point-in-time and annual-daylight recipes call it: `--include-aperture --default`) gives
//! oconv, in this order:
//! 1. `scene/`: each modifier file (`*.mat`) followed by the geometry file of the same name
//!    (`*.rad`); the blacked-out variants (`*.blk`) are for direct-sun studies and not used;
//! 2. `aperture/`: the static apertures, paired the same way, with their normal materials;
//! 3. `aperture_group/states.json`: each dynamic aperture group's *black* file (Honeybee
//!    computes the groups' states separately and adds them, so its static scene has them black),
//!    or the `default` file of a state chosen with [`HoneybeeFolder::open_in_states`];
//! 4. `scene_dynamic/states.json`: each dynamic shade group's first state (`default` file), or a
//!    chosen one;
//! 5. `ies/`: the luminaires' `.rad` files.
//!
//! Folder names and file patterns come from the folder's own `folder.cfg` (written by Honeybee
//! beside the sub-folders), the grids from `grid/_info.json` (`grid/<full_id>.pts`) and the views
//! from `view/_info.json` (`view/<identifier>.vf`), as `honeybee_radiance_folder` reads them.
//! Within a folder, files are taken in name order (Honeybee takes the directory's order).

use crate::error::{Error, Result};
use crate::points::parse_points;
use crate::trace::sensors::Sensor;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The file that marks a Honeybee model folder and names its sub-folders and file patterns.
const CONFIG_FILE: &str = "folder.cfg";

/// A translated Honeybee model: the scene files to load, in order, its grids and its views.
#[derive(Clone, Debug)]
pub struct HoneybeeFolder {
    /// The model folder (the one holding `folder.cfg`).
    pub root: PathBuf,
    /// Scene files in load order (modifier files before the geometry that uses them).
    pub scene_files: Vec<PathBuf>,
    /// Sensor grids listed in `grid/_info.json`.
    pub grids: Vec<HoneybeeGrid>,
    /// Views listed in `view/_info.json`.
    pub views: Vec<HoneybeeView>,
    /// What the user should know about how the folder was read (blacked-out aperture groups,
    /// geometry files without a modifier file).
    pub notes: Vec<String>,
}

/// One sensor grid of the folder.
#[derive(Clone, Debug)]
pub struct HoneybeeGrid {
    pub identifier: String,
    /// `group/identifier` for a grid in a sensor-grid group, else the identifier.
    pub full_id: String,
    /// The sensor count `_info.json` gives (checked against the `.pts` file when read).
    pub count: Option<usize>,
    pub pts: PathBuf,
}

/// One view of the folder.
#[derive(Clone, Debug)]
pub struct HoneybeeView {
    pub identifier: String,
    pub vf: PathBuf,
}

impl HoneybeeFolder {
    /// Read the model folder `dir`: the folder holding `folder.cfg`, or the folder that
    /// `model-to-rad-folder --folder` was given (holding `model/folder.cfg`).
    pub fn open(dir: &Path) -> Result<HoneybeeFolder> {
        HoneybeeFolder::open_in_states(dir, &[])
    }

    /// [`open`](Self::open) with dynamic groups in chosen states: each (group, state) puts that
    /// group's state (its index in `states.json`, from 0, or its identifier) in the scene: an
    /// aperture group's `default` file instead of its black one, a shade group's instead of its
    /// first state's. The `--state GROUP=STATE` of the command line.
    pub fn open_in_states(dir: &Path, states: &[(String, String)]) -> Result<HoneybeeFolder> {
        if !dir.is_dir() {
            return Err(Error::io(format!("{}: no such Honeybee model folder", dir.display())));
        }
        let root = if dir.join(CONFIG_FILE).is_file() {
            dir.to_path_buf()
        } else if dir.join("model").join(CONFIG_FILE).is_file() {
            dir.join("model")
        } else {
            return Err(Error::invalid(format!(
                "{}: not a Honeybee model folder (no {CONFIG_FILE} in it or in its model/ folder; \
                 write one with honeybee-radiance translate model-to-rad-folder)",
                dir.display()
            )));
        };
        let config = FolderConfig::read(&root.join(CONFIG_FILE))?;
        let mut folder = HoneybeeFolder {
            root: root.clone(),
            scene_files: Vec::new(),
            grids: Vec::new(),
            views: Vec::new(),
            notes: Vec::new(),
        };
        for section in ["SCENE", "APERTURE"] {
            let files = folder.paired_files(&config, section)?;
            folder.scene_files.extend(files);
        }
        let mut groups = Vec::new();
        folder.aperture_groups(&config, states, &mut groups)?;
        folder.dynamic_shades(&config, states, &mut groups)?;
        if let Some((g, _)) = states.iter().find(|(g, _)| !groups.contains(g)) {
            return Err(Error::invalid(format!(
                "--state {g}=…: no dynamic group '{g}' in Honeybee folder {} ({})",
                folder.root.display(),
                if groups.is_empty() {
                    "it has none".to_string()
                } else {
                    format!("its groups: {}", groups.join(", "))
                }
            )));
        }
        let ies_dir = root.join(config.get("IES", "path")?);
        let ies = config.pattern("IES", "rad_pattern")?;
        folder.scene_files.extend(matching_files(&ies_dir, &ies)?);
        folder.read_grids(&config)?;
        folder.read_views(&config)?;
        Ok(folder)
    }

    /// The grid named `name` (its identifier, or its `group/identifier`).
    pub fn grid(&self, name: &str) -> Result<&HoneybeeGrid> {
        let by_id: Vec<&HoneybeeGrid> = self.grids.iter().filter(|g| g.identifier == name).collect();
        match by_id.as_slice() {
            [g] => return Ok(g),
            [] => {}
            _ => {
                return Err(Error::invalid(format!(
                    "sensor grid '{name}' is in several groups of {}; name one of: {}",
                    self.root.display(),
                    by_id.iter().map(|g| g.full_id.as_str()).collect::<Vec<_>>().join(", ")
                )));
            }
        }
        self.grids.iter().find(|g| g.full_id == name).ok_or_else(|| {
            let known = if self.grids.is_empty() {
                "it has none".to_string()
            } else {
                format!("its grids: {}", self.grids.iter().map(|g| g.full_id.as_str()).collect::<Vec<_>>().join(", "))
            };
            Error::invalid(format!("unknown sensor grid '{name}' in Honeybee folder {} ({known})", self.root.display()))
        })
    }

    /// The sensors of grid `name`, read from its `.pts` file.
    pub fn grid_sensors(&self, name: &str) -> Result<Vec<Sensor>> {
        let grid = self.grid(name)?;
        let text = std::fs::read_to_string(&grid.pts)
            .map_err(|e| Error::io(format!("{}: cannot read sensor grid '{name}': {e}", grid.pts.display())))?;
        let sensors = parse_points(&text, &grid.pts.display().to_string())?;
        if let Some(n) = grid.count.filter(|&n| n != sensors.len()) {
            return Err(Error::parse(format!(
                "{}: {} sensors, but {} gives grid '{name}' {n}",
                grid.pts.display(),
                sensors.len(),
                self.root.join("grid/_info.json").display()
            )));
        }
        Ok(sensors)
    }

    /// The view file of view `name` (its identifier).
    pub fn view_file(&self, name: &str) -> Result<&Path> {
        self.views.iter().find(|v| v.identifier == name).map(|v| v.vf.as_path()).ok_or_else(|| {
            let known = if self.views.is_empty() {
                "it has none".to_string()
            } else {
                format!(
                    "its views: {}",
                    self.views.iter().map(|v| v.identifier.as_str()).collect::<Vec<_>>().join(", ")
                )
            };
            Error::invalid(format!("unknown view '{name}' in Honeybee folder {} ({known})", self.root.display()))
        })
    }

    /// A static folder's files: each modifier file, then the geometry file of the same stem, as
    /// `ModelFolder._match_files` pairs them (a modifier file without geometry is an error there
    /// too; geometry without a modifier file is left out, as Honeybee leaves it out).
    fn paired_files(&mut self, config: &FolderConfig, section: &str) -> Result<Vec<PathBuf>> {
        let dir = self.root.join(config.get(section, "path")?);
        let geometry = matching_files(&dir, &config.pattern(section, "geo_pattern")?)?;
        let modifiers = matching_files(&dir, &config.pattern(section, "mod_pattern")?)?;
        let mut out = Vec::new();
        for m in &modifiers {
            let stem = m.with_extension("");
            let g = geometry.iter().find(|g| g.with_extension("") == stem).ok_or_else(|| {
                Error::parse(format!("{}: no geometry file of the same name beside this modifier file", m.display()))
            })?;
            out.push(m.clone());
            out.push(g.clone());
        }
        for g in geometry.iter().filter(|g| !out.contains(g)) {
            self.notes.push(format!("{}: no modifier file of the same name; left out, as Honeybee does", g.display()));
        }
        Ok(out)
    }

    /// Each exterior dynamic aperture group's black file (`states[0].black`), or the `default`
    /// file of the state `chosen` names for it. The groups' names go into `groups`.
    fn aperture_groups(
        &mut self,
        config: &FolderConfig,
        chosen: &[(String, String)],
        groups: &mut Vec<String>,
    ) -> Result<()> {
        let dir = self.root.join(config.get("APERTURE-GROUP", "path")?);
        let states = dir.join(config.get("APERTURE-GROUP", "states")?);
        for (group, list) in read_states(&states)? {
            let file = match chosen.iter().find(|(g, _)| *g == group) {
                Some((_, want)) => {
                    let (which, state) = pick_state(&states, &group, &list, want)?;
                    self.notes.push(format!("aperture group '{group}' is in its {which} (--state)"));
                    state_file(&states, &group, state, &which, "default")?
                }
                None => {
                    self.notes.push(format!(
                        "aperture group '{group}' ({}) is black, as in honeybee-radiance's octree from-folder: \
                         Honeybee simulates its states separately (--state {group}=N puts state N in)",
                        states.display()
                    ));
                    state_file(&states, &group, &list[0], "first state", "black")?
                }
            };
            self.scene_files.push(dir.join(file));
            groups.push(group);
        }
        Ok(())
    }

    /// Each outdoor dynamic shade group in its first state (`states[0].default`), or in the state
    /// `chosen` names for it. The groups' names go into `groups`.
    fn dynamic_shades(
        &mut self,
        config: &FolderConfig,
        chosen: &[(String, String)],
        groups: &mut Vec<String>,
    ) -> Result<()> {
        let dir = self.root.join(config.get("DYNAMIC-SCENE", "path")?);
        let states = dir.join(config.get("DYNAMIC-SCENE", "states")?);
        for (group, list) in read_states(&states)? {
            let (which, state) = match chosen.iter().find(|(g, _)| *g == group) {
                Some((_, want)) => pick_state(&states, &group, &list, want)?,
                None => ("first state".to_string(), &list[0]),
            };
            let default = state_file(&states, &group, state, &which, "default")?;
            self.scene_files.push(dir.join(default));
            groups.push(group);
        }
        Ok(())
    }

    fn read_grids(&mut self, config: &FolderConfig) -> Result<()> {
        let dir = self.root.join(config.get("GRID", "path")?);
        for entry in read_info(&dir.join("_info.json"))? {
            let identifier = entry.text("identifier")?;
            let full_id = entry.optional_text("full_id")?.unwrap_or_else(|| identifier.clone());
            let count = entry.optional_count("count")?;
            let pts = dir.join(format!("{full_id}.pts"));
            self.grids.push(HoneybeeGrid { identifier, full_id, count, pts });
        }
        Ok(())
    }

    fn read_views(&mut self, config: &FolderConfig) -> Result<()> {
        let dir = self.root.join(config.get("VIEW", "path")?);
        for entry in read_info(&dir.join("_info.json"))? {
            let identifier = entry.text("identifier")?;
            // View::to_file writes `<identifier>.vf` straight into the view folder (no group folder).
            let vf = dir.join(format!("{identifier}.vf"));
            self.views.push(HoneybeeView { identifier, vf });
        }
        Ok(())
    }
}

/// `folder.cfg`: an INI file (Python's ConfigParser) of sections with `key = value  # comment`.
struct FolderConfig {
    path: PathBuf,
    sections: HashMap<String, HashMap<String, String>>,
}

impl FolderConfig {
    fn read(path: &Path) -> Result<FolderConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
        let mut sections: HashMap<String, HashMap<String, String>> = HashMap::new();
        let mut current: Option<String> = None;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with(';') {
                continue;
            }
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                current = Some(name.trim().to_string());
                sections.entry(name.trim().to_string()).or_default();
                continue;
            }
            let at = || format!("{}:{}", path.display(), i + 1);
            let (Some(section), Some(sep)) = (&current, line.find(['=', ':'])) else {
                return Err(Error::parse(format!("{}: expected '[SECTION]' or 'key = value', got '{line}'", at())));
            };
            // Honeybee's reader drops everything after '#' in a value.
            let value = line[sep + 1..].split('#').next().unwrap_or("").trim();
            let key = line[..sep].trim().to_ascii_lowercase();
            sections.get_mut(section).expect("section entered above").insert(key, value.to_string());
        }
        Ok(FolderConfig { path: path.to_path_buf(), sections })
    }

    /// `[section] key`, or Honeybee's default (folder.cfg of honeybee-radiance-folder 2.11) when
    /// an older folder.cfg lacks it.
    fn get(&self, section: &str, key: &str) -> Result<&str> {
        if let Some(v) = self.sections.get(section).and_then(|s| s.get(key)) {
            return Ok(v);
        }
        let default = match (section, key) {
            ("SCENE", "path") => "scene",
            ("APERTURE", "path") => "aperture",
            ("SCENE" | "APERTURE", "geo_pattern") => r"^.*\.rad$",
            ("SCENE" | "APERTURE", "mod_pattern") => r"^.*\.mat$",
            ("APERTURE-GROUP", "path") => "aperture_group",
            ("DYNAMIC-SCENE", "path") => "scene_dynamic",
            ("APERTURE-GROUP" | "DYNAMIC-SCENE", "states") => "states.json",
            ("IES", "path") => "ies",
            ("IES", "rad_pattern") => r"^(?!__.*__\.rad$).*\.rad$",
            ("GRID", "path") => "grid",
            ("VIEW", "path") => "view",
            _ => return Err(Error::parse(format!("{}: [{section}] has no '{key}'", self.path.display()))),
        };
        Ok(default)
    }

    fn pattern(&self, section: &str, key: &str) -> Result<FilePattern> {
        let text = self.get(section, key)?;
        FilePattern::parse(text).ok_or_else(|| {
            Error::unsupported(format!(
                "{}: [{section}] {key} = {text}: only Honeybee's patterns '^.*\\.ext$' and \
                 '^(?!__.*__\\.ext$).*\\.ext$' are understood",
                self.path.display()
            ))
        })
    }
}

/// The file-name patterns folder.cfg uses (regular expressions, of which Honeybee writes only
/// two forms): names ending in `suffix`, optionally not those wrapped in `__…__`.
#[derive(Debug, PartialEq)]
struct FilePattern {
    suffix: String,
    exclude_dunder: bool,
}

impl FilePattern {
    fn parse(re: &str) -> Option<FilePattern> {
        let (exclude_dunder, rest) = match re.strip_prefix("^(?!__.*__") {
            Some(r) => {
                let close = r.find("$)")?;
                (true, (&r[..close], &r[close + 2..]))
            }
            None => (false, ("", re.strip_prefix('^')?)),
        };
        let suffix = literal(rest.1.strip_prefix(".*")?.strip_suffix('$')?)?;
        if exclude_dunder && literal(rest.0)? != suffix {
            return None;
        }
        Some(FilePattern { suffix, exclude_dunder })
    }

    fn matches(&self, name: &str) -> bool {
        name.ends_with(&self.suffix)
            && !(self.exclude_dunder
                && name.starts_with("__")
                && name.len() >= 4 + self.suffix.len()
                && name[..name.len() - self.suffix.len()].ends_with("__"))
    }
}

/// A regular-expression fragment of plain characters and `\.`, as the text it matches.
fn literal(re: &str) -> Option<String> {
    let mut out = String::new();
    let mut chars = re.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => out.push(chars.next().filter(|c| !c.is_ascii_alphanumeric())?),
            c if c.is_ascii_alphanumeric() || c == '_' || c == '-' => out.push(c),
            _ => return None,
        }
    }
    Some(out)
}

/// Plain files of `dir` whose names match, in name order; none when `dir` does not exist.
fn matching_files(dir: &Path, pattern: &FilePattern) -> Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(format!("{}: {e}", dir.display())))?;
    let mut out = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(format!("{}: {e}", dir.display())))?;
        let name = entry.file_name();
        if name.to_str().is_some_and(|n| pattern.matches(n)) && entry.path().is_file() {
            out.push(entry.path());
        }
    }
    out.sort();
    Ok(out)
}

fn read_json(path: &Path) -> Result<Option<serde_json::Value>> {
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| Error::parse(format!("{}:{}: malformed JSON: {e}", path.display(), e.line())))
}

/// A `states.json`: each group (in name order) with its states (at least one); none if the file
/// is absent.
fn read_states(path: &Path) -> Result<Vec<(String, Vec<serde_json::Value>)>> {
    let Some(json) = read_json(path)? else {
        return Ok(Vec::new());
    };
    let groups = json.as_object().ok_or_else(|| {
        Error::parse(format!("{}: expected an object of groups, each a list of states", path.display()))
    })?;
    let mut out = Vec::new();
    for (group, states) in groups {
        let list = states.as_array().filter(|s| !s.is_empty()).ok_or_else(|| {
            Error::parse(format!("{}: group '{group}' needs a non-empty list of states", path.display()))
        })?;
        out.push((group.clone(), list.clone()));
    }
    Ok(out)
}

/// The state `want` (an index from 0, or an identifier) of `group`'s `list`, with how messages
/// name it ("state 1 (1_EastPane)").
fn pick_state<'a>(
    states: &Path,
    group: &str,
    list: &'a [serde_json::Value],
    want: &str,
) -> Result<(String, &'a serde_json::Value)> {
    let id = |s: &serde_json::Value| s.get("identifier").and_then(|v| v.as_str()).unwrap_or("").to_string();
    let found = match want.parse::<usize>() {
        Ok(i) if i < list.len() => Some(i),
        _ => list.iter().position(|s| id(s) == want),
    };
    let Some(i) = found else {
        let known: Vec<String> = list.iter().enumerate().map(|(i, s)| format!("{i} ({})", id(s))).collect();
        return Err(Error::invalid(format!(
            "--state {group}={want}: {} gives group '{group}' the states {}",
            states.display(),
            known.join(", ")
        )));
    };
    Ok((format!("state {i} ({})", id(&list[i])), &list[i]))
}

/// A state's file entry (`./name.rad`), checked to exist beside `states.json`. `which` names the
/// state in messages ("first state").
fn state_file(states: &Path, group: &str, state: &serde_json::Value, which: &str, key: &str) -> Result<PathBuf> {
    let name = state.get(key).and_then(|v| v.as_str()).ok_or_else(|| {
        Error::parse(format!("{}: group '{group}': its {which} has no '{key}' file", states.display()))
    })?;
    let rel = PathBuf::from(name.trim_start_matches("./"));
    let dir = states.parent().unwrap_or(Path::new(""));
    if !dir.join(&rel).is_file() {
        return Err(Error::io(format!(
            "{}: group '{group}': {key} file {} does not exist",
            states.display(),
            dir.join(&rel).display()
        )));
    }
    Ok(rel)
}

/// One object of an `_info.json` list, with its file for messages.
struct InfoEntry {
    path: PathBuf,
    index: usize,
    object: serde_json::Map<String, serde_json::Value>,
}

impl InfoEntry {
    fn optional_text(&self, key: &str) -> Result<Option<String>> {
        match self.object.get(key) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(serde_json::Value::String(s)) if !s.is_empty() => Ok(Some(s.clone())),
            Some(_) => Err(Error::parse(format!(
                "{}: entry {}: '{key}' must be a non-empty string",
                self.path.display(),
                self.index + 1
            ))),
        }
    }
    fn text(&self, key: &str) -> Result<String> {
        self.optional_text(key)?
            .ok_or_else(|| Error::parse(format!("{}: entry {} has no '{key}'", self.path.display(), self.index + 1)))
    }
    fn optional_count(&self, key: &str) -> Result<Option<usize>> {
        match self.object.get(key) {
            None => Ok(None),
            Some(v) => v.as_u64().map(|n| Some(n as usize)).ok_or_else(|| {
                Error::parse(format!("{}: entry {}: '{key}' must be a count", self.path.display(), self.index + 1))
            }),
        }
    }
}

/// An `_info.json` list (grids or views); empty when the file is absent, as Honeybee reads it.
fn read_info(path: &Path) -> Result<Vec<InfoEntry>> {
    let Some(json) = read_json(path)? else {
        return Ok(Vec::new());
    };
    let serde_json::Value::Array(list) = json else {
        return Err(Error::parse(format!("{}: expected a list of objects", path.display())));
    };
    list.into_iter()
        .enumerate()
        .map(|(index, v)| match v {
            serde_json::Value::Object(object) => Ok(InfoEntry { path: path.to_path_buf(), index, object }),
            _ => Err(Error::parse(format!("{}: entry {} is not an object", path.display(), index + 1))),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn honeybee_patterns() {
        let rad = FilePattern::parse(r"^.*\.rad$").unwrap();
        assert!(rad.matches("envelope.rad") && !rad.matches("envelope.mat") && !rad.matches("x.rad.bak"));
        let ies = FilePattern::parse(r"^(?!__.*__\.rad$).*\.rad$").unwrap();
        assert!(ies.matches("lum.rad") && !ies.matches("__lum__.rad") && ies.matches("__lum.rad"));
        assert_eq!(FilePattern::parse(r"^.*\.\.receiver\.rad$").unwrap().suffix, "..receiver.rad");
        assert!(FilePattern::parse(r"^[a-z]+\.rad$").is_none());
        assert!(FilePattern::parse(r"^.*\.r.d$").is_none());
    }
}
