// `.cal` and data patterns: an interpreter of the flattened code that src/gpu/pattern.rs writes
// into the source tables (layout there; semantics: src/cal/flat.rs' FlatCode::eval, the
// reference this follows). Any value that is not finite, a division by zero or a function
// outside its domain is a fault, and a faulting pattern leaves the colour unchanged (1), as
// RADIANCE's "compute error" does. Everything is f32 (the CPU engine computes in f64).

// Set per scene (src/gpu/shaders.rs' Specialization): false compiles the interpreter away.
override CAL_PATTERNS: bool = true;

const PAT_SLOTS: u32 = 32u;
// Each invocation's slots and then its 12 ray variables live in workgroup memory, which lanes
// index directly: a function-local array indexed at run time is lowered by lavapipe into
// select ladders, at every call site the interpreter is inlined into. Every entry point that
// traces paths calls pattern_lane first; stages run 64 invocations a workgroup.
const PAT_LANE: u32 = 44u;
const PAT_CHANNELS: u32 = 32u;
var<workgroup> pat_memory: array<f32, 2816>;
var<private> pat_lane: u32 = 0u;

fn pattern_lane(local_index: u32) {
    pat_lane = min(local_index, 63u) * PAT_LANE;
}

fn pat_slot(i: u32) -> f32 {
    return pat_memory[pat_lane + min(i, PAT_LANE - 1u)];
}

fn pat_set(i: u32, v: f32) {
    pat_memory[pat_lane + min(i, PAT_LANE - 1u)] = v;
}

const PAT_MAX_DIMS: u32 = 6u;
const PAT_FTINY: f32 = 1e-7;
// The largest finite f32: `abs(v) <= PAT_FLT_MAX` is false for infinities and NaN.
const PAT_FLT_MAX: f32 = 3.40282347e38;

// Opcodes (src/gpu/pattern.rs).
const OP_CONST: u32 = 0u;
const OP_CHAN: u32 = 1u;
const OP_COPY: u32 = 2u;
const OP_NEG: u32 = 3u;
const OP_ADD: u32 = 4u;
const OP_SUB: u32 = 5u;
const OP_MUL: u32 = 6u;
const OP_DIV: u32 = 7u;
const OP_POW: u32 = 8u;
const OP_SQRT: u32 = 10u;
const OP_SIN: u32 = 11u;
const OP_COS: u32 = 12u;
const OP_TAN: u32 = 13u;
const OP_ASIN: u32 = 14u;
const OP_ACOS: u32 = 15u;
const OP_ATAN: u32 = 16u;
const OP_EXP: u32 = 17u;
const OP_LOG: u32 = 18u;
const OP_LOG10: u32 = 19u;
const OP_FLOOR: u32 = 20u;
const OP_CEIL: u32 = 21u;
const OP_RAND: u32 = 22u;
const OP_ERF: u32 = 23u;
const OP_ERFC: u32 = 24u;
const OP_MIN: u32 = 30u;
const OP_MAX: u32 = 31u;
const OP_ATAN2: u32 = 32u;
const OP_ARG: u32 = 40u;
const OP_SELECT_INDEX: u32 = 41u;
const OP_JUMP_UNLESS_POSITIVE: u32 = 42u;
const OP_JUMP_UNLESS_EQUAL: u32 = 43u;
const OP_JUMP: u32 = 44u;
const OP_DATA: u32 = 45u;

fn pat_finite(v: f32) -> bool {
    return abs(v) <= PAT_FLT_MAX;
}

// The source tables read as scalars.
fn table_scalar(i: u32) -> f32 {
    return tables[i >> 2u][i & 3u];
}

// Whether x^y has a value (C's pow): a zero base needs a positive exponent (or zero), a
// negative base a whole one.
fn pat_pow_defined(x: f32, y: f32) -> bool {
    return y == 0.0 || (x == 0.0 && y > 0.0) || x > 0.0 || (x < 0.0 && floor(y) == y);
}

