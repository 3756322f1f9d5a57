// materials.wgsl: RADIANCE's materials as the CPU engine evaluates them (src/material/): the
// normal materials (plastic, metal, trans: NORMDAT set-up, -st folding, dirnorm with the
// W-G-M-D lobe, gaussamp), glass's two-interface coefficients, and the sky brightness patterns
// (skybright.cal's skybr, perezlum.cal's skybright; src/sky/skyfunc.rs) in f32.

const FRESNEL_THRESHOLD: f32 = 0.017999;

fn fresnel_approx(c: f32) -> f32 {
    return exp(-5.85 * c) - 0.00202943064;
}

struct NormalHit {
    color: vec3<f32>,
    scolor: vec3<f32>,
    alpha2: f32,
    pure_spec: bool,
    flat: bool,
    rspec: f32,
    rdiff: f32,
    trans: f32,
    tspec: f32,
    tdiff: f32,
    pdot: f32,
}

struct Lobes {
    diffuse_reflect: vec3<f32>,
    diffuse_transmit: vec3<f32>,
    specular_reflect: vec3<f32>,
    straight_transmit: vec3<f32>,
    glossy_reflect: vec3<f32>,
    glossy_transmit: vec3<f32>,
    alpha2: f32,
}

// Normal::at_hit for material `m` (plastic, metal or trans).
fn normal_at_hit(m: u32, pattern: vec3<f32>, pdot_in: f32, flat: bool) -> NormalHit {
    let mat = materials[m];
    return normal_hit_of(mat.head.x, mat.color.xyz, mat.color.w, mat.p.x, mat.p.y, mat.p.z, pattern, pdot_in, flat);
}

fn normal_hit_of(kind: u32, base: vec3<f32>, spec: f32, rough: f32, trans_in: f32, tspec_in: f32, pattern: vec3<f32>,
                 pdot_in: f32, flat: bool) -> NormalHit {
    var h: NormalHit;
    h.alpha2 = rough * rough;
    h.pure_spec = h.alpha2 <= FTINY;
    h.flat = flat;
    h.pdot = max(pdot_in, 0.001);
    h.color = base * pattern;
    h.rspec = spec;
    var fest = 0.0;
    if (h.pure_spec && h.rspec >= FRESNEL_THRESHOLD) {
        fest = fresnel_approx(h.pdot);
        h.rspec += fest * (1.0 - h.rspec);
    }
    h.trans = 0.0;
    h.tspec = 0.0;
    h.tdiff = 0.0;
    if (kind == M_TRANS) {
        h.trans = trans_in * (1.0 - h.rspec);
        h.tspec = h.trans * tspec_in;
        h.tdiff = h.trans - h.tspec;
    }
    h.rdiff = 1.0 - h.trans - h.rspec;
    if (h.rspec <= FTINY) {
        h.scolor = vec3<f32>(0.0);
    } else if (kind != M_METAL) {
        h.scolor = vec3<f32>(h.rspec);
    } else if (fest > FTINY) {
        h.scolor = vec3<f32>(fest) + h.color * (spec * (1.0 - fest));
    } else {
        h.scolor = h.color * h.rspec;
    }
    return h;
}

fn lobes_of(h: NormalHit, specthresh: f32) -> Lobes {
    var l: Lobes;
    l.diffuse_reflect = vec3<f32>(0.0);
    l.diffuse_transmit = vec3<f32>(0.0);
    l.specular_reflect = vec3<f32>(0.0);
    l.straight_transmit = vec3<f32>(0.0);
    l.glossy_reflect = vec3<f32>(0.0);
    l.glossy_transmit = vec3<f32>(0.0);
    l.alpha2 = h.alpha2;
    let refl_blt = !h.pure_spec && h.rspec > FTINY && specthresh >= h.rspec - FTINY;
    let tran = h.tspec > FTINY;
    let tran_blt = tran && !h.pure_spec && specthresh >= h.tspec - FTINY;
    if (h.rdiff > FTINY) {
        l.diffuse_reflect = h.color * h.rdiff;
    }
    if (refl_blt) {
        l.diffuse_reflect += h.scolor;
    }
    if (h.rspec > FTINY) {
        if (h.pure_spec) {
            l.specular_reflect = h.scolor;
        } else if (!refl_blt) {
            l.glossy_reflect = h.scolor;
        }
    }
    if (h.tdiff > FTINY) {
        l.diffuse_transmit = h.color * select(h.tdiff, h.trans, tran_blt);
    }
    if (tran) {
        if (h.pure_spec) {
            l.straight_transmit = h.color * h.tspec;
        } else if (!tran_blt) {
            l.glossy_transmit = h.color * h.tspec;
        }
    }
    return l;
}

fn has_diffuse(l: Lobes) -> bool {
    return max3(l.diffuse_reflect) > FTINY || max3(l.diffuse_transmit) > FTINY;
}

