//! The `extern "C"` surface of Solstice: opaque handles, status codes, a thread-local last error and
//! one panic boundary. It converts, validates and forwards; no physics lives here.
//!
//! Conventions (the contract, see `architecture.md`, "The C ABI"):
//! - Prefix `sol_`; types `SolScene`, `SolSensorOptions`; status codes `SOL_OK`, `SOL_STATUS_*`.
//! - Handles are opaque; every `_new` has a `_free`, and `_free(NULL)` is a no-op.
//! - Every fallible function returns `SolStatus` (`int32_t`, values never renumbered, `SOL_OK = 0`);
//!   outputs go through trailing out-parameters that are written only on success.
//! - On failure the calling thread's last error holds a message naming the function and argument;
//!   `sol_last_error` copies it. Successful calls leave it unchanged.
//! - Buffers passed in are borrowed for the call only. Structs passed by pointer start with a
//!   `uint32_t size` so that they can grow. No `bool`: flags are `uint8_t` (0 or 1).
//! - Every `extern "C"` body runs inside [`boundary`], which turns a panic into `SOL_STATUS_PANIC`.
//!
//! The header `include/solstice.h` is generated from this module by the pinned cbindgen
//! (`include/cbindgen.toml`); `tests/header.rs` fails when it is stale and
//! `SOLSTICE_BLESS=1 cargo test --test integration header::` (or `./build-header.sh`) rewrites it.

pub mod annual;
pub mod cache;
mod handles;
pub mod material;
pub mod scene;
pub mod sensors;
pub mod session;
pub mod sky;
pub mod status;

pub use annual::*;
pub use material::*;
pub use scene::*;
pub use sensors::{SolSensorOptions, sol_sensor_options_default, sol_sensors_compute};
pub use session::*;
pub use sky::*;
pub use status::*;

use std::any::Any;
use std::cell::RefCell;
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Major version of the C ABI: a wrapper built against another major must refuse to load.
pub const SOL_ABI_VERSION_MAJOR: u32 = 1;
/// Minor version of the C ABI: additions only (new functions, new trailing struct fields).
pub const SOL_ABI_VERSION_MINOR: u32 = 8;

static VERSION_STRING: &std::ffi::CStr =
    match std::ffi::CStr::from_bytes_with_nul(concat!("solstice ", env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
        Ok(s) => s,
        Err(_) => panic!("version string has an interior NUL"),
    };

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Record `message` as the calling thread's last error (NUL bytes are replaced so that the C copy
/// is never cut short).
pub(crate) fn set_last_error(message: &str) {
    let clean = message.replace('\0', "\u{FFFD}");
    // `try_with`: during thread teardown the slot may be gone; losing the message is all we can do.
    let _ = LAST_ERROR.try_with(|e| *e.borrow_mut() = clean);
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}

/// The one panic boundary: runs `body`, and if it panics records a last-error message and returns
/// `on_panic`. Every `extern "C"` function goes through it (directly or via [`guard`]).
pub(crate) fn boundary<T>(function: &str, on_panic: T, body: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(v) => v,
        Err(payload) => {
            let msg = panic_message(&*payload);
            // Dropping the payload could itself panic; never let that unwind into C.
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            let _ = catch_unwind(AssertUnwindSafe(|| {
                set_last_error(&format!("{function}: internal error (panic): {msg}"))
            }));
            on_panic
        }
    }
}

/// [`boundary`] for fallible functions: `Ok` is `SOL_OK`; an error sets the last error and returns
/// its status; a panic returns `SOL_STATUS_PANIC`.
pub(crate) fn guard(function: &str, body: impl FnOnce() -> Result<(), FfiError>) -> SolStatus {
    boundary(function, SOL_STATUS_PANIC, || match body() {
        Ok(()) => SOL_OK,
        Err(e) => {
            set_last_error(&e.message);
            e.status
        }
    })
}

/// Copy `message` into `buf` (capacity `len` bytes) NUL-terminated, truncated at a UTF-8 character
/// boundary to fit; returns the full length in bytes (without the NUL).
///
/// # Safety
/// `buf` must be NULL or valid for writes of `len` bytes.
pub(crate) unsafe fn copy_message(message: &str, buf: *mut c_char, len: usize) -> usize {
    let bytes = message.as_bytes();
    if !buf.is_null() && len > 0 {
        let mut n = bytes.len().min(len - 1);
        while n > 0 && !message.is_char_boundary(n) {
            n -= 1;
        }
        // SAFETY: the caller promises `buf` holds `len` bytes and `n + 1 <= len`.
        unsafe {
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf.cast::<u8>(), n);
            *buf.add(n) = 0;
        }
    }
    bytes.len()
}

