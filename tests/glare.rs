//! Glare metrics against evalglare 3.06.
//!
//! `tests/data/glare/cases.tsv` lists pictures and evalglare arguments; for each case
//! `ID.out` holds what the real evalglare printed (`make_reference.sh` regenerates
//! them; these tests never run evalglare). Every printed number is compared, so the
//! per-source tables of `-d` (luminance, solid angle, position, position index,
//! direction, …) are checked as well as the summary lines.

use std::path::PathBuf;

use solstice::image::{View, rgbe};
use solstice::metrics::{GlareOptions, GlareResult, LuminanceImage, PixelGeometry, evaluate};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/glare").join(name)
}

struct Case {
    id: String,
    picture: String,
    args: Vec<String>,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(data("cases.tsv")).expect("cases.tsv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut f = l.split('\t');
            let id = f.next().unwrap().to_string();
            let picture = f.next().expect("picture column").to_string();
            let args = f.next().unwrap_or("").split_whitespace().map(String::from).collect();
            Case { id, picture, args }
        })
        .collect()
}

/// Run a case the way evalglare would: view options on the command line replace the
/// picture's view, the other options become [`GlareOptions`].
fn run(case: &Case) -> (GlareResult, bool) {
    let mut view: Option<View> = None;
    let mut rest: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < case.args.len() {
        let a = &case.args[i];
        if a.starts_with("-v") && a.len() > 2 {
            let mut v = view.unwrap_or_default();
            let n = v.apply_args(&case.args[i..]).expect("view options");
            assert!(n > 0, "{}: bad view option {a}", case.id);
            view = Some(v);
            i += n;
        } else {
            rest.push(a);
            i += 1;
        }
    }
    let opts = GlareOptions::from_evalglare_args(&rest).expect("glare options");
    let pic = rgbe::read_file(data(&case.picture).to_str().unwrap()).expect("picture");
    let img = LuminanceImage::from_picture(&pic, view.as_ref()).expect("luminance image");
    let geom = PixelGeometry::for_image(&img).expect("geometry");
    let r = evaluate(&img, &geom, &opts).expect("evaluate");
    (r, rest.contains(&"-d"))
}

fn num(s: &str) -> f64 {
    match s {
        "nan" | "-nan" => f64::NAN,
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        _ => s.parse().unwrap_or_else(|_| panic!("not a number: {s}")),
    }
}

/// The numbers of evalglare's output: the source table rows (if `-d`) and the final
/// `name,name,…: values` line.
#[derive(Debug)]
struct Printed {
    sources: Vec<Vec<f64>>,
    names: Vec<String>,
    values: Vec<f64>,
}

fn parse(text: &str) -> Printed {
    let mut sources = Vec::new();
    let (mut names, mut values) = (Vec::new(), Vec::new());
    for line in text.lines() {
        if let Some((head, vals)) = line.split_once(": ") {
            names = head.split(',').map(String::from).collect();
            values = vals.split_whitespace().map(num).collect();
        } else if line.contains("No pixels") {
            continue;
        } else if !line.trim().is_empty() {
            sources.push(line.split_whitespace().map(num).collect());
        }
    }
    assert_eq!(names.len(), values.len(), "malformed line in\n{text}");
    Printed { sources, names, values }
}

/// Two printed numbers agree up to the last printed digit (and a little more for the
/// f32 quantities evalglare prints with more digits than they have).
fn close(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-5 + 1e-6 * b.abs()
}

/// Columns of the `-d` source table.
const SOURCE_COLUMNS: [&str; 22] = [
    "#",
    "npix",
    "x",
    "y",
    "L_s",
    "Omega_s",
    "Posindx",
    "L_b",
    "L_t",
    "E_v",
    "Edir",
    "Max_Lum",
    "Sigma",
    "xdir",
    "ydir",
    "zdir",
    "Eglare",
    "Lveil_cie",
    "teta",
    "zone",
    "r_contrast",
    "r_dgp",
];

#[derive(Default)]
struct Agreement {
    dgp: f64,
    ugr: f64,
    dgi: f64,
    ev_rel: f64,
}

