//! Rendering pictures with the CPU path tracer: cameras from RADIANCE views, passes of one
//! sample per pixel, and their exact accumulation with per-pixel uncertainty.

pub mod accumulation;
pub mod renderer;

pub use accumulation::Accumulation;
pub use renderer::{Budget, Camera, Renderer, render};
