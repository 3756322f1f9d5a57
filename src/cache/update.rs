//! Keeping a cache through an edit (issue 16, "Edits"): the records an edit can change are found,
//! dropped or re-sampled, and the rest kept, so a shade toggle costs what it changes.
//!
//! How "can change" is decided, for the boxes of the meshes that changed (each mesh's old and new
//! world bounding box, from [`SceneKeys::changed_boxes`]):
//! - **dropped**: a record whose validity sphere (radius = its ambient radius) meets a box. The
//!   surface under it may have moved or gone; look-ups there miss and path-trace until a rebuild.
//! - **re-sampled**: a record of which the edit can change at least [`RESAMPLE_SHARE`] of the
//!   indirect irradiance ([`changeable_share`]: probe rays in the record's gather directions that
//!   meet a box, or land on a surface whose sun ray crosses a box or whose own hemisphere meets
//!   one). Tracing the edited scene alone is enough to see a change: a surface that now blocks a
//!   view lies inside a new box, where the ray counts as having met it. Re-sampling runs in
//!   reverse bounce order, so a level reads the re-sampled deeper levels.
//! - **kept**: every other record, with its old value. What remains of an edit's change in them
//!   (under 4 % by the estimate, or light reaching them by more than two bounces) is not hidden:
//!   it is part of the cache bias that the view's validation
//!   ([`crate::session::cached::view_cache_error`]) measures against unbiased paths in the
//!   edited scene.
//!
//! A change of materials or distant sources (a sky change) re-samples every record and keeps the
//! placement (the geometry sampling).
//!
//! A box seen only by way of a mirror is not found: such records are kept unless other rays count.

use super::build::{Tracers, direct_settings, sample_irradiance};
use super::fingerprint::WorldBox;
use super::lookup::RecordTree;
use super::{CacheOptions, IrradianceCache, Record};
use crate::material::Material;
use crate::material::normal::NormalKind;
use crate::trace::rng::{Sampler, hash_combine};
use crate::trace::sampling::cosine_hemisphere;
use crate::trace::{PreparedScene, Tracer};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Rays from a record that estimate the share of its light an edit can change.
pub const PROBE_RAYS: u32 = 32;
/// Rays from each surface a probe ray meets.
pub const SECOND_RAYS: u32 = 4;
/// A record is re-sampled when an edit can change at least this share of its indirect
/// irradiance; smaller changes are left to the stated bias. With 32 probes a record needs two
/// rays that meet a box (one could be chance: a box of 0.5 % of the hemisphere is met by one of
/// 32 rays in 15 % of the records).
pub const RESAMPLE_SHARE: f32 = 0.04;
const VISIBILITY_KEY: u32 = 0x0ca0_a15e;
const UPDATE_KEY: u32 = 0x0ca0_0ed1;

/// What an update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Records of the cache before the edit.
    pub before: usize,
    pub kept: usize,
    pub resampled: usize,
    pub dropped: usize,
    pub elapsed: Duration,
}

impl UpdateStats {
    /// Fraction of the records that survived with their values.
    pub fn kept_fraction(&self) -> f64 {
        if self.before == 0 { 0.0 } else { self.kept as f64 / self.before as f64 }
    }
}

/// What happens to one record.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fate {
    Keep,
    Resample,
    Drop,
}

