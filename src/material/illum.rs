//! illum (m_light.c, source.c): mkillum's secondary source. A surface (polygon, sphere or ring)
//! that the direct calculation samples as a `light` of radiance (R,G,B) times its modifier's
//! pattern (mkillum's brightdata/colordata distribution), while every other ray sees its
//! alternate material instead (`void`: nothing, the ray goes on). RADIANCE's rules, which the
//! tracer follows (`trace::integrator`):
//!
//! - badcomponent: an ambient or rough-specular ray (after any diffuse or glossy event) that meets
//!   an illum from its front sees black. That is how RADIANCE avoids counting the light behind an
//!   illum window twice: the illum already brings it in through the direct calculation, so the
//!   indirect ray must not reach the sky (or a sky sample go out) through the window's glass.
//! - passillum: a ray that did not aim at this illum (primary, mirror and glass rays; shadow rays
//!   toward a sun or a `light`; any ray that meets the illum from behind) sees the alternate
//!   material. mkillum leaves `light` sources such as the sun out of the illum's value (its rays
//!   are PRIMARY|SPECULAR, which see sources black), so the sun keeps reaching the room through
//!   the alternate glass and is counted once.
//! - illumblock: a shadow ray aimed at one illum that meets another illum from its front is
//!   blocked (relaying illum to illum would count the light twice).
//! - A shadow ray aimed at the illum itself reaches it only from its front (flat sources are
//!   sampled on the side they face), where it sees the radiance times the pattern.
//!
//! `-dv` has no effect on an illum: the only rays that see it as a source are its shadow rays.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Illum {
    /// Radiance in W/sr/m² per channel, seen by shadow rays aimed at the surface.
    pub radiance: Vec3,
    /// What every other ray sees.
    pub alternate: IllumAlternate,
}

/// The material that rays other than the illum's own shadow rays see.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IllumAlternate {
    /// Nothing (`void`, or no string argument): the ray continues as if the surface were absent.
    Void,
    /// This material (resolved by the .rad reader: plastic, metal, trans or glass).
    Material(u32),
}