// calcomp's rand(x) (library.rs), in f32.
fn pat_rand(x0: f32) -> f32 {
    var x = x0 * (1.0 / (1.0 + x0 * x0) + 2.71828183);
    x += 0.785398163 - floor(x);
    let y = 1e5 / x;
    return y - floor(y);
}

// Whether a strict one-argument function has a value at x (sqrt, asin, acos, log's domains).
fn pat_lib1_defined(op: u32, x: f32) -> bool {
    switch op {
        case OP_SQRT: { return x >= 0.0; }
        case OP_ASIN, OP_ACOS: { return abs(x) <= 1.0; }
        case OP_LOG, OP_LOG10: { return x > 0.0; }
        default: { return op >= OP_SQRT && op <= OP_ERFC; }
    }
}

// Dimension `d` of the data array whose scalars start at `s`, at coordinate `x0`: data.c's
// lower point index, its two coefficients, and the number of points.
fn data_dim(s: u32, d: u32, x0: f32) -> vec4<f32> {
    let at = s + 2u + 4u * d;
    let org = table_scalar(at);
    let siz = table_scalar(at + 1u);
    let ne = u32(table_scalar(at + 2u));
    let points = table_scalar(at + 3u);
    let last = ne - 2u;
    var i = 0u;
    var x = 0.0;
    if (points < 0.0) {
        x = (x0 - org) / siz * f32(ne - 1u);
        // C's truncation toward zero, then clamped to a division.
        i = u32(clamp(trunc(clamp(x, -1e9, 1e9)), 0.0, f32(last)));
    } else {
        let p0 = u32(points);
        var lower = 0u;
        var upper = ne;
        if (siz <= 0.0) {
            lower = ne;
            upper = 0u;
        }
        var k = 0u;
        for (var guard = 0u; guard < 64u; guard++) {
            k = (lower + upper) >> 1u;
            if (x0 >= table_scalar(p0 + min(k, ne - 1u))) {
                lower = k;
            } else {
                upper = k;
            }
            if (k == ((lower + upper) >> 1u)) {
                break;
            }
        }
        i = min(k, last);
        let a = table_scalar(p0 + i);
        x = f32(i) + (x0 - a) / (table_scalar(p0 + i + 1u) - a);
    }
    let fi = f32(i);
    var c = vec2<f32>(fi + 1.0 - x, x - fi);
    if (x > fi + 2.0) {
        let c0 = 1.0 / (fi - 1.0 - x);
        c = vec2<f32>(c0, -2.0 * c0);
    } else if (x < fi - 1.0) {
        let c1 = 1.0 / (x - fi);
        c = vec2<f32>(-2.0 * c1, c1);
    }
    return vec4<f32>(fi, c, f32(ne));
}

// data.c's data_interp (src/cal/data.rs) for the array at vec4 `base`, at the coordinates in
// slots `coords..`: the 2^n corners' values weighted by the product of their per-dimension
// coefficients. A corner whose partial product (before the last dimension) is within FTINY of
// zero adds nothing, as data_interp stops descending there. Each corner recomputes its
// dimensions rather than keeping them in arrays (see PAT_LANE).
fn data_value(base: u32, coords: u32) -> f32 {
    let s = base * 4u;
    let nd = min(u32(table_scalar(s)), PAT_MAX_DIMS);
    let values = u32(table_scalar(s + 1u));
    var sum = 0.0;
    for (var corner = 0u; corner < (1u << nd); corner++) {
        var coef = 1.0;
        var index = 0u;
        var skip = false;
        for (var d = 0u; d < nd; d++) {
            let dim = data_dim(s, d, pat_slot(coords + d));
            let up = (corner >> (nd - 1u - d)) & 1u;
            coef *= select(dim.y, dim.z, up == 1u);
            // The last dimension changes fastest.
            index = index * u32(dim.w) + u32(dim.x) + up;
            if (d + 1u < nd && abs(coef) <= PAT_FTINY) {
                skip = true;
                break;
            }
        }
        if (!skip) {
            sum += coef * table_scalar(values + index);
        }
    }
    return sum;
}

