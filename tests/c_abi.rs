//! C client tests: every `tests/c/*.c` is compiled with gcc against `include/solstice.h` and the
//! built `libsolstice.so`, then run with the repository root as its argument; it must exit 0.
//!
//! Memory checking: AddressSanitizer + LeakSanitizer + UBSan (`-fsanitize=address,undefined`) when
//! a probe program shows they work here, else valgrind (`--leak-check=full`, errors fail the run).
//! `SOLSTICE_C_CHECKER=asan|valgrind|none` forces one.
//!
//! The library comes from the profile directory this test runs from (`target/release` under
//! `cargo test --release`): the newer of `<profile>/libsolstice.so` and
//! `<profile>/deps/libsolstice.so` (what `cargo test` itself just rebuilt). If neither exists the
//! test runs `cargo build --lib` for that profile.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const RUN_TIMEOUT: Duration = Duration::from_secs(600);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cargo profile directory (target/release or target/debug) of this test binary.
fn profile_dir() -> PathBuf {
    // The test binary is <target>/<profile>/deps/integration-<hash>.
    if let Ok(exe) = std::env::current_exe()
        && let Some(dir) = exe.parent().and_then(|deps| deps.parent())
        && dir.join("deps").is_dir()
    {
        return dir.to_path_buf();
    }
    let target = root().join("target");
    if cfg!(debug_assertions) { target.join("debug") } else { target.join("release") }
}

/// The freshest libsolstice.so of this profile. `cargo test` rebuilds the library into
/// `<profile>/deps/` without copying it up to `<profile>/`, so whichever of the two is newer is the
/// one matching the sources; it is built with `cargo build --lib` if neither exists.
fn find_library() -> PathBuf {
    let dir = profile_dir();
    let newest = |dir: &Path| {
        [dir.join("deps/libsolstice.so"), dir.join("libsolstice.so")]
            .into_iter()
            .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
            .max()
            .map(|(_, p)| p)
    };
    if let Some(p) = newest(&dir) {
        return p;
    }
    let release = dir.file_name().is_some_and(|n| n == "release");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root()).args(["build", "--lib"]);
    if release {
        cmd.arg("--release");
    }
    eprintln!("libsolstice.so not found in {}; running {cmd:?}", dir.display());
    let status = cmd.status().expect("cannot run cargo to build the library");
    assert!(status.success(), "cargo build --lib failed");
    newest(&dir).unwrap_or_else(|| panic!("cargo build did not produce {}/libsolstice.so", dir.display()))
}

/// Copy the library into its own directory so that gcc's `-L`/rpath see exactly that file.
fn library_dir(work: &Path) -> PathBuf {
    let lib = find_library();
    let dir = work.join("lib");
    std::fs::create_dir_all(&dir).unwrap();
    let copy = dir.join("libsolstice.so");
    // Copy to a temporary name and rename, so a concurrent reader never sees half a file.
    let tmp = dir.join(format!("libsolstice.so.{}", std::process::id()));
    std::fs::copy(&lib, &tmp).unwrap_or_else(|e| panic!("cannot copy {}: {e}", lib.display()));
    std::fs::rename(&tmp, &copy).unwrap();
    eprintln!("C ABI tests: using {}", lib.display());
    dir
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Checker {
    Asan,
    Valgrind,
    None,
}

fn have(program: &str, arg: &str) -> bool {
    Command::new(program).arg(arg).stdout(Stdio::null()).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

/// ASan when a sanitized probe compiles and runs (and catches a leak), else valgrind.
fn choose_checker(work: &Path) -> Checker {
    match std::env::var("SOLSTICE_C_CHECKER").as_deref() {
        Ok("asan") => return Checker::Asan,
        Ok("valgrind") => return Checker::Valgrind,
        Ok("none") => return Checker::None,
        _ => {}
    }
    let probe = work.join("asan_probe.c");
    std::fs::write(
        &probe,
        "#include <stdlib.h>\nvoid *volatile g;\nint main(int c, char **v) {\n  (void)v;\n  g = malloc(16);\n  if (c > 1) g = 0;\n  return 0;\n}\n",
    )
    .unwrap();
    let exe = work.join("asan_probe");
    let compiled = Command::new("gcc")
        .args(["-fsanitize=address,undefined", "-g", "-o"])
        .arg(&exe)
        .arg(&probe)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if compiled {
        let clean = Command::new(&exe).stderr(Stdio::null()).status().is_ok_and(|s| s.success());
        // With an argument the probe leaks: LeakSanitizer must notice (it fails under ptrace limits).
        let leak_caught = Command::new(&exe).arg("leak").stderr(Stdio::null()).status().is_ok_and(|s| !s.success());
        if clean && leak_caught {
            return Checker::Asan;
        }
    }
    if have("valgrind", "--version") {
        return Checker::Valgrind;
    }
    eprintln!("warning: neither AddressSanitizer nor valgrind works here; running the C tests unchecked");
    Checker::None
}

fn run_with_timeout(mut cmd: Command, what: &str) -> (bool, String) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stdout, &mut s);
        s
    });
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break Some(status);
        }
        if start.elapsed() > RUN_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let text = format!(
        "--- stdout ---\n{}\n--- stderr ---\n{}",
        out_thread.join().unwrap_or_default(),
        err_thread.join().unwrap_or_default()
    );
    match status {
        Some(s) if s.success() => (true, text),
        Some(s) => (false, format!("{what} exited with {s}\n{text}")),
        None => (false, format!("{what} ran longer than {RUN_TIMEOUT:?} and was killed\n{text}")),
    }
}

