//! Where records go (coarse geometry sampling and record selection): candidates at the primary
//! hits of the sensors and views that will read the cache, then down their bounce tree; a
//! cell-based greedy selection picks records from them, coarse first, then fine records where the
//! coarse ones leave candidates uncovered. A record's radii come from its probe rays: the
//! split-sphere harmonic mean distance (Ward 1988) by default, or the Hessian bound of
//! [`super::hessian`], clamped to [r_min, r_max]. No irradiance is sampled here.

use super::RadiusRule;
use super::hessian::{HessianBound, Radii};
use super::record::Record;
use crate::trace::Tracer;
use crate::trace::rng::{Sampler, hash_combine};
use crate::trace::sampling::cosine_hemisphere;
use glam::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// A surface point that may need a record.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    pub p: Vec3,
    /// Normal on the side the point was seen from.
    pub n: Vec3,
}

const SENSOR_KEY: u32 = 0x0ca0_5e75;
/// Candidates that see a surface closer than this fraction of r_min are on a seam (see
/// [`place_level`]).
pub(crate) const SEAM_FRACTION: f32 = 0.05;
const VIEW_KEY: u32 = 0x0ca0_71e3;
const RECORD_KEY: u32 = 0x0ca0_4ec0;

/// Diffuse surfaces that the sensors' hemispheres see (`rays` cosine-distributed rays each).
pub fn sensor_candidates(tracer: &Tracer, sensors: &[(Vec3, Vec3)], rays: u32, seed: u32) -> Vec<Candidate> {
    sensors
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, &(p, n))| {
            let origin = p + n * 1.1e-4;
            (0..rays).filter_map(move |k| {
                let mut s = Sampler::new(seed, hash_combine(SENSOR_KEY, i as u32), k);
                let (u1, u2) = s.next_2d();
                hit_candidate(tracer, origin, cosine_hemisphere(n, u1, u2), &mut s).map(|(c, _)| c)
            })
        })
        .collect()
}

/// Diffuse surfaces that primary rays (origin, direction; scene frame) see.
pub fn ray_candidates(tracer: &Tracer, rays: &[(Vec3, Vec3)], seed: u32) -> Vec<Candidate> {
    rays.par_iter()
        .enumerate()
        .filter_map(|(i, &(o, d))| {
            let mut s = Sampler::new(seed, VIEW_KEY, i as u32);
            hit_candidate(tracer, o, d, &mut s).map(|(c, _)| c)
        })
        .collect()
}

/// The first diffuse surface along a ray, and the distance to the first surface met.
fn hit_candidate(tracer: &Tracer, origin: Vec3, dir: Vec3, s: &mut Sampler) -> Option<(Candidate, f32)> {
    let (_, g) = tracer.gather_first(origin, dir, s);
    let g = g?;
    if g.diffuse_factor().max_element() <= 0.0 {
        return None;
    }
    Some((Candidate { p: g.position(), n: g.normal() }, g.first_distance))
}

/// What a record-to-be's probe rays found: its radii, what its hemisphere sees (the next
/// level's candidates) and the nearest surface it saw.
pub(crate) struct Probe {
    pub radii: Radii,
    pub hits: Vec<Candidate>,
    pub nearest: f32,
}

impl Probe {
    pub(crate) fn record(&self, c: &Candidate, level: u8) -> Record {
        let Radii { axis, radii } = self.radii;
        Record { position: c.p, normal: c.n, axis, radii, irradiance: Vec3::ZERO, level }
    }
}

/// Geometry rays from a record-to-be (cosine-distributed, `rays` of them).
pub(crate) fn probe(
    tracer: &Tracer,
    c: &Candidate,
    rays: u32,
    seed: u32,
    key: u32,
    limits: (f32, f32),
    rule: RadiusRule,
) -> Probe {
    let origin = c.p + c.n * 1.1e-4;
    let mut nearest = f32::INFINITY;
    let mut inv_sum = 0.0f32;
    let mut hessian = HessianBound::new(c.n);
    let mut hits = Vec::with_capacity(rays as usize);
    for k in 0..rays {
        let mut s = Sampler::new(seed, key, k);
        let (u1, u2) = s.next_2d();
        let dir = cosine_hemisphere(c.n, u1, u2);
        let (_, g) = tracer.gather_first(origin, dir, &mut s);
        hessian.add(dir, g.as_ref().map(|g| g.first_distance));
        if let Some(g) = g {
            nearest = nearest.min(g.first_distance);
            inv_sum += 1.0 / g.first_distance.max(1e-6);
            if g.diffuse_factor().max_element() > 0.0 {
                hits.push(Candidate { p: g.position(), n: g.normal() });
            }
        }
    }
    let radii = match rule {
        RadiusRule::Hessian => hessian.radii(limits),
        RadiusRule::SplitSphere | RadiusRule::RadiometricHessian => {
            let harmonic = if inv_sum > 0.0 { rays as f32 / inv_sum } else { f32::INFINITY };
            Radii { axis: c.n.any_orthonormal_vector(), radii: [harmonic.clamp(limits.0, limits.1); 2] }
        }
    };
    Probe { radii, hits, nearest }
}

