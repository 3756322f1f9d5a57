//! The fixed-size placement (a comparison mode, issue 16): a user-given number of records per
//! level chosen by k-means clustering of the level's candidates, as Accelerad's GPU irradiance
//! cache does (Jones & Reinhart; its `-ac` cluster count, `-an` iterations, `-at` threshold).
//! It exists to show where a record count fixed in advance fails (thin slats, sun patches) and
//! the dynamic, cell-based placement of [`super::placement`] does not; nothing else of the cache
//! differs (irradiance in reverse bounce order, lookup, file).
//!
//! - The distance of a candidate to a cluster centre is Wang et al.'s error metric (their Eq. 2,
//!   which Accelerad uses): α·|x − c| + √(2(1 − n·n_c)), α = 1 / (accuracy × r_max), so that a
//!   validity radius of distance weighs as much as a normal turned by about 60°.
//! - Seeds: one candidate drawn at random from each of k equal slices of the candidate list
//!   (Accelerad's stratified random seeds); Lloyd iterations until fewer than
//!   [`CHANGED_FRACTION`] of the candidates change cluster or [`MAX_ITERATIONS`].
//! - Each cluster's record sits at its member nearest the centre (a real surface point). A fixed
//!   count must stand for every candidate, so the record's radius is its split-sphere radius
//!   stretched until the validity sphere reaches the farthest member it can serve (normal within
//!   the record's cone), up to the scene's r_max / accuracy cap below; a candidate beyond that
//!   is a miss, answered by path tracing as in the dynamic cache.

use super::RadiusRule;
use super::placement::{Candidate, Coverage, Probe, SEAM_FRACTION, probe};
use super::record::{COS_MAX_ANGLE, Record};
use crate::trace::Tracer;
use crate::trace::rng::{Pcg32, hash_combine};
use glam::Vec3;
use rayon::prelude::*;

/// Lloyd iterations at most (Accelerad's `-an` default is 100).
pub const MAX_ITERATIONS: u32 = 100;
/// Iterations stop once fewer than this fraction of candidates change cluster (`-at` 0.05).
pub const CHANGED_FRACTION: f64 = 0.05;
/// A stretched record radius is capped at this many times the scene's r_max: large enough that
/// every member of a cluster of a sparse count is covered, bounded so that one record cannot
/// reach across the whole model.
const STRETCH_CAP: f32 = 4.0;

const SEED_KEY: u64 = 0x0ca0_f1ed;
const FIXED_RECORD_KEY: u32 = 0x0ca0_f1e0;

/// Wang et al.'s clustering error between a candidate and a centre (see the module docs).
#[inline]
fn metric(alpha: f32, p: Vec3, n: Vec3, cp: Vec3, cn: Vec3) -> f32 {
    alpha * (p - cp).length() + (2.0 * (1.0 - n.dot(cn))).max(0.0).sqrt()
}

/// Cluster centres (position, unit normal) sorted by x, so that a nearest-centre search can stop
/// once the x distance alone, times α, exceeds the best metric found.
struct Centres {
    p: Vec<Vec3>,
    n: Vec<Vec3>,
    /// Centre indices by increasing x, and their x.
    order: Vec<u32>,
    xs: Vec<f32>,
}

impl Centres {
    fn new(p: Vec<Vec3>, n: Vec<Vec3>) -> Centres {
        let mut order: Vec<u32> = (0..p.len() as u32).collect();
        order.sort_by(|&a, &b| p[a as usize].x.total_cmp(&p[b as usize].x).then(a.cmp(&b)));
        let xs = order.iter().map(|&i| p[i as usize].x).collect();
        Centres { p, n, order, xs }
    }