#[test]
fn c_clients_pass() {
    let root = root();
    assert!(have("gcc", "--version"), "gcc is needed for the C ABI tests (apt-get install gcc libc6-dev)");
    let work = profile_dir().join("c-tests");
    std::fs::create_dir_all(&work).unwrap();
    let lib_dir = library_dir(&work);
    let checker = choose_checker(&work);
    eprintln!("C ABI tests: library {}/libsolstice.so, checker {checker:?}", lib_dir.display());

    let mut sources: Vec<PathBuf> = std::fs::read_dir(root.join("tests/c"))
        .expect("tests/c is missing")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "c"))
        .collect();
    sources.sort();
    assert!(!sources.is_empty(), "no C tests in tests/c");

    let mut failures = Vec::new();
    for src in &sources {
        let name = src.file_stem().unwrap().to_string_lossy().into_owned();
        let exe = work.join(&name);
        let mut gcc = Command::new("gcc");
        gcc.args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-g", "-O1"]);
        if checker == Checker::Asan {
            gcc.args(["-fsanitize=address,undefined", "-fno-omit-frame-pointer"]);
        }
        gcc.arg("-I")
            .arg(root.join("include"))
            .arg(src)
            .arg("-o")
            .arg(&exe)
            .arg("-L")
            .arg(&lib_dir)
            .arg(format!("-Wl,-rpath,{}", lib_dir.display()))
            .args(["-lsolstice", "-lm", "-pthread"]);
        let out = gcc.output().expect("cannot run gcc");
        if !out.status.success() {
            failures.push(format!(
                "{}: gcc failed ({:?}):\n{}{}",
                src.display(),
                gcc,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
            continue;
        }
        let mut cmd = match checker {
            Checker::Valgrind => {
                let mut c = Command::new("valgrind");
                c.args([
                    "--error-exitcode=99",
                    "--leak-check=full",
                    "--errors-for-leak-kinds=definite",
                    "--show-leak-kinds=definite",
                    "--quiet",
                ])
                .arg(&exe);
                c
            }
            _ => Command::new(&exe),
        };
        cmd.arg(&root)
            .env("LD_LIBRARY_PATH", &lib_dir)
            .env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0:exitcode=98")
            .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1:exitcode=97");
        let (ok, text) = run_with_timeout(cmd, &format!("tests/c/{name}.c ({checker:?})"));
        eprintln!("tests/c/{name}.c ({checker:?}): {}\n{text}", if ok { "ok" } else { "FAILED" });
        if !ok {
            failures.push(text);
        }
    }
    assert!(failures.is_empty(), "C ABI tests failed:\n{}", failures.join("\n\n"));
}
