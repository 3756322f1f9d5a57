//! Output files written atomically: the bytes go to a temporary file beside the destination
//! (`.NAME.PID.N.part`, so on the same file system), which is flushed, synced and renamed over the
//! destination. An interrupted or failed write leaves the previous file (or none) and, on an error,
//! no temporary file either; a crash may leave a `*.part` file, never a half-written output.
//!
//! Every output the engine writes goes through here: pictures (`.hdr`, `.exr`, `.png`), matrices,
//! `metrics.json`, `sensors.csv`, `glare.csv`.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary path beside `path`, unique to this process and call.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "output".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}.{n}.part", std::process::id()))
}

/// Writes `path` through `body`, which gets a buffered writer on the temporary file. If `body`
/// fails, or flushing, syncing or renaming does, the temporary file is removed and `path` is left
/// as it was. I/O errors name `path`; `body`'s own errors are returned unchanged.
pub fn write_with(path: impl AsRef<Path>, body: impl FnOnce(&mut BufWriter<File>) -> Result<()>) -> Result<()> {
    let path = path.as_ref();
    let shown = path.display();
    let temp = temporary_path(path);
    let file = File::create(&temp).map_err(|e| Error::io(format!("cannot create '{shown}': {e}")))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    let result = body(&mut w).and_then(|()| {
        let io = |e: std::io::Error| Error::io(format!("cannot write '{shown}': {e}"));
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        std::fs::rename(&temp, path).map_err(io)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// Writes `bytes` to `path` atomically (see [`write_with`]).
pub fn write(path: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    let path = path.as_ref();
    write_with(path, |w| w.write_all(bytes).map_err(|e| Error::io(format!("cannot write '{}': {e}", path.display()))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("solstice-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn replaces_the_file_and_leaves_nothing_else() {
        let d = dir("ok");
        let p = d.join("out.txt");
        write(&p, b"old").unwrap();
        write(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(entries(&d), ["out.txt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_write_that_fails_half_way_keeps_the_old_file() {
        let d = dir("fail");
        let p = d.join("out.txt");
        write(&p, b"old").unwrap();
        let e = write_with(&p, |w| {
            w.write_all(&[b'x'; 3 << 20]).unwrap(); // more than the buffer: part of it is on disk
            Err(Error::io("interrupted"))
        })
        .unwrap_err();
        assert_eq!(e.message, "interrupted");
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(entries(&d), ["out.txt"]);
        // A destination in a missing folder: an error naming it, nothing created.
        let e = write(d.join("missing/out.txt"), b"x").unwrap_err();
        assert!(e.message.contains("missing/out.txt"), "{}", e.message);
        assert_eq!(entries(&d), ["out.txt"]);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
