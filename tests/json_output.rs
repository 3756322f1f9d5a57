//! Every line a command prints as JSON parses as JSON (`render --metrics --json`, `glare --json`,
//! `bench session`, `annual`'s stdout and metrics.json), and outputs are written atomically: a
//! write that fails leaves the previous file and no temporary file.

use std::path::{Path, PathBuf};
use std::process::Command;

fn office(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/office").join(name).display().to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("solstice-json-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn solstice(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_solstice")).args(args).output().expect("run solstice");
    assert!(out.status.success(), "solstice {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The output as JSON: one pretty-printed document, or every line starting with `{` or `[`.
fn json_values(what: &str, text: &str) -> Vec<serde_json::Value> {
    let trimmed = text.trim();
    if let Ok(v) = serde_json::from_str(trimmed) {
        return vec![v];
    }
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with('{') || l.starts_with('[')).collect();
    assert!(!lines.is_empty(), "{what}: no JSON in {text:?}");
    lines.iter().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{what}: not JSON ({e}): {l}"))).collect()
}

#[test]
fn render_and_glare_json_parse() {
    let d = scratch("render");
    let hdr = d.join("f.hdr").display().to_string();
    let mut args = vec!["render".to_string(), office("materials.rad"), office("office.rad"), office("sky_clear.rad")];
    args.extend(
        ["-vf", &office("views/fisheye.vf"), "-x", "48", "-y", "48", "--passes", "1", "--quiet"].map(String::from),
    );
    args.extend(
        ["-o", &hdr, "--metrics", "--json", "--region", "r \"q\\", "rect", "0", "0", "24", "24"].map(String::from),
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let v = json_values("render --metrics --json", &solstice(&args));
    assert!(v[0].get("dgp").is_some(), "{:?}", v[0]);
    let v = json_values("glare --json", &solstice(&["glare", &hdr, "--json", "--task", "24", "24", "30"]));
    assert!(v[0].get("dgp").is_some(), "{:?}", v[0]);
    // Contrasts as the thesis names them beside the first "contrast" (L_t/L_s): CRd = L_s/L_t
    // and CRv = L_high/L_low, computed from the regions' luminances that the JSON reports.
    let glare = ["glare", &hdr, "--json", "--region", "a", "rect", "0", "0", "24", "48", "--region", "b", "rect"];
    let v = json_values(
        "glare --contrast",
        &solstice(&[&glare[..], &["24", "0", "48", "48", "--contrast", "a", "b"]].concat()),
    );
    let (la, lb) =
        (v[0]["regions"]["a"]["luminance"].as_f64().unwrap(), v[0]["regions"]["b"]["luminance"].as_f64().unwrap());
    let close = |key: &str, want: f64| {
        let got = v[0][key]["a/b"].as_f64().unwrap_or_else(|| panic!("no {key} in {}", v[0]));
        assert!((got - want).abs() <= 1e-9 * want, "{key}: {got}, expected {want}");
    };
    close("contrast", la / lb);
    close("crd", lb / la);
    close("crv", la.max(lb) / la.min(lb));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bench_session_json_parses() {
    let out = solstice(&["bench", "session", "--samples", &office(""), "--frames", "1"]);
    let v = json_values("bench session", &out);
    assert_eq!(v.len(), 2, "{out}");
    for line in &v {
        assert_eq!(line["size"], serde_json::json!([512, 512]), "{line}");
        assert!(line["view"].is_string());
    }
}

#[test]
fn annual_json_parses_and_outputs_are_replaced_whole() {
    let d = scratch("annual");
    let pts = d.join("two.pts");
    std::fs::write(&pts, "1.2 2 0.8 0 0 1\n2.4 5 0.8 0 0 1\n").unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("metrics.json"), "old").unwrap();
    let wea = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/weather/greensboro.wea");
    let args = [
        "annual",
        &office("materials.rad"),
        &office("office.rad"),
        "--points",
        pts.to_str().unwrap(),
        "--weather",
        wea.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--samples",
        "32",
        "--sun-rays",
        "16",
        "--hourly",
        "--quiet",
    ];
    let stdout = solstice(&args);
    json_values("annual stdout", &stdout);
    let text = std::fs::read_to_string(out.join("metrics.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).expect("metrics.json is JSON");
    assert!(v.is_object());
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["illuminance.mtx", "metrics.json", "sensors.csv"], "no temporary files left");
    let _ = std::fs::remove_dir_all(&d);
}

/// `sol_matrix_save` and `sol_session_save_hdr`'s writer where the rename cannot happen (the
/// destination is a folder) and where the folder is missing: an error, the destination as it
/// was, no `*.part` left beside it.
#[test]
fn failed_writes_leave_the_old_file_and_no_temporary() {
    use solstice::annual::matrix::{Matrix, MatrixFormat};
    use std::ffi::CString;
    let d = scratch("atomic");
    let m = Matrix::from_vec(1, 2, 1, vec![1.0, 2.0]).unwrap();
    let good = d.join("m.mtx");
    m.save(&good, MatrixFormat::Ascii).unwrap();
    let before = std::fs::read(&good).unwrap();
    let blocked = d.join("blocked.mtx");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("keep"), "x").unwrap();
    assert!(m.save(&blocked, MatrixFormat::Float).is_err());
    assert!(m.save(d.join("missing/m.mtx"), MatrixFormat::Float).is_err());
    // Through the C ABI.
    let mut handle: *mut solstice::ffi::SolMatrix = std::ptr::null_mut();
    let path = CString::new(good.to_str().unwrap()).unwrap();
    let blocked_c = CString::new(blocked.to_str().unwrap()).unwrap();
    // SAFETY: valid strings and out pointer; the handle is freed below.
    unsafe {
        assert_eq!(solstice::ffi::sol_matrix_load(path.as_ptr(), &mut handle), solstice::ffi::SOL_OK);
        assert_eq!(solstice::ffi::sol_matrix_save(handle, blocked_c.as_ptr(), 0), solstice::ffi::SOL_STATUS_IO_ERROR);
        solstice::ffi::sol_matrix_free(handle);
    }
    let pic = solstice::image::Picture::new(4, 3);
    let hdr = d.join("p.hdr");
    solstice::image::write_picture(hdr.to_str().unwrap(), &pic).unwrap();
    let hdr_before = std::fs::read(&hdr).unwrap();
    let blocked_hdr = d.join("blocked.hdr");
    std::fs::create_dir(&blocked_hdr).unwrap();
    assert!(solstice::image::write_picture(blocked_hdr.to_str().unwrap(), &pic).is_err());
    assert!(solstice::image::write_picture(d.join("blocked.exr").to_str().unwrap(), &pic).is_ok());
    let png = d.join("blocked.png");
    std::fs::create_dir(&png).unwrap();
    assert!(solstice::image::display::write_png(png.to_str().unwrap(), 1, 1, &[0, 0, 0, 255]).is_err());

    assert_eq!(std::fs::read(&good).unwrap(), before);
    assert_eq!(std::fs::read(&hdr).unwrap(), hdr_before);
    let mut names: Vec<String> =
        std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(names, ["blocked.exr", "blocked.hdr", "blocked.mtx", "blocked.png", "m.mtx", "p.hdr"]);
    let _ = std::fs::remove_dir_all(&d);
}
