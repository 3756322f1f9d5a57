//! Bad input gives an error that says where (file and line, or the argument) and what is wrong.

use solstice::ErrorKind;
use solstice::points::parse_points;
use solstice::scene::{Scene, rad};
use std::path::PathBuf;

fn rad_err(text: &str) -> solstice::Error {
    let mut s = Scene::new();
    match rad::load_rad_text(&mut s, text, "bad.rad") {
        Ok(()) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Assert the message contains every fragment (case-sensitive), showing the message on failure.
fn has(e: &solstice::Error, parts: &[&str]) {
    for p in parts {
        assert!(e.message.contains(p), "message {:?} lacks {:?}", e.message, p);
    }
}

const MAT: &str = "void plastic white\n0\n0\n5 .5 .5 .5 0 0\n";

#[test]
fn unknown_modifier() {
    let e = rad_err(&format!("{MAT}\n\nnope polygon p\n0\n0\n9 0 0 0 1 0 0 0 1 0\n"));
    has(&e, &["bad.rad:7", "unknown modifier 'nope'", "polygon 'p'"]);
}

#[test]
fn wrong_argument_counts() {
    let e = rad_err("void plastic w\n0\n0\n4 .5 .5 .5 0\n");
    has(&e, &["bad.rad:1", "plastic 'w'", "5 real arguments", "got 4"]);
    let e = rad_err(&format!("{MAT}white sphere ball\n0\n0\n3 0 0 0\n"));
    has(&e, &["bad.rad:5", "sphere 'ball'", "4 real arguments", "got 3"]);
    let e = rad_err(&format!("{MAT}white polygon tri\n0\n0\n8 0 0 0 1 0 0 0 1\n"));
    has(&e, &["bad.rad:5", "polygon 'tri'", "got 8"]);
    let e = rad_err("void trans t\n0\n0\n5 .5 .5 .5 0 0\n");
    has(&e, &["bad.rad:1", "trans 't'", "7 real arguments"]);
    let e = rad_err("void glow g\n0\n0\n3 1 1 1\n");
    has(&e, &["bad.rad:1", "glow 'g'", "4 real arguments"]);
}

#[test]
fn non_numbers_nan_and_inf() {
    let e = rad_err("void plastic w\n0\n0\n5 .5 .5 abc 0 0\n");
    has(&e, &["bad.rad:4", "plastic 'w'", "'abc' is not a real number"]);
    let e = rad_err("\nvoid plastic w\n0\n0\n5 .5 .5 nan 0 0\n");
    has(&e, &["bad.rad:5", "plastic 'w'", "nan"]);
    let e = rad_err(&format!("{MAT}white sphere s\n0\n0\n4 0 0 inf 1\n"));
    has(&e, &["bad.rad:8", "sphere 's'", "inf"]);
    let e = rad_err("void plastic w\nx\n0\n5 .5 .5 .5 0 0\n");
    has(&e, &["bad.rad:2", "'x'", "number of string arguments"]);
}

#[test]
fn truncated_primitive() {
    let e = rad_err(&format!("{MAT}white polygon p\n0\n0\n12 0 0 0 1 0 0 1 1"));
    has(&e, &["bad.rad:5", "polygon 'p'", "file ends inside its real arguments"]);
    let e = rad_err(&format!("{MAT}white polygon"));
    has(&e, &["bad.rad:5", "unexpected end of file", "polygon"]);
    let e = rad_err(&format!("{MAT}white"));
    has(&e, &["bad.rad:5", "unexpected end of file", "'white'"]);
}

#[test]
fn unknown_type() {
    let e = rad_err(&format!("{MAT}white blob b\n0\n0\n0\n"));
    has(&e, &["bad.rad:5", "unknown primitive type 'blob'"]);
    assert_eq!(e.kind, ErrorKind::Parse);
}

#[test]
fn unsupported_features_are_errors_not_silently_ignored() {
    let e = rad_err("# a comment\n!genrev m r 0 0 1 8\n");
    has(&e, &["bad.rad:2", "!genrev", "not supported"]);
    assert_eq!(e.kind, ErrorKind::Unsupported);
    let e = rad_err(&format!("{MAT}white instance chair\n1 chair.oct\n0\n0\n"));
    has(&e, &["bad.rad:5", "instance 'chair'", "not supported"]);
    assert_eq!(e.kind, ErrorKind::Unsupported);
    let e = rad_err("void texfunc wave\n4 dx dy dz wave.cal\n0\n0\n");
    has(&e, &["bad.rad:1", "texfunc 'wave'", "not supported"]);
    assert_eq!(e.kind, ErrorKind::Unsupported);
}

#[test]
fn bad_sky_command_names_the_line() {
    let e = rad_err("\n!gensky 13 45 12 -c\n");
    has(&e, &["bad.rad:2"]);
}

#[test]
fn missing_rad_file_names_the_path() {
    let mut s = Scene::new();
    let p = PathBuf::from("/nonexistent/dir/scene.rad");
    let e = s.load(&p).unwrap_err();
    has(&e, &["/nonexistent/dir/scene.rad"]);
    assert_eq!(e.kind, ErrorKind::Io);
}

/// Write `text` to a fresh file in a per-test temporary directory and return its path.
fn temp_file(test: &str, name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("solstice-input-errors-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn obj_missing_file() {
    let mut s = Scene::new();
    let e = s.load(&PathBuf::from("/nonexistent/model.obj")).unwrap_err();
    has(&e, &["/nonexistent/model.obj", "cannot read"]);
    assert_eq!(e.kind, ErrorKind::Io);
}

#[test]
fn obj_usemtl_without_material() {
    let p = temp_file("usemtl", "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl mystery\nf 1 2 3\n");
    let mut s = Scene::new();
    let e = s.load(&p).unwrap_err();
    has(&e, &[&p.display().to_string(), "mystery"]);
    // With the RADIANCE material loaded first (the obj2rad convention) the same file loads.
    let mut s = Scene::new();
    rad::load_rad_text(&mut s, "void plastic mystery\n0\n0\n5 .5 .5 .5 0 0\n", "m.rad").unwrap();
    s.load(&p).unwrap();
    assert_eq!(s.triangle_count(), 1);
}

#[test]
fn obj_faces_without_usemtl() {
    let p = temp_file("nomtl", "n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let mut s = Scene::new();
    let e = s.load(&p).unwrap_err();
    has(&e, &[&p.display().to_string(), "usemtl"]);
}

#[test]
fn obj_bad_vertex() {
    let p = temp_file("badv", "v.obj", "# model\nv 0 0 0\nv 1 zero 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
    let mut s = Scene::new();
    let e = s.load(&p).unwrap_err();
    has(&e, &[&format!("{}:3", p.display()), "'zero'"]);
    let p = temp_file("shortv", "v.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
    let e = Scene::new().load(&p).unwrap_err();
    has(&e, &[&format!("{}:2", p.display()), "3 coordinates"]);
    let p = temp_file("nanv", "v.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nusemtl m\nf 1 2 3\n");
    let e = Scene::new().load(&p).unwrap_err();
    has(&e, &[&format!("{}:3", p.display()), "nan"]);
}

#[test]
fn obj_degenerate_triangles_dropped_and_counted() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nusemtl m\nf 1 2 3\nf 1 2 4\nf 1 1 3\n";
    let p = temp_file("degen", "d.obj", text);
    let mut s = Scene::new();
    rad::load_rad_text(&mut s, "void plastic m\n0\n0\n5 .5 .5 .5 0 0\n", "m.rad").unwrap();
    s.load(&p).unwrap();
    assert_eq!(s.triangle_count(), 1);
    assert!(s.warnings.iter().any(|w| w.contains("2 degenerate")), "warnings: {:?}", s.warnings);
}

#[test]
fn rad_degenerate_polygons_dropped_and_counted() {
    let text = format!(
        "{MAT}white polygon ok\n0\n0\n9 0 0 0 1 0 0 0 1 0\nwhite polygon line\n0\n0\n9 0 0 0 1 0 0 2 0 0\nwhite polygon dot\n0\n0\n9 1 1 1 1 1 1 1 1 1\n"
    );
    let mut s = Scene::new();
    rad::load_rad_text(&mut s, &text, "d.rad").unwrap();
    assert_eq!(s.triangle_count(), 1);
    assert!(s.warnings.iter().any(|w| w.contains("degenerate")), "warnings: {:?}", s.warnings);
    assert!(
        s.warnings.iter().any(|w| w.contains("line") || w.contains("dot")),
        "the dropped polygons are named: {:?}",
        s.warnings
    );
}

#[test]
fn points_wrong_field_count() {
    let e = parse_points("0 0 0 0 0 1\n1 2 3 0 0\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:2", "6 numbers", "got 5"]);
    let e = parse_points("# header\n\n0 0 0 0 0 1 7\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:3", "got 7"]);
}

#[test]
fn points_zero_direction() {
    let e = parse_points("0 0 0 0 0 1\n0 0 0 0 0 0\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:2", "direction is zero"]);
}

#[test]
fn points_non_numbers_nan_inf() {
    let e = parse_points("0 0 0 0 0 1\n0 0 x 0 0 1\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:2", "'x'"]);
    let e = parse_points("0 0 NaN 0 0 1\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:1", "NaN", "finite"]);
    let e = parse_points("0 0 0 0 0 1\n\n0 0 0 inf 0 1\n", "grid.pts").unwrap_err();
    has(&e, &["grid.pts:3", "inf"]);
}

