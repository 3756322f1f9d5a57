//! Glare-source detection as evalglare 3.06 does it, step for step:
//!
//! 1. **First scan** (columns left to right, each column bottom to top): a pixel
//!    brighter than the threshold joins the first source `find_near_pgs` meets within
//!    the search radius among the pixels already scanned, or starts a new source; if
//!    the pixel below it was a glare pixel, that pixel's source is reused without a
//!    search.
//! 2. **Merge scan**, repeated until nothing changes: a glare pixel whose 8 neighbours
//!    do not all share its source looks for a pixel of a source with a larger solid
//!    angle within the radius; its whole source then moves into that one.
//! 3. **Peak extraction** (`-Y`, default 50 000 cd/m²): pixels at or above the level
//!    are split off into new sources (grouped within half the radius), which are then
//!    merged among themselves as in step 2.
//!
//! Source statistics are running ω-weighted means updated pixel by pixel in the same
//! order and with the same floating-point operation order as the binary.
//!
//! "Within the radius r" is evalglare's `2·acos(a·b) ≤ r`; it is evaluated as
//! `a·b ≥ t(r)` with `t` the exact threshold of that test over all doubles (glibc's
//! acos is correctly rounded, hence monotonic), and `a·b > 1` (where acos is NaN) is
//! outside, as in the binary.
//!
//! The searches (`find_near_pgs`, `find_split`) walk rows and columns exactly as
//! evalglare's do, including the quirks that make their search region differ from the
//! disc of the radius (the column window follows the midpoint of the previous row's
//! span; a pixel whose direction is 1 ulp longer than 1 fails the test against itself).
//!
//! Faster than evalglare, same results (each shortcut only skips work that cannot
//! change anything):
//! - sources keep member lists, so moving a source touches only its pixels instead of
//!   rescanning the whole image;
//! - a row walk stops when no later row can come within the radius: by the elevation
//!   bound |Δelevation| ≤ angular distance, over all the remaining rows, or, once the
//!   walk has settled on a single column, over that column;
//! - the merge scan does not search from a pixel whose source has the largest solid
//!   angle, nor when every larger source's box of directions is out of reach, nor when
//!   an earlier pass searched the same pixel and met only sources that are still not
//!   larger than its own (the search region depends only on the geometry).

use super::geometry::{PixelGeometry, Vec3, dot};

/// Statistics of one glare source (a row of pictool's `glareinfo` list).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct SourceStats {
    pub npix: f64,
    pub av_posx: f64,
    /// Centroid row counted from the bottom (evalglare's y).
    pub av_posy: f64,
    pub av_lum: f64,
    pub av_omega: f64,
    pub lum_min: f64,
    pub lum_max: f64,
    /// Σ L·cosθ·ω of the source's pixels (`Eglare`).
    pub e_glare: f64,
    /// Component-wise bounds of the directions of all pixels ever added (a box that
    /// contains them; it does not shrink when pixels leave).
    pub dir_lo: [f64; 3],
    pub dir_hi: [f64; 3],
}

impl SourceStats {
    fn empty(lum_min: f64) -> SourceStats {
        SourceStats { lum_min, dir_lo: [f64::INFINITY; 3], dir_hi: [f64::NEG_INFINITY; 3], ..Default::default() }
    }

    /// Upper bound of d·q over the directions q of this source's pixels.
    #[inline]
    fn max_dot(&self, d: &Vec3) -> f64 {
        (0..3).map(|i| (d[i] * self.dir_lo[i]).max(d[i] * self.dir_hi[i])).sum()
    }
}

