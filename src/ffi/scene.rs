//! `SolScene`: an opaque handle owning a [`Scene`] and a lazily rebuilt [`PreparedScene`].

use super::status::{FfiError, SolStatus};
use super::{boundary, guard};
use crate::scene::Scene;
use crate::trace::integrator::PreparedScene;
use parking_lot::{Mutex, RwLock, RwLockUpgradableReadGuard};
use std::ffi::{CStr, c_char};
use std::path::Path;
use std::sync::Arc;

/// An opaque scene: materials, geometry and sky. Create with `sol_scene_new`, fill with
/// `sol_scene_load`, free with `sol_scene_free`. A scene may be used from several threads: loads
/// are serialised and computations read a consistent snapshot.
pub struct SolScene {
    scene: RwLock<Scene>,
    /// The prepared (BVH + source samplers) form of `scene`, keyed by the scene version it was
    /// built from; rebuilt lazily by the first computation after an edit.
    prepared: Mutex<Option<(u64, Arc<PreparedScene>)>>,
}

// A handle may be shared between host threads: make sure that stays true.
const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<SolScene>();
};

impl SolScene {
    fn new() -> SolScene {
        SolScene {
            scene: RwLock::new(Scene::new()),
            prepared: Mutex::new(None),
        }
    }

    /// Read a file into a clone of the scene and swap it in only on success, so that a failed
    /// load leaves the scene exactly as it was.
    pub(crate) fn load(&self, path: &Path) -> crate::Result<()> {
        // An upgradable read serialises loads (no lost update) while computations keep reading.
        let guard = self.scene.upgradable_read();
        let mut next = guard.clone();
        next.load(path)?;
        let version = next.version;
        let mut write = RwLockUpgradableReadGuard::upgrade(guard);
        *write = next;
        drop(write);
        // Free a stale prepared scene early (it would be rebuilt lazily anyway).
        let mut cache = self.prepared.lock();
        if cache.as_ref().is_some_and(|(v, _)| *v != version) {
            *cache = None;
        }
        Ok(())
    }

    /// A read view of the scene (for tests and future queries).
    #[allow(dead_code)]
    pub(crate) fn read(&self) -> parking_lot::RwLockReadGuard<'_, Scene> {
        self.scene.read()
    }

    /// The prepared scene for the current scene version, building it if the scene changed.
    pub(crate) fn prepared(&self) -> Arc<PreparedScene> {
        let scene = self.scene.read();
        let mut cache = self.prepared.lock();
        if let Some((v, p)) = cache.as_ref()
            && *v == scene.version
        {
            return p.clone();
        }
        let p = Arc::new(PreparedScene::new(&scene));
        *cache = Some((scene.version, p.clone()));
        p
    }
}

/// Creates an empty scene and stores its handle in `*out`. Free it with `sol_scene_free`.
///
/// Returns `SOL_STATUS_NULL_ARGUMENT` if `out` is NULL (`*out` is written only on success).
///
/// # Safety
/// `out` must be NULL or valid for writing one pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_new(out: *mut *mut SolScene) -> SolStatus {
    guard("sol_scene_new", || {
        if out.is_null() {
            return Err(FfiError::null("sol_scene_new", "out"));
        }
        let handle = Box::into_raw(Box::new(SolScene::new()));
        // SAFETY: checked non-NULL; the caller promises it is writable.
        unsafe { out.write(handle) };
        Ok(())
    })
}

/// Frees a scene created by `sol_scene_new`. `NULL` is a no-op. The handle must not be in use by
/// another thread and must not be used afterwards.
///
/// # Safety
/// `scene` must be NULL or a handle from `sol_scene_new` that has not been freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_free(scene: *mut SolScene) {
    boundary("sol_scene_free", (), || {
        if !scene.is_null() {
            // SAFETY: the caller passes a live handle from `sol_scene_new`, freed once.
            drop(unsafe { Box::from_raw(scene) });
        }
    })
}

