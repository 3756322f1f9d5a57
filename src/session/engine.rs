//! Which engine renders a session's frames (`SessionOptions::engine`), and the GPU state a
//! session keeps between frames.
//!
//! - `Cpu`: every frame on the CPU renderer.
//! - `Gpu`: the adapter `--engine gpu` picks (lavapipe included); none is an error at
//!   [`super::Session::new`].
//! - `Auto`: a discrete or integrated GPU when there is one, else the CPU engine (never a CPU
//!   adapter such as lavapipe), as sensors and renders decide it.
//!
//! On the GPU, the render stage is compiled once per device ([`RenderPipelines`], kept by the
//! [`Gpu`]); each scene snapshot (scene version) is uploaded once ([`GpuScene`]) and reused by
//! every frame of that version; each (version, view) gets a [`RenderKernel`] (camera, sun pixels,
//! pass image: no compile, no scene upload). An edit therefore costs one upload before its
//! frame 0. Frames are the CPU renderer's passes (the same sampler keys), read back and added to
//! the session's host-side [`Accumulation`](crate::render::Accumulation) exactly as CPU frames
//! are, so every session behaviour (frame 0, restarts after edits, glare and its standard errors
//! per frame, stop rules) is the engine-independent code in `session/mod.rs`.
//!
//! A GPU error at any frame (validation, out of memory, device loss, a scene the GPU engine
//! refuses) moves the session to the CPU engine for good: that frame and every later one render
//! on the CPU, and [`super::FrameInfo::fallback`] says why. Frames read through an irradiance
//! cache (cache mode's cached frames) always render on the CPU: the GPU engine reads no caches.

use crate::error::Result;
use crate::gpu::render::{GpuScene, RenderKernel};
use crate::gpu::{AdapterChoice, Engine, Gpu};
use crate::render::renderer::{Camera, SunPixel, pass_landings};
use crate::trace::PreparedScene;
use crate::trace::integrator::TraceSettings;
use std::sync::Arc;

/// The engine a session renders on now, with its GPU state.
pub(crate) struct SessionEngine {
    /// The device, while the session renders on the GPU; None on the CPU engine.
    gpu: Option<Arc<Gpu>>,
    /// Why the session renders on the CPU although `gpu` or `auto` was asked for.
    fallback: Option<String>,
    /// The scene snapshot on the device, with its scene version.
    scene: Option<(u64, Arc<GpuScene>)>,
    /// The kernel of (scene version, view generation).
    kernel: Option<(u64, u64, RenderKernel)>,
}

/// What one GPU frame renders: the direct-only block preview (frame 0) or pass `n`.
#[derive(Clone, Copy)]
pub(crate) enum GpuFrame {
    Preview { pass: u32, block: usize },
    Pass(u32),
}

impl SessionEngine {
    /// The engine for `engine`: `Gpu` without any adapter is an error naming what is missing;
    /// `Auto` without a discrete or integrated GPU is the CPU engine (saying so).
    pub(crate) fn new(engine: Engine) -> Result<SessionEngine> {
        let (gpu, fallback) = match engine {
            Engine::Cpu => (None, None),
            Engine::Gpu => (Some(Gpu::open(AdapterChoice::Any)?), None),
            Engine::Auto => match Gpu::open(AdapterChoice::Hardware) {
                Ok(g) => (Some(g), None),
                Err(e) => (None, Some(format!("engine auto: the CPU engine renders ({})", e.message))),
            },
        };
        Ok(SessionEngine { gpu, fallback, scene: None, kernel: None })
    }

    /// `Gpu` while frames render on the device, else `Cpu`.
    pub(crate) fn current(&self) -> Engine {
        if self.gpu.is_some() { Engine::Gpu } else { Engine::Cpu }
    }

    pub(crate) fn fallback(&self) -> Option<&str> {
        self.fallback.as_deref()
    }

    /// Leave the GPU for the CPU engine after `why`, dropping the device state.
    pub(crate) fn fall_back(&mut self, why: &str) {
        self.fallback = Some(format!("the GPU engine failed, the CPU engine renders from here on: {why}"));
        self.gpu = None;
        self.scene = None;
        self.kernel = None;
    }

    /// Render `frame` of scene `version` (`prepared`) and view `generation` on the device,
    /// uploading the snapshot and making the camera's kernel only when they are new. Errors:
    /// the GPU's (the caller falls back to the CPU engine).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gpu_frame(
        &mut self,
        frame: GpuFrame,
        version: u64,
        generation: u64,
        prepared: &PreparedScene,
        camera: &Camera,
        suns: &[SunPixel],
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<Vec<[f32; 3]>> {
        let gpu = self.gpu.clone().expect("gpu_frame on the GPU engine only");
        let scene = match &self.scene {
            Some((v, s)) if *v == version => s.clone(),
            _ => {
                self.kernel = None;
                self.scene = None;
                let s = GpuScene::upload(gpu, prepared, trace, seed)?;
                self.scene = Some((version, s.clone()));
                s
            }
        };
        let fresh = !matches!(&self.kernel, Some((v, g, _)) if *v == version && *g == generation);
        if fresh {
            self.kernel = None;
            self.kernel = Some((version, generation, RenderKernel::for_scene(scene, camera, suns)?));
        }
        let kernel = &self.kernel.as_ref().expect("made above").2;
        match frame {
            GpuFrame::Preview { pass, block } => kernel.preview_image(pass, block),
            // The pass's sun landings, traced on the host as the CPU renderer traces them.
            GpuFrame::Pass(n) => kernel.pass_image(n, pass_landings(prepared, trace, seed, n).as_ref()),
        }
    }
}