#[test]
fn matches_evalglare_reference_outputs() {
    let mut failures = Vec::new();
    let mut worst = Agreement::default();
    let mut exact = 0;
    let all = cases();
    assert!(all.len() >= 20, "cases.tsv lost cases");
    for case in &all {
        let reference = std::fs::read_to_string(data(&format!("{}.out", case.id)))
            .unwrap_or_else(|e| panic!("{}.out: {e}", case.id));
        let (r, detailed) = run(case);
        let ours = if detailed { r.evalglare_detailed() } else { r.evalglare_line() + "\n" };
        if ours == reference {
            exact += 1;
        }
        let (e, o) = (parse(&reference), parse(&ours));
        assert_eq!(e.names, o.names, "{}: output fields", case.id);
        for (j, (a, b)) in o.values.iter().zip(&e.values).enumerate() {
            if !close(*a, *b) {
                failures.push(format!("{}: {} = {a}, evalglare {b}", case.id, e.names[j]));
            }
        }
        assert_eq!(e.sources.len(), o.sources.len(), "{}: number of sources", case.id);
        for (i, (rs, es)) in o.sources.iter().zip(&e.sources).enumerate() {
            for (j, (a, b)) in rs.iter().zip(es).enumerate() {
                // evalglare 3.06 sums r_contrast's denominator into an uninitialised
                // variable, so that column is not reproducible
                if SOURCE_COLUMNS[j] != "r_contrast" && !close(*a, *b) {
                    failures.push(format!("{}: source {} {} = {a}, evalglare {b}", case.id, i + 1, SOURCE_COLUMNS[j]));
                }
            }
        }
        // the struct fields carry the printed numbers
        let field = |name: &str| e.values[e.names.iter().position(|n| n == name).unwrap()];
        let diff = |a: f64, b: f64| {
            if a.is_nan() && b.is_nan() { 0.0 } else { (a - b).abs() }
        };
        worst.dgp = worst.dgp.max(diff(r.dgp, field("dgp")));
        worst.ugr = worst.ugr.max(diff(r.ugr, field("ugr")));
        worst.dgi = worst.dgi.max(diff(r.dgi, field("dgi")));
        assert!(diff(r.dgp, field("dgp")) <= 0.005, "{}: DGP", case.id);
        assert!(diff(r.ugr, field("ugr")) <= 0.3, "{}: UGR", case.id);
        assert!(diff(r.dgi, field("dgi")) <= 0.3, "{}: DGI", case.id);
        if detailed {
            let ev = field("E_v");
            let rel = (r.ev - ev).abs() / ev;
            worst.ev_rel = worst.ev_rel.max(rel);
            assert!(rel <= 0.005, "{}: E_v {} vs {ev}", case.id, r.ev);
            for (s, row) in r.sources.iter().zip(&e.sources) {
                assert!(close(s.luminance, row[4]), "{}: source luminance", case.id);
                assert!((s.omega - row[5]).abs() <= 1e-10, "{}: source solid angle", case.id);
                assert_eq!(s.npix as f64, row[1], "{}: source size", case.id);
            }
        }
    }
    println!(
        "{} cases, {exact} printed identically; max |ΔDGP| {:.1e}, |ΔUGR| {:.1e}, |ΔDGI| {:.1e}, ΔE_v/E_v {:.1e}",
        all.len(),
        worst.dgp,
        worst.ugr,
        worst.dgi,
        worst.ev_rel
    );
    assert!(failures.is_empty(), "differences from evalglare:\n{}", failures.join("\n"));
}

fn fisheye() -> solstice::image::ViewFrame {
    let args: Vec<String> = "-vta -vh 180 -vv 180".split(' ').map(String::from).collect();
    View::parse_args(&args).unwrap().0.frame().unwrap()
}

#[test]
fn low_light_correction_is_off_by_default() {
    let get = |id: &str| {
        let c = cases().into_iter().find(|c| c.id == id).unwrap();
        run(&c).0
    };
    let (plain, corrected) = (get("dim_d"), get("dim_lowlight"));
    assert!(plain.ev < 1000.0);
    let f = (0.024 * plain.ev - 4.0).exp() / (1.0 + (0.024 * plain.ev - 4.0).exp());
    assert!((corrected.dgp - plain.dgp * f).abs() < 1e-12);
    assert!(corrected.dgp < plain.dgp);
    assert!((plain.dgps - (6.22e-5 * plain.ev + 0.184)).abs() < 1e-12);
}

