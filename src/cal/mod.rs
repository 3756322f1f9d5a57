//! RADIANCE's function language (calcomp, `.cal` files) and data files, for the patterns that use
//! them (`brightfunc`, `colorfunc`, `brightdata`, `colordata`):
//! - [`parse`]: the language's text (calexpr.c, caldefn.c)
//! - [`program`]: linking a modifier's expressions and evaluating them per ray
//! - [`flat`]: a linked program as straight-line code, for the GPU engine
//! - [`library`]: native functions, ray variables, the standard definitions, illum.cal's fallback
//! - [`data`]: data files and their interpolation (data.c)
//!
//! Files are found as RADIANCE finds them, with the scene file's folder first: see [`find_file`].

pub mod data;
pub mod flat;
pub mod library;
pub mod parse;
pub mod program;

pub use data::DataArray;
pub use program::{CalFile, Fault, Frame, Program, Root};

use std::path::{Path, PathBuf};

/// The folders searched for `.cal` and data files: the scene file's folder (if any), then the
/// `RAYPATH` entries (RADIANCE's library path; `.` is the current folder), or the current folder
/// when RAYPATH is unset.
pub fn search_folders(scene_dir: Option<&Path>) -> Vec<PathBuf> {
    let mut folders: Vec<PathBuf> = scene_dir.map(Path::to_path_buf).into_iter().collect();
    match std::env::var_os("RAYPATH") {
        Some(p) => folders.extend(std::env::split_paths(&p).filter(|f| !f.as_os_str().is_empty())),
        None => folders.push(PathBuf::from(".")),
    }
    folders
}

/// Where `name` is: itself if absolute, else the first of [`search_folders`] holding it.
pub fn find_file(name: &str, scene_dir: Option<&Path>) -> Option<PathBuf> {
    let path = Path::new(name);
    if path.is_absolute() {
        return path.is_file().then(|| path.to_path_buf());
    }
    search_folders(scene_dir).into_iter().map(|f| f.join(path)).find(|p| p.is_file())
}
