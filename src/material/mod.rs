//! RADIANCE material models. Each model lives in its own file; this module holds the table entry
//! type (`Material`), argument parsing with RADIANCE's argument counts, and the scattering events
//! that the tracer samples.
//!
//! The split between "direct" and "indirect" follows RADIANCE's normal.c: light sources (`light`)
//! are counted only through explicit source sampling (dirnorm), never when an indirect ray happens
//! to hit them; rough specular reflection at or below the specular threshold (-st) is folded into
//! the diffuse (ambient) coefficient for indirect light, exactly as `SP_RBLT` does.

pub mod antimatter;
pub mod emitter;
pub mod glass;
pub mod illum;
pub mod mirror;
pub mod normal;

use crate::error::{Error, Result};
use glam::Vec3;

pub use antimatter::Antimatter;
pub use emitter::{Glow, Light};
pub use glass::Glass;
pub use illum::{Illum, IllumAlternate};
pub use mirror::{Mirror, MirrorAlternate};
pub use normal::{Normal, NormalKind};

/// RADIANCE's FTINY.
pub const FTINY: f32 = 1e-6;

/// One material model with its parsed arguments.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    Normal(Normal),
    Glass(Glass),
    Mirror(Mirror),
    Light(Light),
    Glow(Glow),
    /// Built by the .rad reader, which resolves its modifier names (see [`Antimatter`]).
    Antimatter(Antimatter),
    /// mkillum's secondary source; the .rad reader resolves its alternate material (see [`Illum`]).
    Illum(Illum),
}

impl Material {
    /// Parse `type` with its string and real arguments (integer arguments are always zero).
    pub fn from_rad(kind: &str, strings: &[String], reals: &[f64]) -> Result<Material> {
        let expect = |n: usize| -> Result<()> {
            if reals.len() != n {
                return Err(Error::parse(format!(
                    "material type '{kind}' needs {n} real arguments, got {}",
                    reals.len()
                )));
            }
            Ok(())
        };
        let check_finite = || -> Result<()> {
            if let Some(v) = reals.iter().find(|v| !v.is_finite()) {
                return Err(Error::parse(format!("material type '{kind}' has a non-finite argument {v}")));
            }
            Ok(())
        };
        check_finite()?;
        let rgb = |i: usize| Vec3::new(reals[i] as f32, reals[i + 1] as f32, reals[i + 2] as f32);
        Ok(match kind {
            "plastic" | "metal" => {
                expect(5)?;
                let k = if kind == "plastic" { NormalKind::Plastic } else { NormalKind::Metal };
                Material::Normal(Normal::new(k, rgb(0), reals[3] as f32, reals[4] as f32, 0.0, 0.0))
            }
            "trans" => {
                expect(7)?;
                Material::Normal(Normal::new(
                    NormalKind::Trans,
                    rgb(0),
                    reals[3] as f32,
                    reals[4] as f32,
                    reals[5] as f32,
                    reals[6] as f32,
                ))
            }
            "glass" => {
                if reals.len() != 3 && reals.len() != 4 {
                    return Err(Error::parse(format!(
                        "material type 'glass' needs 3 or 4 real arguments, got {}",
                        reals.len()
                    )));
                }
                let n = if reals.len() == 4 { reals[3] as f32 } else { 1.52 };
                Material::Glass(Glass::new(rgb(0), n))
            }
            "mirror" => {
                expect(3)?;
                // The .rad reader resolves an alternate material's name; here only none is possible.
                if !strings.is_empty() {
                    return Err(Error::unsupported("mirror with an alternate material outside a .rad file"));
                }
                Material::Mirror(Mirror { color: rgb(0), alternate: MirrorAlternate::None })
            }
            "light" => {
                expect(3)?;
                Material::Light(Light { radiance: rgb(0) })
            }
            "illum" => {
                // source.c's marksources: an illum takes exactly 3 reals (no glow radius, no spot).
                expect(3)?;
                // The .rad reader resolves an alternate material's name; here only none is possible.
                if !strings.is_empty() {
                    return Err(Error::unsupported("illum with an alternate material outside a .rad file"));
                }
                Material::Illum(Illum { radiance: rgb(0), alternate: IllumAlternate::Void })
            }
            "glow" => {
                expect(4)?;
                Material::Glow(Glow { radiance: rgb(0), max_radius: reals[3] as f32 })
            }
            _ => return Err(Error::unsupported(format!("material type '{kind}'"))),
        })
    }

    /// Whether this material emits light (light, glow, illum).
    pub fn is_emitter(&self) -> bool {
        matches!(self, Material::Light(_) | Material::Glow(_) | Material::Illum(_))
    }
}

/// Whether a scattering event continues the path in a straight line or changes its direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Diffuse reflection or transmission sampled by the cosine distribution (the ambient part).
    Diffuse,
    /// A rough (Gaussian) specular lobe, reflection or transmission.
    Glossy,
    /// A mirror-like reflection: direction changed deterministically.
    SpecularReflect,
    /// A straight-through transmission (glass, pure-specular trans): the path keeps its direction.
    StraightThrough,
}

/// The per-hit description a material gives of its scattering, in RADIANCE's split.
/// `n` is the shading normal turned toward the incoming ray (front side), `d` the ray direction.
#[derive(Clone, Copy, Debug, Default)]
pub struct Lobes {
    /// Diffuse (ambient) reflection coefficient toward the front side, including folded-in rough
    /// specular (SP_RBLT).
    pub diffuse_reflect: Vec3,
    /// Diffuse (ambient) transmission coefficient toward the back side (incl. SP_TBLT).
    pub diffuse_transmit: Vec3,
    /// Pure specular reflection coefficient (mirror direction).
    pub specular_reflect: Vec3,
    /// Pure straight-through transmission coefficient.
    pub straight_transmit: Vec3,
    /// Sampled rough specular reflection coefficient (rs above the threshold) and roughness².
    pub glossy_reflect: Vec3,
    /// Sampled rough specular transmission coefficient (tspec above the threshold).
    pub glossy_transmit: Vec3,
    pub alpha2: f32,
}

impl Lobes {
    pub fn has_diffuse(&self) -> bool {
        self.diffuse_reflect.max_element() > FTINY || self.diffuse_transmit.max_element() > FTINY
    }

    /// Reflects diffusely and (within 1 % of that) nothing else: a surface whose outgoing light an
    /// irradiance cache's front-side value describes completely.
    pub fn is_diffuse_reflector(&self) -> bool {
        let d = self.diffuse_reflect.max_element();
        let other = self.diffuse_transmit.max_element()
            + self.specular_reflect.max_element()
            + self.straight_transmit.max_element()
            + self.glossy_reflect.max_element()
            + self.glossy_transmit.max_element();
        d > FTINY && other <= 0.01 * d
    }
}
