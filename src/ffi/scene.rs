//! `SolScene`: an opaque handle owning a live scene (`session::LiveScene`): loads, edits
//! (meshes, transforms, materials, layers, sky) and the version counter sessions watch.

use super::handles::{self, Kind};
use super::status::{FfiError, SolStatus};
use super::{boundary, guard};
use crate::session::LiveScene;
use crate::trace::integrator::PreparedScene;
use glam::DMat4;
use std::ffi::{CStr, c_char};
use std::path::Path;
use std::sync::Arc;

/// An opaque scene: materials, geometry and sky. Create with `sol_scene_new`, fill with
/// `sol_scene_load` and the edit functions, free with `sol_scene_free`. A scene may be used from
/// several threads: loads and edits are serialised, computations and sessions read a consistent
/// snapshot, and a session keeps the scene's contents alive until the session is freed.
pub struct SolScene {
    pub(crate) live: Arc<LiveScene>,
}

// A handle may be shared between host threads: make sure that stays true.
const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<SolScene>();
};

impl SolScene {
    /// A read view of the scene (for tests).
    #[allow(dead_code)]
    pub(crate) fn read(&self) -> parking_lot::RwLockReadGuard<'_, crate::scene::Scene> {
        self.live.read()
    }

    /// The prepared scene for the current scene version, building it if the scene changed.
    pub(crate) fn prepared(&self) -> Arc<PreparedScene> {
        self.live.snapshot().prepared
    }
}

/// The live scene behind a handle argument.
pub(crate) unsafe fn scene_arg<'a>(f: &str, scene: *const SolScene) -> Result<&'a SolScene, FfiError> {
    // SAFETY: forwarded from the caller's contract.
    unsafe { handles::get(f, "scene", Kind::Scene, scene) }
}

/// A NUL-terminated UTF-8 argument.
pub(crate) unsafe fn str_arg<'a>(f: &str, arg: &str, p: *const c_char) -> Result<&'a str, FfiError> {
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    // SAFETY: non-NULL and NUL-terminated by contract.
    let bytes = unsafe { CStr::from_ptr(p) };
    bytes.to_str().map_err(|e| {
        FfiError::invalid(
            f,
            format!("argument '{arg}' is not valid UTF-8 (invalid byte at offset {})", e.valid_up_to()),
        )
    })
}

/// A borrowed input array of `n` elements (NULL allowed when `n` is 0).
pub(crate) unsafe fn slice_arg<'a, T>(f: &str, arg: &str, p: *const T, n: usize) -> Result<&'a [T], FfiError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    if !(p as usize).is_multiple_of(std::mem::align_of::<T>()) {
        return Err(FfiError::invalid(f, format!("argument '{arg}' is not aligned")));
    }
    if n.checked_mul(std::mem::size_of::<T>()).is_none_or(|b| b > isize::MAX as usize) {
        return Err(FfiError::invalid(f, format!("argument '{arg}' has too many elements ({n})")));
    }
    // SAFETY: the caller promises `n` readable elements, checked non-NULL and aligned.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// Write an out-parameter (only on success).
pub(crate) unsafe fn write_out<T>(f: &str, arg: &str, p: *mut T, value: T) -> Result<(), FfiError> {
    if p.is_null() {
        return Err(FfiError::null(f, arg));
    }
    // SAFETY: non-NULL and writable by contract.
    unsafe { p.write(value) };
    Ok(())
}

fn check_out<T>(f: &str, arg: &str, p: *mut T) -> Result<(), FfiError> {
    if p.is_null() { Err(FfiError::null(f, arg)) } else { Ok(()) }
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
        check_out("sol_scene_new", "out", out)?;
        let handle = Box::into_raw(Box::new(SolScene { live: Arc::new(LiveScene::new()) }));
        handles::register(Kind::Scene, handle as *const ());
        // SAFETY: checked non-NULL; the caller promises it is writable.
        unsafe { out.write(handle) };
        Ok(())
    })
}

/// Frees a scene created by `sol_scene_new`. `NULL` is a no-op, and so is a handle that is not
/// alive (freed already): the library never frees a handle twice. Sessions of the scene keep
/// its contents until they are freed themselves. The handle must not be in use by another
/// thread and must not be used afterwards.
///
/// # Safety
/// `scene` must be NULL or a handle from `sol_scene_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_free(scene: *mut SolScene) {
    boundary("sol_scene_free", (), || {
        if !scene.is_null() && handles::unregister(Kind::Scene, scene as *const ()) {
            // SAFETY: it was registered, so it is a live handle from `sol_scene_new`, freed once.
            drop(unsafe { Box::from_raw(scene) });
        }
    })
}

