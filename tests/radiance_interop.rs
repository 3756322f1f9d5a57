//! Pictures Solstice writes, read by RADIANCE's own tools (getinfo, pvalue, evalglare).
//! Needs RADIANCE 6.0a from pyradiance: `test.sh` installs it and sets
//! SOLSTICE_REQUIRE_RADIANCE=1, so there these tests fail rather than skip when it is missing.

use crate::common;

use common::prepare;
use solstice::image::{View, rgbe};
use solstice::metrics::{GlareOptions, LuminanceImage, PixelGeometry, evaluate};
use solstice::render::{Budget, Camera, render};
use solstice::trace::integrator::TraceSettings;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The pyradiance package directory (bin/ and lib/), or None to skip.
fn radiance() -> Option<PathBuf> {
    let dir = std::env::var("SOLSTICE_RADIANCE").map(PathBuf::from).unwrap_or_else(|_| {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/lib/python3.11/site-packages/pyradiance"))
    });
    if dir.join("bin/getinfo").exists() {
        return Some(dir);
    }
    if std::env::var("SOLSTICE_REQUIRE_RADIANCE").as_deref() == Ok("1") {
        panic!("RADIANCE not found at {} (SOLSTICE_REQUIRE_RADIANCE=1)", dir.display());
    }
    eprintln!("skipping: RADIANCE (pyradiance) not installed; ./test.sh installs it");
    None
}

fn tool(rad: &Path, name: &str, args: &[&str]) -> String {
    let out = Command::new(rad.join("bin").join(name))
        .args(args)
        .env("RAYPATH", format!(".:{}", rad.join("lib").display()))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {name}: {e}"));
    assert!(out.status.success(), "{name} {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A small rendered picture with some structure: a lit box corner under a sky with a sun.
fn rendered(path: &std::path::Path, view_text: &str, w: usize) -> rgbe::Picture {
    let text = format!(
        "void light solar 0 0 3 5e6 5e6 5e6\nsolar source sun 0 0 4 0.3 -0.6 0.74 0.533\n\
         void glow skyglow 0 0 4 20 20 25 0\nskyglow source sky 0 0 4 0 0 1 180\n\
         void plastic grey 0 0 5 0.5 0.4 0.3 0 0\n{}",
        common::box_outward("grey", "block", [-1.0, 2.0, -1.0], [1.0, 4.0, 0.5])
    );
    let (_, prep) = prepare(&text);
    let view = View::parse_header_line(view_text).unwrap();
    let camera = Camera::new(&view, w, w).unwrap();
    let acc = render(&prep, &camera, &TraceSettings::default(), 5, Budget { passes: Some(2), time: None }, |_, _| {});
    let mut pic = acc.picture();
    pic.view = Some(view.to_options_string());
    rgbe::write_file(path.to_str().unwrap(), &pic).unwrap();
    rgbe::read_file(path.to_str().unwrap()).unwrap()
}

#[test]
fn getinfo_and_pvalue_read_our_pictures() {
    let Some(rad) = radiance() else { return };
    let dir = std::env::temp_dir().join(format!("solstice_interop_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("box.hdr");
    let view = "-vta -vp 0 0 0 -vd 0 1 0.3 -vu 0 0 1 -vh 180 -vv 180";
    let pic = rendered(&path, view, 48);
    let p = path.to_str().unwrap();
    let info = tool(&rad, "getinfo", &[p]);
    assert!(info.contains("VIEW= -vta -vp 0 0 0"), "getinfo shows the view:\n{info}");
    assert!(info.contains("EXPOSURE=1") && info.contains("FORMAT=32-bit_rle_rgbe"), "{info}");
    let dims = tool(&rad, "getinfo", &["-d", p]);
    assert!(dims.contains("-Y 48 +X 48"), "{dims}");
    // pvalue -df writes each pixel's r g b as binary floats, in file order (top row first)
    let out = Command::new(rad.join("bin/pvalue")).args(["-h", "-H", "-d", "-df", p]).output().unwrap();
    assert!(out.status.success());
    let floats: Vec<f32> = out.stdout.chunks_exact(4).map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]])).collect();
    assert_eq!(floats.len(), 48 * 48 * 3);
    let mut n = 0;
    for (k, px) in floats.chunks_exact(3).enumerate() {
        let ours = pic.pixels[k];
        for c in 0..3 {
            assert!(
                (px[c] - ours[c]).abs() <= 1e-6 * ours[c].abs(),
                "pixel {k} channel {c}: pvalue {} vs {}",
                px[c],
                ours[c]
            );
        }
        n += 1;
    }
    assert_eq!(n, 48 * 48);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn evalglare_reads_our_renders_as_we_do() {
    let Some(rad) = radiance() else { return };
    let dir = std::env::temp_dir().join(format!("solstice_interop_eg_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("glare.hdr");
    let pic = rendered(&path, "-vta -vp 0 0 0 -vd 0.3 -0.6 0.5 -vu 0 0 1 -vh 180 -vv 180", 128);
    let line = tool(&rad, "evalglare", &[path.to_str().unwrap()]);
    let theirs: Vec<f64> = line.split(':').nth(1).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
    let img = LuminanceImage::from_picture(&pic, None).unwrap();
    let geom = PixelGeometry::for_image(&img).unwrap();
    let ours = evaluate(&img, &geom, &GlareOptions::default()).unwrap();
    let ours_v = [ours.dgp, ours.dgi, ours.ugr, ours.vcp, ours.cgi, ours.lveil];
    eprintln!("evalglare: {line}solstice:  {}", ours.evalglare_line());
    assert!((ours_v[0] - theirs[0]).abs() <= 1e-4, "DGP {} vs {}", ours_v[0], theirs[0]);
    for (k, name) in [(1, "DGI"), (2, "UGR"), (4, "CGI")] {
        assert!((ours_v[k] - theirs[k]).abs() <= 0.01, "{name} {} vs {}", ours_v[k], theirs[k]);
    }
    std::fs::remove_dir_all(&dir).ok();
}
