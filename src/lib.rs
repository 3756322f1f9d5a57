//! Solstice: a daylight and glare simulation engine with RADIANCE-compatible physics, a multi-core
//! CPU engine, and a stable C ABI for CAD plug-ins.
//!
//! Modules, one concept each:
//! - [`scene`]: scene model and readers (RADIANCE `.rad`, OBJ)
//! - [`material`]: RADIANCE material models
//! - [`cal`]: RADIANCE's function language (`.cal`) and data files, for patterns
//! - [`sky`]: solar position, gensky and gendaylit skies
//! - [`accel`]: two-level BVH (obvhs)
//! - [`gpu`]: the GPU engine (wgpu compute, WGSL in `shaders/`)
//! - [`annual`]: sky matrices, daylight coefficients, matrix products, climate-based metrics
//! - [`trace`]: sampling, sources, path tracing, sensors
//! - [`cache`]: the multiple-bounce irradiance cache (opt-in, error stated)
//! - [`image`]: RADIANCE views, RGBE and OpenEXR pictures, tone mapping and false colour
//! - [`metrics`]: glare (evalglare 3.06), region luminance and contrast, RAMMG noise
//! - [`render`]: rendering views by progressive path tracing
//! - [`session`]: live scenes and progressive sessions with per-frame glare metrics
//! - [`ffi`]: the `extern "C"` surface
//! - [`points`]: rtrace-style sensor input
//! - [`weather`]: EPW and `.wea` weather readers, NREL solar position (SPA)

pub mod accel;
pub mod annual;
pub mod atomic;
pub mod bench;
pub mod cache;
pub mod cal;
pub mod color;
pub mod error;
pub mod ffi;
pub mod gpu;
pub mod image;
pub mod material;
pub mod metrics;
pub mod points;
pub mod render;
pub mod scene;
pub mod session;
pub mod sky;
pub mod trace;
pub mod weather;

pub use error::{Error, ErrorKind, Result};

/// Library version (Cargo package version).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
