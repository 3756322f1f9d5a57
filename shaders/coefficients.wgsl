// coefficients.wgsl (stage): daylight coefficients, the CPU engine's
// annual::coefficients::daylight_coefficients. One workgroup takes one chunk (a sensor and up to
// 64 consecutive sample indices); each invocation traces one path with the CPU engine's sampler
// for (seed, sensor, sample index) under FLAG_SKY_TALLY, and `sky_record` adds each sky term
// into the sensor's row, in the patch of its direction (reinhart.cal's binning), to `total` and,
// unless it is direct, to `indirect`.
//
// Layout of `acc` (WGSL has no float atomics): after a 4-word header (word 0: a traversal stack
// overflowed), per sensor of the block and per patch 12 words: total R, G, B then indirect
// R, G, B, each an unsigned 64-bit fixed-point sum with 32 fraction bits as (low, high) words,
// added by u32 atomics with the carry propagated. Integer sums do not depend on the order the
// invocations add in, so a coefficient is the same on every run; see src/gpu/coefficients.rs.

struct DcChunks {
    // x: index of the block's first sensor (rows in `acc` are relative to it); y: patches per
    // row; z: the Reinhart subdivision MF.
    base: vec4<u32>,
    // (sensor, first sample index, sample count, 0)
    items: array<vec4<u32>, 4095>,
}

// Per sky band (0..=7·MF, the zenith cap last): (sky patches below it, patches in it, 0, 0).
struct Bands {
    rows: array<vec4<u32>, 256>,
}

@group(0) @binding(7) var<storage, read> sensors: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> acc: array<atomic<u32>>;
@group(0) @binding(9) var<uniform> chunks: DcChunks;
@group(0) @binding(10) var<uniform> bands: Bands;

const ACC_HEADER: u32 = 4u;
const WORDS_PER_PATCH: u32 = 12u;

// The first word of this invocation's sensor row in `acc`.
var<private> row_start: u32 = 0u;

// PatchBasis::patch_of_direction: 0 (ground) below the horizon, else 1 + the patches of the
// lower bands + the azimuth step nearest the direction's azimuth (the last half step wraps).
fn patch_of(dir: vec3<f32>) -> u32 {
    let len = length(dir);
    if (!(len > 0.0 && len < INF)) {
        return 0u;
    }
    let d = dir / len;
    let alt = asin(clamp(d.z, -1.0, 1.0)) * (180.0 / PI);
    if (alt < 0.0) {
        return 0u;
    }
    var azi = atan2(d.x, d.y);
    if (azi < 0.0) {
        azi += 2.0 * PI;
    }
    azi *= 180.0 / PI;
    let mf = chunks.base.z;
    let alpha = 90.0 / (f32(mf) * 7.0 + 0.5);
    let row = min(u32(floor(alt / alpha)), 7u * mf);
    let band = bands.rows[row];
    let inc = 360.0 / f32(band.y);
    var step = 0u;
    if (359.9999 - 0.5 * inc - azi > 0.0) {
        step = min(u32(floor((azi + 0.5 * inc) / inc)), band.y - 1u);
    }
    return band.x + step + 1u;
}

// Add v (≥ 0) to the 64-bit fixed-point sum at words (i, i + 1), rounded to the nearest 2^-32.
fn add_fixed(i: u32, v: f32) {
    if (!(v > 0.0)) {
        return; // zero, or a value no path weight takes (never negative)
    }
    let whole = floor(v);
    let hi = u32(whole); // saturating: 2^32 per term is far beyond any path weight
    let lo = u32((v - whole) * 4294967296.0 + 0.5);
    let old = atomicAdd(&acc[i], lo);
    let carry = select(0u, 1u, old > 0xffffffffu - lo);
    if (hi + carry > 0u) {
        atomicAdd(&acc[i + 1u], hi + carry);
    }
}

// The integrator's SkyResponse::record for the patch tally (PatchTally::record).
fn sky_record(dir: vec3<f32>, contribution: vec3<f32>, direct: bool) {
    // Never let one bad sample poison a coefficient.
    if (!(abs(contribution.x) < INF && abs(contribution.y) < INF && abs(contribution.z) < INF)) {
        return;
    }
    let k = row_start + patch_of(dir) * WORDS_PER_PATCH;
    add_fixed(k, contribution.x);
    add_fixed(k + 2u, contribution.y);
    add_fixed(k + 4u, contribution.z);
    if (!direct) {
        add_fixed(k + 6u, contribution.x);
        add_fixed(k + 8u, contribution.y);
        add_fixed(k + 10u, contribution.z);
    }
}

@compute @workgroup_size(64)
fn daylight_coefficients(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    let item = chunks.items[wg.x];
    if (li >= item.z) {
        return;
    }
    row_start = ACC_HEADER + (item.x - chunks.base.x) * chunks.base.y * WORDS_PER_PATCH;
    var s = sampler_new(params.seed, item.x, item.y + li);
    let p = sensors[2u * item.x].xyz;
    let n = sensors[2u * item.x + 1u].xyz;
    _ = irradiance_sample(p, n, &s);
    if (overflowed) {
        atomicOr(&acc[0], 1u);
    }
}

// No per-pass set of sun landings here: the sunlit patch traces a landing per vertex.
fn pass_landings_on() -> bool {
    return false;
}

fn landing_record(i: u32) -> vec4<f32> {
    return vec4<f32>(0.0);
}
