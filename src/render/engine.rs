//! Renders on either engine: the one place where `--engine cpu|gpu|auto` is decided for renders
//! (as [`crate::trace::sensors::compute_sensors`] decides it for sensors).
//!
//! - `Cpu`: the CPU renderer ([`Renderer`]), accumulated on the host.
//! - `Gpu`: the GPU render kernel ([`crate::gpu::render::RenderKernel`]) on the adapter
//!   `--engine gpu` picks (lavapipe included); no adapter, or a scene the GPU engine refuses, is
//!   an error naming what is missing.
//! - `Auto`: a discrete or integrated GPU when there is one, and the CPU engine otherwise, or
//!   when the GPU engine fails or refuses the scene (before or during the passes: the render then
//!   starts again on the CPU, whose passes depend only on the seed). [`EngineRender::fallback`]
//!   says why.
//!
//! The seed and trace settings mean the same on both engines: pass `k` of pixel `p` draws the
//! sample sequence keyed (seed, p, k) on either.

use super::accumulation::Accumulation;
use super::renderer::{Budget, Camera, Renderer, pass_landings};
use crate::error::{ErrorKind, Result};
use crate::gpu::render::RenderKernel;
use crate::gpu::{AdapterChoice, Engine, Gpu};
use crate::trace::PreparedScene;
use crate::trace::integrator::{IndirectLookup, TraceSettings};
use std::borrow::Cow;
use std::time::{Duration, Instant};

/// A render in progress on one engine. On the GPU the host still traces each pass's sun
/// landings (as the CPU renderer does, the same set), so it keeps the scene and settings.
pub enum Passes<'a> {
    Cpu { renderer: Box<Renderer<'a>>, acc: Accumulation },
    Gpu { kernel: Box<RenderKernel>, scene: &'a PreparedScene, trace: Box<TraceSettings>, seed: u32 },
}

impl<'a> Passes<'a> {
    /// A render of `camera` on the CPU engine.
    pub fn cpu(scene: &'a PreparedScene, camera: &Camera, trace: &TraceSettings, seed: u32) -> Passes<'a> {
        Self::cpu_with_cache(scene, camera, trace, seed, None)
    }

    /// A render of `camera` on the CPU engine whose passes read `cache` at their primary
    /// surfaces (cached frames, see `session::cached`), if given.
    pub fn cpu_with_cache(
        scene: &'a PreparedScene,
        camera: &Camera,
        trace: &TraceSettings,
        seed: u32,
        cache: Option<&'a dyn IndirectLookup>,
    ) -> Passes<'a> {
        Passes::Cpu {
            renderer: Box::new(Renderer::new(scene, *camera, trace, seed).with_cache(cache)),
            acc: Accumulation::new(camera.width, camera.height),
        }
    }

    /// A render of `camera` on the engine `engine` names (see the module docs); for `Auto`,
    /// the reason the CPU engine was taken, if it was.
    pub fn new(
        engine: Engine,
        scene: &'a PreparedScene,
        camera: &Camera,
        trace: &TraceSettings,
        seed: u32,
    ) -> Result<(Passes<'a>, Option<String>)> {
        let on_gpu = |choice| -> Result<Passes<'a>> {
            let gpu = Gpu::open(choice)?;
            let kernel = Box::new(RenderKernel::new(gpu, scene, camera, trace, seed)?);
            Ok(Passes::Gpu { kernel, scene, trace: Box::new(trace.clone()), seed })
        };
        match engine {
            Engine::Cpu => Ok((Passes::cpu(scene, camera, trace, seed), None)),
            Engine::Gpu => Ok((on_gpu(AdapterChoice::Any)?, None)),
            Engine::Auto => match on_gpu(AdapterChoice::Hardware) {
                Ok(p) => Ok((p, None)),
                Err(e) if crate::gpu::auto_falls_back(e.kind) => {
                    Ok((Passes::cpu(scene, camera, trace, seed), Some(e.message)))
                }
                Err(e) => Err(e),
            },
        }
    }

    /// The engine the passes run on (`Cpu` or `Gpu`), and the device in words.
    pub fn engine(&self) -> (Engine, String) {
        match self {
            Passes::Cpu { .. } => (Engine::Cpu, "cpu".to_string()),
            Passes::Gpu { kernel, .. } => (Engine::Gpu, format!("gpu, {}", kernel.gpu().describe())),
        }
    }

    /// Passes done so far.
    pub fn passes(&self) -> u32 {
        match self {
            Passes::Cpu { acc, .. } => acc.passes,
            Passes::Gpu { kernel, .. } => kernel.passes(),
        }
    }

    /// Trace and accumulate the next pass.
    pub fn step(&mut self) -> Result<()> {
        match self {
            Passes::Cpu { renderer, acc } => {
                let pass = renderer.pass(acc.passes);
                acc.add_pass(&pass);
                Ok(())
            }
            Passes::Gpu { kernel, scene, trace, seed } => {
                let landings = pass_landings(scene, trace, *seed, kernel.passes());
                kernel.pass(landings.as_ref())
            }
        }
    }

    /// The accumulated image (a read-back on the GPU engine).
    pub fn accumulation(&self) -> Result<Cow<'_, Accumulation>> {
        match self {
            Passes::Cpu { acc, .. } => Ok(Cow::Borrowed(acc)),
            Passes::Gpu { kernel, .. } => Ok(Cow::Owned(kernel.accumulation()?)),
        }
    }
}

