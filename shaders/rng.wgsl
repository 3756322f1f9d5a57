// rng.wgsl: the CPU engine's sample sequences (src/trace/rng.rs), value for value: Owen-scrambled,
// shuffled Sobol pairs keyed by (seed, sensor or pixel, sample index), then a PCG32 stream.
// WGSL has no 64-bit integers, so PCG32's state is a vec2<u32> (lo, hi) with 64-bit arithmetic
// written out in 32-bit halves.

fn hash_u32(x0: u32) -> u32 {
    var x = x0;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

fn hash_combine(a: u32, b: u32) -> u32 {
    return hash_u32(a ^ (b + 0x9e3779b9u + (a << 6u) + (a >> 2u)));
}

fn laine_karras(x0: u32, seed: u32) -> u32 {
    var x = x0 + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

// Sobol dimension 1: the XOR of the direction numbers of the index's set bits.
fn sobol_d1(i0: u32) -> u32 {
    var i = i0;
    var d1 = 0u;
    var v = 0x80000000u;
    while (i != 0u) {
        if ((i & 1u) != 0u) {
            d1 ^= v;
        }
        i >>= 1u;
        v ^= v >> 1u;
    }
    return d1;
}

fn to_unit(x: u32) -> f32 {
    return f32(x >> 8u) * (1.0 / 16777216.0);
}

// High 32 bits of a 32×32-bit product, from 16-bit halves.
fn mul_hi(x: u32, y: u32) -> u32 {
    let x0 = x & 0xffffu;
    let x1 = x >> 16u;
    let y0 = y & 0xffffu;
    let y1 = y >> 16u;
    let p00 = x0 * y0;
    let p01 = x0 * y1;
    let p10 = x1 * y0;
    let p11 = x1 * y1;
    let mid = (p00 >> 16u) + (p01 & 0xffffu) + (p10 & 0xffffu);
    return p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u);
}

// 64-bit values as (lo, hi).
fn mul64(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    return vec2<u32>(a.x * b.x, mul_hi(a.x, b.x) + a.x * b.y + a.y * b.x);
}

fn add64(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    let lo = a.x + b.x;
    return vec2<u32>(lo, a.y + b.y + select(0u, 1u, lo < a.x));
}

fn shr64(a: vec2<u32>, s: u32) -> vec2<u32> {
    // 0 < s < 32
    return vec2<u32>((a.x >> s) | (a.y << (32u - s)), a.y >> s);
}

const PCG_MUL: vec2<u32> = vec2<u32>(0x4c957f2du, 0x5851f42du);

struct Pcg32 {
    state: vec2<u32>,
    inc: vec2<u32>,
}

fn pcg_next(r: ptr<function, Pcg32>) -> u32 {
    let old = (*r).state;
    (*r).state = add64(mul64(old, PCG_MUL), (*r).inc);
    let x = shr64(old, 18u);
    let xs = vec2<u32>(x.x ^ old.x, x.y ^ old.y);
    let xorshifted = (xs.x >> 27u) | (xs.y << 5u);
    let rot = old.y >> 27u;
    if (rot == 0u) {
        return xorshifted;
    }
    return (xorshifted >> rot) | (xorshifted << (32u - rot));
}

fn pcg_new(seed: vec2<u32>, stream: vec2<u32>) -> Pcg32 {
    var r: Pcg32;
    r.state = vec2<u32>(0u, 0u);
    r.inc = vec2<u32>((stream.x << 1u) | 1u, (stream.y << 1u) | (stream.x >> 31u));
    pcg_next(&r);
    r.state = add64(r.state, seed);
    pcg_next(&r);
    return r;
}

const SOBOL_PAIRS: u32 = 12u;

struct Sampler {
    key: u32,
    index_reversed: u32,
    pair: u32,
    pcg: Pcg32,
}

fn sampler_new(seed: u32, key: u32, index: u32) -> Sampler {
    let k = hash_combine(hash_u32(seed), key);
    var s: Sampler;
    s.key = k;
    s.index_reversed = reverseBits(index);
    s.pair = 0u;
    s.pcg = pcg_new(vec2<u32>(index, k), vec2<u32>(k, 0u));
    return s;
}

// (The PCG state is copied out and back: naga 31's SPIR-V writer cannot pass a pointer to a
// member reached through a pointer argument.)
fn next_1d(s: ptr<function, Sampler>) -> f32 {
    var r = (*s).pcg;
    let x = pcg_next(&r);
    (*s).pcg = r;
    return to_unit(x);
}

fn next_2d(s: ptr<function, Sampler>) -> vec2<f32> {
    if ((*s).pair < SOBOL_PAIRS) {
        let pair_seed = hash_combine((*s).key, (*s).pair);
        (*s).pair += 1u;
        let d0 = laine_karras((*s).index_reversed, pair_seed);
        let shuffled = reverseBits(d0);
        let d1_reversed = reverseBits(sobol_d1(shuffled));
        return vec2<f32>(
            to_unit(reverseBits(laine_karras(shuffled, hash_combine(pair_seed, 1u)))),
            to_unit(reverseBits(laine_karras(d1_reversed, hash_combine(pair_seed, 2u)))),
        );
    }
    var r = (*s).pcg;
    let a = to_unit(pcg_next(&r));
    let b = to_unit(pcg_next(&r));
    (*s).pcg = r;
    return vec2<f32>(a, b);
}
