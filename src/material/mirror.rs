//! mirror (m_mirror.c): front-side pure specular reflection with coefficient (R,G,B)·pattern.
//! Planar mirrors (flat meshes: polygons, rings) are also virtual sources, as with `rtrace -dr 1`:
//! every diffuse vertex samples each sun's image in each mirror plane (`trace::sources::MirrorPlane`,
//! `Tracer::via_mirror`). Paths that reach a sun by way of a mirror after a diffuse or rough event see
//! it black, so that light is counted once. Not modelled: relays beyond one (-dr 2), images of
//! `light` surfaces (only distant suns are mirrored), sky glows (found by path tracing, as in
//! RADIANCE), and the alternate-material string argument (refused).

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    pub color: Vec3,
}
