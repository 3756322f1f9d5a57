//! A scene's fingerprint: a 64-bit hash of everything a cache's values depend on (the traced
//! geometry in world coordinates, materials, distant sources, visible layers). A cache file
//! carries the fingerprint of the scene it was built for, and loading it into a scene with another
//! fingerprint is refused. Content, not the edit counter: two sessions that read the same files
//! get the same fingerprint, and any edit that changes what is traced changes it.

use crate::scene::Scene;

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
        if !scene.mesh_is_live(i) {
            continue;
        }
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
    for m in &scene.materials {
        h.bytes(format!("{:?}{:?}", m.material, m.patterns).as_bytes());
    }
    for d in &scene.distant {
        h.bytes(format!("{:?}", d).as_bytes());
    }
    h.0
}
