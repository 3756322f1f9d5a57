//! Building a cache: placement level by level (dynamic, or the fixed-size comparison mode), then irradiance in reverse bounce order — the
//! deepest level first (its hemisphere samples are path-traced), then each shallower level with
//! its hemisphere samples reading the records of the levels below it. Every level runs in
//! parallel over its records; every sample's random numbers depend only on (seed, level, record,
//! sample), so the cache is the same on any thread count.

use super::fixed::place_level_fixed;
use super::hessian::{Radii, RadiometricBound};
use super::lookup::RecordTree;
use super::placement::{Candidate, Coverage, place_level, ray_candidates, sensor_candidates};
use super::{CacheOptions, IrradianceCache, RadiusRule, Record, lookup_in};
use crate::error::{Error, ErrorKind, Result};
use crate::trace::rng::{Sampler, hash_combine};
use crate::trace::sampling::cosine_hemisphere;
use crate::trace::sensors::{Sensor, validate_sensors};
use crate::trace::{PreparedScene, TraceSettings, Tracer};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

const IRRADIANCE_KEY: u32 = 0x0ca0_1e44;

/// The two tracers a cache uses: direct light only (sources sampled at full weight, nothing
/// continued diffusely) and the full path tracer (fallback, deepest level).
pub(crate) struct Tracers<'a> {
    pub direct: Tracer<'a>,
    pub full: Tracer<'a>,
}

pub(crate) fn direct_settings(trace: &TraceSettings) -> TraceSettings {
    TraceSettings { direct_only: true, ..trace.clone() }
}

/// One gather sample from `origin` along `dir`: π × the radiance that came back (so that the mean
/// over cosine-distributed directions is irradiance), the indirect part read from the records of
/// a level deeper than `above_level` where one covers the surface hit, path-traced otherwise.
/// Returns the sample, whether it missed the cache, and the distance to the surface hit (None:
/// the ray left the scene).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn gather_sample(
    t: &Tracers,
    records: &[Record],
    tree: &RecordTree,
    accuracy: f32,
    origin: Vec3,
    dir: Vec3,
    above_level: u8,
    s: &mut Sampler,
) -> (Vec3, bool, Option<f32>) {
    let (emitted, g) = t.direct.gather_first(origin, dir, s);
    let Some(g) = g else { return (emitted * PI, false, None) };
    let distance = Some(g.first_distance);
    let accel = &t.direct.scene.accel;
    match lookup_in(records, tree, accuracy, accel, g.position(), g.normal(), above_level) {
        Some(e) => {
            let d = t.direct.gather_direct(&g, s);
            ((emitted + d + g.diffuse_factor() * e) * PI, false, distance)
        }
        None => ((emitted + t.full.gather_path(g, s)) * PI, true, distance),
    }
}

