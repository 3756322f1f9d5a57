//! A scene that lives in the library while a host edits it and sessions render it: the scene
//! behind a read-write lock, and the prepared form (BVH + source samplers) of its latest version,
//! rebuilt on demand from cached bottom levels so that an edit costs what it changes.

use crate::accel::{Accel, BlasCache};
use crate::error::Result;
use crate::scene::Scene;
use crate::trace::integrator::PreparedScene;
use parking_lot::{Mutex, RwLock, RwLockReadGuard, RwLockUpgradableReadGuard};
use std::path::Path;
use std::sync::Arc;

/// A snapshot for one frame or one computation: everything is from one scene version.
#[derive(Clone)]
pub struct Snapshot {
    pub version: u64,
    pub prepared: Arc<PreparedScene>,
}

#[derive(Default)]
pub struct LiveScene {
    scene: RwLock<Scene>,
    /// The prepared form of `scene` at the version it was built from.
    prepared: Mutex<Option<Snapshot>>,
    /// Bottom levels kept between rebuilds (locked only while rebuilding).
    blas: Mutex<BlasCache>,
}

impl LiveScene {
    pub fn new() -> LiveScene {
        LiveScene::default()
    }

    /// Read a file into a copy of the scene and swap it in only on success, so that a failed
    /// load leaves the scene exactly as it was.
    pub fn load(&self, path: &Path, layer: u32) -> Result<()> {
        // An upgradable read serialises loads and edits (no lost update) while renders read.
        let guard = self.scene.upgradable_read();
        let mut next = guard.clone();
        next.load_into_layer(path, layer)?;
        *RwLockUpgradableReadGuard::upgrade(guard) = next;
        Ok(())
    }

    /// Apply an edit under the write lock. Edits validate before they change anything, so an
    /// error leaves the scene as it was.
    pub fn edit<T>(&self, f: impl FnOnce(&mut Scene) -> Result<T>) -> Result<T> {
        f(&mut self.scene.write())
    }

    /// A read view of the scene.
    pub fn read(&self) -> RwLockReadGuard<'_, Scene> {
        self.scene.read()
    }

    pub fn version(&self) -> u64 {
        self.scene.read().version
    }

    /// The prepared scene for the current version, rebuilding (incrementally) if it changed.
    pub fn snapshot(&self) -> Snapshot {
        let scene = self.scene.read();
        let mut cache = self.prepared.lock();
        if let Some(s) = cache.as_ref()
            && s.version == scene.version
        {
            return s.clone();
        }
        // Drop the stale one first: memory never holds two old versions.
        *cache = None;
        let accel = Accel::build_cached(&scene, &mut self.blas.lock());
        let snap = Snapshot { version: scene.version, prepared: Arc::new(PreparedScene::from_accel(&scene, accel)) };
        *cache = Some(snap.clone());
        snap
    }
}