    /// The nearest centre to (p, n) and its metric; ties go to the lower index, so the result
    /// does not depend on the scan order.
    fn nearest(&self, alpha: f32, p: Vec3, n: Vec3) -> (u32, f32) {
        let start = self.xs.partition_point(|&x| x < p.x);
        let mut best = (u32::MAX, f32::INFINITY);
        let consider = |slot: usize, best: &mut (u32, f32)| {
            let c = self.order[slot];
            let d = metric(alpha, p, n, self.p[c as usize], self.n[c as usize]);
            if d < best.1 || (d == best.1 && c < best.0) {
                *best = (c, d);
            }
        };
        // Outward from p.x in both directions; each side stops where α·|Δx| passes the best.
        let (mut lo, mut hi) = (start, start);
        loop {
            let go_hi = hi < self.xs.len() && alpha * (self.xs[hi] - p.x) <= best.1;
            let go_lo = lo > 0 && alpha * (p.x - self.xs[lo - 1]) <= best.1;
            if !go_hi && !go_lo {
                break;
            }
            if go_hi {
                consider(hi, &mut best);
                hi += 1;
            }
            if go_lo {
                lo -= 1;
                consider(lo, &mut best);
            }
        }
        best
    }
}

/// k-means of `candidates` into at most `k` clusters: each candidate's cluster index. Parallel
/// over candidates; deterministic for `seed` (sums are formed in candidate order).
pub fn kmeans(candidates: &[Candidate], k: usize, alpha: f32, seed: u32, level: u8) -> Vec<u32> {
    let m = candidates.len();
    let k = k.min(m);
    if k == 0 {
        return Vec::new();
    }
    let mut rng = Pcg32::new(hash_combine(seed, level as u32) as u64, SEED_KEY);
    let (mut cp, mut cn): (Vec<Vec3>, Vec<Vec3>) = (0..k)
        .map(|j| {
            let lo = j * m / k;
            let hi = ((j + 1) * m / k).max(lo + 1);
            let c = &candidates[lo + rng.next_u32() as usize % (hi - lo)];
            (c.p, c.n)
        })
        .unzip();
    let mut member = vec![u32::MAX; m];
    for _ in 0..MAX_ITERATIONS {
        let centres = Centres::new(cp.clone(), cn.clone());
        let next: Vec<u32> = candidates.par_iter().map(|c| centres.nearest(alpha, c.p, c.n).0).collect();
        let changed = next.iter().zip(&member).filter(|(a, b)| a != b).count();
        member = next;
        // Centres move to their members' mean position and normalised mean normal; a cluster
        // left empty keeps its centre.
        let mut sum_p = vec![Vec3::ZERO; k];
        let mut sum_n = vec![Vec3::ZERO; k];
        let mut count = vec![0u32; k];
        for (c, &j) in candidates.iter().zip(&member) {
            sum_p[j as usize] += c.p;
            sum_n[j as usize] += c.n;
            count[j as usize] += 1;
        }
        let sums = sum_p.iter().zip(&sum_n).zip(&count);
        for ((p, n), ((sp, sn), &c)) in cp.iter_mut().zip(cn.iter_mut()).zip(sums) {
            if c > 0 {
                *p = *sp / c as f32;
                *n = sn.try_normalize().unwrap_or(*n);
            }
        }
        if (changed as f64) < CHANGED_FRACTION * m as f64 {
            break;
        }
    }
    member
}

