// display.wgsl (stage, standalone): what a session shows, made on the device from a render
// kernel's per-pixel sums (src/gpu/display.rs drives it). The CPU's definitions are the
// specification: the image's mean and per-pixel variance (Accumulation::mean,
// luminance_variance_of_mean), the display filter (src/image/denoise.rs: guide, outlier clamp,
// five à-trous passes, the change bound), tone mapping and false colour (src/image/display.rs).
// Dispatched in this order:
//
// 1. `display_moments`: the mean RGB and the variance of the mean luminance → `image`, or
//    the pass image as it is when no pass is averaged (a session's frame-0 preview).
// 2. (filter on) `display_guide` → `aux`; `display_clamp` → plane A; `display_atrous` five
//    times (hole `level.step.x`, planes A → B → A → B → A → B); `display_limit` → plane A.
//    (filter off) `display_copy` → plane A.
// 3. tone mapping: `display_lit` (per workgroup: lit pixels and Σ ln(1e−4 + L); a histogram
//    of the lit luminances' upper 16 bits), `display_select_high` (one workgroup:
//    the log average, the rank of the 99.5th percentile and its upper bits), `display_low` (the
//    lower 16 bits of the pixels in that bin), `display_select_low` (the percentile exactly,
//    as select_nth_unstable finds it: positive floats order as their bits).
// 4. `display_map`: tone map or false colour of plane A → `rgba`, one u32 per pixel (R in the
//    low byte).

struct Display {
    // width, height, passes averaged (0: `pass_rgb` is shown as it is), 1 for false colour.
    size: vec4<u32>,
    // False-colour scale: min, max (cd/m²), 1 for a log scale, 0.
    scale: vec4<f32>,
    // x: workgroups of `display_lit` (each writes its partial sums).
    linear: vec4<u32>,
}

struct Level {
    // x: the à-trous hole (1, 2, 4, 8, 16 pixels); y: 1 for an odd pass (plane B → A).
    step: vec4<u32>,
}

@group(0) @binding(0) var<uniform> display: Display;
// Per pixel: Σ (RGB, L²) then its Kahan compensation (render.wgsl's `sums`).
@group(0) @binding(1) var<storage, read> sums: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> pass_rgb: array<vec4<f32>>;
// Per pixel: the mean RGB (W/sr/m²) and the variance of the mean luminance ((cd/m²)²).
@group(0) @binding(3) var<storage, read_write> image: array<vec4<f32>>;
// Per pixel: the filter's luminance (NOT_FINITE for a colour that is not finite), the guide
// variance, the neighbours' mean variance (`others`), the change bound's local variance.
@group(0) @binding(4) var<storage, read_write> aux: array<vec4<f32>>;
// The à-trous planes: RGB and variance, variance −1 where the pixel takes no part (not finite).
@group(0) @binding(5) var<storage, read_write> plane_a: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> plane_b: array<vec4<f32>>;
// [0, 65536): the upper-bits histogram; [65536, 131072): the lower-bits one; then CONTROL
// words; then two words (count, Σ ln bits) per `display_lit` workgroup.
@group(0) @binding(7) var<storage, read_write> hist: array<atomic<u32>>;
@group(0) @binding(8) var<storage, read_write> rgba: array<u32>;
@group(0) @binding(9) var<uniform> level: Level;

const BINS: u32 = 65536u;
const CONTROL: u32 = 131072u;
// Control words: lit pixels, rank k, upper 16 bits of the k-th, rank within its bin, the tone
// map's scale (f32 bits), 1/L_white² (f32 bits), 1 when nothing is lit; at C_OVERFLOW, the
// preview's pixels whose traversal overflowed its stack (read back with every result).
const C_LIT: u32 = 0u;
const C_RANK: u32 = 1u;
const C_HIGH: u32 = 2u;
const C_RANK_IN_BIN: u32 = 3u;
const C_SCALE: u32 = 4u;
const C_INV_W2: u32 = 5u;
const C_DARK: u32 = 6u;
const C_OVERFLOW: u32 = 8u;
const PARTIALS: u32 = CONTROL + 16u;

