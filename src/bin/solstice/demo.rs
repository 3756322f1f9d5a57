//! `solstice demo`: the bundled sample office.

use crate::args::load_scene;
use crate::progressive;
use solstice::annual::pipeline::{AnnualOptions, annual};
use solstice::error::{Error, Result};
use solstice::image::display::write_png;
use solstice::image::{View, write_picture};
use solstice::points::parse_points;
use solstice::session::{LiveScene, Session, SessionOptions};
use solstice::trace::PreparedScene;
use solstice::trace::sensors::{SensorOptions, compute_sensors};
use solstice::weather::WeatherData;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn samples_dir(args: &[String]) -> Result<PathBuf> {
    let mut dir = PathBuf::from("samples/office");
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--samples" => {
                dir = PathBuf::from(args.get(i + 1).ok_or_else(|| Error::invalid("option --samples needs a value"))?);
                i += 1;
            }
            other => return Err(Error::invalid(format!("unknown option '{other}' for 'solstice demo'"))),
        }
        i += 1;
    }
    if !dir.join("office.rad").exists() {
        return Err(Error::io(format!(
            "{}: the sample office is not there (run from the repository root or pass --samples DIR)",
            dir.display()
        )));
    }
    Ok(dir)
}

pub fn cmd_demo(args: &[String]) -> Result<()> {
    let dir = samples_dir(args)?;
    let grid = dir.join("grid.pts");
    let text = std::fs::read_to_string(&grid).map_err(|e| Error::io(format!("{}: {e}", grid.display())))?;
    let sensors = parse_points(&text, &grid.display().to_string())?;
    for sky in ["sky_clear.rad", "sky_overcast.rad"] {
        let t0 = Instant::now();
        let files = [dir.join("materials.rad"), dir.join("office.rad"), dir.join(sky)];
        let scene = load_scene(&files)?;
        let prepared = PreparedScene::new(&scene);
        let results = compute_sensors(&prepared, &sensors, &SensorOptions::default())?;
        let lux: Vec<f64> = results.iter().map(|r| r.lux).collect();
        let mean = lux.iter().sum::<f64>() / lux.len().max(1) as f64;
        let min = lux.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = lux.iter().cloned().fold(0.0, f64::max);
        println!(
            "{}: {} sensors, {} triangles, mean {:.0} lux, min {:.0}, max {:.0}, {:.2} s",
            Path::new(sky).display(),
            sensors.len(),
            scene.triangle_count(),
            mean,
            min,
            max,
            t0.elapsed().as_secs_f64()
        );
        for (i, (s, v)) in sensors.iter().zip(&lux).enumerate() {
            if i % 8 == 0 {
                println!(
                    "  sensor {:3} at ({:5.2}, {:5.2}, {:4.2}): {:8.1} lux",
                    i + 1,
                    s.position.x,
                    s.position.y,
                    s.position.z,
                    v
                );
            }
        }
    }
    annual_daylight(&dir, &sensors)?;
    glare_view(&dir)
}

/// A year of daylight on the sensor grid (the Greensboro TMY3 weather of the sample), with the
/// default settings of `solstice annual`: sDA, ASE, mean DA and UDI, and the per-sensor CSV.
fn annual_daylight(dir: &Path, sensors: &[solstice::trace::sensors::Sensor]) -> Result<()> {
    let t0 = Instant::now();
    let epw = dir.join("weather/USA_NC_Greensboro.723170_TMY3.epw");
    let weather = WeatherData::read(&epw)?;
    let scene = load_scene(&[dir.join("materials.rad"), dir.join("office.rad")])?;
    let prepared = PreparedScene::new(&scene);
    let result =
        annual(&prepared, sensors, &weather, &AnnualOptions::default(), &mut |_, _| {}, &AtomicBool::new(false))?;
    let m = result.metrics.spatial(None)?;
    println!(
        "annual daylight ({}, {} sensors, 8:00-18:00): sDA300/50% {:.1} %, ASE1000/250h {:.1} %, mean DA {:.1} %, UDI <100 / 100-3000 / >3000 lx {:.1} / {:.1} / {:.1} %, {:.2} s",
        epw.file_name().and_then(|n| n.to_str()).unwrap_or("weather"),
        sensors.len(),
        m.sda,
        m.ase.unwrap_or(f64::NAN),
        m.da_mean,
        m.udi[0],
        m.udi[1],
        m.udi[2],
        t0.elapsed().as_secs_f64()
    );
    let out = PathBuf::from("target/demo");
    std::fs::create_dir_all(&out).map_err(|e| Error::io(format!("{}: {e}", out.display())))?;
    let positions: Vec<[f64; 3]> = sensors.iter().map(|s| s.position.to_array()).collect();
    let csv = out.join("annual_sensors.csv");
    result.metrics.save_sensors_csv(&csv, Some(&positions))?;
    println!("wrote {}", csv.display());
    Ok(())
}

/// The glare view (views/sunlit.vf: the back desk looking at the sunlit window wall) rendered
/// progressively for a few seconds, DGP printed every second, the image written.
fn glare_view(dir: &Path) -> Result<()> {
    let live = Arc::new(LiveScene::new());
    for f in ["materials.rad", "office.rad", "sky_clear.rad"] {
        live.load(&dir.join(f), 0)?;
    }
    let mut view = View::default();
    view.apply_view_file(&dir.join("views/sunlit.vf").display().to_string())?;
    println!("progressive glare session, 512x512 angular fisheye (views/sunlit.vf), clear sky, 4 s:");
    let session = Session::new(live, view, SessionOptions::default())?;
    progressive::run(&session, 4.0, &progressive::Report { every_frame: false })?;
    let out = PathBuf::from("target/demo");
    std::fs::create_dir_all(&out).map_err(|e| Error::io(format!("{}: {e}", out.display())))?;
    let hdr = out.join("glare.hdr");
    write_picture(&hdr.display().to_string(), &session.picture()?)?;
    let (w, h, rgba) = session.rgba8(false).ok_or_else(|| Error::invalid("no frame rendered"))?;
    let png = out.join("glare.png");
    write_png(&png.display().to_string(), w, h, &rgba)?;
    println!("wrote {} and {}", hdr.display(), png.display());
    Ok(())
}
