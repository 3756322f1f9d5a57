//! Antimatter at trace time (m_clip.c): the clip set a ray carries and the crossing counts that
//! decide whether an antimatter face is a cut face (see [`crate::material::Antimatter`]).
//!
//! Each material that some antimatter lists gets a slot; a clip set is a bit mask over slots,
//! and a path keeps, per slot, the front-minus-back crossings of that material's surfaces where
//! the path went straight on (RADIANCE counts them over the whole ray ancestry, reflected
//! children excluded, and so does the path here: the counts are never reset).

use crate::material::Material;
use crate::scene::SceneMaterial;

/// Most distinct clipped modifiers in one scene (the reader refuses more).
pub const MAX_CLIPPED: usize = 16;

/// The materials listed by the scene's antimatter materials, in first-listed order.
pub fn clipped_materials(materials: &[SceneMaterial]) -> Vec<u32> {
    let mut out = Vec::new();
    for m in materials {
        if let Material::Antimatter(a) = &m.material {
            for &id in &a.clipped {
                if !out.contains(&id) {
                    out.push(id);
                }
            }
        }
    }
    out
}

/// What a ray carries through antimatter: the clipped slots it is inside, and the crossing counts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClipState {
    pub set: u16,
    pub crossings: [i16; MAX_CLIPPED],
}

/// Per material: its slot bit (0 if no antimatter lists it) and, for antimatter, what it lists.
pub struct ClipTable {
    bit: Vec<u16>,
    /// For an antimatter material: the mask of its listed slots and its cut-face material.
    antimatter: Vec<Option<(u16, Option<u32>)>>,
}

/// What a surface is to a ray with a given clip state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClipHit {
    /// An ordinary surface: shade it with its own material.
    Surface,
    /// Invisible: go straight on (a clipped surface, or an antimatter face that is not a cut face).
    Pass,
    /// An antimatter cut face: shade it with this material. The ray's state is left as it was
    /// (reflected and shadow rays from the face inherit it); a ray going straight on through the
    /// face takes the state given here.
    CutFace(u32, ClipState),
}

impl ClipTable {
    /// None when the scene has no antimatter (the tracer then skips all of this).
    pub fn new(materials: &[SceneMaterial]) -> Option<ClipTable> {
        if !materials.iter().any(|m| matches!(m.material, Material::Antimatter(_))) {
            return None;
        }
        let slots = clipped_materials(materials);
        let slot_bit =
            |id: u32| -> u16 { slots.iter().position(|&s| s == id).filter(|&k| k < MAX_CLIPPED).map_or(0, |k| 1 << k) };
        let bit = (0..materials.len() as u32).map(slot_bit).collect();
        let antimatter = materials
            .iter()
            .map(|m| match &m.material {
                Material::Antimatter(a) => Some((a.clipped.iter().fold(0u16, |acc, &id| acc | slot_bit(id)), a.shade)),
                _ => None,
            })
            .collect();
        Some(ClipTable { bit, antimatter })
    }

    /// `material`'s slot bit (0 when no antimatter lists it).
    pub fn slot_bit(&self, material: u32) -> u16 {
        self.bit[material as usize]
    }

    /// For an antimatter material: the mask of the slots it lists and its cut-face material
    /// (None for `void`, which never shades).
    pub fn antimatter(&self, material: u32) -> Option<(u16, Option<u32>)> {
        self.antimatter[material as usize]
    }

    /// Whether `material` is invisible to a ray in `state`.
    #[inline]
    pub fn clipped(&self, state: &ClipState, material: u32) -> bool {
        state.set & self.bit[material as usize] != 0
    }

    /// Record that a ray went straight on through a surface of `material` (`front`: against its
    /// normal).
    #[inline]
    pub fn crossed(&self, state: &mut ClipState, material: u32, front: bool) {
        let bit = self.bit[material as usize];
        if bit != 0 {
            let k = bit.trailing_zeros() as usize;
            state.crossings[k] += if front { 1 } else { -1 };
        }
    }

