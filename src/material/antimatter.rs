//! antimatter (m_clip.c): a closed volume with outward normals inside which the listed modifiers
//! are invisible. A ray entering through a front face adds them to its clip set, leaving through a
//! back face removes them; reflected and shadow rays inherit the set of the ray that reached their
//! surface, transmitted rays the updated one. With a non-`void` first modifier, an antimatter face
//! that a ray meets after entering one of the clipped objects (front crossings minus back crossings
//! of its surfaces along the ray's ancestry, reflections excluded, > 0) is shaded with that
//! modifier's material instead: the cut face of a wall shows the wall.

/// The parsed arguments, with the listed modifiers resolved to material ids.
#[derive(Clone, Debug, PartialEq)]
pub struct Antimatter {
    /// Materials made invisible inside the volume (the listed modifiers, `void` skipped).
    pub clipped: Vec<u32>,
    /// The first modifier's material, which shades a cut face; None for `void`.
    pub shade: Option<u32>,
}