/// Build a cache for `sensors` and primary rays `view_rays` (origin, unit direction; world
/// coordinates) of `scene`. `progress` gets the fraction done on the calling thread between
/// stages; setting `cancel` stops the build with an `ErrorKind::Cancelled` error.
pub fn build_cache(
    scene: &PreparedScene,
    scene_fingerprint: u64,
    sensors: &[Sensor],
    view_rays: &[(DVec3, DVec3)],
    options: &CacheOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<IrradianceCache> {
    options.validate()?;
    validate_sensors(sensors)?;
    if sensors.is_empty() && view_rays.is_empty() {
        return Err(Error::invalid("cache build: no sensors and no views to place records for"));
    }
    for (i, (o, d)) in view_rays.iter().enumerate() {
        if !o.is_finite() || !d.is_finite() || d.length() == 0.0 {
            return Err(Error::invalid(format!("cache build: view ray {}: not finite or zero direction", i + 1)));
        }
    }
    let start = Instant::now();
    let cancelled = || {
        if cancel.load(Ordering::Relaxed) {
            Err(Error::new(ErrorKind::Cancelled, "cache build: cancelled by the caller"))
        } else {
            Ok(())
        }
    };
    let direct_trace = direct_settings(&options.trace);
    let t = Tracers { direct: Tracer::new(scene, &direct_trace), full: Tracer::new(scene, &options.trace) };
    let accel = &scene.accel;
    let a = options.accuracy;
    let limits = options.radius_limits(accel.size);
    let seed = options.seed;

    // Coarse geometry sampling, level by level (20 % of the progress bar).
    let frame: Vec<(Vec3, Vec3)> =
        sensors.iter().map(|s| (accel.to_frame(s.position), s.direction.normalize().as_vec3())).collect();
    let rays: Vec<(Vec3, Vec3)> =
        view_rays.iter().map(|(o, d)| (accel.to_frame(*o), d.normalize().as_vec3())).collect();
    let mut candidates: Vec<Candidate> = sensor_candidates(&t.direct, &frame, options.placement_rays, seed);
    candidates.extend(ray_candidates(&t.direct, &rays, seed));
    let mut coverage = Coverage::new(a, a * limits.1);
    for level in 1..=options.bounces as u8 {
        cancelled()?;
        candidates = match options.fixed_records {
            Some(k) => place_level_fixed(
                &t.direct,
                &candidates,
                &mut coverage,
                level,
                k as usize,
                options.placement_rays,
                limits,
                seed,
            ),
            None => place_level(
                &t.direct,
                &candidates,
                &mut coverage,
                level,
                options.placement_rays,
                limits,
                options.max_records_per_level,
                seed,
                options.radii,
            ),
        };
        progress(0.2 * level as f64 / options.bounces as f64);
    }
    let mut records = coverage.records;
    let tree = RecordTree::build(&records, a);

    // Irradiance in reverse bounce order (the remaining 80 %, by level).
    let radiometric = options.radii == RadiusRule::RadiometricHessian;
    let mut tree = tree;
    for level in (1..=options.bounces as u8).rev() {
        cancelled()?;
        let todo: Vec<usize> = (0..records.len()).filter(|&i| records[i].level == level).collect();
        let values =
            sample_irradiance(&t, &records, &tree, a, &todo, level, options, seed, radiometric.then_some(limits));
        for (&i, (e, radii)) in todo.iter().zip(values) {
            records[i].irradiance = e;
            if let Some(r) = radii {
                (records[i].axis, records[i].radii) = (r.axis, r.radii);
            }
        }
        if radiometric {
            // The shallower levels look this level up within its new radii.
            tree = RecordTree::build(&records, a);
        }
        let done = options.bounces as f64 - level as f64 + 1.0;
        progress(0.2 + 0.8 * done / options.bounces as f64);
    }
    Ok(IrradianceCache::new(records, a, options.bounces, scene_fingerprint, start.elapsed()))
}

/// Hemisphere samples of a record of `level`: RADIANCE's ray weight halves them per bounce.
pub(crate) fn gather_samples_at(options: &CacheOptions, level: u8) -> u32 {
    ((options.gather_samples as f64 * 0.5f64.powi(level as i32 - 1)) as u32).max(options.min_gather_samples)
}

/// The indirect irradiance of records `todo` (all of `level`), in parallel: cosine-distributed
/// gather samples whose hits read the records of deeper levels. Sample k of record i draws from
/// (seed, level, i, k) only. With `radiometric_limits`, also each record's radii from the
/// radiometric Hessian bound of its gather samples ([`RadiometricBound`]), clamped to them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sample_irradiance(
    t: &Tracers,
    records: &[Record],
    tree: &RecordTree,
    accuracy: f32,
    todo: &[usize],
    level: u8,
    options: &CacheOptions,
    seed: u32,
    radiometric_limits: Option<(f32, f32)>,
) -> Vec<(Vec3, Option<Radii>)> {
    let samples = gather_samples_at(options, level);
    todo.par_iter()
        .map(|&i| {
            let r = &records[i];
            let origin = r.position + r.normal * 1.1e-4;
            let key = hash_combine(hash_combine(IRRADIANCE_KEY, level as u32), i as u32);
            let mut sum = Vec3::ZERO;
            let mut bound = radiometric_limits.map(|_| RadiometricBound::new(r.normal));
            for k in 0..samples {
                let mut s = Sampler::new(seed, key, k);
                let (u1, u2) = s.next_2d();
                let dir = cosine_hemisphere(r.normal, u1, u2);
                let (e, _, distance) = gather_sample(t, records, tree, accuracy, origin, dir, level, &mut s);
                let e = if e.is_finite() { e } else { Vec3::ZERO };
                sum += e;
                if let Some(b) = bound.as_mut() {
                    b.add(dir, distance, e);
                }
            }
            let radii = bound.zip(radiometric_limits).map(|(b, limits)| b.radii(limits));
            (sum / samples as f32, radii)
        })
        .collect()
}
