// traverse.wgsl: closest-hit and shadow queries over the two-level BVH (layout in common.wgsl):
// a stack-based traversal of obvhs' compressed 8-wide nodes, decoding each child's quantised box
// (p + 2^e · q) and testing it by slabs; the CPU engine's triangle test (accel::RtTri::intersect,
// Möller–Trumbore with the same edge slack). Up to 8 instances are tested one by one against
// their boxes (as the CPU engine does); more go through the top-level BVH.

const EDGE_EPSILON: f32 = 2e-6;
const STACK: u32 = 64u;
const SMALL_TOP_LEVEL: u32 = 8u;

// Set when a traversal stack overflowed (the kernel reports it and the host refuses the result).
var<private> overflowed: bool = false;

fn node_byte(base: u32, word: u32, k: u32) -> u32 {
    return (nodes[base + word + k / 4u] >> (8u * (k % 4u))) & 0xffu;
}

// Entry distance of the ray into child `ch`'s box, or INF when it misses within (0, tmax].
fn child_box(base: u32, ch: u32, o: vec3<f32>, inv: vec3<f32>, tmax: f32) -> f32 {
    let p = vec3<f32>(bitcast<f32>(nodes[base]), bitcast<f32>(nodes[base + 1u]), bitcast<f32>(nodes[base + 2u]));
    let ew = nodes[base + 3u];
    let ext = vec3<f32>(
        bitcast<f32>((ew & 0xffu) << 23u),
        bitcast<f32>(((ew >> 8u) & 0xffu) << 23u),
        bitcast<f32>(((ew >> 16u) & 0xffu) << 23u),
    );
    let qlo = vec3<f32>(f32(node_byte(base, 8u, ch)), f32(node_byte(base, 12u, ch)), f32(node_byte(base, 16u, ch)));
    let qhi = vec3<f32>(f32(node_byte(base, 10u, ch)), f32(node_byte(base, 14u, ch)), f32(node_byte(base, 18u, ch)));
    let t0 = (p + ext * qlo - o) * inv;
    let t1 = (p + ext * qhi - o) * inv;
    let tn = min(t0, t1);
    let tf = max(t0, t1);
    let enter = max(max(tn.x, tn.y), max(tn.z, 0.0));
    let exit = min(min(tf.x, tf.y), min(tf.z, tmax));
    return select(INF, enter, enter <= exit);
}

fn box_entry(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, inv: vec3<f32>, tmax: f32) -> f32 {
    let t0 = (lo - o) * inv;
    let t1 = (hi - o) * inv;
    let tn = min(t0, t1);
    let tf = max(t0, t1);
    let enter = max(max(tn.x, tn.y), max(tn.z, 0.0));
    let exit = min(min(tf.x, tf.y), min(tf.z, tmax));
    return select(INF, enter, enter <= exit);
}

fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let tiny = abs(d) < vec3<f32>(1e-30);
    let s = select(vec3<f32>(-1e30), vec3<f32>(1e30), d >= vec3<f32>(0.0));
    return select(1.0 / d, s, tiny);
}

// Distance to triangle `tri` (global slot) within (0, tmax], or INF.
fn intersect_tri(tri: u32, o: vec3<f32>, d: vec3<f32>, tmax: f32) -> f32 {
    let v0 = tris[3u * tri].xyz;
    let e1 = tris[3u * tri + 1u].xyz;
    let e2 = tris[3u * tri + 2u].xyz;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if (det == 0.0) {
        return INF;
    }
    let inv = 1.0 / det;
    let s = o - v0;
    let u = dot(s, p) * inv;
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if (u < -EDGE_EPSILON || v < -EDGE_EPSILON || u + v > 1.0 + EDGE_EPSILON) {
        return INF;
    }
    let t = dot(e2, q) * inv;
    return select(INF, t, t > 0.0 && t <= tmax);
}

fn tri_mesh(tri: u32) -> u32 {
    return u32(tris[3u * tri].w);
}

struct LocalRay {
    o: vec3<f32>,
    d: vec3<f32>,
}

