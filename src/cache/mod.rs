//! A parallel multiple-bounce irradiance cache (the thesis' Algorithm 4.1, with RADIANCE's record
//! validity from `ambient.c`): an explicit, opt-in estimator whose error is measured and stated
//! apart from its standard error (issue 16).
//!
//! What is cached is the *indirect* irradiance E_ind of diffuse surfaces: light that reached the
//! surface after at least one reflection. Direct light (sun, sky, `light` sources, through glass)
//! is sampled explicitly at every use, so shadows and sun patches stay sharp. An estimate that
//! uses the cache sends gather rays; at the first diffuse surface y a ray meets it takes
//! `direct(y) + ρ(y)/π · E_ind(y)` with E_ind(y) interpolated from the records, or, where no record
//! covers y (a miss), the unbiased path-traced radiance of y.
//!
//! - [`placement`]: where records go: candidates at the primary hits of the given sensors and
//!   views and down their bounce tree, a cell-based greedy selection (coarse, then fine records
//!   where the coarse ones leave gaps), split-sphere radii clamped to [r_min, r_max].
//! - [`fixed`]: the fixed-size placement, a comparison mode (`CacheOptions::fixed_records`):
//!   k-means clusters of the candidates, a record count given in advance (Accelerad's cache).
//! - [`build`]: irradiance sampled in reverse bounce order (deepest level first, each level's
//!   gather reading the deeper levels' records; the deepest level path-traces).
//! - [`record`], [`lookup`]: one record and its validity; the BVH over records.
//! - [`file`]: save and load, with a header carrying a magic, the format version and the scene
//!   fingerprint the cache was built for.
//! - [`update`]: the cache of an edited scene: records the edit can change dropped or
//!   re-sampled, the rest kept.
//! - [`sensors`]: illuminance at sensors through the cache, with the cache bias measured
//!   against unbiased path tracing on a validation subset.

pub mod build;
pub mod file;
pub mod fingerprint;
pub mod fixed;
pub mod hessian;
pub mod lookup;
pub mod placement;
pub mod record;
pub mod sensors;
pub mod update;

pub use build::build_cache;
pub use record::Record;

use crate::accel::{Accel, offset_point};
use crate::trace::TraceSettings;
use glam::Vec3;
use lookup::RecordTree;
use std::time::Duration;

/// How a cache is built (RADIANCE's names where they mean the same thing).
#[derive(Clone, Debug)]
pub struct CacheOptions {
    /// Seed of every random sequence of the build; the same seed gives the same cache on any
    /// thread count.
    pub seed: u32,
    /// Levels of records (bounces cached): light beyond them comes from path tracing at the
    /// deepest level, so this trades build time for nothing but bias in the deep tail's noise.
    pub bounces: u32,
    /// -aa: interpolation accuracy; a record is valid within `accuracy × radius`.
    pub accuracy: f32,
    /// -ar: r_min = scene size / resolution; r_max = min(64 r_min, 0.2 × scene size).
    pub resolution: f32,
    /// -ad: hemisphere samples of a level-1 record; level n takes 0.5^(n−1) of them (at least
    /// `min_gather_samples`), as RADIANCE's ray weight does.
    pub gather_samples: u32,
    pub min_gather_samples: u32,
    /// Rays per sensor, view pixel and record that find the next level's candidates and the
    /// records' radii (coarse geometry sampling).
    pub placement_rays: u32,
    /// View pixels sampled per axis for candidates (views only).
    pub view_resolution: u32,
    /// Upper bound on the records of one level (a safety cap; the greedy selection stops there).
    pub max_records_per_level: usize,
    /// Some(k): the fixed-size comparison mode ([`fixed`]): k records per level chosen by
    /// k-means (Accelerad's `-ac`) instead of the dynamic cell-based placement. Kept only to
    /// chart where a record count fixed in advance fails; not in the C ABI.
    pub fixed_records: Option<u32>,
    /// How a record's radii are set from its probe rays.
    pub radii: RadiusRule,
    /// Path tracing settings for the direct part, the fallback and the deepest level.
    pub trace: TraceSettings,
}

/// How a record's validity radii follow from its probe rays.
///
/// The default is the split sphere: measured on the office (BENCHMARKS.md §9, "Record radii"),
/// the geometric Hessian bound gives no smaller error at the same record count (it sees
/// distances, not the sun patches that make most of the cache's error), and at the same `-aa`
/// it places 1.8× the records for the same RMS error; the radiometric bound was worse.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RadiusRule {
    /// The Hessian bound of [`hessian`]: an ellipse whose radii follow the curvature that the
    /// record's probe distances allow.
    Hessian,
    /// Ward's split sphere: a disc of the hits' harmonic mean distance (RADIANCE before 5.0).
    #[default]
    SplitSphere,
    /// Placement by the split sphere; then each level's radii from the radiometric Hessian bound
    /// of its gather samples ([`hessian::RadiometricBound`]), set before shallower levels read it.
    RadiometricHessian,
}

impl RadiusRule {
    pub fn parse(s: &str) -> crate::Result<RadiusRule> {
        match s {
            "hessian" => Ok(RadiusRule::Hessian),
            "split-sphere" => Ok(RadiusRule::SplitSphere),
            "radiometric" => Ok(RadiusRule::RadiometricHessian),
            _ => {
                Err(crate::Error::invalid(format!("radius rule '{s}': expected split-sphere, hessian or radiometric")))
            }
        }
    }
}

