use solstice::scene::Scene;
use solstice::trace::PreparedScene;
use solstice::trace::sampling::cosine_hemisphere;
use solstice::accel::offset_point;
use std::path::Path;
fn main() {
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", "samples/office/sky_clear.rad"] { scene.load(Path::new(f)).unwrap(); }
    let prep = PreparedScene::new(&scene);
    let p = prep.accel.to_frame(glam::DVec3::new(2.0, 5.1, 0.8));
    let mut esc = 0; let mut esc_noglass = 0;
    for i in 0..200000u32 {
        let u1 = (i as f32 + 0.5)/200000.0; let u2 = ((i as u64 * 7919) % 200000) as f32 / 200000.0;
        let d = cosine_hemisphere(glam::Vec3::Z, u1, u2);
        let mut o = p; let mut glass = false; let mut path = vec![];
        loop {
            match prep.accel.intersect(o, d, f32::INFINITY) {
                None => { esc += 1; if !glass { esc_noglass += 1; if esc_noglass < 5 { println!("escaped without glass dir {d:?} path {path:?}"); } } break; }
                Some(h) => { let inst = &prep.accel.instances[h.instance as usize]; let m = &prep.materials[inst.material as usize];
                   path.push((m.name.clone(), h.t));
                   if matches!(m.material, solstice::material::Material::Glass(_)) { glass = true; let n = prep.accel.normal(&h); let hp = o + d*h.t; o = offset_point(hp, if n.dot(d) > 0.0 { n } else { -n }); } else { break; } }
            }
        }
    }
    println!("escaped {esc} without glass {esc_noglass}");
}