#[test]
fn geometry_is_reusable_across_images() {
    let (w, h) = (64, 64);
    let f = fisheye();
    let geom = PixelGeometry::new(&f, w, h).unwrap();
    let mut results = Vec::new();
    for bright in [3000.0f32, 9000.0] {
        let mut lum = vec![50.0f32; w * h];
        for row in 20..26 {
            for x in 40..46 {
                lum[row * w + x] = bright;
            }
        }
        let img = LuminanceImage::new(w, h, lum, f).unwrap();
        let r = evaluate(&img, &geom, &GlareOptions::default()).unwrap();
        assert_eq!(r.sources.len(), 1);
        // the source lies right of and above the line of sight
        let s = &r.sources[0];
        assert!(s.direction[0] > 0.0 && s.direction[2] > 0.0, "{:?}", s.direction);
        results.push(r);
    }
    assert!(results[1].dgp > results[0].dgp && results[1].ugr > results[0].ugr);
    // a geometry for another size or view is refused
    let other = PixelGeometry::new(&f, 32, 32).unwrap();
    let img = LuminanceImage::new(w, h, vec![1.0; w * h], f).unwrap();
    assert!(evaluate(&img, &other, &GlareOptions::default()).is_err());
}

#[test]
fn bad_pixels_and_views_are_errors() {
    let (w, h) = (32, 32);
    let f = fisheye();
    let geom = PixelGeometry::new(&f, w, h).unwrap();
    let centre = (h / 2) * w + w / 2;
    for bad in [f32::NAN, f32::INFINITY, -1.0] {
        let mut lum = vec![100.0f32; w * h];
        lum[centre] = bad;
        let img = LuminanceImage::new(w, h, lum, f).unwrap();
        let e = evaluate(&img, &geom, &GlareOptions::default()).unwrap_err();
        assert!(e.message.contains("luminance"), "{e}");
    }
    // pixels outside the fisheye circle are not used, whatever they hold
    let mut lum = vec![100.0f32; w * h];
    lum[0] = f32::NAN;
    let img = LuminanceImage::new(w, h, lum, f).unwrap();
    assert!(evaluate(&img, &geom, &GlareOptions::default()).is_ok());
    // empty images, wrong sizes
    assert!(LuminanceImage::new(0, 4, vec![], f).is_err());
    assert!(LuminanceImage::new(4, 4, vec![1.0; 15], f).is_err());
    assert!(PixelGeometry::new(&f, 0, 0).is_err());
    // a picture without a view, or with a parallel one
    let mut pic = solstice::image::Picture::new(8, 8);
    assert!(LuminanceImage::from_picture(&pic, None).is_err());
    pic.header.push("VIEW= -vtl -vh 2 -vv 2".into());
    assert!(LuminanceImage::from_picture(&pic, None).is_err());
    // options evalglare would reject
    let img = LuminanceImage::new(w, h, vec![100.0; w * h], f).unwrap();
    let opts =
        GlareOptions { task: Some(solstice::metrics::TaskArea { x: 40, y: 3, angle: 0.5 }), ..Default::default() };
    assert!(evaluate(&img, &geom, &opts).is_err());
}

#[test]
fn perspective_with_black_corners_needs_force() {
    // a fisheye rendering labelled -vtv: black corners, as evalglare refuses
    let (w, h) = (64, 64);
    let args: Vec<String> = "-vtv -vh 100 -vv 100".split(' ').map(String::from).collect();
    let f = View::parse_args(&args).unwrap().0.frame().unwrap();
    let mut lum = vec![0.0f32; w * h];
    for row in 0..h {
        for x in 0..w {
            let (dx, dy) = (x as f32 - 31.5, row as f32 - 31.5);
            if dx * dx + dy * dy < 31.0 * 31.0 {
                lum[row * w + x] = 200.0;
            }
        }
    }
    let img = LuminanceImage::new(w, h, lum, f).unwrap();
    let geom = PixelGeometry::for_image(&img).unwrap();
    assert!(evaluate(&img, &geom, &GlareOptions::default()).is_err());
    let forced = GlareOptions { force: true, ..Default::default() };
    let r = evaluate(&img, &geom, &forced).unwrap();
    assert!(r.notices.iter().any(|n| n.contains("perspective")));
}