const F32_BIG: f32 = 3.0e38;
const NOT_FINITE: f32 = -3.0e38;
// denoise.rs' constants (SIGMA_L, CLAMP_SE, CLAMP_KEEP_SE, CHANGE_SE).
const SIGMA_L: f32 = 3.0;
const CLAMP_SE: f32 = 6.0;
const CLAMP_KEEP_SE: f32 = 2.0;
const CHANGE_SE: f32 = 10.0;
// 179 × RADIANCE's luminance weights (color.rs' LUMINANCE_WEIGHTS, WHITE_EFFICACY).
const W_LUM: vec3<f32> = vec3<f32>(47.448268554, 119.950518949, 11.601212497);
const WEIGHTS: vec3<f32> = vec3<f32>(0.265074126, 0.670114631, 0.064811243);

fn finite3(c: vec3<f32>) -> bool {
    return all(abs(c) < vec3<f32>(F32_BIG));
}

fn width() -> u32 {
    return display.size.x;
}

fn height() -> u32 {
    return display.size.y;
}

// Pixel index of a 2-D dispatch over the picture, or false outside it.
fn inside(gid: vec3<u32>) -> bool {
    return gid.x < width() && gid.y < height();
}

// ---- 1. the image's moments ----------------------------------------------------------------

// Double-single arithmetic (a value as hi + lo): the sums are Kahan pairs, and the variance of a
// pixel whose passes agree is a small difference of large numbers.
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = a + b;
    let bb = s - a;
    return vec2<f32>(s, (a - (s - bb)) + (b - bb));
}

fn ds_add(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let s = two_sum(a.x, b.x);
    return two_sum(s.x, s.y + a.y + b.y);
}

fn ds_mul_f(a: vec2<f32>, b: f32) -> vec2<f32> {
    let p = a.x * b;
    let e = fma(a.x, b, -p);
    return two_sum(p, e + a.y * b);
}

fn ds_mul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let p = a.x * b.x;
    let e = fma(a.x, b.x, -p);
    return two_sum(p, e + a.x * b.y + a.y * b.x);
}

fn ds_div_f(a: vec2<f32>, b: f32) -> vec2<f32> {
    let q = a.x / b;
    let r = ds_add(a, -ds_mul_f(vec2<f32>(q, 0.0), b));
    return two_sum(q, r.x / b);
}

// A Kahan pair (sum, compensation) as hi + lo: the value is sum − compensation.
fn kahan(s: f32, c: f32) -> vec2<f32> {
    return two_sum(s, -c);
}

@compute @workgroup_size(8, 8)
fn display_moments(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let p = gid.y * width() + gid.x;
    let n = display.size.z;
    var out: vec4<f32>;
    if (n == 0u) {
        let px = pass_rgb[p];
        out = vec4<f32>(px.xyz, 0.0);
        if (px.w != 0.0) {
            atomicAdd(&hist[CONTROL + C_OVERFLOW], 1u);
        }
    } else {
        let s = sums[2u * p];
        let c = sums[2u * p + 1u];
        let nf = f32(n);
        let r = ds_div_f(kahan(s.x, c.x), nf);
        let g = ds_div_f(kahan(s.y, c.y), nf);
        let b = ds_div_f(kahan(s.z, c.z), nf);
        var variance = 0.0;
        if (n >= 2u) {
            // Accumulation::luminance_variance_of_mean: (Σ L²/n − m²)/(n − 1), m = L(Σ RGB)/n.
            // m as render_accumulate computes a sample's L (179 × bright in f32 weights), so
            // that passes which agree give 0 but for the rounding of their L².
            let bright = ds_add(ds_add(ds_mul_f(r, WEIGHTS.x), ds_mul_f(g, WEIGHTS.y)), ds_mul_f(b, WEIGHTS.z));
            let m = ds_mul_f(bright, 179.0);
            let q = ds_div_f(kahan(s.w, c.w), nf);
            let d = ds_add(q, -ds_mul(m, m));
            variance = max((d.x + d.y) / (nf - 1.0), 0.0);
        }
        out = vec4<f32>(r.x + r.y, g.x + g.y, b.x + b.y, variance);
    }
    image[p] = out;
    var l = NOT_FINITE;
    if (finite3(out.xyz)) {
        l = dot(W_LUM, out.xyz);
    }
    aux[p] = vec4<f32>(l, 0.0, 0.0, 0.0);
}

// ---- 2. the display filter ------------------------------------------------------------------

fn lum_at(q: u32) -> f32 {
    return aux[q].x;
}

fn known_variance(q: u32) -> bool {
    let v = image[q].w;
    return v >= 0.0 && v < F32_BIG && lum_at(q) > NOT_FINITE;
}

