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
//! every frame of that version. An edit therefore costs one upload before its frame 0.
//!
//! An image of unbiased frames on the GPU stays on the device: its frame 0 makes a
//! [`RenderKernel`] (camera, sun pixels, sums: no compile, no scene upload), which the session's
//! image holds ([`DeviceImage`]); each later frame adds its pass to the kernel's sums, and
//! nothing is read back per frame. What the host asks for is made there and read back on demand:
//! the display bytes ([`RenderKernel::display_rgba8`]: mean, display filter, tone map or false
//! colour, 4 bytes a pixel) and the mean with its per-pixel variance for glare, the radiance and
//! pictures ([`RenderKernel::mean_and_variance`]). The frames are the CPU renderer's passes (the
//! same sampler keys), so every session behaviour (frame 0, restarts after edits, glare and its
//! standard errors per frame, stop rules) is the engine-independent code in `session/mod.rs`.
//!
//! Cache mode's images stay on the host: their cached frames read an irradiance cache on the CPU
//! engine (the GPU engine reads no caches), and their unbiased refinement frames are traced on
//! the GPU, read back and accumulated on the host beside them.
//!
//! A GPU error at any frame (validation, out of memory, device loss, a scene the GPU engine
//! refuses) moves the session to the CPU engine for good: that frame and every later one render
//! on the CPU, and [`super::FrameInfo::fallback`] says why. An image on the device restarts at
//! frame 0 on the CPU: a failed pass may have added part of itself to the sums.

use crate::error::Result;
use crate::gpu::render::{GpuScene, RenderKernel};
use crate::gpu::{AdapterChoice, Engine, Gpu};
use crate::render::renderer::{Camera, SunPixel, pass_landings};
use crate::trace::PreparedScene;
use crate::trace::integrator::TraceSettings;
use parking_lot::Mutex;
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

/// A session image kept on the device: the kernel whose sums hold its frames (its pass image
/// holds frame 0 until frame 1). Locked by the frame that adds to it and by each read.
pub(crate) type DeviceImage = Arc<Mutex<RenderKernel>>;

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

    /// The snapshot of scene `version` on the device (uploaded when it is new; a new one drops
    /// the kernel of the old).
    fn scene(
        &mut self,
        version: u64,
        prepared: &PreparedScene,
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<Arc<GpuScene>> {
        let gpu = self.gpu.clone().expect("the GPU engine only");
        if let Some((v, s)) = &self.scene
            && *v == version
        {
            return Ok(s.clone());
        }
        self.kernel = None;
        self.scene = None;
        let s = GpuScene::upload(gpu, prepared, trace, seed)?;
        self.scene = Some((version, s.clone()));
        Ok(s)
    }

    /// Render `frame` of scene `version` (`prepared`) and view `generation` on the device and
    /// read it back (a cache-mode image, accumulated on the host), uploading the snapshot and
    /// making the camera's kernel only when they are new. Errors: the GPU's (the caller falls
    /// back to the CPU engine).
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
        let scene = self.scene(version, prepared, trace, seed)?;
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

    /// Frame 0 of a new image kept on the device: a kernel for `camera` of scene `version`
    /// with the direct-only block preview of sampler pass `pass` in its pass image.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn device_preview(
        &mut self,
        pass: u32,
        block: usize,
        version: u64,
        prepared: &PreparedScene,
        camera: &Camera,
        suns: &[SunPixel],
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<DeviceImage> {
        let scene = self.scene(version, prepared, trace, seed)?;
        let kernel = RenderKernel::for_scene(scene, camera, suns)?;
        kernel.preview(pass, block)?;
        Ok(Arc::new(Mutex::new(kernel)))
    }

    /// Add sampler pass `pass` (the pass's sun landings traced on the host, as the CPU renderer
    /// traces them) to an image kept on the device. A session's frame n ≥ 1 is pass n − 1, so
    /// the image holds `pass` passes before it.
    pub(crate) fn device_pass(
        &self,
        image: &DeviceImage,
        pass: u32,
        prepared: &PreparedScene,
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<()> {
        let mut kernel = image.lock();
        if kernel.passes() != pass {
            return Err(crate::error::Error::gpu(format!(
                "the session's image on the device holds {} passes before pass {pass}",
                kernel.passes()
            )));
        }
        kernel.accumulate_pass(pass, pass_landings(prepared, trace, seed, pass).as_ref())
    }
}
