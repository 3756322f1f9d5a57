//! A scene's fingerprint: a 64-bit hash of everything a cache's values depend on (the traced
//! geometry in world coordinates, materials, distant sources, visible layers). A cache file
//! carries the fingerprint of the scene it was built for, and loading it into a scene with another
//! fingerprint is refused. Content, not the edit counter: two sessions that read the same files
//! get the same fingerprint, and any edit that changes what is traced changes it.

use crate::scene::{Mesh, Scene, SceneMaterial};
use glam::DVec3;

/// FNV-1a, 64 bit (stable across runs and platforms, unlike std's SipHash keys).
struct Fnv(u64);

impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
}

pub fn scene_fingerprint(scene: &Scene) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for (i, m) in scene.meshes.iter().enumerate() {
        if scene.mesh_is_live(i) {
            hash_mesh(&mut h, i, m);
        }
    }
    hash_shared(&mut h, scene);
    h.0
}

fn hash_mesh(h: &mut Fnv, i: usize, m: &Mesh) {
    h.u64(i as u64);
    h.u64(m.material as u64);
    h.u64(m.flat as u64);
    for v in 0..m.positions.len() {
        let w = m.world_vertex(v);
        // f32 precision: what is traced.
        for c in [w.x, w.y, w.z] {
            h.bytes(&(c as f32).to_bits().to_le_bytes());
        }
    }
    for t in &m.triangles {
        for &k in t {
            h.bytes(&k.to_le_bytes());
        }
    }
}

/// Materials and distant sources: what every surface's light depends on.
fn hash_shared(h: &mut Fnv, scene: &Scene) {
    for m in &scene.materials {
        hash_material(h, m);
    }
    hash_sources(h, scene);
}

fn hash_material(h: &mut Fnv, m: &SceneMaterial) {
    h.bytes(format!("{:?}{:?}", m.material, m.patterns).as_bytes());
}

fn hash_sources(h: &mut Fnv, scene: &Scene) {
    for d in &scene.distant {
        h.bytes(format!("{:?}", d).as_bytes());
    }
}

/// A world-space axis-aligned box (min, max).
pub type WorldBox = (DVec3, DVec3);

/// One live mesh: its content hash and world bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshKey {
    pub hash: u64,
    pub min: DVec3,
    pub max: DVec3,
}

/// The parts of a scene an edit can change apart: each mesh (None where it is not live: removed
/// or on a hidden layer), each material, and the distant sources.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneKeys {
    pub meshes: Vec<Option<MeshKey>>,
    pub materials: Vec<u64>,
    pub sources: u64,
}

impl SceneKeys {
    pub fn of(scene: &Scene) -> SceneKeys {
        let meshes = (0..scene.meshes.len())
            .map(|i| {
                if !scene.mesh_is_live(i) {
                    return None;
                }
                let m = &scene.meshes[i];
                let mut h = Fnv(0xcbf2_9ce4_8422_2325);
                hash_mesh(&mut h, i, m);
                let (mut min, mut max) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
                for v in 0..m.positions.len() {
                    let w = m.world_vertex(v);
                    min = min.min(w);
                    max = max.max(w);
                }
                Some(MeshKey { hash: h.0, min, max })
            })
            .collect();
        let materials = scene
            .materials
            .iter()
            .map(|m| {
                let mut h = Fnv(0xcbf2_9ce4_8422_2325);
                hash_material(&mut h, m);
                h.0
            })
            .collect();
        let mut h = Fnv(0xcbf2_9ce4_8422_2325);
        hash_sources(&mut h, scene);
        SceneKeys { meshes, materials, sources: h.0 }
    }

    /// What changed from `self` to `next`: None when the light of every surface may have changed
    /// (a material redefined or removed, the sources), else the world boxes of the meshes that
    /// appeared, went or changed (each mesh's old and new box). A material added is no change
    /// until a mesh uses it (that mesh's key changes).
    pub fn changed_boxes(&self, next: &SceneKeys) -> Option<Vec<WorldBox>> {
        let kept = next.materials.len() >= self.materials.len() && next.materials.starts_with(&self.materials);
        if self.sources != next.sources || !kept {
            return None;
        }
        let n = self.meshes.len().max(next.meshes.len());
        let mut boxes = Vec::new();
        for i in 0..n {
            let a = self.meshes.get(i).copied().flatten();
            let b = next.meshes.get(i).copied().flatten();
            if a.map(|k| k.hash) == b.map(|k| k.hash) {
                continue;
            }
            boxes.extend(a.iter().chain(b.iter()).filter(|k| k.min.x <= k.max.x).map(|k| (k.min, k.max)));
        }
        Some(boxes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat4;

    #[test]
    fn changed_boxes_name_what_an_edit_touched() {
        let mut s = Scene::new();
        let grey = s.define_material_text("void plastic grey 0 0 5 .5 .5 .5 0 0").unwrap();
        let tri = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let a = s.add_mesh("a", &tri, &[0, 1, 2], grey, 0).unwrap();
        s.add_mesh("b", &tri.map(|x| x + 5.0), &[0, 1, 2], grey, 1).unwrap();
        let k0 = SceneKeys::of(&s);
        assert_eq!(k0.changed_boxes(&k0), Some(vec![]));
        s.set_mesh_transform(a, DMat4::from_translation(DVec3::new(0.0, 0.0, 2.0))).unwrap();
        let k1 = SceneKeys::of(&s);
        // Mesh a's old and new box.
        let boxes = k0.changed_boxes(&k1).unwrap();
        assert_eq!(boxes.len(), 2);
        assert_eq!((boxes[0].0.z, boxes[1].0.z, boxes[1].1.x), (0.0, 2.0, 1.0));
        // Hiding b's layer: b's box.
        s.set_layer_visible(1, false);
        let k2 = SceneKeys::of(&s);
        assert_eq!(k1.changed_boxes(&k2), Some(vec![(DVec3::splat(5.0), DVec3::new(6.0, 6.0, 5.0))]));
        // A material added changes nothing until a mesh uses it.
        s.define_material_text("void plastic red 0 0 5 .5 .1 .1 0 0").unwrap();
        assert_eq!(k2.changed_boxes(&SceneKeys::of(&s)), Some(vec![]));
        // The fingerprint still sees every change.
        assert_ne!(scene_fingerprint(&s), {
            s.set_layer_visible(1, true);
            scene_fingerprint(&s)
        });
    }
}
