//! WGSL sources of the GPU engine's stages, from the top-level `shaders/` directory.
//!
//! WGSL has no include directive, so each stage is the concatenation, in this fixed order, of
//! the shared files it needs and then its own file (`include_str!` at build time, so the
//! library carries its shaders):
//!
//! 1. `common.wgsl`: scene records and the shared bindings (group 0, bindings 0–6)
//! 2. `rng.wgsl`: the CPU engine's sample sequences
//! 3. `sampling.wgsl`: directions, points, offsets
//! 4. `traverse.wgsl`: two-level BVH traversal and the triangle test
//! 5. `materials.wgsl`: material models and sky patterns
//! 6. `pattern.wgsl`: `.cal` and data patterns (the interpreter of src/gpu/pattern.rs' code)
//! 7. `clip.wgsl`: antimatter's clip sets
//! 8. `sources.wgsl`: suns, sky, portals, light surfaces
//! 9. `integrator.wgsl`: the path tracer
//! 10. the stage: `sensors.wgsl` (bindings 7–9), `render.wgsl` (bindings 7–12) or
//!     `coefficients.wgsl` (bindings 7–10). Each stage defines `sky_record`, the integrator's
//!     hook for its sky terms (empty but for daylight coefficients).
//!
//! `display.wgsl` (a render's display image) stands alone; `sampler_check.wgsl` (tests) needs
//! only `rng.wgsl`; `pattern_check.wgsl` (tests) `common.wgsl`
//! and `pattern.wgsl`. WGSL declarations are order-independent within a module, so the order only
//! keeps line numbers in error messages predictable: a message's line is found in
//! [`stage_file_at`].

const COMMON: &str = include_str!("../../shaders/common.wgsl");
const RNG: &str = include_str!("../../shaders/rng.wgsl");
const SAMPLING: &str = include_str!("../../shaders/sampling.wgsl");
const TRAVERSE: &str = include_str!("../../shaders/traverse.wgsl");
const MATERIALS: &str = include_str!("../../shaders/materials.wgsl");
const PATTERN: &str = include_str!("../../shaders/pattern.wgsl");
const CLIP: &str = include_str!("../../shaders/clip.wgsl");
const SOURCES: &str = include_str!("../../shaders/sources.wgsl");
const INTEGRATOR: &str = include_str!("../../shaders/integrator.wgsl");
const SENSORS: &str = include_str!("../../shaders/sensors.wgsl");
const RENDER: &str = include_str!("../../shaders/render.wgsl");
const COEFFICIENTS: &str = include_str!("../../shaders/coefficients.wgsl");
const SAMPLER_CHECK: &str = include_str!("../../shaders/sampler_check.wgsl");
const PATTERN_CHECK: &str = include_str!("../../shaders/pattern_check.wgsl");
const DISPLAY: &str = include_str!("../../shaders/display.wgsl");

/// The pipeline-overridable constants (`override` in WGSL) of the path-tracing stages, chosen per
/// scene: lavapipe inlines the `.cal` interpreter at every pattern site, which triples a stage's
/// compile time, so scenes without such patterns compile without it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Specialization {
    /// `CAL_PATTERNS` in pattern.wgsl: the scene has `.cal` or data patterns.
    pub cal_patterns: bool,
}

impl Specialization {
    /// The values for `PipelineCompilationOptions::constants`.
    pub fn constants(self) -> &'static [(&'static str, f64)] {
        if self.cal_patterns { &[("CAL_PATTERNS", 1.0)] } else { &[("CAL_PATTERNS", 0.0)] }
    }
}

/// A compute stage: its entry point and the files it is made of, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    SensorIrradiance,
    /// `render.wgsl`: its entry points [`RENDER_SAMPLE`], [`RENDER_PREVIEW`], [`RENDER_SUNS`]
    /// and [`RENDER_ACCUMULATE`] share one module.
    Render,
    SamplerCheck,
    /// `pattern_check.wgsl` (tests): the `.cal` interpreter alone.
    PatternCheck,
    /// `coefficients.wgsl`: daylight coefficients (sensor × sky patch).
    DaylightCoefficients,
    /// `display.wgsl` (standalone): a render's display image, from its sums.
    Display,
}

