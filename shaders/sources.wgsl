// sources.wgsl: distant sources, sky distribution, window portals and light surfaces
// (src/trace/sources.rs), read from `tables` (layout in common.wgsl).

const SKY_NZ: u32 = 64u;
const SKY_NPHI: u32 = 128u;
const CELL_SOLID_ANGLE: f32 = 4.0 * PI / 8192.0;

const CDF_SKY: u32 = 0u;
const CDF_PORTALS: u32 = 1u;
const CDF_LIGHTS: u32 = 2u;

fn cdf_at(which: u32, i: u32) -> f32 {
    switch which {
        case 0u: {
            return tables[params.sky_off + i / 4u][i % 4u];
        }
        case 1u: {
            return tables[params.portal_off + 4u * i].w;
        }
        default: {
            return tables[params.light_off + 5u * i + 4u].w;
        }
    }
}

// sample_cdf: the first entry above `target` (the last one at most).
fn cdf_pick(which: u32, n: u32, goal: f32) -> u32 {
    var lo = 0u;
    var hi = n;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (cdf_at(which, mid) <= goal) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return min(lo, n - 1u);
}

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let l = length(v);
    return select(vec3<f32>(0.0), v / l, l > 0.0 && l < INF);
}

fn distant_dir(i: u32) -> vec4<f32> {
    return tables[params.distant_off + 3u * i];
}

fn distant_info(i: u32) -> vec4<f32> {
    return tables[params.distant_off + 3u * i + 1u];
}

fn distant_contains(i: u32, dir: vec3<f32>) -> bool {
    let d = distant_dir(i);
    return 2.0 * PI * (1.0 - dot(d.xyz, dir)) <= d.w;
}

fn emitted(i: u32, dir: vec3<f32>) -> vec3<f32> {
    let m = u32(distant_info(i).z);
    return materials[m].color.xyz * pattern_at(m, distant_ray(dir));
}

// Environment::escaped: radiance seen by a ray leaving the scene.
fn escaped(dir: vec3<f32>, indirect: bool) -> vec3<f32> {
    var glow = 0xffffffffu;
    for (var i = 0u; i < params.n_distant; i++) {
        if (!distant_contains(i, dir)) {
            continue;
        }
        if (distant_info(i).y != 0.0) {
            if (indirect) {
                return vec3<f32>(0.0);
            }
            return emitted(i, dir);
        }
        if (glow == 0xffffffffu) {
            glow = i;
        }
    }
    if (glow == 0xffffffffu) {
        return vec3<f32>(0.0);
    }
    return emitted(glow, dir);
}

struct DirPdf {
    dir: vec3<f32>,
    pdf: f32,
}

fn sky_sample_dir(u: vec2<f32>) -> DirPdf {
    let total = params.sky_total;
    let cell = cdf_pick(CDF_SKY, params.n_sky, u.x * total);
    let lo = select(cdf_at(CDF_SKY, cell - 1u), 0.0, cell == 0u);
    let hi = cdf_at(CDF_SKY, cell);
    let w = hi - lo;
    let frac = clamp((u.x * total - lo) / max(w, 1e-30), 0.0, 0.9999999);
    let iz = cell / SKY_NPHI;
    let ip = cell % SKY_NPHI;
    let z = -1.0 + 2.0 * (f32(iz) + frac) / f32(SKY_NZ);
    let phi = 2.0 * PI * (f32(ip) + u.y) / f32(SKY_NPHI);
    let r = sqrt(max(1.0 - z * z, 0.0));
    return DirPdf(vec3<f32>(r * cos(phi), r * sin(phi), z), w / total / CELL_SOLID_ANGLE);
}

fn sky_dir_pdf(dir: vec3<f32>) -> f32 {
    let z = clamp(dir.z, -1.0, 1.0);
    let iz = min(u32((z + 1.0) * 0.5 * f32(SKY_NZ)), SKY_NZ - 1u);
    var phi = atan2(dir.y, dir.x);
    if (phi < 0.0) {
        phi += 2.0 * PI;
    }
    let ip = min(u32(phi / (2.0 * PI) * f32(SKY_NPHI)), SKY_NPHI - 1u);
    let cell = iz * SKY_NPHI + ip;
    let lo = select(cdf_at(CDF_SKY, cell - 1u), 0.0, cell == 0u);
    return (cdf_at(CDF_SKY, cell) - lo) / params.sky_total / CELL_SOLID_ANGLE;
}

struct PortalPoint {
    p: vec3<f32>,
    n: vec3<f32>,
}

fn portal_sample_point(u1: f32, u2: f32, u3: f32) -> PortalPoint {
    let i = cdf_pick(CDF_PORTALS, params.n_portals, u1 * params.portal_area);
    let b = params.portal_off + 4u * i;
    return PortalPoint(triangle_point(tables[b].xyz, tables[b + 1u].xyz, tables[b + 2u].xyz, u2, u3), tables[b + 3u].xyz);
}

