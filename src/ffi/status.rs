//! Status codes: `SolStatus` is an `int32_t` with explicit values that are never renumbered.
//! New codes are only ever appended.

use crate::error::{Error, ErrorKind};
use std::ffi::c_char;

/// The result of every fallible function: `SOL_OK` (0) or one of the `SOL_STATUS_*` codes.
/// On failure `sol_last_error` returns a message that names the function and the argument.
/// Values are never renumbered; new codes are appended.
pub type SolStatus = i32;

/// Success.
pub const SOL_OK: SolStatus = 0;
/// A required pointer argument was NULL.
pub const SOL_STATUS_NULL_ARGUMENT: SolStatus = 1;
/// An argument is out of range, malformed or inconsistent (NaN, zero direction, non-UTF-8 path,
/// a struct `size` that is too small, ...).
pub const SOL_STATUS_INVALID_ARGUMENT: SolStatus = 2;
/// An input file (scene, material, sky) could not be parsed.
pub const SOL_STATUS_PARSE_ERROR: SolStatus = 3;
/// A file could not be opened, read or written.
pub const SOL_STATUS_IO_ERROR: SolStatus = 4;
/// The input uses a feature that Solstice does not (yet) implement.
pub const SOL_STATUS_UNSUPPORTED: SolStatus = 5;
/// The computation was cancelled or ran out of its budget.
pub const SOL_STATUS_CANCELLED: SolStatus = 6;
/// A caller-provided buffer is too small; a size query tells the size needed.
pub const SOL_STATUS_BUFFER_TOO_SMALL: SolStatus = 7;
/// The library caught an internal panic (a bug in Solstice); the last error has its message.
/// Handles passed to the failing call stay valid and may be freed.
pub const SOL_STATUS_PANIC: SolStatus = 8;
/// The GPU engine failed: no usable GPU adapter (`SOL_ENGINE_GPU` with none), a device error
/// (shader validation, out of memory, a buffer over the adapter's limits) or a lost device. The
/// message names the adapter and what failed; the library and its handles stay usable.
pub const SOL_STATUS_GPU_ERROR: SolStatus = 9;
/// Saved state (an irradiance cache file) was built for another scene than the one given.
pub const SOL_STATUS_SCENE_MISMATCH: SolStatus = 10;

/// Map the crate's error kinds to status codes.
pub(crate) fn status_of_kind(kind: ErrorKind) -> SolStatus {
    match kind {
        ErrorKind::Parse => SOL_STATUS_PARSE_ERROR,
        ErrorKind::Io => SOL_STATUS_IO_ERROR,
        ErrorKind::InvalidArgument => SOL_STATUS_INVALID_ARGUMENT,
        ErrorKind::Unsupported => SOL_STATUS_UNSUPPORTED,
        ErrorKind::Cancelled => SOL_STATUS_CANCELLED,
        ErrorKind::Gpu => SOL_STATUS_GPU_ERROR,
        ErrorKind::SceneMismatch => SOL_STATUS_SCENE_MISMATCH,
    }
}

/// The static name of a status (`"SOL_OK"`, `"SOL_STATUS_PANIC"`, ...).
pub(crate) fn status_name(status: SolStatus) -> &'static std::ffi::CStr {
    match status {
        SOL_OK => c"SOL_OK",
        SOL_STATUS_NULL_ARGUMENT => c"SOL_STATUS_NULL_ARGUMENT",
        SOL_STATUS_INVALID_ARGUMENT => c"SOL_STATUS_INVALID_ARGUMENT",
        SOL_STATUS_PARSE_ERROR => c"SOL_STATUS_PARSE_ERROR",
        SOL_STATUS_IO_ERROR => c"SOL_STATUS_IO_ERROR",
        SOL_STATUS_UNSUPPORTED => c"SOL_STATUS_UNSUPPORTED",
        SOL_STATUS_CANCELLED => c"SOL_STATUS_CANCELLED",
        SOL_STATUS_BUFFER_TOO_SMALL => c"SOL_STATUS_BUFFER_TOO_SMALL",
        SOL_STATUS_PANIC => c"SOL_STATUS_PANIC",
        SOL_STATUS_GPU_ERROR => c"SOL_STATUS_GPU_ERROR",
        SOL_STATUS_SCENE_MISMATCH => c"SOL_STATUS_SCENE_MISMATCH",
        _ => c"unknown status",
    }
}

/// A failure on its way out through the ABI: a status plus the message for `sol_last_error`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FfiError {
    pub status: SolStatus,
    pub message: String,
}

impl FfiError {
    pub fn new(status: SolStatus, message: impl Into<String>) -> FfiError {
        FfiError { status, message: message.into() }
    }
    /// `function: argument 'name' is NULL`.
    pub fn null(function: &str, argument: &str) -> FfiError {
        FfiError::new(SOL_STATUS_NULL_ARGUMENT, format!("{function}: argument '{argument}' is NULL"))
    }
    pub fn invalid(function: &str, message: impl std::fmt::Display) -> FfiError {
        FfiError::new(SOL_STATUS_INVALID_ARGUMENT, format!("{function}: {message}"))
    }
    /// Wrap a crate error, prefixing the ABI function's name.
    pub fn from_error(function: &str, e: Error) -> FfiError {
        FfiError::new(status_of_kind(e.kind), format!("{function}: {}", e.message))
    }
}

/// Returns the static, NUL-terminated name of `status` (`"SOL_OK"`, `"SOL_STATUS_PARSE_ERROR"`, ...),
/// or `"unknown status"` for a value this library does not define. Never NULL; do not free.
#[unsafe(no_mangle)]
pub extern "C" fn sol_status_name(status: SolStatus) -> *const c_char {
    super::boundary("sol_status_name", c"unknown status".as_ptr(), || status_name(status).as_ptr())
}