/// Reads a RADIANCE `.rad` file (also `.mat`, `.sky`; `!gensky`/`!gendaylit` lines are run
/// internally) or an `.obj` file (with its `.mtl`) and adds its contents to `scene`, on layer 0.
/// Modifiers defined by earlier loads are visible to later ones, so load materials before
/// geometry.
///
/// `path` is a NUL-terminated UTF-8 path. On any error the scene is left unchanged.
/// Returns `SOL_STATUS_NULL_ARGUMENT` (NULL `scene` or `path`), `SOL_STATUS_INVALID_ARGUMENT`
/// (empty or non-UTF-8 path, unknown extension, freed handle), `SOL_STATUS_IO_ERROR` (cannot
/// read the file), `SOL_STATUS_PARSE_ERROR` or `SOL_STATUS_UNSUPPORTED` (with the file and line
/// in the message).
///
/// # Safety
/// `scene` must be NULL or a scene handle; `path` must be NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_load(scene: *mut SolScene, path: *const c_char) -> SolStatus {
    // SAFETY: forwarded.
    unsafe { load("sol_scene_load", scene, path, 0) }
}

/// Like `sol_scene_load`, putting the file's geometry on `layer` (for `sol_layer_set_visible`).
/// File geometry of one layer shares one bottom-level BVH, so loading or toggling a layer never
/// rebuilds the others.
///
/// # Safety
/// As `sol_scene_load`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_load_layer(scene: *mut SolScene, path: *const c_char, layer: u32) -> SolStatus {
    // SAFETY: forwarded.
    unsafe { load("sol_scene_load_layer", scene, path, layer) }
}

unsafe fn load(f: &'static str, scene: *mut SolScene, path: *const c_char, layer: u32) -> SolStatus {
    guard(f, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(f, scene) }?;
        let path = unsafe { str_arg(f, "path", path) }?;
        if path.is_empty() {
            return Err(FfiError::invalid(f, "argument 'path' is an empty string"));
        }
        scene.live.load(Path::new(path), layer).map_err(|e| FfiError::from_error(f, e))
    })
}

/// Defines one RADIANCE material from its text, e.g. `"void plastic grey 0 0 5 .5 .5 .5 0 0"`
/// (any material type Solstice reads; it may be modified by a pattern already in the scene), and
/// stores its id in `*id`. A later definition of the same name is a new material; meshes keep
/// the one they were given. Returns `SOL_STATUS_PARSE_ERROR` with the line for bad text and
/// `SOL_STATUS_INVALID_ARGUMENT` if the text holds a surface or more than one definition.
///
/// # Safety
/// `scene` a scene handle; `rad_text` NULL or NUL-terminated; `id` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_material_define(scene: *mut SolScene, rad_text: *const c_char, id: *mut u32) -> SolStatus {
    const F: &str = "sol_material_define";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let text = unsafe { str_arg(F, "rad_text", rad_text) }?;
        check_out(F, "id", id)?;
        let m = scene.live.edit(|s| s.define_material_text(text)).map_err(|e| FfiError::from_error(F, e))?;
        unsafe { write_out(F, "id", id, m) }
    })
}

/// Looks up a material (or a modifier chain ending in one) by name, from the scene's files or
/// `sol_material_define`, and stores its id in `*id`. Unknown names are
/// `SOL_STATUS_INVALID_ARGUMENT` with the name in the message.
///
/// # Safety
/// `scene` a scene handle; `name` NULL or NUL-terminated; `id` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_material_find(scene: *mut SolScene, name: *const c_char, id: *mut u32) -> SolStatus {
    const F: &str = "sol_material_find";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let name = unsafe { str_arg(F, "name", name) }?;
        check_out(F, "id", id)?;
        // Resolving interns the material: an edit under the write lock (the version is unchanged).
        let m = scene.live.edit(|s| s.find_material(name)).map_err(|e| FfiError::from_error(F, e))?;
        unsafe { write_out(F, "id", id, m) }
    })
}

/// Adds a triangle mesh and stores its id in `*mesh_id`.
///
/// - `xyz`: `n_vertices × 3` doubles, world coordinates in metres (finite, |x| ≤ 1e7).
/// - `indices`: `n_triangles × 3` vertex indices (each < `n_vertices`), counter-clockwise seen
///   from the front. Zero-area triangles are dropped (a scene warning).
/// - `material`: an id from `sol_material_define` or `sol_material_find`.
/// - `layer`: any number; `sol_layer_set_visible` shows and hides layers.
///
/// The mesh gets its own bottom-level BVH: moving, re-materialing or hiding it later rebuilds
/// only the top level. Returns `SOL_STATUS_INVALID_ARGUMENT` naming the bad vertex, index or id.
///
/// # Safety
/// `scene` a scene handle; the arrays NULL or valid for their lengths; `mesh_id` NULL or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn sol_mesh_add(
    scene: *mut SolScene,
    xyz: *const f64,
    n_vertices: u32,
    indices: *const u32,
    n_triangles: u32,
    material: u32,
    layer: u32,
    mesh_id: *mut u32,
) -> SolStatus {
    const F: &str = "sol_mesh_add";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let xyz = unsafe { slice_arg(F, "xyz", xyz, n_vertices as usize * 3) }?;
        let indices = unsafe { slice_arg(F, "indices", indices, n_triangles as usize * 3) }?;
        check_out(F, "mesh_id", mesh_id)?;
        let id = scene
            .live
            .edit(|s| s.add_mesh(&format!("mesh{}", s.meshes.len()), xyz, indices, material, layer))
            .map_err(|e| FfiError::from_error(F, e))?;
        unsafe { write_out(F, "mesh_id", mesh_id, id as u32) }
    })
}