/// Returns the ABI version as `(major << 16) | minor`. A wrapper compares the major with
/// `SOL_ABI_VERSION_MAJOR` from the header it was built against and refuses to run if they differ.
#[unsafe(no_mangle)]
pub extern "C" fn sol_abi_version() -> u32 {
    boundary("sol_abi_version", 0, || (SOL_ABI_VERSION_MAJOR << 16) | SOL_ABI_VERSION_MINOR)
}

/// Returns the library version as a static NUL-terminated string, `"solstice X.Y.Z"`.
/// Never NULL; do not free.
#[unsafe(no_mangle)]
pub extern "C" fn sol_version() -> *const c_char {
    boundary("sol_version", c"solstice".as_ptr(), || VERSION_STRING.as_ptr())
}

/// Copies the calling thread's last error message into `buf` (at most `len` bytes including the
/// terminating NUL; longer messages are truncated at a UTF-8 character boundary) and returns the
/// message's full length in bytes, excluding the NUL. `buf` may be NULL with `len` 0 to query the
/// size: allocate the result + 1. Returns 0 (and writes `""`) if no call on this thread has failed.
/// The message stays until the next failing call on the same thread.
///
/// # Safety
/// `buf` must be NULL or point to at least `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_last_error(buf: *mut c_char, len: usize) -> usize {
    boundary("sol_last_error", 0, || {
        LAST_ERROR
            .try_with(|e| {
                let e = e.borrow();
                // SAFETY: forwarded from the caller's contract.
                unsafe { copy_message(&e, buf, len) }
            })
            .unwrap_or(0)
    })
}

