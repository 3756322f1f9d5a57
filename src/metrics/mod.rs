//! Image metrics: glare as evalglare 3.06 computes it, luminance of regions and their
//! contrast, and the RAMMG noise measure for progressive renders.
//!
//! One concept per file:
//! - [`luminance`]: [`LuminanceImage`] (cd/m² + view) read from RADIANCE pictures;
//! - [`geometry`]: [`PixelGeometry`], per-pixel direction, solid angle, validity and
//!   position index for a view and resolution (build once, reuse every frame);
//! - [`posindex`]: the position index (Guth/Iwata, Kim);
//! - `sources`: glare-source detection, merging and peak extraction;
//! - [`glare`]: [`evaluate`], [`GlareOptions`], [`GlareResult`], the metrics and
//!   evalglare's output lines;
//! - [`regions`]: task-area luminance and contrast ratios;
//! - [`noise`]: the RAMMG noise measure;
//! - [`printf`], [`special`]: C `%f` formatting and the error function.
//!
//! ```no_run
//! use solstice::image::rgbe;
//! use solstice::metrics::{GlareOptions, LuminanceImage, PixelGeometry, evaluate};
//! let pic = rgbe::read_file("fisheye.hdr")?;
//! let img = LuminanceImage::from_picture(&pic, None)?;
//! let geom = PixelGeometry::for_image(&img)?; // once per view and size
//! let r = evaluate(&img, &geom, &GlareOptions::default())?;
//! println!("{}", r.evalglare_line());
//! # Ok::<(), solstice::Error>(())
//! ```

pub mod geometry;
pub mod glare;
pub mod luminance;
pub mod noise;
pub mod posindex;
pub mod printf;
pub mod regions;
mod sources;
pub mod special;
pub mod uncertainty;

pub use geometry::PixelGeometry;
pub use glare::{BackgroundMode, DgpCoefficients, GlareOptions, GlareResult, GlareSource, TaskArea, evaluate};
pub use luminance::LuminanceImage;
pub use noise::rammg;
pub use posindex::PositionIndexModel;
pub use regions::{Region, RegionStats, contrast_ratio, region_luminance};