/// Replaces a mesh's vertices and triangles (same array conventions as `sol_mesh_add`); its
/// material, layer and transform stay. Rebuilds that mesh's bottom-level BVH only.
///
/// # Safety
/// As `sol_mesh_add`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_mesh_replace(
    scene: *mut SolScene,
    mesh: u32,
    xyz: *const f64,
    n_vertices: u32,
    indices: *const u32,
    n_triangles: u32,
) -> SolStatus {
    const F: &str = "sol_mesh_replace";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let xyz = unsafe { slice_arg(F, "xyz", xyz, n_vertices as usize * 3) }?;
        let indices = unsafe { slice_arg(F, "indices", indices, n_triangles as usize * 3) }?;
        scene.live.edit(|s| s.replace_mesh(mesh as usize, xyz, indices)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Sets a mesh's local-to-world transform: 16 doubles, a 4×4 matrix in row-major order
/// (translation in elements 3, 7, 11; last row 0 0 0 1), applied to the mesh's vertices as
/// given to `sol_mesh_add`. It must be finite and invertible. Rebuilds only the top-level BVH.
///
/// # Safety
/// `scene` a scene handle; `matrix` NULL or 16 readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_mesh_set_transform(scene: *mut SolScene, mesh: u32, matrix: *const f64) -> SolStatus {
    const F: &str = "sol_mesh_set_transform";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let m = unsafe { slice_arg(F, "matrix", matrix, 16) }?;
        let rows: [f64; 16] = m.try_into().expect("16 elements");
        let t = DMat4::from_cols_array(&rows).transpose();
        scene.live.edit(|s| s.set_mesh_transform(mesh as usize, t)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Gives a mesh another material (an id from `sol_material_define`/`sol_material_find`).
///
/// # Safety
/// `scene` a scene handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_mesh_set_material(scene: *mut SolScene, mesh: u32, material: u32) -> SolStatus {
    const F: &str = "sol_mesh_set_material";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        scene.live.edit(|s| s.set_mesh_material(mesh as usize, material)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Removes a mesh. Its id is not reused; using it again is `SOL_STATUS_INVALID_ARGUMENT`.
///
/// # Safety
/// `scene` a scene handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_mesh_remove(scene: *mut SolScene, mesh: u32) -> SolStatus {
    const F: &str = "sol_mesh_remove";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        scene.live.edit(|s| s.remove_mesh(mesh as usize)).map_err(|e| FfiError::from_error(F, e))
    })
}

/// Shows (`visible` = 1) or hides (0) every mesh on `layer`; other values are rejected.
/// Rebuilds only the top-level BVH. Showing a visible layer changes nothing (no new version).
///
/// # Safety
/// `scene` a scene handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_layer_set_visible(scene: *mut SolScene, layer: u32, visible: u8) -> SolStatus {
    const F: &str = "sol_layer_set_visible";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        let visible = match visible {
            0 => false,
            1 => true,
            v => return Err(FfiError::invalid(F, format!("argument 'visible' is {v}: must be 0 or 1"))),
        };
        scene
            .live
            .edit(|s| {
                s.set_layer_visible(layer, visible);
                Ok(())
            })
            .map_err(|e| FfiError::from_error(F, e))
    })
}

/// Stores the scene's version in `*version`: a counter bumped by every load and edit. Sessions
/// restart their accumulation when it changes.
///
/// # Safety
/// `scene` a scene handle; `version` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sol_scene_version(scene: *const SolScene, version: *mut u64) -> SolStatus {
    const F: &str = "sol_scene_version";
    guard(F, || {
        // SAFETY: forwarded from the caller's contract.
        let scene = unsafe { scene_arg(F, scene) }?;
        unsafe { write_out(F, "version", version, scene.live.version()) }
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
        std::fs::write(&disc, "void plastic black\n0\n0\n5 0 0 0 0 0\n\nblack ring disc\n0\n0\n8 0 0 1 0 0 -1 0 1\n")
            .unwrap();
        let sky = CString::new(concat!(env!("CARGO_MANIFEST_DIR"), "/samples/office/sky_uniform.rad")).unwrap();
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
