//! Which handles are alive: every `_new` registers its pointer and every `_free` removes it, so a
//! freed (or never created) handle passed back is reported as an invalid argument instead of
//! being dereferenced — as far as it is detectable (an address the allocator has reused for a new
//! handle of the same type cannot be told apart).

use super::status::FfiError;
use parking_lot::Mutex;
use std::collections::HashSet;

/// The kinds of handle, each with its own set so that a scene passed as a session is caught.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum Kind {
    Scene,
    Session,
    Weather,
    Matrix,
    Cache,
}

static LIVE: Mutex<Option<HashSet<(Kind, usize)>>> = Mutex::new(None);

pub(crate) fn register(kind: Kind, p: *const ()) {
    LIVE.lock().get_or_insert_with(HashSet::new).insert((kind, p as usize));
}

/// Forget a handle; false if it was not alive (double free, foreign pointer).
pub(crate) fn unregister(kind: Kind, p: *const ()) -> bool {
    LIVE.lock().as_mut().is_some_and(|s| s.remove(&(kind, p as usize)))
}

pub(crate) fn is_live(kind: Kind, p: *const ()) -> bool {
    LIVE.lock().as_ref().is_some_and(|s| s.contains(&(kind, p as usize)))
}

/// A live handle of `kind` as a reference, or NULL/invalid-argument errors naming `arg`.
///
/// # Safety
/// A registered pointer must still point to its object (guaranteed while it is registered,
/// unless another thread frees it during the call, which the ABI forbids).
pub(crate) unsafe fn get<'a, T>(f: &str, arg: &str, kind: Kind, p: *const T) -> Result<&'a T, FfiError> {
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    if !is_live(kind, p.cast()) {
        return Err(FfiError::invalid(
            f,
            format!("argument '{arg}' is not a live {} handle (freed already, or never created)", name(kind)),
        ));
    }
    // SAFETY: registered handles point to live objects (see above).
    Ok(unsafe { &*p })
}

fn name(kind: Kind) -> &'static str {
    match kind {
        Kind::Scene => "SolScene",
        Kind::Session => "SolSession",
        Kind::Weather => "SolWeather",
        Kind::Matrix => "SolMatrix",
        Kind::Cache => "SolCache",
    }
}