impl Default for CacheOptions {
    fn default() -> Self {
        CacheOptions {
            seed: 1,
            bounces: 4,
            accuracy: 0.15,
            resolution: 256.0,
            gather_samples: 512,
            min_gather_samples: 64,
            placement_rays: 32,
            view_resolution: 64,
            max_records_per_level: 200_000,
            fixed_records: None,
            radii: RadiusRule::SplitSphere,
            trace: TraceSettings::default(),
        }
    }
}

impl CacheOptions {
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |what: &str| Err(crate::Error::invalid(format!("cache options: {what}")));
        if self.bounces == 0 || self.bounces > 32 {
            return bad(&format!("bounces {} must be 1..=32", self.bounces));
        }
        if !(self.accuracy > 0.0 && self.accuracy <= 1.0) {
            return bad(&format!("accuracy {} must be in (0, 1]", self.accuracy));
        }
        if !(self.resolution >= 1.0 && self.resolution.is_finite()) {
            return bad(&format!("resolution {} must be finite and >= 1", self.resolution));
        }
        if self.gather_samples < 4 || self.min_gather_samples < 4 || self.placement_rays < 4 {
            return bad("gather_samples, min_gather_samples and placement_rays must be >= 4");
        }
        if self.fixed_records == Some(0) {
            return bad("fixed_records must be >= 1");
        }
        if self.view_resolution == 0 {
            return bad("view_resolution must be >= 1");
        }
        Ok(())
    }

    /// (r_min, r_max) for a scene of size `size` (the accelerator's bounding cube).
    pub fn radius_limits(&self, size: f32) -> (f32, f32) {
        let r_min = size / self.resolution;
        (r_min, (64.0 * r_min).min(0.2 * size).max(r_min))
    }
}

/// The cache as the path tracer reads it: every record level, shadow-tested.
pub struct CacheLookup<'a> {
    pub cache: &'a IrradianceCache,
    pub accel: &'a crate::accel::Accel,
}

impl crate::trace::integrator::IndirectLookup for CacheLookup<'_> {
    fn indirect(&self, p: glam::Vec3, n: glam::Vec3) -> Option<glam::Vec3> {
        self.cache.lookup(self.accel, p, n, 0)
    }
}

/// Figures about a cache (`sol_cache_info`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CacheInfo {
    pub records: usize,
    pub bounces: u32,
    pub build_time: Duration,
    /// Bytes held by the records and their lookup tree.
    pub memory_bytes: usize,
    /// The scene fingerprint the cache was built for (see [`fingerprint`]).
    pub scene_fingerprint: u64,
    /// Records per level (index 0 = level 1).
    pub records_per_level: Vec<usize>,
}

/// Records and their lookup structure.
#[derive(Clone, Debug)]
pub struct IrradianceCache {
    pub records: Vec<Record>,
    pub accuracy: f32,
    pub bounces: u32,
    pub scene_fingerprint: u64,
    pub build_time: Duration,
    tree: RecordTree,
}

impl IrradianceCache {
    pub fn new(
        records: Vec<Record>,
        accuracy: f32,
        bounces: u32,
        scene_fingerprint: u64,
        build_time: Duration,
    ) -> IrradianceCache {
        let tree = RecordTree::build(&records, accuracy);
        IrradianceCache { records, accuracy, bounces, scene_fingerprint, build_time, tree }
    }

    pub fn info(&self) -> CacheInfo {
        let mut per_level = vec![0usize; self.bounces as usize];
        for r in &self.records {
            if let Some(c) = per_level.get_mut(r.level as usize - 1) {
                *c += 1;
            }
        }
        CacheInfo {
            records: self.records.len(),
            bounces: self.bounces,
            build_time: self.build_time,
            memory_bytes: self.records.len() * (std::mem::size_of::<Record>() + 2 * 4 + 16),
            scene_fingerprint: self.scene_fingerprint,
            records_per_level: per_level,
        }
    }

    /// Interpolated indirect irradiance at `x` (normal `n`, scene frame) from records of a level
    /// deeper than `above_level` (0 = all), or None on a miss. Only records that see `x` count:
    /// a shadow test from each record to `x` keeps a record from lending its light through a
    /// wall (RADIANCE's `plugaleak` does this for directions the corral marks).
    pub fn lookup(&self, accel: &Accel, x: Vec3, n: Vec3, above_level: u8) -> Option<Vec3> {
        lookup_in(&self.records, &self.tree, self.accuracy, accel, x, n, above_level)
    }
}

/// [`IrradianceCache::lookup`] over a record set that is still being filled.
pub(crate) fn lookup_in(
    records: &[Record],
    tree: &RecordTree,
    accuracy: f32,
    accel: &Accel,
    x: Vec3,
    n: Vec3,
    above_level: u8,
) -> Option<Vec3> {
    let mut sum = Vec3::ZERO;
    let mut wsum = 0.0f32;
    let xo = offset_point(x, n);
    tree.for_each_near(x, |i| {
        let r = &records[i as usize];
        if r.level <= above_level {
            return;
        }
        let Some(w) = r.weight(x, n, accuracy) else { return };
        let from = offset_point(r.position, r.normal);
        let to = xo - from;
        let dist = to.length();
        if dist > 1e-6 && !accel.unoccluded(from, to / dist, dist, |_, _, _, _| true) {
            return;
        }
        sum += r.irradiance * w;
        wsum += w;
    });
    if wsum > 1e-6 { Some(sum / wsum) } else { None }
}
