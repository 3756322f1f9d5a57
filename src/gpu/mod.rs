//! The GPU engine: WGSL compute kernels (top-level `shaders/`) run through `wgpu` on Vulkan, Metal
//! or DX12, giving the CPU engine's numbers on any vendor's GPU.
//!
//! - [`context`]: the process's one `wgpu` instance (created lazily), adapter choice, the device
//!   with its error handling (error scopes → `Result`, an uncaptured-error handler that records
//!   instead of panicking, device loss reported).
//! - [`shaders`]: how each stage's source is put together from the shared files.
//! - [`scene`]: the prepared scene flattened into the buffers the kernels read.
//! - [`sensors`]: the sensor irradiance kernel's driver.
//! - [`render`]: the render kernel's driver (passes traced and accumulated on the device).
//! - [`coefficients`]: the daylight-coefficient kernel's driver (sensor × sky patch tallies).
//!
//! Design: a megakernel (one invocation follows one path to its end), chosen for this first
//! slice because sensors need no per-pixel state, the CPU engine's integrator maps onto it
//! statement for statement (which is what parity is checked against), and it needs no queues
//! between stages. Renders use the same megakernel per pixel (`render.wgsl`, calling the
//! integrator's `radiance_sample`), for the same reason: parity with the CPU renderer first. A
//! wavefront split (pbrt-v4's GPU path) is the candidate for renders and sessions once it can be
//! measured on a real GPU; the scene buffers and the sampler are shared by both designs.

pub mod coefficients;
pub mod context;
pub mod display;
pub mod pattern;
pub mod render;
pub mod scene;
pub mod sensors;
pub mod shaders;

pub use context::{AdapterChoice, Gpu, engine_info};

use crate::error::{Error, Result};

/// Which engine computes: the CPU engine, the GPU engine, or the GPU when a discrete or
/// integrated GPU exists and the CPU otherwise. The numbers are those of `SOL_ENGINE_*`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Engine {
    #[default]
    Cpu = 0,
    Gpu = 1,
    Auto = 2,
}

impl Engine {
    /// From the command line's `cpu`, `gpu` or `auto`.
    pub fn parse(s: &str) -> Result<Engine> {
        match s {
            "cpu" => Ok(Engine::Cpu),
            "gpu" => Ok(Engine::Gpu),
            "auto" => Ok(Engine::Auto),
            _ => Err(Error::invalid(format!("engine '{s}': expected cpu, gpu or auto"))),
        }
    }

    /// From the C ABI's `SOL_ENGINE_*` value.
    pub fn from_u32(v: u32) -> Option<Engine> {
        match v {
            0 => Some(Engine::Cpu),
            1 => Some(Engine::Gpu),
            2 => Some(Engine::Auto),
            _ => None,
        }
    }
}

/// Errors on which `--engine auto` runs the job on the CPU engine instead: the GPU failed, or the
/// GPU engine does not support the scene (.cal patterns, …).
pub fn auto_falls_back(kind: crate::ErrorKind) -> bool {
    matches!(kind, crate::ErrorKind::Gpu | crate::ErrorKind::Unsupported)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engine_names_and_numbers() {
        assert_eq!(Engine::parse("gpu").unwrap(), Engine::Gpu);
        assert!(Engine::parse("cuda").unwrap_err().message.contains("cpu, gpu or auto"));
        assert_eq!(Engine::from_u32(2), Some(Engine::Auto));
        assert_eq!(Engine::from_u32(3), None);
        assert_eq!(Engine::default(), Engine::Cpu);
    }
}
