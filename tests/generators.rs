//! `!xform`, `!genbox` and `!genprism` evaluated natively, against RADIANCE 6.0a's own tools.
//!
//! Stored references (tests/data/generators/*.ref.rad, made by make_reference.sh from cases.txt)
//! always run: genbox and genprism must give byte-identical text, xform (and pipelines into xform)
//! the same primitives with the same printed numbers (comments aside). With RADIANCE (SOLSTICE_RADIANCE, as radiance_interop.rs)
//! the tools are also run live on the same cases; without it that part is skipped with a message.

use crate::common;

use glam::DVec3;
use solstice::scene::xform::{Expander, MAX_DEPTH};
use solstice::scene::{Scene, rad};
use solstice::trace::integrator::PreparedScene;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/generators"))
}

/// The pyradiance package directory (bin/ and lib/), or None to skip.
fn radiance() -> Option<PathBuf> {
    let dir = std::env::var("SOLSTICE_RADIANCE").map(PathBuf::from).unwrap_or_else(|_| {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.venv/lib/python3.11/site-packages/pyradiance"))
    });
    if dir.join("bin/xform").exists() {
        return Some(dir);
    }
    if std::env::var("SOLSTICE_REQUIRE_RADIANCE").as_deref() == Ok("1") {
        panic!("RADIANCE not found at {} (SOLSTICE_REQUIRE_RADIANCE=1)", dir.display());
    }
    eprintln!("skipping the live RADIANCE comparison: RADIANCE (pyradiance) not installed; ./test.sh installs it");
    None
}

/// (name, command) from cases.txt.
fn cases() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(data_dir().join("cases.txt")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (n, c) = l.split_once('\t').expect("NAME<TAB>COMMAND");
            (n.to_string(), c.to_string())
        })
        .collect()
}

fn native(command: &str) -> String {
    Expander::new().command(command, &data_dir()).unwrap_or_else(|e| panic!("native '{command}' failed: {}", e.message))
}

/// The primitives' words, comments dropped: what a scene reader sees.
fn words(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .flat_map(|l| l.split_whitespace().map(str::to_string).collect::<Vec<_>>())
        .collect()
}