fn local_ray(inst: u32, o: vec3<f32>, d: vec3<f32>) -> LocalRay {
    let m = instances[inst].to_local;
    if (instances[inst].info.z != 0u) {
        return LocalRay(o + vec3<f32>(m[0].w, m[1].w, m[2].w), d);
    }
    let o4 = vec4<f32>(o, 1.0);
    let d4 = vec4<f32>(d, 0.0);
    return LocalRay(vec3<f32>(dot(m[0], o4), dot(m[1], o4), dot(m[2], o4)),
                    vec3<f32>(dot(m[0], d4), dot(m[1], d4), dot(m[2], d4)));
}

// Unit geometric normal (winding orientation) of a global triangle slot in the scene frame.
fn tri_normal(inst: u32, tri: u32) -> vec3<f32> {
    let n = normalize(cross(tris[3u * tri + 1u].xyz, tris[3u * tri + 2u].xyz));
    if (instances[inst].info.z != 0u) {
        return n;
    }
    let r = instances[inst].normal_rows;
    let w = vec3<f32>(dot(r[0].xyz, n), dot(r[1].xyz, n), dot(r[2].xyz, n));
    let l = length(w);
    return select(vec3<f32>(0.0), w / l, l > 0.0);
}

struct Hit {
    t: f32,
    inst: u32,
    tri: u32,
}

// Closest hit in one instance's bottom level, improving `best`.
fn blas_closest(inst: u32, o: vec3<f32>, d: vec3<f32>, best: ptr<function, Hit>) {
    let info = instances[inst].info;
    if (info.w == 0u) {
        return;
    }
    let r = local_ray(inst, o, d);
    let inv = safe_inverse(r.d);
    var stack: array<u32, STACK>;
    var sp = 1u;
    stack[0] = 0u;
    while (sp > 0u) {
        sp -= 1u;
        let base = (info.x + stack[sp]) * 20u;
        let imask = nodes[base + 3u] >> 24u;
        let child_base = nodes[base + 4u];
        let prim_base = nodes[base + 5u];
        for (var ch = 0u; ch < 8u; ch++) {
            let cm = node_byte(base, 6u, ch);
            if (cm == 0u) {
                continue;
            }
            if (child_box(base, ch, r.o, inv, (*best).t) == INF) {
                continue;
            }
            if ((imask & (1u << ch)) != 0u) {
                let slot = (cm & 31u) - 24u;
                let rel = countOneBits(imask & ((1u << slot) - 1u));
                if (sp < STACK) {
                    stack[sp] = child_base + rel;
                    sp += 1u;
                } else {
                    overflowed = true;
                }
            } else {
                let first = prim_base + (cm & 31u);
                for (var i = 0u; i < 3u; i++) {
                    if ((cm & (32u << i)) != 0u) {
                        let tri = info.y + first + i;
                        let t = intersect_tri(tri, r.o, r.d, (*best).t);
                        if (t < (*best).t) {
                            (*best).t = t;
                            (*best).inst = inst;
                            (*best).tri = tri;
                        }
                    }
                }
            }
        }
    }
}

// Closest hit along o + t·d for t in (0, tmax); `inst` is 0xffffffff for none.
fn closest(o: vec3<f32>, d: vec3<f32>, tmax: f32) -> Hit {
    var best = Hit(tmax, 0xffffffffu, 0u);
    let inv = safe_inverse(d);
    if (params.n_instances <= SMALL_TOP_LEVEL) {
        for (var k = 0u; k < params.n_instances; k++) {
            if (box_entry(instances[k].lo.xyz, instances[k].hi.xyz, o, inv, best.t) < best.t) {
                blas_closest(k, o, d, &best);
            }
        }
        return best;
    }
    var stack: array<u32, STACK>;
    var sp = 1u;
    stack[0] = 0u;
    while (sp > 0u) {
        sp -= 1u;
        let base = (params.tlas_root + stack[sp]) * 20u;
        let imask = nodes[base + 3u] >> 24u;
        let child_base = nodes[base + 4u];
        let prim_base = nodes[base + 5u];
        for (var ch = 0u; ch < 8u; ch++) {
            let cm = node_byte(base, 6u, ch);
            if (cm == 0u || child_box(base, ch, o, inv, best.t) == INF) {
                continue;
            }
            if ((imask & (1u << ch)) != 0u) {
                let slot = (cm & 31u) - 24u;
                if (sp < STACK) {
                    stack[sp] = child_base + countOneBits(imask & ((1u << slot) - 1u));
                    sp += 1u;
                } else {
                    overflowed = true;
                }
            } else {
                let first = prim_base + (cm & 31u);
                for (var i = 0u; i < 3u; i++) {
                    if ((cm & (32u << i)) != 0u) {
                        blas_closest(nodes[params.tlas_prims + first + i], o, d, &best);
                    }
                }
            }
        }
    }
    return best;
}