// The pattern at vec4 `base` for a ray along `dir` that met a surface of normal `ng` (as the
// surface defines it) at `p` after `dist`; (1, 1, 1) on a fault.
fn cal_pattern(base: u32, dir: vec3<f32>, p: vec3<f32>, ng: vec3<f32>, dist: f32) -> vec3<f32> {
    let head = tables[base];
    let n = u32(head.x);
    let frame = tables[base + 4u];
    let sca = frame.x;
    // The ray variables in the pattern's frame (Frame::channels): D, N, P, T, Rdot, Ts.
    let r0 = tables[base + 1u];
    let r1 = tables[base + 2u];
    let r2 = tables[base + 3u];
    let c = PAT_CHANNELS;
    pat_set(c, dot(dir, r0.xyz) / sca);
    pat_set(c + 1u, dot(dir, r1.xyz) / sca);
    pat_set(c + 2u, dot(dir, r2.xyz) / sca);
    pat_set(c + 3u, dot(ng, r0.xyz) / sca);
    pat_set(c + 4u, dot(ng, r1.xyz) / sca);
    pat_set(c + 5u, dot(ng, r2.xyz) / sca);
    pat_set(c + 6u, dot(p, r0.xyz) + r0.w);
    pat_set(c + 7u, dot(p, r1.xyz) + r1.w);
    pat_set(c + 8u, dot(p, r2.xyz) + r2.w);
    pat_set(c + 9u, dist * sca);
    pat_set(c + 10u, clamp(-dot(dir, ng), -1.0, 1.0));
    pat_set(c + 11u, dist * sca);
    var pc = 0u;
    // Jumps go forward only, so n steps run every instruction at most once. The body reads two
    // slots and writes one, and calls each transcendental function once, whatever the opcode:
    // lavapipe inlines this interpreter at every pattern_at call site.
    for (var guard = 0u; guard < n && pc < n; guard++) {
        let ins = tables[base + 5u + pc];
        let op = u32(ins.x);
        let dst = min(u32(ins.y), PAT_SLOTS - 1u);
        let a = min(u32(ins.z), PAT_SLOTS - 1u);
        let x = pat_slot(dst);
        let b = pat_slot(a);
        pc += 1u;
        if (op == OP_JUMP_UNLESS_POSITIVE || op == OP_JUMP_UNLESS_EQUAL || op == OP_JUMP) {
            let stay = (op == OP_JUMP_UNLESS_POSITIVE && b > 0.0) || (op == OP_JUMP_UNLESS_EQUAL && b == ins.w);
            if (!stay) {
                pc = u32(ins.y);
            }
            continue;
        }
        // Faults: a division by zero, x^y or a function without a value.
        if ((op == OP_DIV && b == 0.0) || (op == OP_POW && !pat_pow_defined(x, b))
            || (op >= OP_SQRT && op <= OP_ERFC && !pat_lib1_defined(op, x)) || op > OP_DATA) {
            return vec3<f32>(1.0);
        }
        // The transcendental functions, once each: log2 (log, log10, pow), exp2 (exp, pow, erfc),
        // sin and cos (sin, cos, tan), atan2 (atan, asin, acos, atan2).
        let ax = abs(x);
        let lg = log2(select(1.0, select(ax, x, op != OP_POW), op == OP_LOG || op == OP_LOG10 || (op == OP_POW && x != 0.0)));
        var ex = 0.0;
        let t_erfc = 1.0 / (1.0 + 0.5 * ax);
        if (op == OP_EXP) {
            ex = x * 1.44269504;
        } else if (op == OP_POW) {
            ex = b * lg;
        } else if (op == OP_ERF || op == OP_ERFC) {
            ex = 1.44269504 * (-ax * ax - 1.26551223 + t_erfc * (1.00002368 + t_erfc * (0.37409196 + t_erfc * (0.09678418
                + t_erfc * (-0.18628806 + t_erfc * (0.27886807 + t_erfc * (-1.13520398 + t_erfc * (1.48851587
                + t_erfc * (-0.82215223 + t_erfc * 0.17087277)))))))));
        }
        let e2 = exp2(ex);
        let sn = sin(x);
        let cs = cos(x);
        var ay = x;
        var axx = 1.0;
        if (op == OP_ATAN2) {
            axx = b;
        } else if (op == OP_ASIN) {
            axx = sqrt(max(1.0 - x * x, 0.0));
        } else if (op == OP_ACOS) {
            ay = sqrt(max(1.0 - x * x, 0.0));
            axx = x;
        }
        let at = select(atan2(ay, axx), 0.0, ay == 0.0 && axx == 0.0);
        // erfc(|x|), and erf's series near 0 (where 1 - erfc loses the digits).
        let erfc_abs = t_erfc * e2;
        let x2 = x * x;
        let erf_series = 1.12837917 * x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.1 - x2 * (1.0 / 42.0 - x2 / 216.0))));
        let erfc_x = select(2.0 - erfc_abs, erfc_abs, x >= 0.0);
        var v = 0.0;
        switch op {
            case OP_CONST: { v = ins.z; }
            case OP_CHAN: { v = pat_slot(PAT_CHANNELS + min(u32(ins.z), 11u)); }
            case OP_COPY: { v = b; }
            case OP_NEG: { v = -x; }
            case OP_ADD: { v = x + b; }
            case OP_SUB: { v = x - b; }
            case OP_MUL: { v = x * b; }
            case OP_DIV: { v = x / b; }
            case OP_POW: {
                // C's pow: a zero base gives 0, a negative one keeps the sign for an odd exponent
                // (exponents past 2^24 are all even in f32).
                let odd = x < 0.0 && abs(b) < 16777216.0 && (i32(abs(b)) & 1) == 1;
                v = select(select(e2, -e2, odd), 0.0, x == 0.0);
                v = select(v, 1.0, b == 0.0);
            }
            case OP_SQRT: { v = sqrt(x); }
            case OP_SIN: { v = sn; }
            case OP_COS: { v = cs; }
            case OP_TAN: { v = sn / cs; }
            case OP_ASIN, OP_ACOS, OP_ATAN, OP_ATAN2: { v = at; }
            case OP_EXP: { v = e2; }
            case OP_LOG: { v = lg * 0.693147181; }
            case OP_LOG10: { v = lg * 0.301029996; }
            case OP_FLOOR: { v = floor(x); }
            case OP_CEIL: { v = ceil(x); }
            case OP_RAND: { v = pat_rand(x); }
            case OP_ERF: { v = select(1.0 - erfc_x, erf_series, ax < 0.5); }
            case OP_ERFC: { v = erfc_x; }
            case OP_MIN: { v = min(x, b); }
            case OP_MAX: { v = max(x, b); }
            case OP_ARG: {
                // rt/func.c's arg(n): below 1 the count; past the last a fault.
                let k = floor(x + 0.5);
                if (k > frame.y) {
                    return vec3<f32>(1.0);
                }
                v = select(table_scalar(u32(frame.z) * 4u + u32(max(k, 1.0)) - 1u), frame.y, k < 1.0);
            }
            case OP_SELECT_INDEX: {
                let k = floor(x + 0.5);
                if (x < -0.5 || k >= ins.z) {
                    return vec3<f32>(1.0);
                }
                v = k;
            }
            case OP_DATA: { v = data_value(u32(ins.w), a); }
            default: {
                // OP_FAULT.
                return vec3<f32>(1.0);
            }
        }
        if (!pat_finite(v)) {
            return vec3<f32>(1.0);
        }
        pat_set(dst, v);
    }
    return vec3<f32>(pat_slot(u32(head.y)), pat_slot(u32(head.z)), pat_slot(u32(head.w)));
}