/// The cache for the edited scene `scene` (fingerprint `fingerprint`) from `cache`, given what
/// changed: `changed` = the world boxes of the changed meshes, or None when every record's light
/// may have changed (materials or sources). `old_center` is the scene-frame origin the records
/// were stored in (the accelerator's centre before the edit); records move with it. `options`
/// gives the gather samples and the seed of the re-sampling; its accuracy and bounces are the
/// cache's own.
pub fn update_cache(
    cache: &IrradianceCache,
    old_center: DVec3,
    changed: Option<&[WorldBox]>,
    scene: &PreparedScene,
    fingerprint: u64,
    options: &CacheOptions,
) -> (IrradianceCache, UpdateStats) {
    let start = Instant::now();
    let accel = &scene.accel;
    let shift = (old_center - accel.center).as_vec3();
    let moved: Vec<Record> = cache.records.iter().map(|r| Record { position: r.position + shift, ..*r }).collect();
    let boxes: Option<Vec<(Vec3, Vec3)>> =
        changed.map(|b| b.iter().map(|(lo, hi)| (accel.to_frame(*lo), accel.to_frame(*hi))).collect());
    let pad = box_pad(scene);
    let boxes: Option<Vec<(Vec3, Vec3)>> = boxes.map(|b| b.into_iter().map(|(lo, hi)| (lo - pad, hi + pad)).collect());
    let fates: Vec<Fate> = match &boxes {
        None => vec![Fate::Resample; moved.len()],
        Some(b) if b.is_empty() => vec![Fate::Keep; moved.len()],
        Some(b) => {
            let changed = Changed {
                boxes: b,
                with_sun_patches: b.iter().copied().chain(sun_patch_boxes(scene, b, options.seed)).collect(),
                suns: scene.env.suns().map(|(d, _)| d.dir).collect(),
            };
            moved
                .par_iter()
                .enumerate()
                .map(|(i, r)| fate(scene, r, i as u32, &changed, cache.accuracy, options.seed))
                .collect()
        }
    };
    let mut records = Vec::with_capacity(moved.len());
    let mut resample = Vec::new();
    for (r, f) in moved.iter().zip(&fates) {
        match f {
            Fate::Drop => continue,
            Fate::Resample => resample.push(records.len()),
            Fate::Keep => {}
        }
        records.push(*r);
    }
    let count = |f: Fate| fates.iter().filter(|&&x| x == f).count();
    let stats = UpdateStats {
        before: moved.len(),
        kept: count(Fate::Keep),
        resampled: count(Fate::Resample),
        dropped: count(Fate::Drop),
        elapsed: Duration::ZERO,
    };
    let a = cache.accuracy;
    let tree = RecordTree::build(&records, a);
    let direct_trace = direct_settings(&options.trace);
    let t = Tracers { direct: Tracer::new(scene, &direct_trace), full: Tracer::new(scene, &options.trace) };
    // A seed apart from the build's, so re-sampled values are fresh draws.
    let seed = hash_combine(UPDATE_KEY, options.seed);
    for level in (1..=cache.bounces as u8).rev() {
        let todo: Vec<usize> = resample.iter().copied().filter(|&i| records[i].level == level).collect();
        if todo.is_empty() {
            continue;
        }
        // Radii stay as built (a radiometric cache's too: the edit's change is in the stated bias).
        let values = sample_irradiance(&t, &records, &tree, a, &todo, level, options, seed, None);
        for (&i, (e, _)) in todo.iter().zip(values) {
            records[i].irradiance = e;
        }
    }
    let build_time = cache.build_time + start.elapsed();
    let updated = IrradianceCache::new(records, a, cache.bounces, fingerprint, build_time);
    (updated, UpdateStats { elapsed: start.elapsed(), ..stats })
}

/// Flat boxes (a planar shade) get this thickness, so that rays can enter them.
fn box_pad(scene: &PreparedScene) -> Vec3 {
    Vec3::splat(1e-4 * scene.accel.size.max(1.0))
}

/// What an edit changed, in the scene frame, for every record's test.
struct Changed<'a> {
    /// The changed meshes' boxes (padded).
    boxes: &'a [(Vec3, Vec3)],
    /// Those and the boxes of the surfaces whose sunlight they can change ([`sun_patch_boxes`]),
    /// which count as changed for the share but drop no record.
    with_sun_patches: Vec<(Vec3, Vec3)>,
    /// Directions to the suns.
    suns: Vec<Vec3>,
}

/// Whether record `r` (index `i`) is dropped, re-sampled or kept.
fn fate(scene: &PreparedScene, r: &Record, i: u32, changed: &Changed, accuracy: f32, seed: u32) -> Fate {
    let valid = accuracy * r.max_radius();
    if changed.boxes.iter().any(|&(lo, hi)| r.position.clamp(lo, hi).distance(r.position) < valid) {
        return Fate::Drop;
    }
    let key = hash_combine(VISIBILITY_KEY, i);
    if changeable_share(scene, r, &changed.with_sun_patches, &changed.suns, key, seed) >= RESAMPLE_SHARE {
        Fate::Resample
    } else {
        Fate::Keep
    }
}

