//! mirror (m_mirror.c): front-side pure specular reflection with coefficient (R,G,B)·pattern.
//! Planar mirrors (flat meshes: polygons, rings) are also virtual sources, as with `rtrace -dr 1`:
//! every diffuse vertex samples each sun's image in each mirror plane (`trace::sources::MirrorPlane`,
//! `Tracer::via_mirror`). Paths that reach a sun by way of a mirror after a diffuse or rough event see
//! it black, so that light is counted once. Not modelled: relays beyond one (-dr 2), images of
//! `light` surfaces (only distant suns are mirrored), sky glows (found by path tracing, as in
//! RADIANCE). With an alternate material (one string argument), rays not aimed at a virtual source
//! see that material instead (nothing for `void`) where RADIANCE's m_mirror lets them: from the
//! back, or before any diffuse or rough event; later rays see the mirror unless the alternate is
//! transparent, so that the sun's image is not counted twice.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    pub color: Vec3,
    pub alternate: MirrorAlternate,
}

/// What rays other than virtual-source shadow rays see of a mirror.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MirrorAlternate {
    /// The mirror itself.
    None,
    /// Nothing: the surface is invisible to them.
    Void,
    /// This material (resolved by the .rad reader).
    Material(u32),
}
