//! Honeybee model folders (`--honeybee DIR --grid NAME`, src/scene/honeybee.rs) on the shoebox
//! that tests/data/honeybee/make_model.py builds with honeybee-radiance and translates with its
//! `model_to_rad_folder` (the folder is committed, so these tests need no Honeybee install):
//! * the folder gives the files `honeybee-radiance octree from-folder` gives oconv;
//! * `solstice sensors`/`annual`/`render` through the folder print what the same files given one
//!   by one print, bit for bit;
//! * sensor illuminance agrees with rtrace on Honeybee's own octree (tests/data/honeybee/README.md);
//! * a missing folder, an unknown grid or view and broken JSON are errors that name them.

use solstice::scene::Scene;
use solstice::scene::honeybee::HoneybeeFolder;
use solstice::trace::integrator::PreparedScene;
use solstice::trace::sensors::{SensorOptions, compute_sensors};
use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/honeybee")
}

fn model() -> PathBuf {
    data().join("model")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("solstice-honeybee-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_solstice")).args(args).output().expect("run solstice")
}

fn solstice(args: &[&str]) -> String {
    solstice_in(Path::new("."), args)
}

/// Run in `dir` (for relative file names as a user types them).
fn solstice_in(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_solstice")).args(args).current_dir(dir).output().expect("run solstice");
    assert!(out.status.success(), "solstice {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The message of a run that must fail (exit status 2, nothing on standard output).
fn failure(args: &[&str]) -> String {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "solstice {args:?} should fail: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The folder's scene files relative to tests/data/honeybee, as the command line takes them.
fn folder_files() -> Vec<String> {
    let folder = HoneybeeFolder::open(&model()).unwrap_or_else(|e| panic!("{}", e.message));
    folder.scene_files.iter().map(|p| p.strip_prefix(data()).unwrap().display().to_string()).collect()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Honeybee's listing (`octree from-folder --dry-run`, saved by make_model.py) and Solstice's:
/// the same files, folder by folder in the same order (within a folder Honeybee takes the
/// directory's order, Solstice name order), each modifier file just before its geometry.
#[test]
fn folder_gives_the_files_honeybee_gives_oconv() {
    let dry = std::fs::read_to_string(data().join("octree_from_folder.txt")).unwrap();
    let honeybee: Vec<String> =
        dry.split_whitespace().skip_while(|w| !w.starts_with("model/")).map(String::from).collect();
    let ours = folder_files();
    let by_folder = |files: &[String]| {
        let mut groups: Vec<(String, Vec<String>)> = Vec::new();
        for f in files {
            let dir = Path::new(f).parent().unwrap().display().to_string();
            match groups.last_mut() {
                Some((d, list)) if *d == dir => list.push(f.clone()),
                _ => groups.push((dir, vec![f.clone()])),
            }
        }
        for (_, list) in &mut groups {
            list.sort();
        }
        groups
    };
    assert_eq!(by_folder(&ours), by_folder(&honeybee), "ours {ours:?}\nHoneybee's {honeybee:?}");
    for pair in ours.chunks(2).take_while(|p| p[0].ends_with(".mat")) {
        assert_eq!(pair[0].trim_end_matches(".mat"), pair[1].trim_end_matches(".rad"), "{ours:?}");
    }
    // The dynamic aperture group is in its black state, as in Honeybee's static octree.
    assert_eq!(ours.last().map(String::as_str), Some("model/aperture_group/EastPane..black.rad"));
    assert_eq!(ours.len(), 7, "{ours:?}");
}

/// `--honeybee model --grid Office` and the same files one by one with `--points`: the same
/// numbers, bit for bit, with the same seed (and a different seed changes them, so the
/// comparison can fail).
#[test]
fn sensors_through_the_folder_equal_the_files_one_by_one() {
    let dir = data();
    let solstice = |args: &[&str]| solstice_in(&dir, args);
    let common = ["--seed", "7", "--target-error", "0.05", "--threads", "2", "sky_clear.rad"];
    let via_folder = solstice(&[&["sensors", "--honeybee", "model", "--grid", "Office"][..], &common].concat());
    let files = folder_files();
    let mut args: Vec<&str> = vec!["sensors", "--points", "model/grid/Office.pts"];
    args.extend(files.iter().map(String::as_str));
    let one_by_one = solstice(&[&args[..], &common].concat());
    assert_eq!(via_folder.lines().count(), 24);
    assert_eq!(via_folder, one_by_one);
    let lux: Vec<f64> = via_folder.lines().map(|l| l.parse().unwrap()).collect();
    assert!(lux.iter().all(|&v| v > 20.0), "{lux:?}");
    let other_seed = solstice(&["sensors", "--honeybee", "model", "--grid", "Office", "--seed", "8", "sky_clear.rad"]);
    assert_ne!(via_folder, other_seed);
    // The folder path may also be the one given to model-to-rad-folder (holding model/).
    let parent = solstice(&[&["sensors", "--honeybee", ".", "--grid", "Office"][..], &common].concat());
    assert_eq!(parent, via_folder);
}

/// `--state EastPane=1` puts the dynamic aperture group's state 1 (its dark glass) in the scene
/// instead of its black file: the folder's files one by one with that swap give the same numbers,
/// bit for bit; the state's identifier gives the same; its clear state 0 lets in more light than
/// the dark one, which lets in more than black; unknown states and groups are errors naming what
/// exists.
#[test]
fn dynamic_group_in_a_chosen_state() {
    let dir = data();
    let solstice = |args: &[&str]| solstice_in(&dir, args);
    let common = ["--seed", "7", "--target-error", "0.05", "--threads", "2", "sky_clear.rad"];
    let folder = |state: &[&str]| {
        solstice(&[&["sensors", "--honeybee", "model", "--grid", "Office"][..], state, &common].concat())
    };
    let dark = folder(&["--state", "EastPane=1"]);
    assert_eq!(folder(&["--state", "EastPane=1_EastPane"]), dark);
    let files: Vec<String> = folder_files()
        .into_iter()
        .map(|f| {
            if f.ends_with("EastPane..black.rad") { "model/aperture_group/EastPane..default..1.rad".into() } else { f }
        })
        .collect();
    assert!(files.iter().any(|f| f.ends_with("default..1.rad")), "{files:?}");
    let mut args: Vec<&str> = vec!["sensors", "--points", "model/grid/Office.pts"];
    args.extend(files.iter().map(String::as_str));
    assert_eq!(solstice(&[&args[..], &common].concat()), dark);
    // Mean lux (24 sensors at 5 %: about 1 % noise): measured black 3166, dark 4041, clear 6829.
    let mean = |t: &str| t.lines().map(|l| l.parse::<f64>().unwrap()).sum::<f64>() / 24.0;
    let (black, dark, clear) = (mean(&folder(&[])), mean(&dark), mean(&folder(&["--state", "EastPane=0"])));
    assert!(clear > 1.3 * dark && dark > 1.1 * black, "black {black:.0}, dark {dark:.0}, clear {clear:.0} lx");

    let m = model().display().to_string();
    let sky = data().join("sky_clear.rad").display().to_string();
    let msg = failure(&["sensors", "--honeybee", &m, "--grid", "Office", "--state", "EastPane=2", &sky]);
    assert!(msg.contains("--state EastPane=2") && msg.contains("the states 0 (0_EastPane), 1 (1_EastPane)"), "{msg}");
    let msg = failure(&["sensors", "--honeybee", &m, "--grid", "Office", "--state", "West=0", &sky]);
    assert!(msg.contains("no dynamic group 'West'") && msg.contains("its groups: EastPane"), "{msg}");
    let msg = failure(&["sensors", "--honeybee", &m, "--grid", "Office", "--state", "EastPane", &sky]);
    assert!(msg.contains("--state expects GROUP=STATE"), "{msg}");
    let msg = failure(&["sensors", "--grid", "Office", "--state", "EastPane=1", &sky]);
    assert!(msg.contains("--honeybee DIR"), "{msg}");
}

/// `annual --honeybee model --grid Office` against `--points` with the same files: the same
/// metrics and sensors.csv.
#[test]
fn annual_through_the_folder_equals_the_files_one_by_one() {
    let dir = data();
    let d = scratch("annual");
    let wea = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/weather/greensboro.wea");
    let settings = ["--samples", "32", "--sun-rays", "16", "--quiet", "--weather", wea.to_str().unwrap()];
    let run_annual = |out: &str, source: &[String]| {
        let out = d.join(out);
        let mut args: Vec<&str> = vec!["annual", "--out", out.to_str().unwrap()];
        args.extend(source.iter().map(String::as_str));
        args.extend(settings);
        solstice(&args);
        let mut metrics: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
        metrics.as_object_mut().unwrap().remove("timings_s");
        (metrics, std::fs::read_to_string(out.join("sensors.csv")).unwrap())
    };
    let m = model().display().to_string();
    let via_folder = run_annual("folder", &["--honeybee".into(), m, "--grid".into(), "Office".into()]);
    let mut one_by_one: Vec<String> = folder_files().iter().map(|f| dir.join(f).display().to_string()).collect();
    one_by_one.extend(["--points".into(), model().join("grid/Office.pts").display().to_string()]);
    let files = run_annual("files", &one_by_one);
    assert_eq!(via_folder.1.lines().count(), 25, "header and 24 sensors");
    assert_eq!(via_folder, files);
    let _ = std::fs::remove_dir_all(&d);
}

/// `render --honeybee model --view Interior`: the folder's view file (`-vh 80 -vv 60` there),
/// adjusted by view options given beside it, as `-vf` with those options renders it.
#[test]
fn render_takes_the_folders_view() {
    let d = scratch("render");
    let m = model().display().to_string();
    let sky = data().join("sky_clear.rad").display().to_string();
    let a = d.join("a.hdr").display().to_string();
    let b = d.join("b.hdr").display().to_string();
    let common = ["-x", "16", "-y", "12", "--passes", "1", "--quiet", "-vh", "70"];
    solstice(&[&["render", "--honeybee", &m, "--view", "Interior", &sky, "-o", &a][..], &common].concat());
    let vf = model().join("view/Interior.vf").display().to_string();
    let mut args = vec!["render", "-vf", &vf, &sky, "-o", &b];
    let files: Vec<String> = folder_files().iter().map(|f| data().join(f).display().to_string()).collect();
    args.extend(files.iter().map(String::as_str));
    solstice(&[&args[..], &common].concat());
    let pa = std::fs::read(&a).unwrap();
    let pb = std::fs::read(&b).unwrap();
    let view_line = |bytes: &[u8]| {
        String::from_utf8_lossy(bytes).lines().find(|l| l.starts_with("VIEW=")).map(String::from).unwrap_or_default()
    };
    assert!(view_line(&pa).contains("-vp 2 5.5 1.2") && view_line(&pa).contains("-vh 70"), "{}", view_line(&pa));
    assert_eq!(view_line(&pa), view_line(&pb));
    let pixels = |bytes: &[u8]| bytes[bytes.windows(2).position(|w| w == b"\n\n").unwrap()..].to_vec();
    assert_eq!(pixels(&pa), pixels(&pb));
    let msg = failure(&["render", "--honeybee", &m, "--view", "Outside", &sky, "-o", &a]);
    assert!(msg.contains("unknown view 'Outside'") && msg.contains("its views: Interior"), "{msg}");
    let msg = failure(&["render", "--honeybee", &m, &sky, "-o", &a]);
    assert!(msg.contains("--view NAME (the Honeybee folder's views: Interior)"), "{msg}");
    let _ = std::fs::remove_dir_all(&d);
}

fn read_values(p: &Path) -> Vec<f64> {
    std::fs::read_to_string(p).unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect()
}

/// Sensor lux through the folder against rtrace on Honeybee's octree (the mean of a forward and
/// a reverse-order run, |a − b|/2 each sensor's standard error), with the statistics of
/// tests/office.rs: over sensors above 50 lx, mean relative bias within 1.5 % (+ 3 standard
/// errors of the mean) and RMS relative error, reference and Solstice noise removed, at most 4 %.
/// Both with at most 8 diffuse bounces, as the reference.
#[test]
fn honeybee_shoebox_against_rtrace() {
    let folder = HoneybeeFolder::open(&model()).unwrap();
    let mut scene = Scene::new();
    for f in folder.scene_files.iter().cloned().chain([data().join("sky_clear.rad")]) {
        scene.load(&f).unwrap_or_else(|e| panic!("{}", e.message));
    }
    let sensors = folder.grid_sensors("Office").unwrap();
    let a = read_values(&data().join("ref_clear.txt"));
    let b = read_values(&data().join("ref_clear_rev.txt"));
    assert_eq!((a.len(), b.len()), (24, 24));
    let mut options = SensorOptions { seed: 2024, target_error: 0.01, ..SensorOptions::default() };
    options.trace.max_diffuse_bounces = 8;
    let res = compute_sensors(&PreparedScene::new(&scene), &sensors, &options).unwrap();
    let (mut rel, mut noise2) = (Vec::new(), Vec::new());
    for (r, (x, y)) in res.iter().zip(a.iter().zip(&b)) {
        let (m, se) = ((x + y) / 2.0, (x - y).abs() / 2.0);
        if m > 50.0 {
            rel.push((r.lux - m) / m);
            noise2.push((se / m).powi(2) + (r.std_error_lux / m).powi(2));
        }
    }
    let n = rel.len() as f64;
    let bias = rel.iter().sum::<f64>() / n;
    let rms = (rel.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    let rms_corrected = (rms * rms - noise2.iter().sum::<f64>() / n).max(0.0).sqrt();
    let bias_se = noise2.iter().sum::<f64>().sqrt() / n;
    println!(
        "honeybee shoebox: {} sensors > 50 lx; bias {:+.2} % (± {:.2} %), RMS {:.2} % raw, {:.2} % after removing noise",
        rel.len(),
        100.0 * bias,
        100.0 * bias_se,
        100.0 * rms,
        100.0 * rms_corrected
    );
    assert!(rel.len() >= 20, "{} sensors above 50 lx", rel.len());
    assert!(bias.abs() <= 0.015 + 3.0 * bias_se, "mean bias {:+.2} %", 100.0 * bias);
    assert!(rms_corrected <= 0.04, "RMS relative error {:.2} %", 100.0 * rms_corrected);
}

/// Missing folder, not a Honeybee folder, unknown grid, broken JSON, a grid file shorter than its
/// count, --grid without --honeybee: errors naming the folder, file or the known grids.
#[test]
fn honeybee_errors_name_the_folder_file_or_grids() {
    let m = model().display().to_string();
    let sky = data().join("sky_clear.rad").display().to_string();
    let msg = failure(&["sensors", "--honeybee", "/nonexistent/hb", "--grid", "Office", &sky]);
    assert!(msg.contains("/nonexistent/hb: no such Honeybee model folder"), "{msg}");
    let msg = failure(&["sensors", "--honeybee", &data().join("model/grid").display().to_string(), "--grid", "x"]);
    assert!(msg.contains("not a Honeybee model folder"), "{msg}");
    let msg = failure(&["sensors", "--honeybee", &m, "--grid", "Kitchen", &sky]);
    assert!(msg.contains("unknown sensor grid 'Kitchen'") && msg.contains("its grids: Office"), "{msg}");
    let msg = failure(&["sensors", "--honeybee", &m, &sky]);
    assert!(msg.contains("--honeybee needs --grid NAME (the folder's grids: Office)"), "{msg}");
    let msg = failure(&["sensors", "--grid", "Office", &sky]);
    assert!(msg.contains("--grid") && msg.contains("--honeybee DIR"), "{msg}");
    let msg = failure(&["annual", "--honeybee", &m, "--grid", "Kitchen", "--weather", "x.wea", &sky]);
    assert!(msg.contains("unknown sensor grid 'Kitchen'"), "{msg}");

    let d = scratch("broken");
    copy_dir(&model(), &d.join("model"));
    let hb = d.join("model").display().to_string();
    let info = d.join("model/grid/_info.json");
    let good = std::fs::read_to_string(&info).unwrap();
    std::fs::write(&info, good.replacen("\"count\"", "\"count\" 24,", 1)).unwrap();
    let msg = failure(&["sensors", "--honeybee", &hb, "--grid", "Office", &sky]);
    assert!(msg.contains(&format!("{}:3: malformed JSON", info.display())), "{msg}");
    std::fs::write(&info, good.replacen("24", "25", 1)).unwrap();
    let msg = failure(&["sensors", "--honeybee", &hb, "--grid", "Office", &sky]);
    assert!(msg.contains("Office.pts: 24 sensors") && msg.contains("gives grid 'Office' 25"), "{msg}");
    std::fs::write(&info, good).unwrap();
    let states = d.join("model/aperture_group/states.json");
    std::fs::write(&states, "{\"EastPane\": [ {\"identifier\": \"0\" ").unwrap();
    let msg = failure(&["sensors", "--honeybee", &hb, "--grid", "Office", &sky]);
    assert!(msg.contains(&format!("{}:1: malformed JSON", states.display())), "{msg}");
    std::fs::write(&states, "{\"EastPane\": [{\"identifier\": \"0\", \"default\": \"./x.rad\"}]}").unwrap();
    let msg = failure(&["sensors", "--honeybee", &hb, "--grid", "Office", &sky]);
    assert!(msg.contains("group 'EastPane': its first state has no 'black' file"), "{msg}");
    std::fs::remove_file(&states).unwrap();
    std::fs::remove_file(d.join("model/scene/shades.rad")).unwrap();
    let msg = failure(&["sensors", "--honeybee", &hb, "--grid", "Office", &sky]);
    assert!(msg.contains("shades.mat: no geometry file of the same name"), "{msg}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The committed folder is what the installed honeybee-radiance writes: make_model.py run afresh
/// (with the Python that `SOLSTICE_HONEYBEE_PYTHON` names; test.sh installs honeybee-radiance
/// into .venv and sets it) gives the same files, byte for byte, and the same oconv listing. Without
/// that variable the check is skipped (with a note) unless `SOLSTICE_REQUIRE_HONEYBEE` is set.
#[test]
fn committed_folder_is_what_honeybee_writes() {
    let Some(python) = std::env::var_os("SOLSTICE_HONEYBEE_PYTHON") else {
        assert!(
            std::env::var_os("SOLSTICE_REQUIRE_HONEYBEE").is_none(),
            "SOLSTICE_REQUIRE_HONEYBEE is set but SOLSTICE_HONEYBEE_PYTHON is not"
        );
        println!("skipped: set SOLSTICE_HONEYBEE_PYTHON to a Python with honeybee-radiance");
        return;
    };
    let d = scratch("fresh");
    let out = Command::new(&python).arg(data().join("make_model.py")).arg(&d).output().expect("run make_model.py");
    assert!(out.status.success(), "make_model.py: {}", String::from_utf8_lossy(&out.stderr));
    fn files(root: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                files(root, &p, out);
            } else {
                out.push((p.strip_prefix(root).unwrap().to_path_buf(), std::fs::read(&p).unwrap()));
            }
        }
    }
    let (mut fresh, mut committed) = (Vec::new(), Vec::new());
    files(&d, &d.join("model"), &mut fresh);
    files(&data(), &model(), &mut committed);
    let names = |v: &[(PathBuf, Vec<u8>)]| v.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fresh), names(&committed));
    for ((p, a), (_, b)) in fresh.iter().zip(&committed) {
        assert!(a == b, "{} differs from the committed copy: rerun make_model.py", p.display());
    }
    let listing = |dir: &Path| std::fs::read_to_string(dir.join("octree_from_folder.txt")).unwrap();
    assert_eq!(listing(&d), listing(&data()));
    let _ = std::fs::remove_dir_all(&d);
}