/// The smallest double `t` with `2·acos(t) ≤ r`, so that `2·acos(d) ≤ r ⇔ t ≤ d ≤ 1`
/// (returns a value above 1 when no d qualifies).
pub(crate) fn acos_threshold(r: f64) -> f64 {
    let inside = |d: f64| d.acos() * 2.0 <= r;
    if !inside(1.0) {
        return 2.0;
    }
    if inside(-1.0) {
        return -1.0;
    }
    // bisect on the order-preserving integer image of the doubles in [-1, 1]
    let key = |d: f64| -> i64 {
        let b = d.to_bits() as i64;
        if b < 0 { i64::MIN - b } else { b }
    };
    let unkey =
        |k: i64| -> f64 { if k < 0 { f64::from_bits((i64::MIN - k) as u64) } else { f64::from_bits(k as u64) } };
    let (mut lo, mut hi) = (key(-1.0), key(1.0)); // inside(lo) false, inside(hi) true
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if inside(unkey(mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    unkey(hi)
}

/// A radius test `2·acos(a·b) ≤ r` as a dot-product threshold, with the elevation
/// bound used to stop row searches early.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Radius {
    /// The dot-product threshold t(r).
    pub t: f64,
    /// r/2 plus a safety margin (rad); `None` disables row pruning.
    prune_half: Option<f64>,
}

impl Radius {
    pub fn new(r: f64) -> Radius {
        let t = acos_threshold(r);
        // pixels without a ray have direction 0 (a·b = 0) and must stay outside
        let prune_half = (t > 0.0 && r.is_finite()).then_some(0.5 * r + 1e-7);
        Radius { t, prune_half }
    }

    #[inline]
    pub fn contains(&self, d: f64) -> bool {
        d >= self.t && d <= 1.0
    }
}

/// Per-row elevation hulls below and above each row, for early search stops.
struct RowBounds {
    /// min/max elevation over rows 0..=y.
    below: Vec<(f64, f64)>,
    /// min/max elevation over rows y..height.
    above: Vec<(f64, f64)>,
}

impl RowBounds {
    fn new(g: &PixelGeometry) -> RowBounds {
        let h = g.height;
        let mut below = Vec::with_capacity(h);
        let mut acc = (f64::INFINITY, f64::NEG_INFINITY);
        for y in 0..h {
            acc = (acc.0.min(g.row_elev[y].0), acc.1.max(g.row_elev[y].1));
            below.push(acc);
        }
        let mut above = vec![(0.0, 0.0); h];
        let mut acc = (f64::INFINITY, f64::NEG_INFINITY);
        for y in (0..h).rev() {
            acc = (acc.0.min(g.row_elev[y].0), acc.1.max(g.row_elev[y].1));
            above[y] = acc;
        }
        RowBounds { below, above }
    }

    /// Are all rows from `iy` on in direction `dy` farther than the radius from a
    /// pixel at elevation `e`?
    #[inline]
    fn all_out(&self, rad: &Radius, e: f64, iy: i32, dy: i32) -> bool {
        let Some(h) = rad.prune_half else {
            return false;
        };
        let (lo, hi) = if dy < 0 { self.below[iy as usize] } else { self.above[iy as usize] };
        lo > hi || e - h > hi || e + h < lo
    }
}

/// The state of the source detection: source number per pixel and source statistics.
pub(crate) struct Detector<'a> {
    g: &'a PixelGeometry,
    /// Luminance per pixel (storage index), 0 for pixels evalglare does not use.
    lum: &'a [f64],
    /// Source number per pixel (0 = none), storage index x*height + y.
    pub gsn: Vec<i32>,
    /// The same, row by row (y*width + x), for the searches along rows.
    gsn_rows: Vec<i32>,
    /// Source statistics; entry 0 is evalglare's unused source 0.
    pub src: Vec<SourceStats>,
    /// Pixels of each source in scan order (storage index x·height + y); may hold
    /// stale entries (pixels since moved elsewhere), filtered on use.
    members: Vec<Vec<u32>>,
    bounds: RowBounds,
    /// Largest source solid angle (for skipping searches that cannot merge).
    max_omega: f64,
    /// For each source moved into another, the source it went to (0 = in use).
    merged_into: Vec<i32>,
}

/// The other sources a merge search met within the radius (up to 4), which certify
/// that searching the same pixel again finds nothing unless one of them has since
/// become larger than the pixel's own source.
#[derive(Clone, Copy, Debug, Default)]
struct Seen {
    labels: [i32; 4],
    n: u8,
    overflow: bool,
}