/// Reads a RADIANCE `.rad` file (also `.mat`, `.sky`; `!gensky`/`!gendaylit` lines are run
/// internally) or an `.obj` file (with its `.mtl`) and adds its contents to `scene`. Modifiers
/// defined by earlier loads are visible to later ones, so load materials before geometry.
///
/// `path` is a NUL-terminated UTF-8 path. On any error the scene is left unchanged.
/// Returns `SOL_STATUS_NULL_ARGUMENT` (NULL `scene` or `path`), `SOL_STATUS_INVALID_ARGUMENT`
/// (empty or non-UTF-8 path, unknown extension), `SOL_STATUS_IO_ERROR` (cannot read the file),
/// `SOL_STATUS_PARSE_ERROR` or `SOL_STATUS_UNSUPPORTED` (with the file and line in the message).
///
/// # Safety
/// `scene` must be NULL or a live handle; `path` must be NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_load(scene: *mut SolScene, path: *const c_char) -> SolStatus {
    const F: &str = "sol_scene_load";
    guard(F, || {
        // SAFETY: the caller passes NULL or a live handle.
        let scene = unsafe { scene.as_ref() }.ok_or_else(|| FfiError::null(F, "scene"))?;
        if path.is_null() {
            return Err(FfiError::null(F, "path"));
        }
        // SAFETY: non-NULL and NUL-terminated by contract.
        let bytes = unsafe { CStr::from_ptr(path) };
        let path = bytes.to_str().map_err(|e| {
            FfiError::invalid(
                F,
                format!(
                    "argument 'path' is not valid UTF-8 (invalid byte at offset {})",
                    e.valid_up_to()
                ),
            )
        })?;
        if path.is_empty() {
            return Err(FfiError::invalid(F, "argument 'path' is an empty string"));
        }
        scene
            .load(Path::new(path))
            .map_err(|e| FfiError::from_error(F, e))
    })
}

#[cfg(test)]
mod tests {
    use super::super::status::*;
    use super::*;
    use std::ffi::CString;

    /// Loads and computations from several threads on one handle: no deadlock, and each
    /// computation sees a whole scene (the sky, or the sky plus the black disc), never a half one.
    #[test]
    fn concurrent_loads_and_computations() {
        let dir = std::env::temp_dir().join(format!("solstice-ffi-scene-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let disc = dir.join("disc.rad");
        std::fs::write(
            &disc,
            "void plastic black\n0\n0\n5 0 0 0 0 0\n\nblack ring disc\n0\n0\n8 0 0 1 0 0 -1 0 1\n",
        )
        .unwrap();
        let sky = CString::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/samples/office/sky_uniform.rad"
        ))
        .unwrap();
        let disc = CString::new(disc.to_str().unwrap()).unwrap();
        let mut scene: *mut SolScene = std::ptr::null_mut();
        assert_eq!(unsafe { sol_scene_new(&mut scene) }, SOL_OK);
        assert_eq!(unsafe { sol_scene_load(scene, sky.as_ptr()) }, SOL_OK);
        struct Ptr(*mut SolScene);
        unsafe impl Send for Ptr {}
        unsafe impl Sync for Ptr {}
        let shared = Ptr(scene);
        std::thread::scope(|s| {
            for _ in 0..3 {
                s.spawn(|| {
                    let p = &shared;
                    let rays = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
                    for _ in 0..4 {
                        let mut lux = [0.0];
                        let st = unsafe {
                            super::super::sol_sensors_compute(
                                p.0,
                                rays.as_ptr(),
                                1,
                                std::ptr::null(),
                                lux.as_mut_ptr(),
                                std::ptr::null_mut(),
                            )
                        };
                        assert_eq!(st, SOL_OK);
                        assert!(lux[0] > 1000.0 && lux[0] < 6000.0, "{}", lux[0]);
                    }
                });
            }
            s.spawn(|| {
                let p = &shared;
                assert_eq!(unsafe { sol_scene_load(p.0, disc.as_ptr()) }, SOL_OK);
            });
        });
        assert_eq!(unsafe { (*scene).read().meshes.len() }, 1);
        unsafe { sol_scene_free(scene) };
        let _ = std::fs::remove_dir_all(&dir);
    }
}
