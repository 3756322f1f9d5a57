//! Rendering pictures by path tracing: cameras from RADIANCE views, passes of one sample per
//! pixel, and their exact accumulation with per-pixel uncertainty; on the CPU engine
//! ([`renderer`]) or the GPU engine ([`crate::gpu::render`]), chosen in [`engine`].

pub mod accumulation;
pub mod engine;
pub mod renderer;

pub use accumulation::Accumulation;
pub use engine::{EngineRender, Passes, render_on, render_on_with_cache};
pub use renderer::{Budget, Camera, Renderer, render};