// The pixels within r of (x, y), clipped to the picture: first column and row, last column and
// row (inclusive), as Grid::window.
fn window(x: u32, y: u32, r: u32) -> vec4<u32> {
    return vec4<u32>(
        u32(max(i32(x) - i32(r), 0)),
        u32(max(i32(y) - i32(r), 0)),
        min(x + r, width() - 1u),
        min(y + r, height() - 1u),
    );
}

// Spatial variance of the finite luminances within r of (x, y), two passes over the window (a
// mean then squared deviations: no cancellation in f32).
fn spatial_variance(x: u32, y: u32, r: u32) -> f32 {
    let win = window(x, y, r);
    var s = 0.0;
    var n = 0.0;
    for (var j = win.y; j <= win.w; j++) {
        for (var i = win.x; i <= win.z; i++) {
            let l = lum_at(j * width() + i);
            if (l > NOT_FINITE) {
                s += l;
                n += 1.0;
            }
        }
    }
    if (n < 2.0) {
        return 0.0;
    }
    let m = s / n;
    var d2 = 0.0;
    for (var j = win.y; j <= win.w; j++) {
        for (var i = win.x; i <= win.z; i++) {
            let l = lum_at(j * width() + i);
            if (l > NOT_FINITE) {
                d2 += (l - m) * (l - m);
            }
        }
    }
    return max(d2 / (n - 1.0), 0.0);
}

// Grid::mean_variance (≥ 2 passes) or the 5×5 spatial variance (1 pass) as the guide and
// `others`; Grid::limit_change's local variance (the 3×3 maximum of the known variances, or the
// 3×3 spatial variance if larger).
@compute @workgroup_size(8, 8)
fn display_guide(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let x = gid.x;
    let y = gid.y;
    let p = y * width() + x;
    var guide: f32;
    var others: f32;
    if (display.size.z >= 2u) {
        var sum = 0.0;
        var n = 0.0;
        let win = window(x, y, 2u);
        for (var j = win.y; j <= win.w; j++) {
            for (var i = win.x; i <= win.z; i++) {
                let q = j * width() + i;
                if (known_variance(q)) {
                    sum += image[q].w;
                    n += 1.0;
                }
            }
        }
        guide = select(sum / n, 0.0, n == 0.0);
        if (!known_variance(p)) {
            others = guide;
        } else if (n <= 1.0) {
            others = 0.0;
        } else {
            others = max((sum - image[p].w) / (n - 1.0), 0.0);
        }
    } else {
        guide = spatial_variance(x, y, 2u);
        others = guide;
    }
    var largest = 0.0;
    let win = window(x, y, 1u);
    for (var j = win.y; j <= win.w; j++) {
        for (var i = win.x; i <= win.z; i++) {
            let v = image[j * width() + i].w;
            if (v < F32_BIG) {
                largest = max(largest, v);
            }
        }
    }
    aux[p] = vec4<f32>(lum_at(p), guide, others, max(largest, spatial_variance(x, y, 1u)));
}

// Grid::clamp_outliers, written to plane A with the guide as the planes' variance.
@compute @workgroup_size(8, 8)
fn display_clamp(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let x = gid.x;
    let y = gid.y;
    let p = y * width() + x;
    let a = aux[p];
    let c = image[p].xyz;
    let l = a.x;
    if (!(l > NOT_FINITE)) {
        plane_a[p] = vec4<f32>(0.0, 0.0, 0.0, -1.0);
        return;
    }
    // The two smallest and two largest neighbour luminances.
    var lo = vec2<f32>(F32_BIG);
    var hi = vec2<f32>(-F32_BIG);
    var n = 0u;
    let win = window(x, y, 1u);
    for (var j = win.y; j <= win.w; j++) {
        for (var i = win.x; i <= win.z; i++) {
            let lq = lum_at(j * width() + i);
            if ((i == x && j == y) || !(lq > NOT_FINITE)) {
                continue;
            }
            if (lq < lo.x) {
                lo = vec2<f32>(lq, lo.x);
            } else if (lq < lo.y) {
                lo.y = lq;
            }
            if (lq > hi.x) {
                hi = vec2<f32>(lq, hi.x);
            } else if (lq > hi.y) {
                hi.y = lq;
            }
            n += 1u;
        }
    }
    var out = c;
    if (n >= 3u && !(l >= lo.y && l <= hi.y)) {
        let v = image[p].w;
        let own = select(0.0, max(v, 0.0), v < F32_BIG);
        let reach = CLAMP_SE * sqrt(max(own, a.y));
        let keep = CLAMP_KEEP_SE * sqrt(a.z);
        var target_l: f32;
        if (l > hi.y) {
            target_l = l - min(reach, max(l - hi.y - keep, 0.0));
        } else {
            target_l = l + min(reach, max(lo.y - l - keep, 0.0));
        }
        if (l > 0.0) {
            out = c * (target_l / l);
        } else {
            // A black pixel raised: it takes its neighbours' mean colour.
            var mean = vec3<f32>(0.0);
            for (var j = win.y; j <= win.w; j++) {
                for (var i = win.x; i <= win.z; i++) {
                    let q = j * width() + i;
                    if (q != p && lum_at(q) > NOT_FINITE) {
                        mean += image[q].xyz;
                    }
                }
            }
            let lm = dot(W_LUM, mean);
            out = mean * select(0.0, target_l / lm, lm > 0.0);
        }
    }
    plane_a[p] = vec4<f32>(out, a.y);
}

