//! Pictures and views: RADIANCE view options (`-vt? -vp -vd ...`, `VIEW=` header
//! lines, per-pixel rays and solid angles as evalglare uses them), the RADIANCE
//! RGBE/XYZE picture format (header, resolution string, RLE scanlines), OpenEXR, and
//! display output (tone mapping, false colour, PNG, and the display filter of progressive
//! images).
//!
//! See the design reference §8.1 (per-pixel direction and solid angle), §10.2 (view
//! options) and §10.3 (RGBE format).

pub mod denoise;
pub mod display;
mod font;
pub mod openexr;
pub mod rgbe;
pub mod view;

pub use rgbe::{Format, Picture};
pub use view::{View, ViewFrame, ViewType};

use crate::error::{Error, Result};

/// Read a RADIANCE picture or an OpenEXR file, told apart by their first bytes.
pub fn read_picture(path: &str) -> Result<Picture> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(format!("cannot read picture '{path}': {e}")))?;
    let pic = if openexr::is_exr(&bytes) { openexr::read(&bytes) } else { rgbe::read(&bytes) };
    pic.map_err(|e| e.at(path))
}

/// The file formats a picture can be written in, chosen by the file name's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PictureFile {
    /// `.hdr`, `.pic`, `.rgbe`: RADIANCE RGBE.
    Radiance,
    /// `.exr`: OpenEXR float RGB.
    OpenExr,
}

impl PictureFile {
    pub fn from_path(path: &str) -> Result<PictureFile> {
        let ext = std::path::Path::new(path).extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("hdr" | "pic" | "rgbe") => Ok(PictureFile::Radiance),
            Some("exr") => Ok(PictureFile::OpenExr),
            _ => Err(Error::invalid(format!("output '{path}': unknown picture type (use .hdr, .pic or .exr)"))),
        }
    }
}

/// Write a picture in the format its file name asks for.
pub fn write_picture(path: &str, pic: &Picture) -> Result<()> {
    match PictureFile::from_path(path)? {
        PictureFile::Radiance => rgbe::write_file(path, pic),
        PictureFile::OpenExr => openexr::write_file(path, pic),
    }
}