// Every surface along one instance's part of the segment goes to `shadow_visit` (integrator.wgsl)
// until one is opaque; returns false then.
fn blas_clear(inst: u32, o: vec3<f32>, d: vec3<f32>, tmax: f32, st: ptr<function, ShadowState>) -> bool {
    let info = instances[inst].info;
    if (info.w == 0u) {
        return true;
    }
    let r = local_ray(inst, o, d);
    let inv = safe_inverse(r.d);
    var stack: array<u32, STACK>;
    var sp = 1u;
    stack[0] = 0u;
    while (sp > 0u) {
        sp -= 1u;
        let base = (info.x + stack[sp]) * 20u;
        let imask = nodes[base + 3u] >> 24u;
        let child_base = nodes[base + 4u];
        let prim_base = nodes[base + 5u];
        for (var ch = 0u; ch < 8u; ch++) {
            let cm = node_byte(base, 6u, ch);
            if (cm == 0u || child_box(base, ch, r.o, inv, tmax) == INF) {
                continue;
            }
            if ((imask & (1u << ch)) != 0u) {
                let slot = (cm & 31u) - 24u;
                if (sp < STACK) {
                    stack[sp] = child_base + countOneBits(imask & ((1u << slot) - 1u));
                    sp += 1u;
                } else {
                    overflowed = true;
                }
            } else {
                let first = prim_base + (cm & 31u);
                for (var i = 0u; i < 3u; i++) {
                    if ((cm & (32u << i)) != 0u) {
                        let tri = info.y + first + i;
                        let t = intersect_tri(tri, r.o, r.d, tmax);
                        if (t < INF && shadow_visit(inst, tri, d, t, st)) {
                            return false;
                        }
                    }
                }
            }
        }
    }
    return true;
}

// Whether nothing opaque lies along o + t·d, t in (0, tmax]; transparent surfaces met are
// folded into `st` by `shadow_visit`.
fn unoccluded(o: vec3<f32>, d: vec3<f32>, tmax: f32, st: ptr<function, ShadowState>) -> bool {
    let inv = safe_inverse(d);
    if (params.n_instances <= SMALL_TOP_LEVEL) {
        for (var k = 0u; k < params.n_instances; k++) {
            if (box_entry(instances[k].lo.xyz, instances[k].hi.xyz, o, inv, tmax) < INF) {
                if (!blas_clear(k, o, d, tmax, st)) {
                    return false;
                }
            }
        }
        return true;
    }
    var stack: array<u32, STACK>;
    var sp = 1u;
    stack[0] = 0u;
    while (sp > 0u) {
        sp -= 1u;
        let base = (params.tlas_root + stack[sp]) * 20u;
        let imask = nodes[base + 3u] >> 24u;
        let child_base = nodes[base + 4u];
        let prim_base = nodes[base + 5u];
        for (var ch = 0u; ch < 8u; ch++) {
            let cm = node_byte(base, 6u, ch);
            if (cm == 0u || child_box(base, ch, o, inv, tmax) == INF) {
                continue;
            }
            if ((imask & (1u << ch)) != 0u) {
                let slot = (cm & 31u) - 24u;
                if (sp < STACK) {
                    stack[sp] = child_base + countOneBits(imask & ((1u << slot) - 1u));
                    sp += 1u;
                } else {
                    overflowed = true;
                }
            } else {
                let first = prim_base + (cm & 31u);
                for (var i = 0u; i < 3u; i++) {
                    if ((cm & (32u << i)) != 0u) {
                        if (!blas_clear(nodes[params.tlas_prims + first + i], o, d, tmax, st)) {
                            return false;
                        }
                    }
                }
            }
        }
    }
    return true;
}