fn difference(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return dot(W_LUM, abs(a - b));
}

// One à-trous pass (Planes::a_trous and tap_lanes) from `src` into the other plane: even levels
// read A and write B, odd ones read B and write A (the host binds them in that order).
fn a_trous(x: u32, y: u32, centre: vec4<f32>, odd: bool) -> vec4<f32> {
    if (centre.w < 0.0) {
        return centre;
    }
    let step = i32(level.step.x);
    let se = sqrt(max(centre.w, 0.0));
    let certain = !(se > 0.0);
    let inv_width = select(1.0 / (SIGMA_L * se), 0.0, certain);
    let kernel = vec3<f32>(0.25, 0.5, 0.25);
    var sum = vec3<f32>(0.0);
    var sw = 0.0;
    var sv = 0.0;
    for (var dy = 0; dy < 3; dy++) {
        let j = i32(y) + (dy - 1) * step;
        if (j < 0 || j >= i32(height())) {
            continue;
        }
        for (var dx = 0; dx < 3; dx++) {
            let i = i32(x) + (dx - 1) * step;
            if (i < 0 || i >= i32(width())) {
                continue;
            }
            let q = u32(j) * width() + u32(i);
            var tap: vec4<f32>;
            if (odd) {
                tap = plane_b[q];
            } else {
                tap = plane_a[q];
            }
            if (tap.w < 0.0) {
                continue;
            }
            let d = difference(centre.xyz, tap.xyz);
            // An SE of 0 keeps only identical neighbours; beyond 20 widths a weight is 0.
            var t = 0.0;
            if (d != 0.0) {
                t = select(d * inv_width, 20.0, certain);
            }
            let edge = select(0.0, exp2(-t * 1.442695041), t < 20.0);
            let wt = kernel[dy] * kernel[dx] * edge;
            sum += wt * tap.xyz;
            sw += wt;
            sv += wt * wt * tap.w;
        }
    }
    let inv = 1.0 / sw;
    return vec4<f32>(sum * inv, sv * inv * inv);
}

@compute @workgroup_size(8, 8)
fn display_atrous(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let p = gid.y * width() + gid.x;
    let odd = level.step.y != 0u;
    if (odd) {
        plane_a[p] = a_trous(gid.x, gid.y, plane_b[p], true);
    } else {
        plane_b[p] = a_trous(gid.x, gid.y, plane_a[p], false);
    }
}

// Grid::limit_change: the filtered pixel (plane B after the last pass), its luminance change
// bounded by CHANGE_SE local standard errors; plane A gets what is shown.
@compute @workgroup_size(8, 8)
fn display_limit(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let p = gid.y * width() + gid.x;
    let r = image[p].xyz;
    let f = plane_b[p];
    var out = r;
    if (finite3(r) && f.w >= 0.0 && finite3(f.xyz)) {
        let limit = CHANGE_SE * sqrt(aux[p].w);
        let change = abs(dot(W_LUM, f.xyz) - aux[p].x);
        if (change <= limit) {
            out = f.xyz;
        } else {
            out = r + (f.xyz - r) * (limit / change);
        }
    }
    plane_a[p] = vec4<f32>(out, 0.0);
}

// The filter off (or a preview): plane A is the image.
@compute @workgroup_size(8, 8)
fn display_copy(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let p = gid.y * width() + gid.x;
    plane_a[p] = vec4<f32>(image[p].xyz, 0.0);
}

// ---- 3. tone mapping's log average and 99.5th percentile -----------------------------------

// display::luminance: 179 × bright, in f32 as the CPU computes it.
fn shown_luminance(c: vec3<f32>) -> f32 {
    return 179.0 * dot(WEIGHTS, c);
}

