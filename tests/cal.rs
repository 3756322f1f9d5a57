//! RADIANCE's function language and the patterns made with it (`brightfunc`, `colorfunc`,
//! `brightdata`, `colordata`): the evaluator's rules (precedence, functions, if/select, arg,
//! recursion refused, errors naming file:line) and two scenes against rtrace
//! (tests/data/cal, made by make_reference.sh): a glow sky with ringlight.rad's ring expression
//! seen through a roof hole, and a `light` shaped by a 2-D data distribution in a turned frame.

use crate::common;

use solstice::cal::{CalFile, DataArray, Fault, Frame, Program, Root};
use solstice::scene::{PatternContext, Scene};
use solstice::trace::integrator::PreparedScene;
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cal"))
}

/// `expr` evaluated against the definitions `defs` (file "t.cal"), real arguments `args`, for a
/// ray along `dir` meeting a surface of normal +z at (1, 2, 3) after 5 m.
fn value(defs: &str, expr: &str, args: &[f64], dir: [f64; 3]) -> Result<std::result::Result<f64, Fault>, String> {
    let file = CalFile::parse(defs, "t.cal").map_err(|e| e.message)?;
    let root = Root::expression(expr, "expr").map_err(|e| e.message)?;
    let prog = Program::link(Some(&file), &[root], args, Frame::IDENTITY).map_err(|e| e.message)?;
    let ch = Frame::IDENTITY.channels(dir, [0.0, 0.0, 1.0], [1.0, 2.0, 3.0], 5.0);
    Ok(prog.eval(0, &ch, &[]))
}

fn num(defs: &str, expr: &str) -> f64 {
    value(defs, expr, &[], [0.0, 0.6, 0.8])
        .unwrap_or_else(|e| panic!("{expr}: {e}"))
        .unwrap_or_else(|f| panic!("{expr}: {f:?}"))
}

#[test]
fn precedence_as_calcomp() {
    assert_eq!(num("", "2+3*4^2"), 50.0);
    assert_eq!(num("", "-2^2"), 4.0, "unary minus binds tighter than ^ in calcomp");
    assert_eq!(num("", "2^3^2"), 512.0, "^ is right-associative");
    assert_eq!(num("", "10-4-3"), 3.0);
    assert_eq!(num("", "8/4/2"), 1.0);
    assert_eq!(num("", "2*-3"), -6.0);
    assert_eq!(num("", "(1+2)*3"), 9.0);
    assert_eq!(num("", "1.5e-1*10+.5"), 2.0);
    assert_eq!(num("", "{ a { nested } comment } 7"), 7.0);
}

#[test]
fn library_and_standard_functions() {
    assert_eq!(num("", "sqrt(16)+floor(2.7)+ceil(2.1)"), 9.0);
    assert!((num("", "atan2(1,1)*4") - std::f64::consts::PI).abs() < 1e-15);
    assert!((num("", "PI") - std::f64::consts::PI).abs() < 1e-15);
    assert!((num("", "DEGREE*180") - std::f64::consts::PI).abs() < 1e-15);
    assert_eq!(num("", "if(0,1,2)"), 2.0, "if takes its second argument only for c > 0");
    assert_eq!(num("", "if(.1,1,2)"), 1.0);
    assert_eq!(num("", "select(2,10,20,30)"), 20.0);
    assert_eq!(num("", "select(0,10,20,30)"), 3.0, "select(0, …) is the count");
    assert_eq!(num("", "max(1,5,3)+min(4,-2)"), 3.0);
    assert_eq!(num("", "abs(-3)+sgn(-2)+sq(3)+noneg(-1)+bound(0,7,5)"), 3.0 - 1.0 + 9.0 + 0.0 + 5.0);
    assert_eq!(num("", "mod(7,3)+frac(2.25)+and(1,-1)+or(-1,2)+not(1)"), 1.0 + 0.25 - 1.0 + 2.0 - 1.0);
    assert_eq!(num("", "Acos(1.5)+Sqrt(-4)+Atan2(0,0)+Exp(-200)"), 0.0, "the guarded versions");
    assert!((num("", "erf(1)") - 0.842_700_792_949_714_9).abs() < 1e-12);
    assert!((0.0..1.0).contains(&num("", "rand(3.7)")));
    assert_eq!(num("", "rand(3.7)"), num("", "rand(3.7)"));
    assert!((num("", "linterp(.25,4,8)") - 5.0).abs() < 1e-15);
}