impl Seen {
    #[inline]
    fn add(&mut self, g: i32) {
        if self.labels[..self.n as usize].contains(&g) {
            return;
        }
        if (self.n as usize) < self.labels.len() {
            self.labels[self.n as usize] = g;
            self.n += 1;
        } else {
            self.overflow = true;
        }
    }
}

impl<'a> Detector<'a> {
    pub fn new(g: &'a PixelGeometry, lum: &'a [f64]) -> Detector<'a> {
        Detector {
            g,
            lum,
            gsn: vec![0; g.width * g.height],
            gsn_rows: vec![0; g.width * g.height],
            src: vec![SourceStats::empty(0.0)],
            members: vec![Vec::new()],
            bounds: RowBounds::new(g),
            max_omega: 0.0,
            merged_into: vec![0],
        }
    }

    /// Highest source number in use (evalglare's `igs`).
    pub fn igs(&self) -> i32 {
        (self.src.len() - 1) as i32
    }

    #[inline]
    fn idx(&self, x: i32, y: i32) -> usize {
        x as usize * self.g.height + y as usize
    }

    #[inline]
    fn scan_index(&self, x: i32, y: i32) -> u32 {
        self.idx(x, y) as u32
    }

    #[inline]
    /// (x, y) of storage index `s`.
    fn coords(&self, s: u32) -> (i32, i32) {
        let h = self.g.height as u32;
        ((s / h) as i32, (s % h) as i32)
    }

    fn new_source(&mut self, lum_min: f64) -> i32 {
        self.src.push(SourceStats::empty(lum_min));
        self.members.push(Vec::new());
        self.merged_into.push(0);
        self.igs()
    }

    /// `add_pixel_to_gs` (statistics only; member lists are kept by the callers).
    fn add_stats(&mut self, x: i32, y: i32, gsn: i32) {
        let k = self.idx(x, y);
        let w = self.g.omega[k];
        let l = self.lum[k];
        let s = &mut self.src[gsn as usize];
        s.npix += 1.0;
        let (px, py, pl, po) = (s.av_posx, s.av_posy, s.av_lum, s.av_omega);
        let new_omega = po + w;
        let sum = pl * po + l * w;
        s.av_lum = sum / new_omega;
        s.av_posx = ((x as f64 * w) * l + (px * pl) * po) / sum;
        s.av_posy = ((y as f64 * w) * l + (py * pl) * po) / sum;
        s.av_omega = new_omega;
        if l < s.lum_min {
            s.lum_min = l;
        }
        if l > s.lum_max {
            s.lum_max = l;
        }
        for ((lo, hi), &c) in s.dir_lo.iter_mut().zip(&mut s.dir_hi).zip(&self.g.dir[k]) {
            *lo = lo.min(c);
            *hi = hi.max(c);
        }
        if new_omega > self.max_omega {
            self.max_omega = new_omega;
        }
        self.gsn[k] = gsn;
        self.gsn_rows[y as usize * self.g.width + x as usize] = gsn;
    }

    /// Add a pixel to a source, appending it to the member list (callers add pixels
    /// in scan order).
    fn add_pixel(&mut self, x: i32, y: i32, gsn: i32) {
        self.add_stats(x, y, gsn);
        let s = self.scan_index(x, y);
        self.members[gsn as usize].push(s);
    }

    /// `split_pixel_from_gs`: move one pixel from its source to `new_gsn`.
    fn split_pixel(&mut self, x: i32, y: i32, new_gsn: i32) {
        let k = self.idx(x, y);
        let old = self.gsn[k] as usize;
        let w = self.g.omega[k];
        let l = self.lum[k];
        let s = &mut self.src[old];
        s.npix -= 1.0;
        let (px, py, pl, po) = (s.av_posx, s.av_posy, s.av_lum, s.av_omega);
        let new_omega = po - w;
        s.av_omega = new_omega;
        let diff = po * pl - w * l;
        s.av_lum = diff / new_omega;
        s.av_posx = ((px * po) * pl - (x as f64 * w) * l) / diff;
        s.av_posy = ((py * po) * pl - (y as f64 * w) * l) / diff;
        self.add_pixel(x, y, new_gsn);
    }

    /// Move every pixel of source `old` into `new` (the merge branch of
    /// `find_near_pgs`), in scan order.
    fn merge_into(&mut self, old: i32, new: i32) {
        self.merged_into[old as usize] = new;
        let (lo, hi) = (self.src[old as usize].dir_lo, self.src[old as usize].dir_hi);
        {
            let t = &mut self.src[new as usize];
            for i in 0..3 {
                t.dir_lo[i] = t.dir_lo[i].min(lo[i]);
                t.dir_hi[i] = t.dir_hi[i].max(hi[i]);
            }
        }
        {
            let s = &mut self.src[old as usize];
            s.av_lum = 0.0;
            s.av_omega = 0.0;
            s.npix = 0.0;
            s.lum_max = 0.0;
        }
        let moved: Vec<u32> = std::mem::take(&mut self.members[old as usize])
            .into_iter()
            .filter(|&s| {
                let (x, y) = self.coords(s);
                self.gsn[self.idx(x, y)] == old
            })
            .collect();
        for &s in &moved {
            let (x, y) = self.coords(s);
            self.add_stats(x, y, new);
        }
        let dst = std::mem::take(&mut self.members[new as usize]);
        self.members[new as usize] = merge_sorted(&dst, &moved);
    }

    /// `find_near_pgs`: with `act_gsn == 0` (first scan) the number of a source found
    /// near (x, y) among the scanned pixels, or 0; with `act_gsn > 0` merge the pixel's
    /// source into a larger neighbour within [min_gsn, max_gsn] if there is one, and
    /// return the pixel's (possibly new) source.
    fn find_near(&mut self, rad: &Radius, x: i32, y: i32, act_gsn: i32, max_gsn: i32, min_gsn: i32) -> i32 {
        self.find_near_seen(rad, x, y, act_gsn, max_gsn, min_gsn, &mut Seen::default())
    }

    /// Can a search from pixel `k` (source `own`, solid angle `om_own`) meet, within
    /// the radius, a pixel of a larger source numbered in [min_gsn, max_gsn]? `false`
    /// only when every such source's direction box is provably out of reach; `true`
    /// also when there are too many sources to check cheaply.
    fn larger_source_near(&self, rad: &Radius, k: usize, own: i32, om_own: f64, min_gsn: i32, max_gsn: i32) -> bool {
        if max_gsn - min_gsn > 256 {
            return true;
        }
        let d = &self.g.dir[k];
        (min_gsn.max(1)..=max_gsn).any(|g| {
            let s = &self.src[g as usize];
            // a small margin keeps the bound safe against its own rounding
            g != own && s.npix > 0.0 && s.av_omega > om_own && s.max_dot(d) >= rad.t - 1e-12
        })
    }

    /// The source a merged source's pixels carry now.
    fn resolve(&self, mut g: i32) -> i32 {
        while self.merged_into[g as usize] != 0 {
            g = self.merged_into[g as usize];
        }
        g
    }

    /// [`Self::find_near`], recording in `seen` the other sources met within the radius.
    #[allow(clippy::too_many_arguments)]
    fn find_near_seen(
        &mut self,
        rad: &Radius,
        x: i32,
        y: i32,
        act_gsn: i32,
        max_gsn: i32,
        min_gsn: i32,
        seen: &mut Seen,
    ) -> i32 {
        let (w, h) = (self.g.width as i32, self.g.height as i32);
        let x_max = if act_gsn == 0 { x } else { w - 1 };
        let y_max = h - 1;
        let k0 = self.idx(x, y);
        let d0 = self.g.dir[k0];
        let e0 = self.g.elevation[k0];
        let old = self.gsn[k0];
        let mut new = old;
        let mut change = false;
        let mut i_near = if act_gsn > 0 { old } else { 0 };
        let ww = self.g.width;
        for dy in [-1i32, 1] {
            let mut iy = if dy == -1 { y } else { y + 1 };
            let mut ixm = [0i32, x, x];
            'rows: while iy <= y_max && iy >= 0 {
                if self.bounds.all_out(rad, e0, iy, dy) {
                    break;
                }
                let mut row_has_inside = false;
                for iix in 1..=2usize {
                    let dx = 2 * iix as i32 - 3;
                    let mut ix = (ixm[1] + ixm[2]) / 2;
                    while ix <= x_max && ix >= 0 {
                        let k = iy as usize * ww + ix as usize;
                        if rad.contains(dot(&d0, &self.g.dir_rows[k])) {
                            row_has_inside = true;
                            let gk = self.gsn_rows[k];
                            if gk > 0 {
                                if act_gsn == 0 {
                                    i_near = gk;
                                    break 'rows;
                                }
                                if gk != old {
                                    seen.add(gk);
                                }
                                let om = |g: i32| self.src[g as usize].av_omega;
                                if om(old) < om(gk) && om(gk) > om(new) && gk >= min_gsn && gk <= max_gsn {
                                    new = gk;
                                    change = true;
                                    break 'rows;
                                }
                            }
                        } else {
                            ixm[iix] = ix - dx;
                            break;
                        }
                        ix += dx;
                    }
                }
                iy += dy;
                // after a row with nothing inside, stop when no later row can change
                // anything (exactly what walking on would give)
                let in_image = iy <= y_max && iy >= 0;
                if !row_has_inside && (!in_image || !self.tail_may_hit(rad, e0, &ixm, x_max, iy, dy)) {
                    break;
                }
            }
        }
        if change {
            i_near = new;
            self.merge_into(old, new);
        }
        i_near
    }

    /// After a row without any pixel inside the radius, can a later row still meet
    /// one? While rows stay empty, the search state (ixm) evolves without looking at
    /// the pixels; once it reaches its fixed point (m+1, m−1), every later row tests
    /// column m only, which the column's elevation hull may rule out for good. Returns
    /// `true` when the rows must still be walked.
    #[inline]
    fn tail_may_hit(&self, rad: &Radius, e0: f64, ixm: &[i32; 3], x_max: i32, iy: i32, dy: i32) -> bool {
        let m = (ixm[1] + ixm[2]) / 2;
        if m < 0 || m > x_max {
            return false; // no later row evaluates a pixel
        }
        if ixm[1] != m + 1 || ixm[2] != m - 1 {
            return true; // not settled yet
        }
        let Some(half) = rad.prune_half else {
            return true;
        };
        let k = m as usize * self.g.height + iy as usize;
        let (lo, hi) = if dy < 0 { self.g.col_below[k] } else { self.g.col_above[k] };
        // f32 hulls: widen by their rounding
        let half = half + 1e-5;
        !(lo > hi || e0 - half > hi as f64 || e0 + half < lo as f64)
    }

    /// `find_split`: the last split source in [start, end] met within `rad` of (x, y)
    /// while walking rows outwards from it, or 0. Reproduces evalglare's column limit
    /// `ysize − 1` (for images wider than tall, columns beyond it are not searched;
    /// for taller images evalglare reads past its array, here the search stops at the
    /// last column).
    fn find_split(&self, rad: &Radius, x: i32, y: i32, start: i32, end: i32) -> i32 {
        let (w, h) = (self.g.width as i32, self.g.height as i32);
        let x_max = (h - 1).min(w - 1);
        let y_max = h - 1;
        let d0 = self.g.dir[self.idx(x, y)];
        let mut found = 0;
        for dy in [-1i32, 1] {
            let mut iy = if dy == -1 { y } else { y + 1 };
            while iy <= y_max && iy >= 0 {
                let mut out_r = false;
                for dx in [-1i32, 1] {
                    let mut ix = if dx == -1 { x } else { x + 1 };
                    while ix <= x_max && ix >= 0 {
                        let k = iy as usize * self.g.width + ix as usize;
                        if rad.contains(dot(&d0, &self.g.dir_rows[k])) {
                            out_r = true;
                            let g = self.gsn_rows[k];
                            if g >= start && g <= end {
                                found = g;
                            }
                        } else {
                            break;
                        }
                        ix += dx;
                    }
                }
                if !out_r {
                    break;
                }
                iy += dy;
            }
        }
        found
    }

    #[inline]
    fn usable(&self, k: usize) -> bool {
        self.g.has_ray[k] && self.g.valid[k]
    }

    /// First scan. Returns the largest luminance among the glare pixels.
    pub fn first_scan(&mut self, rad: &Radius, lum_source: f64, search_pix: f64) -> f64 {
        let (w, h) = (self.g.width as i32, self.g.height as i32);
        let mut lum_total_max = 0.0f64;
        let mut actual = 0i32;
        for x in 0..w {
            let mut last = 0i32;
            for y in 0..h {
                let k = self.idx(x, y);
                if !self.usable(k) {
                    continue; // neither resets "last pixel was a glare pixel"
                }
                let l = self.lum[k];
                if l > lum_source {
                    if l > lum_total_max {
                        lum_total_max = l;
                    }
                    if last == 0 || search_pix <= 1.0 {
                        actual = self.find_near(rad, x, y, 0, self.igs(), 1);
                    }
                    if actual == 0 {
                        actual = self.new_source(f64::INFINITY);
                    }
                    self.add_pixel(x, y, actual);
                    last = actual;
                } else {
                    last = 0;
                }
            }
        }
        lum_total_max
    }

    /// Second scan: merge neighbouring sources until nothing changes.
    pub fn merge_scan(&mut self, rad: &Radius) {
        let (w, h) = (self.g.width as i32, self.g.height as i32);
        let mut certs: std::collections::HashMap<usize, Seen> = std::collections::HashMap::new();
        let mut change = true;
        while change {
            change = false;
            for x in 0..w {
                for y in 0..h {
                    let k = self.idx(x, y);
                    if !self.g.has_ray[k] {
                        continue;
                    }
                    let before = self.gsn[k];
                    if before <= 0 || !self.g.valid[k] {
                        continue;
                    }
                    if x > 1 && x < w - 2 && y > 1 && y < h - 2 {
                        let same = |xx: i32, yy: i32| self.gsn[self.idx(xx, yy)] == before;
                        if same(x - 1, y)
                            && same(x + 1, y)
                            && same(x, y - 1)
                            && same(x, y + 1)
                            && same(x - 1, y - 1)
                            && same(x + 1, y - 1)
                            && same(x - 1, y + 1)
                            && same(x + 1, y + 1)
                        {
                            continue;
                        }
                    }
                    // a source with the largest solid angle cannot move anywhere
                    let om_own = self.src[before as usize].av_omega;
                    if om_own >= self.max_omega {
                        continue;
                    }
                    // an earlier pass searched here and met only sources that are
                    // still no larger than this one: the search would find nothing
                    if let Some(c) = certs.get(&k) {
                        let stale = c.labels[..c.n as usize].iter().any(|&g| {
                            let r = self.resolve(g);
                            r != before && self.src[r as usize].av_omega > om_own
                        });
                        if !stale {
                            continue;
                        }
                    }
                    let igs = self.igs();
                    if !self.larger_source_near(rad, k, before, om_own, 1, igs) {
                        continue;
                    }
                    let mut seen = Seen::default();
                    if self.find_near_seen(rad, x, y, before, igs, 1, &mut seen) != before {
                        change = true;
                        certs.remove(&k);
                    } else if seen.overflow {
                        certs.remove(&k);
                    } else {
                        certs.insert(k, seen);
                    }
                }
            }
        }
    }

    /// Peak extraction: split pixels with L ≥ `limit` into new sources.
    pub fn extract_peaks(&mut self, rad: &Radius, rad_split: &Radius, limit: f64) {
        let i_max = self.igs();
        for i in 0..=i_max {
            if self.src[i as usize].npix <= 0.0 {
                continue;
            }
            let l_max = self.src[i as usize].lum_max;
            let i_splitstart = self.igs() + 1;
            if l_max >= limit {
                let snapshot = self.members[i as usize].clone();
                for s in snapshot {
                    let (x, y) = self.coords(s);
                    let k = self.idx(x, y);
                    if !(self.usable(k) && self.lum[k] >= limit && self.gsn[k] == i) {
                        continue;
                    }
                    let mut i_split = if i_splitstart == self.igs() + 1 {
                        self.new_source(99999999999999.999)
                    } else {
                        self.find_split(rad_split, x, y, i_splitstart, self.igs())
                    };
                    if i_split == 0 {
                        i_split = self.new_source(99999999999999.999);
                    }
                    self.split_pixel(x, y, i_split);
                }
            }
            if self.igs() < i_splitstart {
                continue; // nothing split off: evalglare's merge loop finds nothing
            }
            // the pixels of the new sources, in scan order (invariant while merging)
            let mut split_pixels: Vec<u32> = Vec::new();
            for g in i_splitstart..=self.igs() {
                let m = merge_sorted(&split_pixels, &self.members[g as usize]);
                split_pixels = m;
            }
            split_pixels.dedup();
            let max_new = |d: &Detector| {
                (i_splitstart..=d.igs()).map(|g| d.src[g as usize].av_omega).fold(f64::NEG_INFINITY, f64::max)
            };
            let mut largest = max_new(self);
            let mut change = true;
            while change {
                change = false;
                for &s in &split_pixels {
                    let (x, y) = self.coords(s);
                    let k = self.idx(x, y);
                    let before = self.gsn[k];
                    if before < i_splitstart || !self.usable(k) {
                        continue;
                    }
                    // only a source larger than this one can absorb it
                    let om_own = self.src[before as usize].av_omega;
                    if om_own >= largest {
                        continue;
                    }
                    let igs = self.igs();
                    if !self.larger_source_near(rad, k, before, om_own, i_splitstart, igs) {
                        continue;
                    }
                    if self.find_near(rad, x, y, before, igs, i_splitstart) != before {
                        change = true;
                        largest = max_new(self);
                    }
                }
            }
        }
    }

    /// Direct illuminance of each source (Σ L·cosθ·ω over its pixels, in scan order)
    /// and in total (`E_v_dir`).
    pub fn direct_illuminance(&mut self) -> f64 {
        let mut e_dir = 0.0;
        for k in 0..self.g.width * self.g.height {
            let g = self.gsn[k];
            if g > 0 && self.usable(k) {
                let de = self.g.cos_omega[k] * self.lum[k];
                self.src[g as usize].e_glare += de;
                e_dir += de;
            }
        }
        e_dir
    }
}

/// Merge two ascending lists.
fn merge_sorted(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        if a[i] <= b[j] {
            out.push(a[i]);
            i += 1;
        } else {
            out.push(b[j]);
            j += 1;
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_is_exact() {
        for r in [0.2f32 as f64, 0.1, 0.05, 1.0, 3.0] {
            let t = acos_threshold(r);
            assert!(t.acos() * 2.0 <= r);
            let below = f64::from_bits(t.to_bits() - 1);
            assert!(below.acos() * 2.0 > r, "r {r}");
        }
        assert_eq!(acos_threshold(-1.0), 2.0);
        assert_eq!(acos_threshold(7.0), -1.0);
        let rad = Radius::new(0.2);
        assert!(!rad.contains(1.0 + 1e-16_f64.max(f64::EPSILON)));
        assert!(rad.contains(1.0));
    }

    #[test]
    fn merge_keeps_order() {
        assert_eq!(merge_sorted(&[1, 4, 9], &[2, 3, 10]), vec![1, 2, 3, 4, 9, 10]);
    }
}
