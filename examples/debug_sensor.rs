use solstice::scene::Scene;
use solstice::trace::{PreparedScene, TraceSettings, Tracer};
use solstice::trace::rng::Sampler;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let idx: usize = a[1].parse().unwrap();
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", "samples/office/sky_clear.rad"] { scene.load(Path::new(f)).unwrap(); }
    let pts = solstice::points::parse_points(&std::fs::read_to_string("samples/office/grid.pts").unwrap(), "g").unwrap();
    let prep = PreparedScene::new(&scene);
    let mut st = TraceSettings::default();
    if a.len() > 2 { st.max_diffuse_bounces = a[2].parse().unwrap(); }
    let tr = Tracer::new(&prep, &st);
    let s = pts[idx];
    let p = prep.accel.to_frame(s.position); let n = s.direction.as_vec3();
    let mut v: Vec<f64> = (0..20000).map(|i| { let mut sm = Sampler::new(1, idx as u32, i); let e = tr.irradiance_sample(p, n, &mut sm); 179.0*(0.265*e.x+0.670*e.y+0.065*e.z) as f64 }).collect();
    let mean = v.iter().sum::<f64>()/v.len() as f64;
    v.sort_by(|a,b| b.partial_cmp(a).unwrap());
    println!("sensor {:?} mean {mean:.1} top {:?}", s.position, &v[..10]);
    let top: f64 = v[..20].iter().sum::<f64>()/v.len() as f64;
    println!("share of top 20 samples in mean: {:.3}", top/mean);
    let var = v.iter().map(|x| (x-mean)*(x-mean)).sum::<f64>()/v.len() as f64; println!("rel std per sample {:.2}", var.sqrt()/mean);
}