/// Place level `level`'s records the fixed-size way: k-means of its candidates into `k`
/// clusters, one record per cluster (see the module docs). Records go into `coverage`; returns
/// the next level's candidates (what the new records' hemispheres see).
#[allow(clippy::too_many_arguments)]
pub fn place_level_fixed(
    tracer: &Tracer,
    candidates: &[Candidate],
    coverage: &mut Coverage,
    level: u8,
    k: usize,
    rays: u32,
    limits: (f32, f32),
    seed: u32,
) -> Vec<Candidate> {
    let a = coverage.accuracy();
    let alpha = 1.0 / (a * limits.1);
    let member = kmeans(candidates, k, alpha, seed, level);
    let k = k.min(candidates.len());
    // Representative: the member nearest its cluster's centre (recomputed from the members).
    let mut sum_p = vec![Vec3::ZERO; k];
    let mut sum_n = vec![Vec3::ZERO; k];
    for (c, &j) in candidates.iter().zip(&member) {
        sum_p[j as usize] += c.p;
        sum_n[j as usize] += c.n;
    }
    let mut count = vec![0u32; k];
    member.iter().for_each(|&j| count[j as usize] += 1);
    let mut rep = vec![(usize::MAX, f32::INFINITY); k];
    for (i, (c, &j)) in candidates.iter().zip(&member).enumerate() {
        let j = j as usize;
        let d = metric(alpha, c.p, c.n, sum_p[j] / count[j] as f32, sum_n[j].normalize_or_zero());
        if d < rep[j].1 {
            rep[j] = (i, d);
        }
    }
    // How far each representative must reach: its farthest member within the record's cone.
    let mut reach = vec![0.0f32; k];
    for (c, &j) in candidates.iter().zip(&member) {
        let r = &candidates[rep[j as usize].0];
        if c.n.dot(r.n) > COS_MAX_ANGLE {
            reach[j as usize] = reach[j as usize].max((c.p - r.p).length());
        }
    }
    let reps: Vec<usize> = (0..k).filter(|&j| rep[j].0 != usize::MAX).collect();
    let probes: Vec<Probe> = reps
        .par_iter()
        .map(|&j| {
            let key = hash_combine(hash_combine(FIXED_RECORD_KEY, level as u32), j as u32);
            probe(tracer, &candidates[rep[j].0], rays, seed, key, limits, RadiusRule::SplitSphere)
        })
        .collect();
    let mut next = Vec::new();
    for (&j, p) in reps.iter().zip(probes) {
        // A seam point sees through the seam (see placement::place_level): no record there.
        if p.nearest < SEAM_FRACTION * limits.0 {
            continue;
        }
        let c = &candidates[rep[j].0];
        // The validity sphere (accuracy × radius) reaches the farthest member, 1 % beyond it,
        // in every direction (a disc: a k-means cluster has no preferred axis).
        let stretched = p.radii.radii[1].max(1.01 * reach[j] / a).min(STRETCH_CAP * limits.1 / a);
        coverage.insert(Record::isotropic(c.p, c.n, stretched, level));
        next.extend(p.hits);
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kmeans_separates_two_walls_and_is_deterministic() {
        // Two patches 4 m apart with opposite normals, 200 points each.
        let mut c = Vec::new();
        for i in 0..200 {
            let t = i as f32 * 0.01;
            c.push(Candidate { p: Vec3::new(t, (t * 7.0).sin(), 0.0), n: Vec3::Z });
            c.push(Candidate { p: Vec3::new(4.0 + t, (t * 5.0).cos(), 0.0), n: -Vec3::Z });
        }
        let m = kmeans(&c, 2, 1.0, 3, 1);
        assert_eq!(m, kmeans(&c, 2, 1.0, 3, 1));
        for (x, &j) in c.iter().zip(&m) {
            let first_of_side = c.iter().zip(&m).find(|(y, _)| y.n == x.n).unwrap().1;
            assert_eq!(j, *first_of_side, "a point at {:?} is clustered with the other wall", x.p);
        }
        assert_ne!(m[0], m[1]);
        // More clusters than candidates: every candidate its own cluster.
        let few = &c[..5];
        let m = kmeans(few, 10, 1.0, 3, 1);
        let mut s = m.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 5);
    }

    #[test]
    fn nearest_centre_matches_brute_force() {
        let p: Vec<Vec3> = (0..50).map(|i| Vec3::new((i as f32 * 0.7).sin() * 3.0, i as f32 * 0.1, 0.0)).collect();
        let n: Vec<Vec3> = (0..50).map(|i| if i % 3 == 0 { Vec3::X } else { Vec3::Z }).collect();
        let centres = Centres::new(p.clone(), n.clone());
        for q in 0..40 {
            let x = Vec3::new((q as f32 * 1.3).cos() * 3.0, q as f32 * 0.12, 0.1);
            let nq = if q % 2 == 0 { Vec3::Z } else { Vec3::X };
            let (best, d) = centres.nearest(0.8, x, nq);
            let brute = (0..50)
                .map(|c| (c as u32, metric(0.8, x, nq, p[c], n[c])))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .unwrap();
            assert_eq!((best, d), brute, "query {q}");
        }
    }
}