    /// A ray in `state` meets a surface of `material` from its front (`front`) or back side:
    /// what the surface is, with `state` updated as m_clip and raycont do. On `Pass` the caller
    /// goes straight on (the crossing is already counted).
    pub fn meet(&self, state: &mut ClipState, material: u32, front: bool) -> ClipHit {
        if self.clipped(state, material) {
            self.crossed(state, material, front);
            return ClipHit::Pass;
        }
        let Some((mask, shade)) = self.antimatter[material as usize] else { return ClipHit::Surface };
        // The cut-face test counts crossings before this face (the ray's ancestry).
        let inside: i32 = (0..MAX_CLIPPED).filter(|k| mask & (1 << k) != 0).map(|k| state.crossings[k] as i32).sum();
        let mut next = *state;
        if front {
            next.set |= mask;
        } else {
            next.set &= !mask;
        }
        self.crossed(&mut next, material, front);
        match shade {
            Some(m) if inside > 0 => ClipHit::CutFace(m, next),
            _ => {
                *state = next;
                ClipHit::Pass
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, rad};

    fn table(text: &str) -> (Scene, ClipTable) {
        let mut s = Scene::new();
        rad::load_rad_text(&mut s, text, "t.rad").unwrap();
        let t = ClipTable::new(&s.materials).expect("antimatter in the scene");
        (s, t)
    }

    fn id(s: &Scene, name: &str) -> u32 {
        s.materials.iter().position(|m| m.name == name).unwrap() as u32
    }

    const SCENE: &str = "void plastic wall 0 0 5 .5 .5 .5 0 0\nvoid plastic other 0 0 5 .5 .5 .5 0 0\n\
        void antimatter cut 1 wall 0 0\nvoid antimatter hole 2 void wall 0 0\n\
        wall polygon w 0 0 9 0 0 0 1 0 0 0 1 0\nother polygon o 0 0 9 0 0 1 1 0 1 0 1 1\n\
        cut polygon c 0 0 9 0 0 2 1 0 2 0 1 2\nhole polygon h 0 0 9 0 0 3 1 0 3 0 1 3\n";

    #[test]
    fn entering_hides_the_listed_modifiers_until_leaving() {
        let (s, t) = table(SCENE);
        let (wall, other, hole) = (id(&s, "wall"), id(&s, "other"), id(&s, "hole"));
        let mut st = ClipState::default();
        assert_eq!(t.meet(&mut st, wall, true), ClipHit::Surface);
        assert_eq!(t.meet(&mut st, hole, true), ClipHit::Pass);
        assert_eq!(t.meet(&mut st, wall, true), ClipHit::Pass, "inside the hole the wall is invisible");
        assert_eq!(t.meet(&mut st, other, true), ClipHit::Surface, "unlisted modifiers stay");
        assert_eq!(t.meet(&mut st, wall, false), ClipHit::Pass);
        assert_eq!(t.meet(&mut st, hole, false), ClipHit::Pass, "a void first modifier never shades");
        assert_eq!(t.meet(&mut st, wall, true), ClipHit::Surface, "after leaving the wall is back");
    }

    #[test]
    fn a_face_met_after_entering_a_clipped_object_is_a_cut_face() {
        let (s, t) = table(SCENE);
        let (wall, cut) = (id(&s, "wall"), id(&s, "cut"));
        // Straight through: enter the cut volume, pass the wall's front and back, leave.
        let mut st = ClipState::default();
        assert_eq!(t.meet(&mut st, cut, true), ClipHit::Pass);
        assert_eq!(t.meet(&mut st, wall, true), ClipHit::Pass);
        assert_eq!(t.meet(&mut st, wall, false), ClipHit::Pass);
        assert_eq!(t.meet(&mut st, cut, false), ClipHit::Pass);
        assert_eq!(st.set, 0);
        // Into a reveal: enter, pass the wall's front only, meet the cut volume's side from inside.
        let mut st = ClipState::default();
        t.meet(&mut st, cut, true);
        t.meet(&mut st, wall, true);
        let before = st;
        match t.meet(&mut st, cut, false) {
            ClipHit::CutFace(m, next) => {
                assert_eq!(m, wall, "shaded with the first modifier");
                assert_eq!(st, before, "reflections from the cut face keep the ray's set");
                assert_eq!(next.set, 0, "a ray going on has left the volume");
            }
            h => panic!("expected a cut face, got {h:?}"),
        }
    }

    #[test]
    fn reader_checks_antimatter_arguments() {
        let mut s = Scene::new();
        let e = rad::load_rad_text(&mut s, "void antimatter a 1 nope 0 0\n", "a.rad").unwrap_err();
        assert!(e.message.contains("a.rad:1") && e.message.contains("'nope'"), "{}", e.message);
        let e = rad::load_rad_text(&mut s, "void antimatter a 0 0 0\n", "b.rad").unwrap_err();
        assert!(e.message.contains("b.rad:1") && e.message.contains("at least one modifier"), "{}", e.message);
        let mut s = Scene::new();
        rad::load_rad_text(&mut s, "void plastic w 0 0 5 .5 .5 .5 0 0\nvoid antimatter a 2 w nope 0 0\n", "c.rad")
            .unwrap();
        assert!(s.warnings.iter().any(|w| w.contains("unknown modifier 'nope'")), "{:?}", s.warnings);
    }
}
