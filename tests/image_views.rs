//! Views (RADIANCE view options, rays) and RADIANCE picture I/O.

use glam::DVec3;
use solstice::image::rgbe::{self, Format, Picture};
use solstice::image::view::{View, ViewType};

fn args(s: &str) -> Vec<String> {
    s.split_whitespace().map(String::from).collect()
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn view_defaults_and_round_trip() {
    let d = View::default();
    assert_eq!(d.to_options_string(), " -vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 45 -vo 0 -va 0 -vs 0 -vl 0");
    let (v, n) = View::parse_args(&args("-vta -vp 1 2 3 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180 -x 5")).unwrap();
    assert_eq!(n, 17);
    assert_eq!(v.kind, ViewType::Angular);
    let s = v.to_options_string();
    assert_eq!(s, " -vta -vp 1 2 3 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180 -vo 0 -va 0 -vs 0 -vl 0");
    let v2 = View::parse_header_line(&format!("VIEW={s}")).unwrap();
    assert_eq!(v, v2);
    let odd = View { vp: DVec3::new(0.1, -2.5e-7, 1234567.0), vs: 0.25, vl: -0.125, ..View::default() };
    let back = View::parse_header_line(&format!("VIEW={}", odd.to_options_string())).unwrap();
    assert!((back.vp - odd.vp).length() < 1e-5 * odd.vp.length()); // %.6g precision
    assert_eq!((back.vs, back.vl), (0.25, -0.125));
}

#[test]
fn view_file() {
    let p = std::env::temp_dir().join(format!("solstice_view_{}.vf", std::process::id()));
    std::fs::write(&p, "rvu -vth -vp 1 1 1 -vd 1 0 0 -vu 0 0 1 -vh 180 -vv 180\n").unwrap();
    let a = vec!["-vf".to_string(), p.to_string_lossy().into_owned(), "-vp".into(), "2".into(), "2".into(), "2".into()];
    let (v, n) = View::parse_args(&a).unwrap();
    std::fs::remove_file(&p).ok();
    assert_eq!(n, 6);
    assert_eq!(v.kind, ViewType::Hemispherical);
    assert_eq!(v.vd, DVec3::X);
    assert_eq!(v.vp, DVec3::splat(2.0));
}

#[test]
fn view_errors() {
    let e = View::parse_args(&args("-vtx")).unwrap_err();
    assert!(e.message.contains("-vtx"), "{}", e.message);
    assert!(View::parse_args(&args("-vd 0 0 0")).unwrap_err().message.contains("zero view direction"));
    assert!(View::parse_args(&args("-vd 0 0 1")).unwrap_err().message.contains("parallel"));
    assert!(View::parse_args(&args("-vtv -vh 180")).unwrap_err().message.contains("-vh"));
    assert!(View::parse_args(&args("-vth -vv 190")).unwrap_err().message.contains("-vv"));
    assert!(View::parse_args(&args("-vta -vh 360")).is_ok());
    assert!(View::parse_args(&args("-vta -vh 361")).is_err());
    assert!(View::parse_args(&args("-vts -vh 360")).is_err());
    assert!(View::parse_args(&args("-vtc -vh 360 -vv 179")).is_ok());
    assert!(View::parse_args(&args("-vp 1 2")).is_err());
    assert!(View::parse_args(&args("-vh abc")).is_err());
    assert!(View::parse_args(&args("-vo 2 -va 1")).is_err());
    assert!(View::parse_args(&args("-vf /nonexistent/file.vf")).is_err());
}

#[test]
fn rays() {
    let (v, _) = View::parse_args(&args("-vtv -vd 1 1 0 -vh 60 -vv 40")).unwrap();
    let (o, d) = v.ray(0.5, 0.5).unwrap();
    assert_eq!(o, DVec3::ZERO);
    assert!((d - DVec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-12);
    // top edge of a 40° perspective view is 20° up
    let (_, d) = v.ray(0.5, 1.0).unwrap();
    assert!((d.z.asin().to_degrees() - 20.0).abs() < 1e-9);
    let (h, _) = View::parse_args(&args("-vth -vh 180 -vv 180")).unwrap();
    let (_, d) = h.ray(0.0, 0.5).unwrap();
    assert!((d.dot(DVec3::Y)).abs() < 1e-9 && (d + DVec3::X).length() < 1e-9);
    assert!(h.ray(0.0, 0.0).is_none());
    // pixel_ray: row 0 is the top
    let (_, d) = h.frame().unwrap().pixel_ray(1, 1, 4, 4).unwrap();
    assert!(d.x < 0.0 && d.z > 0.0);
    // planisphere and cylindrical give unit directions
    for t in ["-vts -vh 200 -vv 200", "-vtc -vh 360 -vv 90"] {
        let (v, _) = View::parse_args(&args(t)).unwrap();
        let (_, d) = v.ray(0.9, 0.2).unwrap();
        assert!((d.length() - 1.0).abs() < 1e-12, "{t}");
        let (_, d) = v.ray(0.5, 0.5).unwrap();
        assert!((d - DVec3::Y).length() < 1e-12, "{t}");
    }
    // parallel: origins move, direction fixed
    let (p, _) = View::parse_args(&args("-vtl -vh 10 -vv 10")).unwrap();
    let (o, d) = p.ray(1.0, 0.5).unwrap();
    assert_eq!(d, DVec3::Y);
    assert!((o - DVec3::new(5.0, 0.0, 0.0)).length() < 1e-12);
}

fn rel_ok(a: f32, b: f32, m: f32) -> bool {
    // RGBE quantisation: error ≤ one mantissa step of the pixel's largest channel
    (a - b).abs() <= m / 128.0 + 1e-30
}

#[test]
fn rgbe_round_trip() {
    let mut r = Lcg(42);
    for &(w, h) in &[(37usize, 11usize), (5, 3), (8, 2), (300, 4)] {
        let mut pic = Picture::new(w, h);
        for (k, p) in pic.pixels.iter_mut().enumerate() {
            let s = (10f64).powf(r.next() * 8.0 - 4.0);
            *p = [(r.next() * s) as f32, (r.next() * s) as f32, (r.next() * s) as f32];
            if k % 7 < 3 {
                *p = [1.5, 0.25, 0.0]; // runs
            }
        }
        pic.exposure = 2.5;
        pic.view = Some("-vta -vh 180 -vv 180".into());
        let bytes = rgbe::write(&pic);
        let back = rgbe::read(&bytes).unwrap();
        assert_eq!((back.width, back.height), (w, h));
        assert_eq!(back.exposure, 2.5);
        assert_eq!(back.format, Format::Rgbe);
        assert_eq!(back.view.as_deref(), Some("-vta -vh 180 -vv 180"));
        for (a, b) in pic.pixels.iter().zip(&back.pixels) {
            let m = a[0].max(a[1]).max(a[2]);
            for c in 0..3 {
                assert!(rel_ok(a[c], b[c], m), "{a:?} vs {b:?}");
            }
        }
        // re-encoding decoded values is lossless
        assert_eq!(rgbe::write(&back), bytes);
    }
}

fn header(res: &str) -> Vec<u8> {
    format!("#?RADIANCE\nEXPOSURE=2\nEXPOSURE=3\nFORMAT=32-bit_rle_xyze\n\n{res}\n").into_bytes()
}

#[test]
fn old_style_rle_and_flat() {
    // width 10: first pixel, then repeat 2, then (1,1,1,0) followed by shifted count...
    let mut b = header("-Y 1 +X 10");
    b.extend_from_slice(&[128, 64, 32, 129]); // pixel 0
    b.extend_from_slice(&[1, 1, 1, 3]); // +3 copies -> 4 pixels
    b.extend_from_slice(&[140, 20, 30, 130]); // pixel 4
    b.extend_from_slice(&[1, 1, 1, 1]); // +1 -> 6
    b.extend_from_slice(&[1, 1, 1, 0]); // +0<<8 -> 6 (shift grows)
    b.extend_from_slice(&[200, 0, 0, 128]); // pixel 6
    b.extend_from_slice(&[1, 1, 1, 9]); // +9, clipped at the scanline end
    let p = rgbe::read(&b).unwrap();
    assert_eq!(p.exposure, 6.0);
    assert_eq!(p.format, Format::Xyze);
    let px = |i: usize| rgbe::encode_rgbe(p.pixels[i]);
    for i in 0..4 {
        assert_eq!(px(i), [128, 64, 32, 129]);
    }
    assert_eq!(px(4), [140, 20, 30, 130]);
    assert_eq!(px(5), [140, 20, 30, 130]);
    for i in 6..10 {
        assert_eq!(px(i), [200, 0, 0, 128]);
    }
    // shifted count: 1 pixel then (1,1,1,1),(1,1,1,1) = 1 + 1 + (1<<8) = 258 pixels
    let mut b = header("-Y 1 +X 258");
    b.extend_from_slice(&[200, 100, 100, 130, 1, 1, 1, 1, 1, 1, 1, 1]);
    let p = rgbe::read(&b).unwrap();
    assert!(p.pixels.iter().all(|&c| rgbe::encode_rgbe(c) == [200, 100, 100, 130]));
}

#[test]
fn all_orientations() {
    // a 3 (wide) x 2 (high) picture with distinct pixels v = 1 + x + 3*row_from_top
    let (w, h) = (3usize, 2usize);
    let val = |x: usize, top: usize| [(1 + x + 3 * top) as f32, 0.0, 0.0];
    for &ymaj in &[true, false] {
        for &xd in &[false, true] {
            for &yd in &[false, true] {
                let sx = if xd { '-' } else { '+' };
                let sy = if yd { '-' } else { '+' };
                let res = if ymaj { format!("{sy}Y {h} {sx}X {w}") } else { format!("{sx}X {w} {sy}Y {h}") };
                let mut b = header(&res);
                let (nsl, sl) = if ymaj { (h, w) } else { (w, h) };
                for s in 0..nsl {
                    for k in 0..sl {
                        let (xa, ya) = if ymaj { (k, s) } else { (s, k) };
                        let x = if xd { w - 1 - xa } else { xa };
                        let yb = if yd { h - 1 - ya } else { ya };
                        b.extend_from_slice(&rgbe::encode_rgbe(val(x, h - 1 - yb)));
                    }
                }
                let p = rgbe::read(&b).unwrap();
                assert_eq!((p.width, p.height), (w, h), "{res}");
                for top in 0..h {
                    for x in 0..w {
                        let got = p.get(x, top)[0];
                        assert!((got - val(x, top)[0]).abs() < 0.05, "{res}: ({x},{top}) = {got}");
                    }
                }
            }
        }
    }
}

#[test]
fn bad_files_are_errors() {
    let mut pic = Picture::new(20, 5);
    for (i, p) in pic.pixels.iter_mut().enumerate() {
        *p = [i as f32, 1.0, 2.0];
    }
    let good = rgbe::write(&pic);
    assert!(rgbe::read(&good).is_ok());
    for cut in [5, 12, 40, good.len() - 1, good.len() - 30] {
        assert!(rgbe::read(&good[..cut]).is_err(), "cut at {cut}");
    }
    assert!(rgbe::read(b"").is_err());
    assert!(rgbe::read(b"P6\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\nFORMAT=jpeg\n\n-Y 1 +X 1\n\0\0\0\0").is_err());
    assert!(rgbe::read(b"#?RADIANCE\n\n-Y 0 +X 1\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\n\n-Y 100000 +X 100000\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\n\n-Y 1 -Y 1\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\n\nhello\n").is_err());
    assert!(rgbe::read(b"#?RADIANCE\nEXPOSURE=abc\n\n-Y 1 +X 1\n\0\0\0\0").is_err());
    // width mismatch in an RLE scanline
    let mut b = header("-Y 1 +X 20");
    b.extend_from_slice(&[2, 2, 0, 21]);
    assert!(rgbe::read(&b).unwrap_err().message.contains("width"));
    // run overrun
    let mut b = header("-Y 1 +X 20");
    b.extend_from_slice(&[2, 2, 0, 20, 128 + 25, 7]);
    assert!(rgbe::read(&b).unwrap_err().message.contains("overrun"));
    // huge claimed size with little data: error, not an allocation failure
    assert!(rgbe::read(&header("-Y 16000 +X 16000")).is_err());
}