// dirnorm(): coefficient of a source of radiance L toward `l` subtending `omega`.
fn direct_coef(h: NormalHit, n: vec3<f32>, d: vec3<f32>, l: vec3<f32>, omega: f32) -> vec3<f32> {
    let ldot = dot(n, l);
    if (select(h.trans >= 1.0 - FTINY, h.trans <= FTINY, ldot < 0.0)) {
        return vec3<f32>(0.0);
    }
    var lrdiff = h.rdiff;
    var ltdiff = h.tdiff;
    if (h.pure_spec && h.rspec >= FRESNEL_THRESHOLD && (lrdiff > FTINY || ltdiff > FTINY)) {
        let f = 1.0 - fresnel_approx(abs(ldot));
        lrdiff *= f;
        ltdiff *= f;
    }
    var c = vec3<f32>(0.0);
    if (ldot > FTINY && lrdiff > FTINY) {
        c += h.color * (ldot * omega * lrdiff / PI);
    }
    if (ldot < -FTINY && ltdiff > FTINY) {
        c += h.color * (-ldot * omega * ltdiff / PI);
    }
    if (ldot > FTINY && h.rspec > FTINY && !h.pure_spec) {
        var a2 = h.alpha2;
        if (h.flat) {
            a2 += omega * (0.25 / PI);
        }
        let hv = l - d;
        let hn = dot(hv, n);
        let d2 = hn * hn;
        let d3 = dot(hv, hv);
        let d4 = (d3 - d2) / d2;
        let f = exp(-d4 / a2) * d3 / (PI * d2 * d2 * a2);
        if (f > FTINY) {
            c += h.scolor * (f * ldot * omega);
        }
    }
    if (ldot < -FTINY && h.tspec > FTINY && !h.pure_spec) {
        let b = h.alpha2 + omega / PI;
        let g = exp((2.0 * dot(d, l) - 2.0) / b) / (PI * b);
        if (g > FTINY) {
            c += h.color * (h.tspec * g * omega * sqrt(-ldot / h.pdot));
        }
    }
    return c;
}

