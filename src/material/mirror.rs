//! mirror (m_mirror.c): front-side pure specular reflection with coefficient (R,G,B)·pattern.
//! Virtual light sources (-dr) are not modelled yet: light reaching a diffuse surface by way of a
//! mirror is found by path tracing only through glows, as with `rtrace -dr 0`.

use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    pub color: Vec3,
}
