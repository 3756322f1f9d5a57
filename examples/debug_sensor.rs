use solstice::scene::Scene;
use solstice::trace::{PreparedScene, TraceSettings, Tracer};
use solstice::trace::rng::Sampler;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let idx: usize = a[1].parse().unwrap();
    let mut scene = Scene::new();
    for f in ["samples/office/materials.rad", "samples/office/office.rad", std::env::var("SKY").unwrap_or("samples/office/sky_clear.rad".into()).leak()] { scene.load(Path::new(f)).unwrap(); }
    let pts = solstice::points::parse_points(&std::fs::read_to_string("samples/office/grid.pts").unwrap(), "g").unwrap();
    let prep = PreparedScene::new(&scene);
    let mut st = TraceSettings::default();
    if a.len() > 2 { st.max_diffuse_bounces = a[2].parse().unwrap(); }
    if let Ok(lw) = std::env::var("LW") { st.min_weight = lw.parse().unwrap(); }
    let tr = Tracer::new(&prep, &st);
    let t0 = std::time::Instant::now();
    let s = pts[idx];
    let p = prep.accel.to_frame(s.position); let n = s.direction.as_vec3();
    let lum = |i: u32| { let mut sm = Sampler::new(1, idx as u32, i); let e = tr.irradiance_sample(p, n, &mut sm); 179.0*(0.265*e.x+0.670*e.y+0.065*e.z) as f64 };
    let mut v: Vec<(f64,u32)> = (0..20000).map(|i| (lum(i), i)).collect();
    #[cfg(feature = "count-rays")]
    let rps = solstice::accel::RAYS.load(std::sync::atomic::Ordering::Relaxed) as f64 / 20000.0;
    #[cfg(not(feature = "count-rays"))]
    let rps = 0.0;
    let us = t0.elapsed().as_secs_f64() * 1e6 / 20000.0;
    let mean = v.iter().map(|x| x.0).sum::<f64>()/v.len() as f64;
    let var = v.iter().map(|x| (x.0-mean)*(x.0-mean)).sum::<f64>()/v.len() as f64;
    v.sort_by(|a,b| b.0.partial_cmp(&a.0).unwrap());
    println!("sensor {idx} mean {mean:.1} rel std {:.2} rays/sample {rps:.1} Mrays-to-1% {:.2}", var.sqrt()/mean, var/(mean*mean)*1e4*rps/1e6);
    if std::env::var("SHOW").is_ok() { solstice::trace::integrator::DEBUG.store(true, std::sync::atomic::Ordering::Relaxed); lum(v[0].1); }
}
