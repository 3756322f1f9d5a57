//! `solstice glare`: evalglare-compatible metrics of a picture.

use solstice::error::{Error, Result};
use solstice::render::{Accumulation, Camera};

pub fn cmd_glare(_args: &[String]) -> Result<()> {
    Err(Error::unsupported("glare: not yet"))
}

pub fn print_render_metrics(_acc: &Accumulation, _camera: &Camera, _json: bool) -> Result<()> {
    Err(Error::unsupported("glare: not yet"))
}