/// An estimate of the share of the record's indirect irradiance an edit inside `boxes` can
/// change, as if every direction brought the same radiance, except that a changed sun is
/// counted in full. [`PROBE_RAYS`] cosine-distributed rays leave the record (the directions its
/// gather samples); a ray counts 1 when it meets a box before its first opaque surface y (glass
/// and pure transmitters are passed), or when y's ray to a sun crosses a box (the edit moves a
/// shadow or a sun patch), and otherwise the share of [`SECOND_RAYS`] cosine rays from y that
/// meet a box (the edit changes y's light; y's reflectance is taken as 1, an upper bound).
fn changeable_share(
    scene: &PreparedScene,
    r: &Record,
    boxes: &[(Vec3, Vec3)],
    suns: &[Vec3],
    key: u32,
    seed: u32,
) -> f32 {
    let origin = r.position + r.normal * 1.1e-4;
    let mut share = 0.0f32;
    for k in 0..PROBE_RAYS {
        let mut s = Sampler::new(seed, key, k);
        let (u1, u2) = s.next_2d();
        let dir = cosine_hemisphere(r.normal, u1, u2);
        let Some((y, n)) = (match first_opaque(scene, origin, dir, boxes) {
            Reach::Box => {
                share += 1.0;
                continue;
            }
            Reach::Surface(y, n) => Some((y, n)),
            Reach::Nothing => None,
        }) else {
            continue;
        };
        let n = if n.dot(dir) > 0.0 { -n } else { n };
        let yo = y + n * 1.1e-4;
        if suns.iter().any(|&d| d.dot(n) > 0.0 && sun_through_box(scene, yo, d, boxes)) {
            share += 1.0;
            continue;
        }
        let mut met = 0;
        for _ in 0..SECOND_RAYS {
            let (v1, v2) = s.next_2d();
            if matches!(first_opaque(scene, yo, cosine_hemisphere(n, v1, v2), boxes), Reach::Box) {
                met += 1;
            }
        }
        share += met as f32 / SECOND_RAYS as f32;
    }
    share / PROBE_RAYS as f32
}

/// Sun rays per changed box that find the surfaces whose sunlight the box can change.
const SUN_PATCH_RAYS: u32 = 1024;
const SUN_PATCH_KEY: u32 = 0x0ca0_5a7c;

/// Surfaces whose sunlight an edit inside `boxes` can change — its sun patch or shadow: from
/// points drawn in each box that the sun reaches, rays continue away from the sun past the box
/// (through glass) to the first opaque surface. The points found are boxed per mesh they lie on.
/// A sun patch is the brightest thing a room's records see, so a record that sees one, or sees
/// a surface lit by one, is as changed as one that sees the shade itself.
fn sun_patch_boxes(scene: &PreparedScene, boxes: &[(Vec3, Vec3)], seed: u32) -> Vec<(Vec3, Vec3)> {
    let mut per_mesh: std::collections::BTreeMap<u32, (Vec3, Vec3)> = Default::default();
    for (b, &(lo, hi)) in boxes.iter().enumerate() {
        for (si, (sun, _)) in scene.env.suns().enumerate() {
            let d = sun.dir;
            let key = hash_combine(hash_combine(SUN_PATCH_KEY, b as u32), si as u32);
            for k in 0..SUN_PATCH_RAYS {
                let mut s = Sampler::new(seed, key, k);
                let (u1, u2) = s.next_2d();
                let p = lo + (hi - lo) * Vec3::new(u1, u2, s.next_1d());
                // In the sun with the box empty: nothing opaque between the box and the sun.
                let Some(up) = exit_distance(p, d, lo, hi) else { continue };
                if !matches!(first_opaque(scene, p + d * up, d, &[]), Reach::Nothing) {
                    continue;
                }
                let Some(down) = exit_distance(p, -d, lo, hi) else { continue };
                let o = p - d * down;
                let Some(hit) = first_opaque_hit(scene, o, -d) else { continue };
                let y = o - d * hit.t;
                let e = per_mesh.entry(hit.mesh).or_insert((y, y));
                *e = (e.0.min(y), e.1.max(y));
            }
        }
    }
    let pad = box_pad(scene);
    per_mesh.into_values().map(|(lo, hi)| (lo - pad, hi + pad)).collect()
}

