//! The committed C header `include/solstice.h` must equal what the pinned cbindgen (0.29.4, a
//! dev-dependency) generates from `src/ffi/` with `include/cbindgen.toml`.
//!
//! Regenerate after changing the ABI:
//!
//!     SOLSTICE_BLESS=1 cargo test --test integration header::      (or ./build-header.sh)

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Generate the header text in memory.
fn generate() -> String {
    let root = root();
    let config = cbindgen::Config::from_file(root.join("include/cbindgen.toml"))
        .expect("include/cbindgen.toml is not a valid cbindgen config");
    // Parse src/ffi/mod.rs and the submodules it declares: the ABI lives there and only there,
    // and no `cargo metadata` run is needed.
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/ffi/mod.rs"))
        .generate()
        .expect("cbindgen failed to generate the header from src/ffi");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("header is not UTF-8")
}

fn first_difference(a: &str, b: &str) -> String {
    let (al, bl): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    for i in 0..al.len().max(bl.len()) {
        let (x, y) = (al.get(i), bl.get(i));
        if x != y {
            return format!(
                "first difference at line {}:\n  committed: {}\n  generated: {}",
                i + 1,
                x.map_or("<end of file>".to_string(), |s| format!("{s:?}")),
                y.map_or("<end of file>".to_string(), |s| format!("{s:?}")),
            );
        }
    }
    "the files differ only in line endings or a trailing newline".to_string()
}

#[test]
fn header_is_up_to_date() {
    let path: PathBuf = root().join("include/solstice.h");
    let generated = generate();
    assert!(generated.contains("sol_sensors_compute"), "generated header lacks sol_sensors_compute");
    if std::env::var_os("SOLSTICE_BLESS").is_some_and(|v| v != "0") {
        std::fs::write(&path, &generated).expect("cannot write include/solstice.h");
        eprintln!("wrote {}", path.display());
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        // Leave the fresh version next to the target directory for `diff`.
        let fresh = root().join("target/solstice.h.generated");
        let _ = std::fs::create_dir_all(fresh.parent().unwrap_or(Path::new(".")));
        let _ = std::fs::write(&fresh, &generated);
        panic!(
            "include/solstice.h is stale (it differs from what cbindgen 0.29.4 generates from src/ffi).\n\
             {}\n\
             See the whole difference with: diff -u include/solstice.h {}\n\
             Regenerate with: SOLSTICE_BLESS=1 cargo test --test integration header::   (or ./build-header.sh)",
            first_difference(&committed, &generated),
            fresh.display()
        );
    }
}