// gaussamp(); w = 0 when the sample fell below the surface.
fn sample_glossy_reflect(n: vec3<f32>, d: vec3<f32>, alpha2: f32, u: vec2<f32>) -> vec4<f32> {
    let phi = 2.0 * PI * u.x;
    let r = select(sqrt(alpha2 * -log(u.y)), 1.0, u.y <= FTINY);
    let hv = n + r * (cos(phi) * basis_u(n) + sin(phi) * basis_v(n));
    let s = -2.0 * dot(hv, d) / (1.0 + r * r);
    let out = d + hv * s;
    if (dot(out, n) <= FTINY) {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(normalize(out), 1.0);
}

fn sample_glossy_transmit(n: vec3<f32>, d: vec3<f32>, alpha2: f32, u: vec2<f32>) -> vec4<f32> {
    let phi = 2.0 * PI * u.x;
    let r = select(sqrt(alpha2 * -log(u.y)), 1.0, u.y <= FTINY);
    let out = d + r * (cos(phi) * basis_u(n) + sin(phi) * basis_v(n));
    if (dot(out, n) >= -FTINY) {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(normalize(out), 1.0);
}

struct GlassCoef {
    t: vec3<f32>,
    r: vec3<f32>,
}

fn glass_channel(tn: f32, cos2: f32, rs: f32, rp: f32) -> vec2<f32> {
    let d = pow(max(tn, 0.0), 1.0 / cos2);
    let t = 0.5 * (1.0 - rs) * (1.0 - rs) * d / (1.0 - rs * rs * d * d)
        + 0.5 * (1.0 - rp) * (1.0 - rp) * d / (1.0 - rp * rp * d * d);
    let r = 0.5 * rs * (1.0 + (1.0 - 2.0 * rs) * d * d) / (1.0 - rs * rs * d * d)
        + 0.5 * rp * (1.0 + (1.0 - 2.0 * rp) * d * d) / (1.0 - rp * rp * d * d);
    return vec2<f32>(t, r);
}

fn glass_coefficients(m: u32, cos_in: f32) -> GlassCoef {
    let tn = materials[m].color.xyz;
    let n = materials[m].p.w;
    let cos1 = max(abs(cos_in), 1e-6);
    let cos2 = sqrt(1.0 - 1.0 / (n * n) + cos1 * cos1 / (n * n));
    let rs0 = (cos1 - n * cos2) / (cos1 + n * cos2);
    let rp0 = (1.0 / cos1 - n / cos2) / (1.0 / cos1 + n / cos2);
    let rs = rs0 * rs0;
    let rp = rp0 * rp0;
    let a = glass_channel(tn.x, cos2, rs, rp);
    let b = glass_channel(tn.y, cos2, rs, rp);
    let c = glass_channel(tn.z, cos2, rs, rp);
    return GlassCoef(vec3<f32>(a.x, b.x, c.x), vec3<f32>(a.y, b.y, c.y));
}

fn pattern_arg(m: u32, k: u32, i: u32) -> f32 {
    return materials[m].pat[3u * k + i / 4u][i % 4u];
}

fn horizon_blend(dz: f32, sky: f32, ground: f32) -> f32 {
    let w = pow(dz + 1.01, 10.0);
    let iw = 1.0 / w;
    return (w * sky + iw * ground) / (w + iw);
}

fn acos_clamped(x: f32) -> f32 {
    return acos(clamp(x, -1.0, 1.0));
}

fn eval_pattern(m: u32, k: u32, kind: u32, dir: vec3<f32>) -> f32 {
    let d = normalize(dir);
    if (kind == 1u) {
        // skybright.cal: skybr type zenith ground [F2 sx sy sz]
        let ty = floor(pattern_arg(m, k, 0u) + 0.5);
        let zenith = pattern_arg(m, k, 1u);
        let ground = pattern_arg(m, k, 2u);
        var sky = zenith;
        if (ty == 2.0) {
            sky = zenith * (1.0 + 2.0 * d.z) / 3.0;
        } else if (ty == 1.0 || ty == 4.0) {
            let f2 = pattern_arg(m, k, 3u);
            let sun = vec3<f32>(pattern_arg(m, k, 4u), pattern_arg(m, k, 5u), pattern_arg(m, k, 6u));
            let cosgamma = dot(d, sun);
            let gamma = acos_clamped(cosgamma);
            if (ty == 1.0) {
                let horizon = select(1.0, 1.0 - exp(-0.32 / d.z), d.z - 0.01 > 0.0);
                sky = zenith * (0.91 + 10.0 * exp(-3.0 * gamma) + 0.45 * cosgamma * cosgamma) * horizon / f2;
            } else {
                let zt = acos_clamped(sun.z);
                let eta = acos_clamped(d.z);
                sky = zenith * ((1.35 * sin(5.631 - 3.59 * eta) + 3.12) * sin(4.396 - 2.6 * zt) + 6.37 - eta) / 2.326
                    * exp(gamma * -0.563 * ((2.629 - eta) * (1.562 - zt) + 0.812)) / f2;
            }
        }
        return horizon_blend(d.z, sky, ground);
    }
    if (kind == 2u) {
        // perezlum.cal: skybright diffnorm ground a b c d e sx sy sz
        let norm = pattern_arg(m, k, 0u);
        let ground = pattern_arg(m, k, 1u);
        let a = pattern_arg(m, k, 2u);
        let b = pattern_arg(m, k, 3u);
        let c = pattern_arg(m, k, 4u);
        let dd = pattern_arg(m, k, 5u);
        let e = pattern_arg(m, k, 6u);
        let sun = vec3<f32>(pattern_arg(m, k, 7u), pattern_arg(m, k, 8u), pattern_arg(m, k, 9u));
        let cosgamma = dot(d, sun);
        let gamma = acos_clamped(cosgamma);
        let dz = select(0.01, d.z, d.z - 0.01 > 0.0);
        let x1 = b / dz;
        let x2 = dd * gamma;
        let e1 = select(exp(x1), 0.0, -x1 - 100.0 > 0.0);
        let e2 = select(exp(x2), 0.0, -x2 - 100.0 > 0.0);
        let sky = norm * (1.0 + a * e1) * (1.0 + c * e2 + e * cosgamma * cosgamma);
        return horizon_blend(d.z, sky, ground);
    }
    return 0.0;
}

// PatternContext: the ray a pattern is evaluated for, travelling along `dir`, that met a surface
// of normal `ng` (as the surface defines it: not turned toward the ray) at `p` after `dist`.
struct PatternRay {
    dir: vec3<f32>,
    p: vec3<f32>,
    ng: vec3<f32>,
    dist: f32,
}

fn pattern_ray(dir: vec3<f32>, p: vec3<f32>, ng: vec3<f32>, dist: f32) -> PatternRay {
    return PatternRay(dir, p, ng, dist);
}

// PatternContext::distant: a ray reaching a distant source, met far away and facing the ray.
fn distant_ray(dir: vec3<f32>) -> PatternRay {
    return PatternRay(dir, dir * 1e10, -dir, 1e10);
}

// A material record's pattern kinds (src/gpu/scene.rs).
const PATTERN_CAL: u32 = 4u;

// SceneMaterial::pattern_at: the product of the material's patterns (at most two) for ray `r`.
// One loop body, so that the interpreter of .cal patterns is inlined once per call site.
fn pattern_at(m: u32, r: PatternRay) -> vec3<f32> {
    let head = materials[m].head;
    var f = vec3<f32>(1.0);
    for (var k = 0u; k < min(head.y, 2u); k++) {
        let kind = select(head.z, head.w, k == 1u);
        if (CAL_PATTERNS && kind == PATTERN_CAL) {
            f *= cal_pattern(u32(pattern_arg(m, k, 0u)), r.dir, r.p, r.ng, r.dist);
        } else {
            f *= eval_pattern(m, k, kind, r.dir);
        }
    }
    return f;
}