/// The render stage's entry points (see `render.wgsl`).
pub const RENDER_SAMPLE: &str = "render_sample";
pub const RENDER_SUNS: &str = "render_suns";
pub const RENDER_PREVIEW: &str = "render_preview";
pub const RENDER_ACCUMULATE: &str = "render_accumulate";

/// The parts every path-tracing stage starts with, in concatenation order.
const PATH_TRACER: [(&str, &str); 9] = [
    ("common.wgsl", COMMON),
    ("rng.wgsl", RNG),
    ("sampling.wgsl", SAMPLING),
    ("traverse.wgsl", TRAVERSE),
    ("materials.wgsl", MATERIALS),
    ("pattern.wgsl", PATTERN),
    ("clip.wgsl", CLIP),
    ("sources.wgsl", SOURCES),
    ("integrator.wgsl", INTEGRATOR),
];

impl Stage {
    pub fn entry_point(self) -> &'static str {
        match self {
            Stage::SensorIrradiance => "sensor_irradiance",
            Stage::Render => RENDER_SAMPLE,
            Stage::SamplerCheck => "sampler_check",
            Stage::PatternCheck => "pattern_check",
            Stage::DaylightCoefficients => "daylight_coefficients",
            Stage::Display => "display_moments",
        }
    }

    /// (file name, text) of each part, in concatenation order.
    pub fn parts(self) -> Vec<(&'static str, &'static str)> {
        match self {
            Stage::SensorIrradiance => [&PATH_TRACER[..], &[("sensors.wgsl", SENSORS)]].concat(),
            Stage::Render => [&PATH_TRACER[..], &[("render.wgsl", RENDER)]].concat(),
            Stage::DaylightCoefficients => [&PATH_TRACER[..], &[("coefficients.wgsl", COEFFICIENTS)]].concat(),
            Stage::SamplerCheck => vec![("rng.wgsl", RNG), ("sampler_check.wgsl", SAMPLER_CHECK)],
            Stage::Display => vec![("display.wgsl", DISPLAY)],
            Stage::PatternCheck => {
                vec![("common.wgsl", COMMON), ("pattern.wgsl", PATTERN), ("pattern_check.wgsl", PATTERN_CHECK)]
            }
        }
    }

    /// The stage's full WGSL source. With `SOLSTICE_SHADER_DIR` set (a development aid), the
    /// files are read from that directory at run time instead, so that shader edits need no
    /// rebuild.
    pub fn source(self) -> String {
        let dir = std::env::var_os("SOLSTICE_SHADER_DIR").map(std::path::PathBuf::from);
        let mut s = String::new();
        for (name, text) in self.parts() {
            let text = match &dir {
                Some(d) => std::fs::read_to_string(d.join(name)).unwrap_or_else(|_| text.to_string()),
                None => text.to_string(),
            };
            s.push_str(&text);
            if !text.ends_with('\n') {
                s.push('\n');
            }
        }
        s
    }
}

/// Which file (and line in it) line `line` (1-based) of a stage's source comes from.
pub fn stage_file_at(stage: Stage, line: usize) -> Option<(&'static str, usize)> {
    let mut start = 1;
    for (name, text) in stage.parts() {
        let n = text.lines().count();
        if line < start + n {
            return Some((name, line - start + 1));
        }
        start += n;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_lines_map_back_to_files() {
        let n_common = COMMON.lines().count();
        assert_eq!(stage_file_at(Stage::SensorIrradiance, 1), Some(("common.wgsl", 1)));
        assert_eq!(stage_file_at(Stage::SensorIrradiance, n_common + 2), Some(("rng.wgsl", 2)));
        assert!(Stage::SensorIrradiance.source().contains("fn sensor_irradiance"));
        assert!(!Stage::SamplerCheck.source().contains("var<uniform> params"));
    }
}