/// Records placed so far (all levels), hashed by cell for the coverage test of the greedy pass.
pub struct Coverage {
    cell: f32,
    grid: HashMap<[i32; 3], Vec<u32>>,
    pub records: Vec<Record>,
    accuracy: f32,
}

impl Coverage {
    /// `max_valid`: the largest validity radius (accuracy × r_max): the grid's cell size.
    pub fn new(accuracy: f32, max_valid: f32) -> Coverage {
        Coverage { cell: max_valid.max(1e-6), grid: HashMap::new(), records: Vec::new(), accuracy }
    }

    pub fn accuracy(&self) -> f32 {
        self.accuracy
    }

    fn key(&self, p: Vec3) -> [i32; 3] {
        let q = (p / self.cell).floor();
        [q.x as i32, q.y as i32, q.z as i32]
    }

    /// Whether a record already placed is valid at (p, n) (no visibility test: placement only).
    pub fn covers(&self, p: Vec3, n: Vec3) -> bool {
        let k = self.key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                        && list.iter().any(|&i| self.records[i as usize].weight(p, n, self.accuracy).is_some())
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    pub(crate) fn insert(&mut self, r: Record) {
        let k = self.key(r.position);
        self.grid.entry(k).or_default().push(self.records.len() as u32);
        self.records.push(r);
    }
}

/// One normal class per signed dominant axis, so that both faces of a thin wall or the two
/// sides of a corner get their own candidates in a cell.
fn normal_class(n: Vec3) -> i32 {
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    axis * 2 + (n[axis as usize] < 0.0) as i32
}

/// First candidate (in list order) per cell of size `h` and normal class, skipping covered ones.
fn one_per_cell(candidates: &[Candidate], h: f32, coverage: &Coverage) -> Vec<usize> {
    let mut seen = std::collections::HashSet::new();
    let mut picked = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        let q = (c.p / h).floor();
        let key = (q.x as i32, q.y as i32, q.z as i32, normal_class(c.n));
        if seen.insert(key) && !coverage.covers(c.p, c.n) {
            picked.push(i);
        }
    }
    picked
}

/// Place the records of `level` from its candidates: a coarse pass (one candidate per cell of
/// half the largest validity radius), then a fine pass over the candidates still uncovered (cells
/// of the smallest validity radius). Records go into `coverage`; returns the next level's
/// candidates (what the new records' hemispheres see).
#[allow(clippy::too_many_arguments)]
pub fn place_level(
    tracer: &Tracer,
    candidates: &[Candidate],
    coverage: &mut Coverage,
    level: u8,
    rays: u32,
    limits: (f32, f32),
    max_records: usize,
    seed: u32,
    rule: RadiusRule,
) -> Vec<Candidate> {
    let a = coverage.accuracy;
    let mut next = Vec::new();
    let mut placed = 0usize;
    for (pass, h) in [(0u32, 0.5 * a * limits.1), (1, a * limits.0)] {
        if placed >= max_records {
            break;
        }
        let picked = one_per_cell(candidates, h.max(1e-6), coverage);
        let probes: Vec<Probe> = picked
            .par_iter()
            .map(|&i| {
                let key = hash_combine(hash_combine(RECORD_KEY, level as u32 * 2 + pass), i as u32);
                probe(tracer, &candidates[i], rays, seed, key, limits, rule)
            })
            .collect();
        for (&i, p) in picked.iter().zip(probes) {
            let c = &candidates[i];
            // A point on a seam (a floor meeting a wall, hit positions rounded to the wrong side)
            // may see through it: no record there, its neighbours or path tracing answer.
            if placed >= max_records || p.nearest < SEAM_FRACTION * limits.0 || coverage.covers(c.p, c.n) {
                continue;
            }
            coverage.insert(p.record(c, level));
            placed += 1;
            next.extend(p.hits);
        }
    }
    next
}

/// Primary rays of `view` on a `resolution` × `resolution` grid of pixel centres (world frame):
/// what a cache built for the view places its first records from.
pub fn view_rays(view: &crate::image::view::View, resolution: u32) -> crate::Result<Vec<(glam::DVec3, glam::DVec3)>> {
    let frame = view.frame()?;
    let n = resolution.max(1);
    let mut rays = Vec::with_capacity((n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            if let Some(r) = frame.ray((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64) {
                rays.push(r);
            }
        }
    }
    Ok(rays)
}