fn lit_luminance(p: u32) -> f32 {
    let l = shown_luminance(plane_a[p].xyz);
    return select(0.0, l, l > 0.0 && l < F32_BIG);
}

// Pixel of a 1-D dispatch of 256-invocation workgroups (rows of up to 65,535 workgroups).
fn linear_pixel(wid: vec3<u32>, nwg: vec3<u32>, li: u32) -> u32 {
    return (wid.y * nwg.x + wid.x) * 256u + li;
}

var<workgroup> wg_count: array<u32, 256>;
var<workgroup> wg_sum: array<f32, 256>;

// Lit pixels and their Σ ln(1e−4 + L).
struct Tally {
    count: u32,
    sum: f32,
}

// The sum over a 256-invocation workgroup of each invocation's tally (a tree in workgroup
// memory), returned to all; called in uniform control flow.
fn workgroup_total(li: u32, own: Tally) -> Tally {
    wg_count[li] = own.count;
    wg_sum[li] = own.sum;
    workgroupBarrier();
    for (var half = 128u; half > 0u; half = half / 2u) {
        if (li < half) {
            wg_count[li] += wg_count[li + half];
            wg_sum[li] += wg_sum[li + half];
        }
        workgroupBarrier();
    }
    let total = Tally(wg_count[0], wg_sum[0]);
    workgroupBarrier();
    return total;
}

@compute @workgroup_size(256)
fn display_lit(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    let p = linear_pixel(wid, nwg, li);
    var count = 0u;
    var s = 0.0;
    if (p < width() * height()) {
        let l = lit_luminance(p);
        if (l > 0.0) {
            count = 1u;
            s = log(1e-4 + l);
            let bits = bitcast<u32>(l);
            atomicAdd(&hist[bits >> 16u], 1u);
        }
    }
    let total = workgroup_total(li, Tally(count, s));
    let g = wid.y * nwg.x + wid.x;
    // (A 2-D dispatch's last row may hold workgroups past the picture.)
    if (li == 0u && g < display.linear.x) {
        atomicStore(&hist[PARTIALS + 2u * g], total.count);
        atomicStore(&hist[PARTIALS + 2u * g + 1u], bitcast<u32>(total.sum));
    }
}

var<workgroup> wg_bins: array<u32, 256>;

// In one workgroup: find the bin of histogram `base` where the cumulative count passes `rank`;
// returns (bin, rank within it). Each invocation sums 256 bins, then invocation 0 walks the 256
// partial sums.
fn select_bin(base: u32, rank: u32, li: u32) -> vec2<u32> {
    var s = 0u;
    for (var b = 0u; b < 256u; b++) {
        s += atomicLoad(&hist[base + li * 256u + b]);
    }
    wg_bins[li] = s;
    workgroupBarrier();
    var found = vec2<u32>(0u);
    if (li == 0u) {
        var left = rank;
        var chunk = 0u;
        for (; chunk < 255u; chunk++) {
            if (left < wg_bins[chunk]) {
                break;
            }
            left -= wg_bins[chunk];
        }
        var bin = chunk * 256u;
        for (; bin < chunk * 256u + 255u; bin++) {
            let c = atomicLoad(&hist[base + bin]);
            if (left < c) {
                break;
            }
            left -= c;
        }
        found = vec2<u32>(bin, left);
    }
    return found;
}

// The log average over the per-workgroup partials and the percentile's rank and upper bits.
@compute @workgroup_size(256)
fn display_select_high(@builtin(local_invocation_index) li: u32) {
    let groups = display.linear.x;
    var count = 0u;
    var s = 0.0;
    var comp = 0.0;
    for (var g = li; g < groups; g += 256u) {
        count += atomicLoad(&hist[PARTIALS + 2u * g]);
        // Kahan: thousands of partial sums of up to 256 logarithms each.
        let y = bitcast<f32>(atomicLoad(&hist[PARTIALS + 2u * g + 1u])) - comp;
        let t = s + y;
        comp = (t - s) - y;
        s = t;
    }
    let total = workgroup_total(li, Tally(count, s));
    let n = total.count;
    let log_sum = total.sum;
    // tonemap_rgba8: k = ⌊0.995 n⌋, at most n − 1 (in u32 without overflow).
    var k = (n / 1000u) * 995u + ((n % 1000u) * 995u) / 1000u;
    k = min(k, max(n, 1u) - 1u);
    let found = select_bin(0u, k, li);
    if (li == 0u) {
        atomicStore(&hist[CONTROL + C_LIT], n);
        atomicStore(&hist[CONTROL + C_RANK], k);
        atomicStore(&hist[CONTROL + C_HIGH], found.x);
        atomicStore(&hist[CONTROL + C_RANK_IN_BIN], found.y);
        let log_avg = exp(log_sum / f32(max(n, 1u)));
        atomicStore(&hist[CONTROL + C_SCALE], bitcast<u32>(0.18 / log_avg));
        atomicStore(&hist[CONTROL + C_DARK], select(0u, 1u, n == 0u));
    }
}