#[test]
fn definitions_arguments_and_ray_variables() {
    let defs = "f(x, y) = 10*x + y;\ng = f(1, 2) + A1;\nc : 2*3;\na = 1; a = 2;\nsq(x) = 3;";
    let v = |expr: &str, args: &[f64]| value(defs, expr, args, [0.0, 0.6, 0.8]).unwrap().unwrap();
    assert_eq!(v("g", &[5.0]), 17.0);
    assert_eq!(v("c", &[]), 6.0);
    assert_eq!(v("a", &[]), 2.0, "the last definition wins");
    assert_eq!(v("sq(2)", &[]), 3.0, "a file's definition hides the standard one");
    assert_eq!(v("arg(0)+arg(2)", &[5.0, 6.0]), 8.0);
    assert_eq!(v("AC", &[5.0, 6.0, 7.0]), 3.0);
    assert_eq!(v("Dz", &[]), 0.8);
    assert_eq!(v("Rdot", &[]), -0.8, "Rdot = -D·N");
    assert_eq!(v("Px+Py+Pz", &[]), 6.0);
    assert_eq!(v("T", &[]), 5.0);
    assert_eq!(v("S+Ix+Jy+Kz+Tx", &[]), 4.0, "the identity frame");
    let fact = "fact(n) = if(n - 1.5, n*fact(n - 1), 1);";
    assert_eq!(value(fact, "fact(5)", &[], [0.0, 0.0, 1.0]).unwrap().unwrap(), 120.0);
}

#[test]
fn runaway_recursion_and_domain_errors_are_faults() {
    let dir = [0.0, 0.6, 0.8];
    assert_eq!(value("f(x) = f(x + 1);", "f(1)", &[], dir).unwrap(), Err(Fault::Depth));
    assert_eq!(value("a = b + 1; b = a;", "a", &[], dir).unwrap(), Err(Fault::Depth));
    assert_eq!(value("f(x) = if(x, f(x - 1) + f(x - 1), 1);", "f(60)", &[], dir).unwrap(), Err(Fault::Steps));
    assert_eq!(value("", "sqrt(Dz - 1)", &[], dir).unwrap(), Err(Fault::Domain));
    assert_eq!(value("", "1/(Dz - Dz)", &[], dir).unwrap(), Err(Fault::Domain));
    assert_eq!(value("", "arg(3*Dz + .6)", &[1.0], dir).unwrap(), Err(Fault::Argument), "arg(3) of 1");
    assert_eq!(value("", "arg(2)", &[1.0], dir).unwrap(), Err(Fault::Argument));
    // A constant condition links only the branch taken (source.cal's corr with no arguments).
    assert_eq!(value("corr(v) = if(AC - .5, A1*v, v);", "corr(Dz)", &[], dir).unwrap(), Ok(0.8));
}

