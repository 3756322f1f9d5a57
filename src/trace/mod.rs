//! Shared tracing kernels: sample sequences, direction sampling, sources, and the path tracer that
//! sensors (and later images and daylight coefficients) are computed with.

pub mod clip;
pub mod integrator;
pub mod rng;
pub mod sampling;
pub mod sensors;
pub mod sources;

pub use integrator::{PreparedScene, TraceSettings, Tracer};