// Portals::sample_point_2d: the triangle picked by u1 by area, u1 rescaled within its share
// places the point with u2, so a stratified (u1, u2) stays stratified over the portals' area.
fn portal_sample_point_2d(u1: f32, u2: f32) -> vec3<f32> {
    let goal = u1 * params.portal_area;
    let i = cdf_pick(CDF_PORTALS, params.n_portals, goal);
    let lo = select(cdf_at(CDF_PORTALS, i - 1u), 0.0, i == 0u);
    let w = cdf_at(CDF_PORTALS, i) - lo;
    let v = clamp((goal - lo) / max(w, 1e-30), 0.0, 0.99999994);
    let b = params.portal_off + 4u * i;
    return triangle_point(tables[b].xyz, tables[b + 1u].xyz, tables[b + 2u].xyz, v, u2);
}

// Portals::pdf_along: Σ t²/(A·|cos|) over the portal triangles the line crosses (obvhs'
// Möller–Trumbore variant, as the CPU engine's PortalTri).
fn portal_pdf_along(o: vec3<f32>, d: vec3<f32>) -> f32 {
    var sum = 0.0;
    for (var i = 0u; i < params.n_portals; i++) {
        let b = params.portal_off + 4u * i;
        let v0 = tables[b].xyz;
        let e1 = v0 - tables[b + 1u].xyz;
        let e2 = tables[b + 2u].xyz - v0;
        let n = cross(e1, e2);
        let nd = dot(n, d);
        if (nd == 0.0) {
            continue;
        }
        let c = v0 - o;
        let r = cross(d, c);
        let inv_det = 1.0 / nd;
        let u = dot(r, e2) * inv_det;
        let v = dot(r, e1) * inv_det;
        let w = 1.0 - u - v;
        if (((bitcast<u32>(u) | bitcast<u32>(v) | bitcast<u32>(w)) & 0x80000000u) == 0u) {
            let t = dot(n, c) * inv_det;
            if (t >= 1e-6) {
                sum += t * t / max(abs(dot(tables[b + 3u].xyz, d)), 1e-6);
            }
        }
    }
    return sum / params.portal_area;
}

struct LightSample {
    point: vec3<f32>,
    normal: vec3<f32>,
    // The material's radiance before its patterns, which the caller evaluates along its ray.
    radiance: vec3<f32>,
    pdf_area: f32,
    material: u32,
    // An illum (mkillum's secondary source): its shadow ray is blocked by other illums' fronts.
    illum: bool,
}

fn light_sample(u1: f32, u2: f32, u3: f32) -> LightSample {
    let i = cdf_pick(CDF_LIGHTS, params.n_lights, u1 * params.light_total);
    let b = params.light_off + 5u * i;
    let lo = select(cdf_at(CDF_LIGHTS, i - 1u), 0.0, i == 0u);
    let p_pick = (cdf_at(CDF_LIGHTS, i) - lo) / params.light_total;
    let na = tables[b + 3u];
    let v0 = tables[b];
    let v1 = tables[b + 1u];
    return LightSample(triangle_point(v0.xyz, v1.xyz, tables[b + 2u].xyz, u2, u3), na.xyz,
                       tables[b + 4u].xyz, p_pick / na.w, u32(v0.w), v1.w != 0.0);
}

// Mirror planes (MirrorPlane): the front side of each sun's virtual image (rtrace -dr 1).
const NO_PLANE: u32 = 0xffffffffu;

// Unit front normal, w: normal · x for points x of the plane.
fn mirror_plane(k: u32) -> vec4<f32> {
    return tables[params.mirror_off + 3u * k];
}

// MirrorPlane::contains: whether a world triangle with unit normal `n` through `p` lies in plane k.
fn mirror_contains(k: u32, n: vec3<f32>, p: vec3<f32>) -> bool {
    let pl = mirror_plane(k);
    return dot(n, pl.xyz) > 1.0 - 1e-4 && abs(dot(p, pl.xyz) - pl.w) <= 1e-4 * (1.0 + abs(pl.w));
}

// MirrorPlane::aperture_hit: whether the line from `p` along `dir` meets plane k from the front,
// ahead and within its mirror triangles' bounds (padded).
fn mirror_aperture_hit(k: u32, p: vec3<f32>, dir: vec3<f32>) -> bool {
    let pl = mirror_plane(k);
    let denom = dot(dir, pl.xyz);
    if (denom >= -1e-6) {
        return false;
    }
    let t = (pl.w - dot(p, pl.xyz)) / denom;
    if (t <= 0.0) {
        return false;
    }
    let q = p + dir * t;
    let lo = tables[params.mirror_off + 3u * k + 1u];
    let hi = tables[params.mirror_off + 3u * k + 2u].xyz;
    return all(q >= lo.xyz - vec3<f32>(lo.w)) && all(q <= hi + vec3<f32>(lo.w));
}

// PreparedScene::mirror_plane_of: the first plane containing the triangle, or NO_PLANE.
fn mirror_plane_of(n: vec3<f32>, p: vec3<f32>) -> u32 {
    for (var k = 0u; k < params.n_mirrors; k++) {
        if (mirror_contains(k, n, p)) {
            return k;
        }
    }
    return NO_PLANE;
}