#[test]
fn errors_name_file_line_and_name() {
    let e = value("a = 1;\n\nb = c + 1;\n", "b", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:3") && e.contains("undefined variable 'c'"), "{e}");
    let e = value("a = 1;\nb = nofunc(a);\n", "b", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:2") && e.contains("undefined function 'nofunc'"), "{e}");
    let e = value("f(x, y) = x;\nb = f(1);\n", "b", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:2") && e.contains("'f' takes 2 arguments"), "{e}");
    let e = value("a = 1;\nb = 1 +;\n", "b", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:2") && e.contains("';'"), "{e}");
    let e = value("a = 1 b = 2;", "a", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:1") && e.contains("';' expected"), "{e}");
    let e = value("\n{ never closed\n a = 1;", "a", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("t.cal:2") && e.contains("comment"), "{e}");
    let e = value("", "sqrt(-1)", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("no finite value"), "{e}");
    let deep = format!("{}1{}", "(".repeat(5000), ")".repeat(5000));
    let e = value("", &deep, &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("nested"), "{e}");
    let long = vec!["Dz"; 5000].join("+");
    let e = value("", &long, &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("deep"), "{e}");
    let chain: String = (0..3000).map(|i| format!("v{i} = v{} + 1;\n", i + 1)).collect::<String>() + "v3000 = Dz;";
    let e = value(&chain, "v0", &[], [0.0, 0.0, 1.0]).unwrap_err();
    assert!(e.contains("nested too deeply"), "{e}");
}

/// RADIANCE data files (data.c): even and uneven points, extrapolation, errors.
#[test]
fn data_file_one_dimension_even_and_uneven() {
    let a = DataArray::parse("1\n0 2 3\n1 3 7\n", "a.dat").unwrap();
    assert_eq!(a.value(&[0.5]), 2.0);
    assert_eq!(a.value(&[1.5]), 5.0);
    // One division past the end: linear; beyond, tapering (data.c's rule).
    assert!((a.value(&[2.5]) - 9.0).abs() < 1e-12);
    let b = DataArray::parse("1\n0 0 3 0 1 4\n1 3 7\n", "b.dat").unwrap();
    assert!((b.value(&[2.5]) - 5.0).abs() < 1e-12);
    let c = DataArray::parse("# RCSid comment\n1 # one dimension\n0 0 3 4 1 0\n7 3 1\n", "c.dat").unwrap();
    assert!((c.value(&[2.5]) - 5.0).abs() < 1e-12);
}

#[test]
fn data_file_two_dimensions_bilinear() {
    // f(x, y) = x + 10 y on a 2 x 3 grid, decreasing x as mkillum writes altitudes.
    let a = DataArray::parse("2\n1 0 2\n0 2 3\n1 11 21 0 10 20\n", "a.dat").unwrap();
    assert!((a.value(&[0.25, 1.5]) - 15.25).abs() < 1e-12);
}

#[test]
fn data_file_errors_name_file_and_line() {
    let e = DataArray::parse("1\n0 1 3\n1 2\n", "s.dat").unwrap_err();
    assert!(e.message.contains("s.dat:2") && e.message.contains("3 points"), "{}", e.message);
    let e = DataArray::parse("1\n0 1 2\n1\n", "s.dat").unwrap_err();
    assert!(e.message.contains("s.dat:2") && e.message.contains("2 points"), "{}", e.message);
    let e = DataArray::parse("9\n", "s.dat").unwrap_err();
    assert!(e.message.contains("s.dat:1"), "{}", e.message);
    let e = DataArray::parse("1\n0 1 2\n1 nan\n", "s.dat").unwrap_err();
    assert!(e.message.contains("s.dat:3") && e.message.contains("nan"), "{}", e.message);
    let e = DataArray::parse("2\n0 1 99999999999\n0 1 99999999999\n1\n", "s.dat").unwrap_err();
    assert!(e.message.contains("s.dat:2"), "{}", e.message);
}

/// The first material's pattern factor for `ctx` in a scene read from `text`.
fn factor(text: &str, ctx: &PatternContext) -> glam::DVec3 {
    let s = common::scene_from_text(text);
    s.materials[0].pattern_factor(ctx)
}

#[test]
fn patterns_in_scene_files() {
    let surface = "p light l 0 0 3 1 1 1\nl sphere s 0 0 4 0 0 0 1\n";
    let up = PatternContext::hit(glam::Vec3::new(0.0, 0.6, 0.8), glam::Vec3::ZERO, glam::Vec3::Z, 1.0);
    let f = factor(&format!("void brightfunc p 2 Dz*A1+A2 . 0 2 2 1\n{surface}"), &up);
    assert!((f - glam::DVec3::splat(2.6)).abs().max_element() < 1e-6, "{f}");
    let f = factor(&format!("void colorfunc p 4 Dx Dy Dz . 0 0\n{surface}"), &up);
    assert!((f - glam::DVec3::new(0.0, 0.6, 0.8)).abs().max_element() < 1e-6, "{f}");
    // -rz 90 turns the pattern's x axis onto the world's y: a ray along world y has Dx = 1.
    let f = factor(&format!("void brightfunc p 4 Dx . -rz 90 0 0\n{surface}"), &up);
    assert!((f.x - 0.6).abs() < 1e-6, "{f}");
    // A computation error leaves the colour unchanged (RADIANCE's "compute error").
    let f = factor(&format!("void brightfunc p 2 sqrt(Dz-1) . 0 0\n{surface}"), &up);
    assert_eq!(f, glam::DVec3::ONE);
    // Two patterns in a chain multiply.
    let f = factor(&format!("void brightfunc a 2 2 . 0 0\na brightfunc p 2 Dz . 0 0\n{surface}"), &up);
    assert!((f.x - 1.6).abs() < 1e-6, "{f}");
}

#[test]
fn pattern_errors_name_the_primitive() {
    let mut s = Scene::new();
    let text = "\nvoid brightfunc p 2 Dz*nothing . 0 0\n";
    let e = solstice::scene::rad::load_rad_text(&mut s, text, "x.rad").unwrap_err();
    assert!(e.message.contains("x.rad:2") && e.message.contains("undefined variable 'nothing'"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(&mut s, "void brightfunc p 2 f no_such_file.cal 0 0\n", "x.rad")
        .unwrap_err();
    assert!(e.message.contains("x.rad:1") && e.message.contains("no_such_file.cal"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(&mut s, "void brightdata p 4 noneg none.dat . Dz 0 0\n", "x.rad")
        .unwrap_err();
    assert!(e.message.contains("cannot find data file 'none.dat'"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(&mut s, "void brightfunc p 4 Dz . -rz x 0 0\n", "x.rad").unwrap_err();
    assert!(e.message.contains("bad transform"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(&mut s, "void brightfunc p 2 A3*Dz . 0 1 1\n", "x.rad").unwrap_err();
    assert!(e.message.contains("x.rad:1") && e.message.contains("beyond the 1 it has"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(&mut s, "void brightfunc p 1 Dz 0 0\n", "x.rad").unwrap_err();
    assert!(e.message.contains("needs at least 2 string arguments"), "{}", e.message);
    let e = solstice::scene::rad::load_rad_text(
        &mut s,
        "void brightfunc p 2 f(1) . 0 0\nvoid brightfunc q 2 g(1) . 0 0\n",
        "x.rad",
    )
    .unwrap_err();
    assert!(e.message.contains("undefined function 'f'"), "{}", e.message);
}

/// A scratch folder for files a test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("solstice-cal-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// mkillum's output names illum.cal; without such a file the built-in one gives il_alth (the
/// squared cosine of the direction light leaves in to the hemisphere's w axis) and il_azih.
#[test]
fn illum_cal_fallback_and_colordata() {
    let dir = scratch("illum");
    // Altitude from 1 down to 0 (as mkillum writes it) x azimuth 0..2π: value = 10*alt + azi.
    std::fs::write(
        dir.join("d.dat"),
        "2\n1 0 3\n0 6.283185307179586 2\n10 16.283185307179586 5 11.283185307179586 0 6.283185307179586\n",
    )
    .unwrap();
    std::fs::write(dir.join("g.dat"), "2\n1 0 2\n0 6.283185307179586 2\n1 1 1 1\n").unwrap();
    let rad = "void brightdata dist 5 noneg d.dat illum.cal il_alth il_azih\n0\n9 1 0 0 0 1 0 0 0 1\n\
               void colordata cdist 9 red green blue d.dat g.dat d.dat illum.cal il_alth il_azih\n0\n9 1 0 0 0 1 0 0 0 1\n\
               dist light l 0 0 3 1 1 1\nl sphere s 0 0 4 0 0 0 1\ncdist light m 0 0 3 1 1 1\nm sphere t 0 0 4 3 0 0 1\n";
    std::fs::write(dir.join("s.rad"), rad).unwrap();
    let mut s = Scene::new();
    s.load(&dir.join("s.rad")).unwrap_or_else(|e| panic!("{}", e.message));
    // Light leaving along `leave` is met by a ray travelling the other way: il_alth = 0.8² and
    // il_azih = 2π (the azimuth 0 turned to 2π, as illum.cal's norm_rad does).
    let leave = glam::DVec3::new(0.6, 0.0, 0.8);
    let ctx = PatternContext::hit((-leave).as_vec3(), glam::Vec3::ZERO, glam::Vec3::Z, 1.0);
    let (alt, azi) = (0.64f64, std::f64::consts::TAU);
    let expected = 10.0 * alt + azi;
    let f = s.materials[0].pattern_factor(&ctx);
    assert!((f.x - expected).abs() < 1e-5, "{f} vs {expected}");
    let c = s.materials[1].pattern_factor(&ctx);
    assert!((c.x - expected).abs() < 1e-5 && (c.y - 1.0).abs() < 1e-6 && (c.z - expected).abs() < 1e-5, "{c}");
    std::fs::remove_dir_all(&dir).ok();
}

fn sensors(file: &str) -> Vec<solstice::trace::sensors::Sensor> {
    common::sensor_points(&data().join(file))
}

/// Per sensor: mean and standard error of a reference file's lines.
fn reference(file: &str) -> Vec<(f64, f64)> {
    std::fs::read_to_string(data().join(file))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let runs: Vec<f64> = l.split_whitespace().map(|v| v.parse().unwrap()).collect();
            if runs.len() == 1 { (runs[0], 0.0) } else { common::mean_se(&runs) }
        })
        .collect()
}

/// Within 3 % of rtrace or 3 combined standard errors, every sensor.
fn compare(scene: &Scene, sensors_file: &str, reference_file: &str, target: f64) {
    let prep = PreparedScene::new(scene);
    let refs = reference(reference_file);
    let sensors = sensors(sensors_file);
    assert_eq!(refs.len(), sensors.len());
    let results = common::run(&prep, &sensors, &common::options(11, target));
    let mut failures = Vec::new();
    for (i, (r, (m, se))) in results.iter().zip(&refs).enumerate() {
        let rel = r.lux / m - 1.0;
        let sigma = (r.std_error_lux.powi(2) + se.powi(2)).sqrt();
        eprintln!(
            "sensor {i}: solstice {:.1} ± {:.1}, rtrace {m:.1} ± {se:.1}: {:+.2} % (z {:+.1})",
            r.lux,
            r.std_error_lux,
            100.0 * rel,
            (r.lux - m) / sigma
        );
        assert!(r.std_error_lux < 0.01 * r.lux, "sensor {i}: estimate too noisy for a 3 % test");
        if rel.abs() > 0.03 && (r.lux - m).abs() > 3.0 * sigma {
            failures.push(format!("sensor {i}: {:.1} lux vs rtrace {m:.1} ({:+.2} %)", r.lux, 100.0 * rel));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn ring_sky_brightfunc_against_rtrace() {
    let mut scene = Scene::new();
    scene.load(&data().join("room.rad")).unwrap();
    scene.load(&data().join("ringsky.rad")).unwrap();
    compare(&scene, "ring_sensors.pts", "ring_reference.txt", 0.004);
}

#[test]
fn lamp_brightdata_against_rtrace() {
    let mut scene = Scene::new();
    scene.load(&data().join("lamp.rad")).unwrap_or_else(|e| panic!("{}", e.message));
    compare(&scene, "lamp_sensors.pts", "lamp_reference.txt", 0.004);
}

/// The ring expression's cost per evaluation (ns), printed for BENCHMARKS: not a test of speed.
/// `cargo test --release --test integration cal::ring_expression_speed -- --ignored --nocapture`
#[test]
#[ignore]
fn ring_expression_speed() {
    let s = common::scene_from_text(
        "void brightfunc r 2 if(Dz-.75,1,.5+.5*cos(40*(acos(Dz)-acos(.75)))) . 0 0\nr light l 0 0 3 1 1 1\nl sphere s 0 0 4 0 0 0 1\n",
    );
    let m = &s.materials[0];
    let n = 10_000_000;
    let t = std::time::Instant::now();
    let mut sum = 0.0;
    for i in 0..n {
        let z = (i % 1000) as f32 / 1000.0;
        let ctx =
            PatternContext::hit(glam::Vec3::new((1.0 - z * z).sqrt(), 0.0, z), glam::Vec3::ZERO, glam::Vec3::Z, 1.0);
        sum += m.pattern_factor(&ctx).x;
    }
    let ns = t.elapsed().as_secs_f64() * 1e9 / n as f64;
    eprintln!("ring expression: {ns:.1} ns per evaluation (pattern_factor, checksum {sum:.3})");
}