/// The first opaque surface along a ray (glass and pure transmitters passed): the hit, with `t`
/// measured from `origin`.
fn first_opaque_hit(scene: &PreparedScene, origin: Vec3, dir: Vec3) -> Option<crate::accel::Hit> {
    let accel = &scene.accel;
    let mut o = origin;
    let mut travelled = 0.0f32;
    for _ in 0..8 {
        let mut hit = accel.intersect(o, dir, f32::INFINITY)?;
        let t = travelled + hit.t;
        if !transmits(&scene.materials[hit.material as usize].material) {
            hit.t = t;
            return Some(hit);
        }
        let n = accel.normal(&hit);
        o = crate::accel::offset_point(o + dir * hit.t, if n.dot(dir) > 0.0 { n } else { -n });
        travelled = t;
    }
    None
}

/// Whether the ray from `y` to a sun meets a changed box and, beyond the box, nothing opaque:
/// what happens in the box then decides whether `y` is sunlit, so the edit can change it.
fn sun_through_box(scene: &PreparedScene, y: Vec3, d: Vec3, boxes: &[(Vec3, Vec3)]) -> bool {
    if !matches!(first_opaque(scene, y, d, boxes), Reach::Box) {
        return false;
    }
    let exit = boxes.iter().filter_map(|&(lo, hi)| exit_distance(y, d, lo, hi)).fold(0.0f32, f32::max);
    matches!(first_opaque(scene, y + d * exit, d, &[]), Reach::Nothing)
}

/// What a ray meets first: a changed box, an opaque surface (point, geometric normal), or
/// nothing.
enum Reach {
    Box,
    Surface(Vec3, Vec3),
    Nothing,
}

fn first_opaque(scene: &PreparedScene, origin: Vec3, dir: Vec3, boxes: &[(Vec3, Vec3)]) -> Reach {
    let enter = boxes.iter().filter_map(|&(lo, hi)| entry_distance(origin, dir, lo, hi)).fold(f32::INFINITY, f32::min);
    match first_opaque_hit(scene, origin, dir) {
        Some(hit) if hit.t < enter => Reach::Surface(origin + dir * hit.t, scene.accel.normal(&hit)),
        _ if enter.is_finite() => Reach::Box,
        _ => Reach::Nothing,
    }
}

/// Materials that a ray passes on its way to a box (glass, pure transmitters).
fn transmits(m: &Material) -> bool {
    match m {
        Material::Glass(_) => true,
        Material::Normal(n) => n.kind == NormalKind::Trans,
        _ => false,
    }
}

/// Where the ray (o, d) is inside the box: (entry, exit) distances, entry 0 when `o` is inside;
/// None if it misses the box.
fn box_span(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> Option<(f32, f32)> {
    let inv = d.recip();
    let t0 = (lo - o) * inv;
    let t1 = (hi - o) * inv;
    let near = t0.min(t1).max_element().max(0.0);
    let far = t0.max(t1).min_element();
    (far >= near).then_some((near, far))
}

fn entry_distance(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> Option<f32> {
    box_span(o, d, lo, hi).map(|s| s.0)
}

fn exit_distance(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> Option<f32> {
    box_span(o, d, lo, hi).map(|s| s.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_distance_of_a_box() {
        let (lo, hi) = (Vec3::new(1.0, -1.0, -1.0), Vec3::new(2.0, 1.0, 1.0));
        assert_eq!(entry_distance(Vec3::ZERO, Vec3::X, lo, hi), Some(1.0));
        assert_eq!(entry_distance(Vec3::new(1.5, 0.0, 0.0), Vec3::X, lo, hi), Some(0.0));
        assert_eq!(entry_distance(Vec3::ZERO, -Vec3::X, lo, hi), None);
        assert_eq!(entry_distance(Vec3::ZERO, Vec3::Y, lo, hi), None);
        assert_eq!(exit_distance(Vec3::new(1.5, 0.0, 0.0), Vec3::X, lo, hi), Some(0.5));
    }
}