/// A finished render and where it ran.
pub struct EngineRender {
    pub acc: Accumulation,
    /// `Cpu` or `Gpu`: the engine that rendered it.
    pub engine: Engine,
    /// The engine (and GPU adapter) in words.
    pub device: String,
    /// Under `auto`: why the CPU engine rendered it, if it did.
    pub fallback: Option<String>,
}

/// Render `camera` on `engine` until the budget is spent (as [`super::render`] does on the
/// CPU), calling `after_pass(passes, elapsed)` after every pass; it may return an error to
/// stop. Time counts from the call, the GPU's set-up included.
pub fn render_on(
    engine: Engine,
    scene: &PreparedScene,
    camera: &Camera,
    trace: &TraceSettings,
    seed: u32,
    budget: Budget,
    after_pass: impl FnMut(&Passes, Duration) -> Result<()>,
) -> Result<EngineRender> {
    render_on_with_cache(engine, scene, camera, trace, seed, None, budget, after_pass)
}

/// [`render_on`] with passes that read an irradiance cache (`cache`), which only the CPU engine
/// does: `Gpu` is refused, `Auto` renders on the CPU and says why.
#[allow(clippy::too_many_arguments)]
pub fn render_on_with_cache<'a>(
    engine: Engine,
    scene: &'a PreparedScene,
    camera: &Camera,
    trace: &TraceSettings,
    seed: u32,
    cache: Option<&'a dyn IndirectLookup>,
    budget: Budget,
    mut after_pass: impl FnMut(&Passes, Duration) -> Result<()>,
) -> Result<EngineRender> {
    let start = Instant::now();
    let (mut passes, mut fallback) = match (cache, engine) {
        (None, _) => Passes::new(engine, scene, camera, trace, seed)?,
        (Some(_), Engine::Gpu) => {
            return Err(crate::Error::new(
                ErrorKind::Unsupported,
                "the GPU engine does not read irradiance caches: use --engine cpu (or auto) with --cache",
            ));
        }
        (Some(c), _) => (
            Passes::cpu_with_cache(scene, camera, trace, seed, Some(c)),
            (engine == Engine::Auto).then(|| "the GPU engine does not read irradiance caches".to_string()),
        ),
    };
    loop {
        if let Err(e) = passes.step() {
            // Only `auto` recovers: the CPU engine starts again from pass 0.
            if engine == Engine::Auto && crate::gpu::auto_falls_back(e.kind) && matches!(passes, Passes::Gpu { .. }) {
                fallback = Some(e.message);
                passes = Passes::cpu_with_cache(scene, camera, trace, seed, cache);
                continue;
            }
            return Err(e);
        }
        let elapsed = start.elapsed();
        after_pass(&passes, elapsed)?;
        let passes_done = budget.passes.is_some_and(|n| passes.passes() >= n);
        let time_done = budget.time.is_some_and(|t| elapsed >= t);
        if passes_done || time_done || (budget.passes.is_none() && budget.time.is_none()) {
            let (engine, device) = passes.engine();
            let acc = passes.accumulation()?.into_owned();
            return Ok(EngineRender { acc, engine, device, fallback });
        }
    }
}