@compute @workgroup_size(256)
fn display_low(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    let p = linear_pixel(wid, nwg, li);
    if (p >= width() * height()) {
        return;
    }
    let l = lit_luminance(p);
    let bits = bitcast<u32>(l);
    if (l > 0.0 && (bits >> 16u) == atomicLoad(&hist[CONTROL + C_HIGH])) {
        atomicAdd(&hist[BINS + (bits & 0xffffu)], 1u);
    }
}

@compute @workgroup_size(256)
fn display_select_low(@builtin(local_invocation_index) li: u32) {
    let high = atomicLoad(&hist[CONTROL + C_HIGH]);
    let found = select_bin(BINS, atomicLoad(&hist[CONTROL + C_RANK_IN_BIN]), li);
    if (li == 0u) {
        let white_l = bitcast<f32>((high << 16u) | found.x);
        let scale = bitcast<f32>(atomicLoad(&hist[CONTROL + C_SCALE]));
        let white = max(white_l * scale, 1.0);
        atomicStore(&hist[CONTROL + C_INV_W2], bitcast<u32>(1.0 / (white * white)));
    }
}

// ---- 4. the display bytes -------------------------------------------------------------------

fn byte(v: f32) -> u32 {
    return u32(clamp(v, 0.0, 1.0) * 255.0 + 0.5);
}

// display.rs' srgb_byte.
fn srgb_byte(v0: f32) -> u32 {
    let v = clamp(v0, 0.0, 1.0);
    var s = 12.92 * v;
    if (v > 0.0031308) {
        s = 1.055 * pow(v, 1.0 / 2.4) - 0.055;
    }
    return u32(s * 255.0 + 0.5);
}

// FalseColorScale::position and palette (RADIANCE falsecolor's "spec", gamma 2.2).
fn false_colour(l: f32) -> vec3<u32> {
    let sc = display.scale;
    var v: f32;
    if (sc.z != 0.0) {
        v = (log(max(l, 1e-30)) - log(sc.x)) / (log(sc.y) - log(sc.x));
    } else {
        v = (l - sc.x) / (sc.y - sc.x);
    }
    v = clamp(v, 0.0, 1.0);
    let r = 1.6 * v - 0.6;
    let g = select(8.0 / 3.0 * v, 1.6 - 1.6 * v, v > 0.375);
    let b = 1.0 - 8.0 / 3.0 * v;
    let gamma = 1.0 / 2.2;
    return vec3<u32>(
        byte(pow(clamp(r, 0.0, 1.0), gamma)),
        byte(pow(clamp(g, 0.0, 1.0), gamma)),
        byte(pow(clamp(b, 0.0, 1.0), gamma)),
    );
}

@compute @workgroup_size(8, 8)
fn display_map(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!inside(gid)) {
        return;
    }
    let p = gid.y * width() + gid.x;
    let c = plane_a[p].xyz;
    let l = shown_luminance(c);
    var rgb = vec3<u32>(0u);
    if (display.size.w != 0u) {
        // A luminance that is not finite is at the scale's bottom, as position() puts NaN.
        rgb = false_colour(select(0.0, l, abs(l) < F32_BIG));
    } else if (atomicLoad(&hist[CONTROL + C_DARK]) == 0u && l > 0.0 && l < F32_BIG) {
        let scale = bitcast<f32>(atomicLoad(&hist[CONTROL + C_SCALE]));
        let inv_w2 = bitcast<f32>(atomicLoad(&hist[CONTROL + C_INV_W2]));
        let lm = l * scale;
        let ld = lm * (1.0 + lm * inv_w2) / (1.0 + lm);
        let f = ld / l;
        rgb = vec3<u32>(srgb_byte(c.x * f * 179.0), srgb_byte(c.y * f * 179.0), srgb_byte(c.z * f * 179.0));
    }
    rgba[p] = rgb.x | (rgb.y << 8u) | (rgb.z << 16u) | (255u << 24u);
}