/// Compare a native output with RADIANCE's: byte-identical for the generators, same words for xform.
fn compare(name: &str, command: &str, ours: &str, theirs: &str) -> Option<String> {
    if command.starts_with("xform") || command.contains("| xform") {
        let (a, b) = (words(ours), words(theirs));
        if a == b {
            return None;
        }
        let at = a.iter().zip(&b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
        Some(format!(
            "{name} ({command}): words differ at {at} of {}/{}: ours {:?}, RADIANCE {:?}",
            a.len(),
            b.len(),
            &a[at.saturating_sub(4)..(at + 4).min(a.len())],
            &b[at.saturating_sub(4)..(at + 4).min(b.len())]
        ))
    } else if ours != theirs {
        let line = ours.lines().zip(theirs.lines()).position(|(x, y)| x != y);
        Some(format!(
            "{name} ({command}): text differs at line {line:?}: ours {:?}, RADIANCE {:?}",
            line.and_then(|l| ours.lines().nth(l)),
            line.and_then(|l| theirs.lines().nth(l))
        ))
    } else {
        None
    }
}

#[test]
fn native_output_equals_stored_radiance_references() {
    let mut failures = Vec::new();
    let all = cases();
    assert!(all.len() >= 25, "cases.txt lists {} cases", all.len());
    for (name, command) in &all {
        let reference = std::fs::read_to_string(data_dir().join(format!("{name}.ref.rad"))).unwrap();
        let ours = native(command);
        failures.extend(compare(name, command, &ours, &reference));
        // What the reader makes of it: the native text must load (with the materials it names).
        let mut s = Scene::new();
        let mats = "void plastic mat 0 0 5 .5 .5 .5 0 0\nvoid plastic m2 0 0 5 .5 .5 .5 0 0\n\
                    void plastic red 0 0 5 .5 .1 .1 0 0\nvoid plastic wall 0 0 5 .5 .5 .5 0 0\n\
                    void glass glass_m 0 0 3 .8 .8 .8\nvoid light lamp 0 0 3 10 10 10\n";
        if !ours.contains("brightfunc") {
            rad::load_rad_text(&mut s, &format!("{mats}{ours}"), name)
                .unwrap_or_else(|e| panic!("{name}: native output does not load: {}", e.message));
            assert!(s.triangle_count() > 0, "{name}");
        }
    }
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn native_output_equals_live_radiance() {
    let Some(rad) = radiance() else { return };
    let path = format!("{}:{}", rad.join("bin").display(), std::env::var("PATH").unwrap_or_default());
    let mut failures = Vec::new();
    for (name, command) in cases() {
        let shell = if command.starts_with("xform -c ") { format!("{command} | xform -e") } else { command.clone() };
        let out = Command::new("sh")
            .arg("-c")
            .arg(&shell)
            .current_dir(data_dir())
            .env("PATH", &path)
            .env("RAYPATH", format!(".:{}", rad.join("lib").display()))
            .output()
            .unwrap();
        assert!(out.status.success(), "{shell}: {}", String::from_utf8_lossy(&out.stderr));
        let theirs = String::from_utf8_lossy(&out.stdout);
        failures.extend(compare(&name, &command, &native(&command), &theirs));
    }
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("solstice_gen_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load(path: &Path) -> Result<Scene, String> {
    let mut s = Scene::new();
    rad::load_rad_file(&mut s, path).map_err(|e| e.message)?;
    Ok(s)
}

/// World-space triangles of a scene.
fn triangles(s: &Scene) -> Vec<[DVec3; 3]> {
    let mut out = Vec::new();
    for m in &s.meshes {
        for t in &m.triangles {
            out.push(t.map(|i| m.transform.transform_point3(m.local_origin + m.positions[i as usize].as_dvec3())));
        }
    }
    out
}

#[test]
fn xform_array_of_a_box_file_gives_the_boxes_triangles() {
    let d = temp_dir("array");
    std::fs::write(d.join("box.rad"), "!genbox m b 1 1 1\n").unwrap();
    std::fs::create_dir_all(d.join("sub")).unwrap();
    // A file in a subfolder naming box.rad relative to itself, as xform resolves it.
    std::fs::write(d.join("sub/two.rad"), "!xform -mx -a 2 -t -2 0 0 ../box.rad\n").unwrap();
    std::fs::write(
        d.join("main.rad"),
        "void plastic m 0 0 5 .5 .5 .5 0 0\n!xform -a 3 -t 2 0 0 box.rad\n!xform -t 0 5 0 sub/two.rad\n",
    )
    .unwrap();
    let s = load(&d.join("main.rad")).unwrap();
    let tris = triangles(&s);
    assert_eq!(tris.len(), 5 * 12, "5 boxes of 6 quads");
    let (lo, hi) = s.bounds().unwrap();
    assert!((lo - DVec3::new(-3.0, 0.0, 0.0)).length() < 1e-6 && (hi - DVec3::new(5.0, 6.0, 1.0)).length() < 1e-6);
    // Every face faces away from its box's centre, mirrored copies included (xform reverses them).
    let centres = [[0.5, 0.5], [2.5, 0.5], [4.5, 0.5], [-0.5, 5.5], [-2.5, 5.5]];
    for t in &tris {
        let c = (t[0] + t[1] + t[2]) / 3.0;
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let b = centres.iter().find(|b| (c.x - b[0]).abs() <= 0.5 + 1e-9 && (c.y - b[1]).abs() <= 0.5 + 1e-9).unwrap();
        let out = c - DVec3::new(b[0], b[1], 0.5);
        assert!(n.dot(out) > 0.0, "triangle {t:?} faces inward");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn transformed_scene_sensors_equal_radiance_pretransformed_scene() {
    let dir = data_dir();
    let scene = |file: &str| {
        let mut s = Scene::new();
        s.load(&dir.join("materials.rad")).unwrap();
        s.load(&dir.join(file)).unwrap_or_else(|e| panic!("{file}: {}", e.message));
        s
    };
    let ours = scene("sensor_scene.rad");
    let theirs = scene("room_xformed.ref.rad");
    assert_eq!(ours.triangle_count(), theirs.triangle_count());
    assert_eq!(triangles(&ours), triangles(&theirs), "the same triangles, bit for bit");
    // room.rad's centre (2, 1.5) after -rz 30 -t 1 2 0 -mx.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let centre = |x: f64, y: f64| [-(x * c - y * s + 1.0), x * s + y * c + 2.0];
    let sensors: Vec<_> = [(2.0, 1.5), (1.0, 1.0), (3.0, 2.0), (0.5, 2.5)]
        .iter()
        .flat_map(|&(x, y)| {
            let p = centre(x, y);
            [common::sensor([p[0], p[1], 0.8], [0.0, 0.0, 1.0]), common::sensor([p[0], p[1], 1.5], [0.0, 0.0, -1.0])]
        })
        .collect();
    let o = common::options(7, 0.05);
    let a = common::run(&PreparedScene::new(&ours), &sensors, &o);
    let b = common::run(&PreparedScene::new(&theirs), &sensors, &o);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(x.lux > 0.0, "sensor {i} is dark");
        assert_eq!(x.lux, y.lux, "sensor {i}");
    }
}

fn load_err(path: &Path) -> String {
    match load(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(m) => m,
    }
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message lacks '{p}': {msg}");
    }
}

#[test]
fn deep_nesting_huge_arrays_and_cycles_are_refused() {
    let d = temp_dir("refuse");
    std::fs::write(d.join("box.rad"), "!genbox m b 1 1 1\n").unwrap();
    let mat = "void plastic m 0 0 5 .5 .5 .5 0 0\n";
    // A chain of files, each xforming the next, deeper than the limit.
    let n = MAX_DEPTH + 10;
    for i in 0..n {
        std::fs::write(d.join(format!("d{i}.rad")), format!("# level {i}\n!xform -t 0 0 1 d{}.rad\n", i + 1)).unwrap();
    }
    std::fs::write(d.join(format!("d{n}.rad")), "!genbox m b 1 1 1\n").unwrap();
    std::fs::write(d.join("deep.rad"), format!("{mat}!xform -t 1 0 0 d0.rad\n")).unwrap();
    let t = std::time::Instant::now();
    let e = load_err(&d.join("deep.rad"));
    has(&e, &["deep.rad:2", &format!("d{}.rad:2", MAX_DEPTH - 1), "nested more than 64 levels"]);
    assert!(e.len() < 1000, "one location per end, not a chain of 64: {e}");
    // A chain just within the limit loads.
    std::fs::write(d.join("ok.rad"), format!("{mat}!xform -t 1 0 0 d{}.rad\n", n - (MAX_DEPTH - 2))).unwrap();
    assert_eq!(load(&d.join("ok.rad")).unwrap().triangle_count(), 12);

    std::fs::write(d.join("huge.rad"), format!("{mat}\n!xform -a 1000000 -t 1 0 0 box.rad\n")).unwrap();
    has(&load_err(&d.join("huge.rad")), &["huge.rad:3", "-a 1000000", "refused"]);
    std::fs::write(d.join("product.rad"), format!("{mat}!xform -a 1000 -t 1 0 0 -a 1000 -t 0 1 0 box.rad\n")).unwrap();
    has(&load_err(&d.join("product.rad")), &["product.rad:2", "1000000 copies", "refused"]);
    // Arrays within the bound whose copies add up to too many primitives.
    std::fs::write(d.join("many.rad"), "!xform -a 100 -t 0 0 2 box.rad\n").unwrap();
    std::fs::write(d.join("total.rad"), format!("{mat}!xform -a 5000 -t 2 0 0 many.rad\n")).unwrap();
    has(&load_err(&d.join("total.rad")), &["total.rad:2", "box.rad:1", "more than 1000000 primitives"]);

    std::fs::write(d.join("a.rad"), format!("{mat}!xform -t 1 0 0 b.rad\n")).unwrap();
    std::fs::write(d.join("b.rad"), "\n!xform -t 0 1 0 a.rad\n").unwrap();
    has(&load_err(&d.join("a.rad")), &["a.rad:2", "b.rad:2", "cyclic file inclusion", "a.rad -> "]);
    std::fs::write(d.join("self.rad"), format!("{mat}!xform -s 2 self.rad\n")).unwrap();
    has(&load_err(&d.join("self.rad")), &["self.rad:2", "cyclic"]);
    assert!(t.elapsed().as_secs() < 60, "refusals took {:?}", t.elapsed());

    // Bad arguments and unsupported forms name their line.
    for (text, parts) in [
        ("!xform -t 1 0 box.rad\n", &["bad.rad:2", "command line error"][..]),
        ("!xform -t 1 0 0\n", &["bad.rad:2", "standard input"]),
        ("!xform -t 1 0 0 missing.rad\n", &["bad.rad:2", "missing.rad"]),
        ("!genbox m b 1 0 1\n", &["bad.rad:2", "genbox", "positive"]),
        ("!genbox m b 1 1 1 -r .1 -i\n", &["bad.rad:2", "-r with -i"]),
        ("!genprism m p 2 0 0 1 0\n", &["bad.rad:2", "not enough vertices"]),
        ("!genbox m b 1 1 1 > box.rad\n", &["bad.rad:2", "shell syntax '>'"]),
        ("!genbox m b 1 1 1 | rtrace -h\n", &["bad.rad:2", "pipeline stage 2 'rtrace -h'", "only xform"]),
        ("!genbox m b 1 1 1 | xform -t 1 0 0 box.rad\n", &["bad.rad:2", "stage 2", "'box.rad'", "piped input"]),
        ("!genbox m b 1 1 1 | xform -t 1 0 | xform -s 2\n", &["bad.rad:2", "stage 2", "command line error"]),
        ("!genbox m b 1 1 1 |\n", &["bad.rad:2", "empty pipeline stage"]),
        ("!genrev m r 'sin(t)' 'cos(t)' 8\n", &["bad.rad:2", "!genrev", "not supported"]),
    ] {
        std::fs::write(d.join("bad.rad"), format!("{mat}{text}")).unwrap();
        has(&load_err(&d.join("bad.rad")), parts);
    }
    let _ = std::fs::remove_dir_all(&d);
}
