//! One error type for the whole library: every message says where (file:line, argument name) and what.

use std::fmt;

/// What kind of failure, so that the C ABI can map it to a status code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// Malformed or unsupported input data (scene, points, weather, images).
    Parse,
    /// A file could not be opened, read or written.
    Io,
    /// An argument or option is out of range or inconsistent.
    InvalidArgument,
    /// A feature RADIANCE has that Solstice does not (yet) implement.
    Unsupported,
    /// The computation was cancelled or ran out of budget.
    Cancelled,
    /// The GPU engine failed: no usable adapter, a device error (validation, out of memory,
    /// a limit exceeded) or a lost device.
    Gpu,
    /// Saved state (a cache file) belongs to another scene than the one it is used with.
    SceneMismatch,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    pub kind: ErrorKind,
    pub message: String,
}

impl Error {
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error { kind, message: message.into() }
    }
    pub fn parse(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Parse, message)
    }
    pub fn io(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Io, message)
    }
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::InvalidArgument, message)
    }
    pub fn unsupported(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Unsupported, message)
    }
    pub fn gpu(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Gpu, message)
    }
    /// Prefix the message with a location such as `office.rad:12`.
    pub fn at(mut self, location: &str) -> Self {
        self.message = format!("{location}: {}", self.message);
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;