/// Copies a description of the engines into `buf` (at most `len` bytes including the NUL;
/// longer text is truncated at a UTF-8 character boundary) and returns the text's full length in
/// bytes, excluding the NUL, as `sol_last_error` does: call with NULL and 0 to size the buffer.
/// The text has one line per GPU adapter found (name, type, backend, driver, limits), then
/// `gpu: ...` (the adapter `SOL_ENGINE_GPU` uses, or why there is none) and `auto: ...`
/// (`cpu`, or `gpu` and the adapter); `no GPU adapter` when there is none at all.
///
/// # Safety
/// `buf` must be NULL or point to at least `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_engine_info(buf: *mut c_char, len: usize) -> usize {
    boundary("sol_engine_info", 0, || {
        let text = crate::gpu::engine_info();
        // SAFETY: forwarded from the caller's contract.
        unsafe { copy_message(&text, buf, len) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, ErrorKind};
    use std::ffi::CStr;

    fn last_error() -> String {
        let n = unsafe { sol_last_error(std::ptr::null_mut(), 0) };
        let mut buf = vec![0 as c_char; n + 1];
        let m = unsafe { sol_last_error(buf.as_mut_ptr(), buf.len()) };
        assert_eq!(m, n);
        unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap().to_string()
    }

    /// A test-only ABI function that panics inside the boundary.
    extern "C" fn sol_test_panic() -> SolStatus {
        guard("sol_test_panic", || panic!("deliberate test panic {}", 42))
    }

    #[test]
    fn panic_becomes_status_and_message() {
        assert_eq!(sol_test_panic(), SOL_STATUS_PANIC);
        let msg = last_error();
        assert!(msg.contains("sol_test_panic"), "{msg}");
        assert!(msg.contains("deliberate test panic 42"), "{msg}");
        // A panic with a non-string payload still gives a message.
        let s = guard("sol_test_any", || std::panic::panic_any(7u8));
        assert_eq!(s, SOL_STATUS_PANIC);
        assert!(last_error().contains("non-string"));
        // Value-returning functions get their fallback.
        assert_eq!(boundary("f", 5u32, || panic!("x")), 5);
    }

    #[test]
    fn errors_set_last_error_and_ok_leaves_it() {
        let s = guard("sol_x", || Err(FfiError::null("sol_x", "out")));
        assert_eq!(s, SOL_STATUS_NULL_ARGUMENT);
        assert_eq!(last_error(), "sol_x: argument 'out' is NULL");
        assert_eq!(guard("sol_y", || Ok(())), SOL_OK);
        assert_eq!(last_error(), "sol_x: argument 'out' is NULL");
    }

    #[test]
    fn status_mapping() {
        let cases = [
            (ErrorKind::Parse, SOL_STATUS_PARSE_ERROR),
            (ErrorKind::Io, SOL_STATUS_IO_ERROR),
            (ErrorKind::InvalidArgument, SOL_STATUS_INVALID_ARGUMENT),
            (ErrorKind::Unsupported, SOL_STATUS_UNSUPPORTED),
            (ErrorKind::Cancelled, SOL_STATUS_CANCELLED),
            (ErrorKind::Gpu, SOL_STATUS_GPU_ERROR),
            (ErrorKind::SceneMismatch, super::status::SOL_STATUS_SCENE_MISMATCH),
        ];
        for (kind, status) in cases {
            assert_eq!(status_of_kind(kind), status);
            let e = FfiError::from_error("sol_f", Error::new(kind, "boom"));
            assert_eq!(e.status, status);
            assert_eq!(e.message, "sol_f: boom");
        }
        // The values are part of the ABI: never renumber.
        let fixed = [
            (SOL_OK, 0, "SOL_OK"),
            (SOL_STATUS_NULL_ARGUMENT, 1, "SOL_STATUS_NULL_ARGUMENT"),
            (SOL_STATUS_INVALID_ARGUMENT, 2, "SOL_STATUS_INVALID_ARGUMENT"),
            (SOL_STATUS_PARSE_ERROR, 3, "SOL_STATUS_PARSE_ERROR"),
            (SOL_STATUS_IO_ERROR, 4, "SOL_STATUS_IO_ERROR"),
            (SOL_STATUS_UNSUPPORTED, 5, "SOL_STATUS_UNSUPPORTED"),
            (SOL_STATUS_CANCELLED, 6, "SOL_STATUS_CANCELLED"),
            (SOL_STATUS_BUFFER_TOO_SMALL, 7, "SOL_STATUS_BUFFER_TOO_SMALL"),
            (SOL_STATUS_PANIC, 8, "SOL_STATUS_PANIC"),
            (SOL_STATUS_GPU_ERROR, 9, "SOL_STATUS_GPU_ERROR"),
            (super::status::SOL_STATUS_SCENE_MISMATCH, 10, "SOL_STATUS_SCENE_MISMATCH"),
        ];
        for (status, value, name) in fixed {
            assert_eq!(status, value);
            let p = sol_status_name(status);
            assert_eq!(unsafe { CStr::from_ptr(p) }.to_str().unwrap(), name);
        }
        for unknown in [-1, 11, 1000, i32::MIN, i32::MAX] {
            let p = sol_status_name(unknown);
            assert_eq!(unsafe { CStr::from_ptr(p) }.to_str().unwrap(), "unknown status");
        }
    }

    #[test]
    fn last_error_truncation() {
        set_last_error("héllo wörld");
        let full = "héllo wörld".len();
        assert_eq!(unsafe { sol_last_error(std::ptr::null_mut(), 0) }, full);
        // len 0 with a real buffer writes nothing.
        let mut buf = [0x55 as c_char; 16];
        assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), 0) }, full);
        assert_eq!(buf[0], 0x55);
        // len 1: just the NUL.
        assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), 1) }, full);
        assert_eq!(buf[0], 0);
        // len 3: "h" + 2-byte 'é' does not fit with the NUL, so only "h".
        let mut buf = [0x55 as c_char; 16];
        assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), 3) }, full);
        assert_eq!(unsafe { CStr::from_ptr(buf.as_ptr()) }.to_bytes(), b"h");
        assert_eq!(buf[2], 0x55, "nothing written past the NUL");
        // len 4: "hé".
        assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), 4) }, full);
        assert_eq!(unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap(), "hé");
        // Exactly enough.
        let mut buf = vec![0x55 as c_char; full + 1];
        assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), full + 1) }, full);
        assert_eq!(unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap(), "héllo wörld");
        // Interior NUL never truncates the C copy.
        set_last_error("a\0b");
        assert!(last_error().starts_with('a') && last_error().ends_with('b'));
    }

    #[test]
    fn last_error_is_per_thread() {
        set_last_error("main thread message");
        std::thread::spawn(|| {
            assert_eq!(unsafe { sol_last_error(std::ptr::null_mut(), 0) }, 0);
            let mut buf = [0x55 as c_char; 4];
            assert_eq!(unsafe { sol_last_error(buf.as_mut_ptr(), 4) }, 0);
            assert_eq!(buf[0], 0);
            set_last_error("other");
        })
        .join()
        .unwrap();
        assert_eq!(last_error(), "main thread message");
    }

    #[test]
    fn versions() {
        assert_eq!(sol_abi_version(), (1 << 16) | SOL_ABI_VERSION_MINOR);
        let v = unsafe { CStr::from_ptr(sol_version()) }.to_str().unwrap();
        assert_eq!(v, format!("solstice {}", crate::VERSION));
    }
}