#[test]
fn sensors_validated_by_compute_sensors() {
    use glam::DVec3;
    use solstice::trace::integrator::PreparedScene;
    use solstice::trace::sensors::{Sensor, SensorOptions, compute_sensors};
    let prep = PreparedScene::new(&Scene::new());
    let bad = [
        Sensor { position: DVec3::ZERO, direction: DVec3::Z },
        Sensor { position: DVec3::new(f64::NAN, 0.0, 0.0), direction: DVec3::Z },
    ];
    let e = compute_sensors(&prep, &bad, &SensorOptions::default()).unwrap_err();
    has(&e, &["sensor 2"]);
}

#[test]
fn illum_arguments_and_alternate() {
    let glass = "void glass g\n0\n0\n3 .9 .9 .9\n";
    let e = rad_err(&format!("{glass}void illum ill\n1 g\n0\n4 1 1 1 0\n"));
    has(&e, &["bad.rad:5", "illum 'ill'", "3 real arguments", "got 4"]);
    let e = rad_err(&format!("{glass}void illum ill\n2 g g\n0\n3 1 1 1\n"));
    has(&e, &["bad.rad:5", "illum 'ill'", "at most one string argument"]);
    let e = rad_err(&format!("{glass}\nvoid illum ill\n1 nothere\n0\n3 1 1 1\n"));
    has(&e, &["bad.rad:6", "illum 'ill'", "unknown alternate material 'nothere'"]);
    let e = rad_err("void light l\n0\n0\n3 1 1 1\nvoid illum ill\n1 l\n0\n3 1 1 1\n");
    has(&e, &["bad.rad:5", "illum 'ill'", "alternate material 'l' must be plastic, metal, trans or glass"]);
    assert_eq!(e.kind, ErrorKind::Unsupported);
    // RADIANCE's source.c makes no source of a cone, and no distant illum here.
    let e = rad_err(&format!("{glass}void illum ill\n1 g\n0\n3 1 1 1\nill cylinder c\n0\n0\n7 0 0 0 0 0 1 .5\n"));
    has(&e, &["bad.rad:9", "cylinder 'c'", "illum 'ill' on a cylinder"]);
    let e = rad_err("void illum ill\n0\n0\n3 1 1 1\nill source s\n0\n0\n4 0 0 1 5\n");
    has(&e, &["bad.rad:5", "source 's'", "illum on a distant source"]);
    // Accepted: no string argument (alternate `void`), `void`, a glass alternate.
    let mut s = Scene::new();
    rad::load_rad_text(
        &mut s,
        &format!(
            "{glass}void illum a\n0\n0\n3 1 1 1\nvoid illum b\n1 void\n0\n3 1 1 1\nvoid illum c\n1 g\n0\n3 1 1 1\n\
             a polygon p 0 0 9 0 0 0 1 0 0 0 1 0\nb sphere q 0 0 4 0 0 0 1\nc ring r 0 0 8 0 0 0 0 0 1 0 1\n"
        ),
        "ok.rad",
    )
    .unwrap();
    assert_eq!(s.meshes.len(), 3);
}