#[test]
fn no_sources_gives_evalglare_zeros() {
    let (w, h) = (48, 48);
    let f = fisheye();
    let img = LuminanceImage::new(w, h, vec![300.0; w * h], f).unwrap();
    let geom = PixelGeometry::for_image(&img).unwrap();
    let r = evaluate(&img, &geom, &GlareOptions::default()).unwrap();
    assert!(r.sources.is_empty());
    assert_eq!((r.dgi, r.ugr, r.cgi, r.vcp), (0.0, 0.0, 0.0, 100.0));
    assert!((r.dgp - (5.87e-5 * r.ev + 0.159)).abs() < 1e-12);
    // a uniform hemisphere of L gives E_v ≈ πL
    assert!((r.ev / (std::f64::consts::PI * 300.0) - 1.0).abs() < 0.02, "{}", r.ev);
    assert!(r.evalglare_detailed().starts_with("0 No pixels"));
}

/// Time of one evaluation of a 512² fisheye with a window and a sun, with a prebuilt
/// geometry. Run with `cargo test --release --test integration glare::timing_512 -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing_512() {
    let pic = rgbe::read_file(data("office.hdr").to_str().unwrap()).unwrap();
    // upsample the 256² office picture to 512² (nearest neighbour)
    let (w, h) = (512, 512);
    let mut big = solstice::image::Picture::new(w, h);
    big.header = pic.header.clone();
    for row in 0..h {
        for x in 0..w {
            big.pixels[row * w + x] = pic.get(x / 2, row / 2);
        }
    }
    let img = LuminanceImage::from_picture(&big, None).unwrap();
    let t0 = std::time::Instant::now();
    let geom = PixelGeometry::for_image(&img).unwrap();
    let tg = t0.elapsed();
    let opts = GlareOptions::default();
    let _ = evaluate(&img, &geom, &opts).unwrap();
    let n = 10;
    let t1 = std::time::Instant::now();
    for _ in 0..n {
        std::hint::black_box(evaluate(&img, &geom, &opts).unwrap());
    }
    println!("512x512: geometry {:?} (once per view), evaluate {:?} per image", tg, t1.elapsed() / n);
}

#[test]
fn tiny_and_extreme_images_do_not_panic() {
    for v in [
        "-vta -vh 180 -vv 180",
        "-vth -vh 180 -vv 180",
        "-vtv -vh 60 -vv 40",
        "-vtc -vh 200 -vv 60",
        "-vts -vh 180 -vv 180",
    ] {
        let args: Vec<String> = v.split(' ').map(String::from).collect();
        let f = View::parse_args(&args).unwrap().0.frame().unwrap();
        for (w, h) in [(1, 1), (2, 1), (1, 3), (3, 2), (5, 5), (40, 3)] {
            for bright in [0.0f32, 5e4, 3e38] {
                let mut lum = vec![100.0f32; w * h];
                lum[(h / 2) * w + w / 2] = bright;
                let img = LuminanceImage::new(w, h, lum, f).unwrap();
                let geom = PixelGeometry::for_image(&img).unwrap();
                for opts in [
                    GlareOptions::default(),
                    GlareOptions::from_evalglare_args(&["-t", "0", "0", "1", "-q", "1"]).unwrap(),
                    GlareOptions::from_evalglare_args(&["-r", "3", "-Y", "10"]).unwrap(),
                ] {
                    let opts = GlareOptions { force: true, pixel_statistics: true, ..opts };
                    let r = evaluate(&img, &geom, &opts).unwrap();
                    let _ = (r.evalglare_line(), r.evalglare_detailed());
                }
            }
        }
    }
}
