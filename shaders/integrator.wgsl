// integrator.wgsl: the CPU engine's path tracer (src/trace/integrator.rs, SceneSky only),
// step for step and drawing from the sample sequence in the same order: source sampling at each
// vertex with a diffuse part (suns by their disc, light surfaces by power, the sky by the
// mixture of portal and sky-brightness sampling, balanced against the indirect ray), one
// scattering event chosen by brightness, glass and mirrors followed specularly, RADIANCE's
// -lw roulette and -lr depth cap, the suns' virtual images in planar mirrors (rtrace -dr 1),
// mirrors' and illums' alternate materials, and antimatter (clip.wgsl: rays carry clip sets and,
// in a scene with antimatter, shadow rays meet surfaces in order).
// The sunlit-patch strategy runs as in the CPU engine: a landing traced per vertex (sensors), or
// drawn from a pass's set traced on the host (renders: the stage's `landing_record`).
//
// Entry points for the stages: `irradiance_sample` (sensors, daylight coefficients),
// `radiance_sample` (a primary ray: renders), `glass_transmittance` and `mirror_sun_leg` (a
// renderer's sun pixels).
//
// Light from the sky goes through the CPU engine's SkyResponse, here `sky_radiance` and the
// stage's `sky_record(dir, contribution, direct)` (every stage defines one; sensors and renders
// an empty one): with FLAG_SKY_TALLY (daylight coefficients, the CPU's PatchTally under
// Tracer::for_uniform_sky) every direction has unit radiance, the scene's own emitters take no
// part, explicit sky samples go through the portals only, and each sky term is handed to
// `sky_record`, which bins it into its patch.

struct Vertex {
    p: vec3<f32>,
    n: vec3<f32>,
    d: vec3<f32>,
    hit: NormalHit,
    lobes: Lobes,
    // The clip set and crossings of the ray that reached it (antimatter): its reflected and
    // shadow rays inherit them.
    clip: ClipState,
    // The previous diffuse vertex, if it ran the sunlit patch (the CPU's PrevDiffuse): the pdf of
    // the direction that led here (0: none) and the distance travelled from it.
    prev_pdf: f32,
    prev_dist: f32,
}

// How a shadow ray treats the illums it crosses (the CPU engine's Aim): toward a sun, a light or
// a sun's mirror image, or a primary ray, every illum passes as its alternate (AIM_SOURCE);
// toward an illum, or a sky sample standing in for an ambient ray, an illum's front blocks
// (AIM_ILLUM: illumblock, badcomponent).
const AIM_SOURCE: u32 = 0u;
const AIM_ILLUM: u32 = 1u;

struct ShadowState {
    t: vec3<f32>,
    // Only glass passes (Tracer::glass_transmittance): trans surfaces block too.
    glass_only: bool,
    // Nothing but glass was passed (Transmission::only_glass: a trans surface clears it).
    only_glass: bool,
    aim: u32,
    // Σ 1/|cos| over the portal glass crossed (the sunlit patch's density).
    portal_inv_cos: f32,
    // Where the query starts (the patterns' hit points).
    origin: vec3<f32>,
}

// Tracer::transmit_from's Transmission: `clear` false when something opaque is in the way.
struct Transmission {
    t: vec3<f32>,
    clear: bool,
    only_glass: bool,
    portal_inv_cos: f32,
}

struct Mis {
    on: bool,
    bsdf_pdf: f32,
    portal_pdf: f32,
    // Distance travelled since the diffuse event, and whether its vertex ran the sunlit patch.
    travelled: f32,
    sunlit_patch: bool,
}

fn no_mis() -> Mis {
    return Mis(false, 0.0, 0.0, 0.0, false);
}

fn mesh_material(mesh: u32) -> u32 {
    return meshes[mesh] & 0x3fffffffu;
}

fn mesh_flat(mesh: u32) -> bool {
    return (meshes[mesh] & 0x40000000u) != 0u;
}

fn mesh_portal(mesh: u32) -> bool {
    return (meshes[mesh] & 0x80000000u) != 0u;
}

// A pure-specular trans surface of material `m` on a shadow ray `r` (its direction and the
// surface's geometric normal in `r`): folds its transmittance into `t` and returns false, or
// returns true (it blocks).
fn trans_blocks(m: u32, r: PatternRay, flat: bool, t: ptr<function, vec3<f32>>) -> bool {
    let n = select(-r.ng, r.ng, dot(r.ng, r.dir) < 0.0);
    let h = normal_at_hit(m, pattern_at(m, r), dot(n, -r.dir), flat);
    if (!h.pure_spec || h.tspec <= FTINY) {
        return true;
    }
    *t *= h.color * h.tspec;
    return false;
}

// Tracer::alternate_blocks: a shadow ray (not aimed at a virtual source) meets mirror `m`, which
// has an alternate material: `void` passes, a glass alternate transmits, anything else blocks.
fn alternate_blocks(m: u32, r: PatternRay, t: ptr<function, vec3<f32>>) -> bool {
    if (alt_mode(m) == ALT_VOID) {
        return false;
    }
    let alt = alt_material(m);
    if (alt_mode(m) == ALT_MATERIAL && mat_kind(alt) == M_GLASS) {
        *t *= glass_coefficients(alt, abs(dot(r.ng, r.dir))).t * pattern_at(alt, r);
        return false;
    }
    return true;
}

// Tracer::illum_blocks: a shadow ray with aim `aim` meets illum `m`: whether it is blocked; if
// not, `t` takes the alternate's transmittance (glass, or pure-specular trans, which clears
// `only_glass`) and a `void` alternate passes it unchanged.
fn illum_blocks(m: u32, r: PatternRay, flat: bool, aim: u32, t: ptr<function, vec3<f32>>,
                only_glass: ptr<function, bool>) -> bool {
    let cos = dot(r.ng, r.dir);
    if (cos < 0.0 && aim == AIM_ILLUM) {
        return true;
    }
    if (alt_mode(m) != ALT_MATERIAL) {
        return false;
    }
    let alt = alt_material(m);
    let kind = mat_kind(alt);
    if (kind == M_GLASS) {
        *t *= glass_coefficients(alt, abs(cos)).t * pattern_at(alt, r);
        return false;
    }
    if (kind == M_TRANS) {
        if (trans_blocks(alt, r, flat, t)) {
            return true;
        }
        *only_glass = false;
        return false;
    }
    return true;
}

// A shadow ray `r` meets a surface of material `m` (`portal`: the mesh is a portal): glass and pure-specular trans pass with their transmittance folded into
// `st`, mirrors and illums as their alternates (alternate_blocks, illum_blocks: the alternate is
// resolved first, so that one glass and one trans step serve all three); anything else is opaque
// (returns true).
fn shadow_material_blocks(m0: u32, r: PatternRay, flat: bool, portal: bool, st: ptr<function, ShadowState>) -> bool {
    var m = m0;
    var kind = mat_kind(m);
    let cos = dot(r.ng, r.dir);
    if (kind == M_ILLUM) {
        if (cos < 0.0 && (*st).aim == AIM_ILLUM) {
            return true;
        }
        if (alt_mode(m) != ALT_MATERIAL) {
            return false;
        }
        m = alt_material(m);
        kind = mat_kind(m);
        // Glass only (Tracer::glass_transmittance): a trans alternate blocks too, as trans does.
        if (kind != M_GLASS && kind != M_TRANS) {
            return true;
        }
    } else if (kind == M_MIRROR && alt_mode(m) != ALT_NONE) {
        if (alt_mode(m) == ALT_VOID) {
            return false;
        }
        m = alt_material(m);
        kind = mat_kind(m);
        if (kind != M_GLASS) {
            return true;
        }
    }
    if (kind == M_GLASS) {
        (*st).t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, r);
        // Portal glass itself (not an alternate) counts toward the sunlit patch's density.
        if (portal && m == m0) {
            (*st).portal_inv_cos += 1.0 / max(abs(cos), 1e-6);
        }
        return false;
    }
    if (kind == M_TRANS && !(*st).glass_only) {
        var t = (*st).t;
        if (trans_blocks(m, r, flat, &t)) {
            return true;
        }
        (*st).t = t;
        (*st).only_glass = false;
        return false;
    }
    return true;
}

// The per-surface step of an unordered shadow query (Tracer::transmit_along's visitor, called
// from traverse.wgsl) for a surface met after `t`.
fn shadow_visit(inst: u32, tri: u32, dir: vec3<f32>, t: f32, st: ptr<function, ShadowState>) -> bool {
    let mesh = tri_mesh(tri);
    let r = pattern_ray(dir, (*st).origin + dir * t, tri_normal(inst, tri), t);
    return shadow_material_blocks(mesh_material(mesh), r, mesh_flat(mesh), mesh_portal(mesh), st);
}

fn blocked() -> Transmission {
    return Transmission(vec3<f32>(0.0), false, false, 0.0);
}

// Tracer::transmit_along, Tracer::glass_transmittance (`glass_only`: only glass passes) and
// Tracer::transmit_clipped: transmittance from an origin already offset from its surface along
// `dir` up to `tmax`, for a shadow ray aimed as `aim` and carrying clip state `clip`. Every
// shadow ray of a stage comes through here once (see `direct`).
fn shadow_query(origin: vec3<f32>, dir: vec3<f32>, tmax: f32, aim: u32, glass_only: bool, clip: ClipState) -> Transmission {
    var st = ShadowState(vec3<f32>(1.0), glass_only, true, aim, 0.0, origin);
    if (clip_on()) {
        if (!transmit_clipped(origin, dir, tmax, clip, &st)) {
            return blocked();
        }
    } else if (!unoccluded(origin, dir, tmax, &st)) {
        return blocked();
    }
    if (max3(st.t) <= 0.0) {
        return blocked();
    }
    return Transmission(st.t, true, st.only_glass, st.portal_inv_cos);
}

// Tracer::transmit_clipped: with antimatter, surfaces are met in order (closest hit after
// closest hit), each with the ray's clip state, and passed by the shadow rules with the material
// the clip state gives them. Whether the ray gets through (its transmittance folded into `st`).
fn transmit_clipped(origin0: vec3<f32>, dir: vec3<f32>, tmax: f32, clip0: ClipState, st: ptr<function, ShadowState>) -> bool {
    var origin = origin0;
    var clip = clip0;
    for (var crossing = 0u; crossing < MAX_PASSES; crossing++) {
        let hit = closest(origin, dir, tmax - max(dot(origin - origin0, dir), 0.0));
        if (hit.inst == 0xffffffffu) {
            return true;
        }
        let p = origin + dir * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let front = dot(ng, dir) < 0.0;
        let mesh = tri_mesh(hit.tri);
        var straight_on = clip;
        let m = clip_surface(&clip, mesh_material(mesh), front, &straight_on);
        if (m != CLIP_PASSES) {
            if (shadow_material_blocks(m, pattern_ray(dir, p, ng, hit.t), mesh_flat(mesh), mesh_portal(mesh), st)) {
                return false;
            }
            clip = straight_on;
        }
        origin = offset_point(p, select(ng, -ng, front));
    }
    return false;
}

fn tally_on() -> bool {
    return (params.flags & FLAG_SKY_TALLY) != 0u;
}

// SkyResponse::radiance: the scene's sky, or unit radiance everywhere for the tally.
fn sky_radiance(dir: vec3<f32>, indirect: bool) -> vec3<f32> {
    if (tally_on()) {
        return vec3<f32>(1.0);
    }
    return escaped(dir, indirect);
}

fn event_weight(l: Lobes, ambient: bool, e: u32) -> f32 {
    let amb = select(0.0, 1.0, ambient);
    switch e {
        case 0u: { return amb * bright(l.diffuse_reflect); }
        case 1u: { return amb * bright(l.diffuse_transmit); }
        case 2u: { return bright(l.specular_reflect); }
        case 3u: { return bright(l.straight_transmit); }
        case 4u: { return bright(l.glossy_reflect); }
        default: { return bright(l.glossy_transmit); }
    }
}

fn event_total(l: Lobes, ambient: bool) -> f32 {
    var t = 0.0;
    for (var e = 0u; e < 6u; e++) {
        t += event_weight(l, ambient, e);
    }
    return t;
}

fn roulette(throughput: ptr<function, vec3<f32>>, w0: f32, limit: f32, s: ptr<function, Sampler>) -> bool {
    let w = bright(*throughput) / w0;
    if (!(w > 0.0) || !(w < INF)) {
        return false;
    }
    if (w < limit) {
        let q = w / limit;
        if (next_1d(s) >= q) {
            return false;
        }
        *throughput /= q;
    }
    return true;
}

// Sky and indirect rays sample through the portals (the settings' `use_portals`; the sunlit
// patch samples the portals' table whenever the scene has one).
fn portals_on() -> bool {
    return (params.flags & FLAG_PORTALS) != 0u;
}

fn portal_pdf(p: vec3<f32>, dir: vec3<f32>) -> f32 {
    if (!portals_on()) {
        return 0.0;
    }
    return portal_pdf_along(p, dir);
}

fn sky_pdf(dir: vec3<f32>, ppdf: f32) -> f32 {
    // SkySampling::Portals (the tally's; ppdf is 0 without portals).
    if (tally_on()) {
        return ppdf;
    }
    if ((params.flags & FLAG_SKY_MIXTURE) == 0u) {
        return 0.0;
    }
    return (1.0 - params.portal_fraction) * sky_dir_pdf(dir) + params.portal_fraction * ppdf;
}

fn diffuse_direction_pdf(cos: f32, ppdf: f32) -> f32 {
    let b = params.indirect_portal_fraction;
    return (1.0 - b) * max(cos, 0.0) / PI + b * ppdf;
}

fn diffuse_pdf(v: Vertex, dir: vec3<f32>, ppdf: f32) -> f32 {
    let total = event_total(v.lobes, true);
    if (total <= 0.0) {
        return 0.0;
    }
    let cos = dot(v.n, dir);
    let e = select(1u, 0u, cos > 0.0);
    return event_weight(v.lobes, true, e) / total * diffuse_direction_pdf(abs(cos), ppdf);
}

fn diffuse_cos(v: Vertex, dir: vec3<f32>) -> vec3<f32> {
    let cos = dot(v.n, dir);
    if (cos > 0.0) {
        return v.lobes.diffuse_reflect * (cos / PI);
    }
    return v.lobes.diffuse_transmit * (-cos / PI);
}

// What `direct` does with a shadow ray's transmittance: add `weight` times it (REQ_PLAIN); the
// same, balanced against the previous vertex's sunlit patch (REQ_SUN, a sun's disc sample) or
// handed to `sky_record` too (REQ_SKY); or, for the sunlit patch's ray from its landing to the
// sun (REQ_LANDING_SUN), make the connection from the vertex to the landing its next request.
const REQ_PLAIN: u32 = 0u;
const REQ_SUN: u32 = 1u;
const REQ_SKY: u32 = 2u;
const REQ_LANDING_SUN: u32 = 3u;

// A source sample's one shadow ray (see `direct`): from `origin` along unit `dir` up to `tmax`,
// aimed as `aim`, with clip state `clip`; what reaches the vertex is `weight` (radiance × the
// vertex's coefficient × any mirror leg's transmittance) times the ray's transmittance, as
// `kind` says. `live` false: the sample contributes nothing.
struct ShadowRequest {
    origin: vec3<f32>,
    dir: vec3<f32>,
    tmax: f32,
    aim: u32,
    weight: vec3<f32>,
    kind: u32,
    live: bool,
    clip: ClipState,
}

fn no_request() -> ShadowRequest {
    return ShadowRequest(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, AIM_SOURCE, vec3<f32>(0.0), REQ_PLAIN, false, no_clip());
}

// Tracer::transmit_from's ray as a request: from `p` (surface normal `n`, either side) along
// `dir` to infinity, with clip state `clip`.
fn request_from(p: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, aim: u32, weight: vec3<f32>, clip: ClipState) -> ShadowRequest {
    let origin = offset_point(p, select(-n, n, dot(dir, n) >= 0.0));
    return ShadowRequest(origin, dir, INF, aim, weight, REQ_PLAIN, true, clip);
}

// Tracer::transmit_to's ray as a request: from vertex `v` toward the point `goal`, stopping just
// short of it; the ray leaves the offset origin aimed at the point itself (aimed from `v.p` it
// would run parallel to that line and, at grazing incidence, meet the target's own surface early).
fn request_to(v: Vertex, goal: vec3<f32>, aim: u32, weight: vec3<f32>) -> ShadowRequest {
    let origin = offset_point(v.p, select(-v.n, v.n, dot(goal - v.p, v.n) >= 0.0));
    let aimed = goal - origin;
    let d = length(aimed);
    if (!(d > 0.0)) {
        return no_request();
    }
    return ShadowRequest(origin, aimed / d, d * (1.0 - 1e-4) - 1e-6, aim, weight, REQ_PLAIN, true, v.clip);
}

// Tracer::sky_sample's shadow ray: one explicit sky sample toward `dir`, balanced against the
// diffuse continuation.
fn sky_request(v: Vertex, dir: vec3<f32>) -> ShadowRequest {
    let f = diffuse_cos(v, dir);
    if (!(max3(f) > 0.0)) {
        return no_request();
    }
    let le = sky_radiance(dir, true);
    if (!(max3(le) > 0.0)) {
        return no_request();
    }
    let ppdf = portal_pdf(v.p, dir);
    let q = sky_pdf(dir, ppdf);
    var p_b = 0.0;
    if ((params.flags & FLAG_DIRECT_ONLY) == 0u) {
        p_b = diffuse_pdf(v, dir, ppdf);
    }
    if (!(q + p_b > 0.0)) {
        return no_request();
    }
    // A sky sample stands in for an ambient ray: an illum's front blocks it (badcomponent).
    var rq = request_from(v.p, v.n, dir, AIM_ILLUM, le * f / (q + p_b), v.clip);
    rq.kind = REQ_SKY;
    return rq;
}

// The sky's explicit sample at a vertex with a diffuse part (its draws, then its request).
fn sky_sample_request(v: Vertex, s: ptr<function, Sampler>) -> ShadowRequest {
    if (tally_on()) {
        // SkySampling::Portals: one point stratified over the portals' area.
        if (!portals_on()) {
            return no_request();
        }
        let u = next_2d(s);
        return sky_request(v, normalize_or_zero(portal_sample_point_2d(u.x, u.y) - v.p));
    }
    if ((params.flags & FLAG_SKY_MIXTURE) == 0u) {
        return no_request();
    }
    let u = next_2d(s);
    let choose = next_1d(s);
    var dir: vec3<f32>;
    if (portals_on() && choose < params.portal_fraction) {
        let u3 = next_1d(s);
        let q = portal_sample_point(u.x, u.y, u3);
        dir = normalize_or_zero(q.p - v.p);
    } else {
        dir = sky_sample_dir(u).dir;
    }
    return sky_request(v, dir);
}

// The light surfaces' sample: three draws, then the ray toward the point.
fn light_request(v: Vertex, s: ptr<function, Sampler>) -> ShadowRequest {
    let u = next_2d(s);
    let u3 = next_1d(s);
    let ls = light_sample(u.x, u.y, u3);
    let to = ls.point - v.p;
    let dist2 = dot(to, to);
    let dist = sqrt(dist2);
    let l = to / dist;
    let cos_l = -dot(ls.normal, l);
    if (!(cos_l > 0.0 && dist > 0.0)) {
        return no_request();
    }
    let coef = direct_coef(v.hit, v.n, v.d, l, cos_l / (dist2 * ls.pdf_area));
    if (!(max3(coef) > 0.0)) {
        return no_request();
    }
    // The pattern (mkillum's distribution) along the shadow ray, as m_light's raytexture
    // evaluates it.
    let weight = ls.radiance * pattern_at(ls.material, pattern_ray(l, ls.point, ls.normal, dist)) * coef;
    return request_to(v, ls.point, select(AIM_SOURCE, AIM_ILLUM, ls.illum), weight);
}

// The sun's image in mirror plane `k` for the disc sample `l` (virtual sources, RADIANCE's
// -dr 1: the sample reflected, no draw of its own): the mirror leg traced here, the leg from the
// mirror to the sun as the request. Paths that reach the sun by way of a mirror after the first
// vertex are indirect and see it black, so nothing is counted twice.
fn image_request(v: Vertex, l: vec3<f32>, radiance: vec3<f32>, omega: f32, k: u32) -> ShadowRequest {
    let pl = mirror_plane(k);
    let ln = dot(l, pl.xyz);
    if (ln <= 0.0 || dot(pl.xyz, v.p) <= pl.w) {
        return no_request(); // the sun or the vertex behind the mirror
    }
    let lv = l - pl.xyz * (2.0 * ln);
    let cv = direct_coef(v.hit, v.n, v.d, lv, omega);
    if (!(max3(cv) > 0.0) || !mirror_aperture_hit(k, v.p, lv)) {
        return no_request();
    }
    return via_mirror(v, lv, l, k, radiance * cv);
}

// Tracer::patch_possible: the sunlit patch can run at all (not in a direct-only pass, not at
// -ab 0, not without portals, not with antimatter, where a landing's clip set would be unknown).
fn patch_possible() -> bool {
    return (params.flags & (FLAG_SUNLIT_PATCH | FLAG_DIRECT_ONLY)) == FLAG_SUNLIT_PATCH;
}

// Tracer::patch_active: it runs at a vertex reached after `diffuse` diffuse events, where sunlit
// areas dominate the indirect light (the first bounces).
fn patch_active(v: Vertex, diffuse: u32) -> bool {
    return diffuse <= params.patch_depth && diffuse < params.max_diffuse && patch_possible() && has_diffuse(v.lobes);
}

// A sunlit-patch landing met by `landing_request`, and what its connection needs: the point, the
// connection's weight before the sun's and the connection's transmittance (f × radiance × the
// landing's coefficient), |cos| of the landing's normal with the sun and with the connection,
// the squared distance, and the connection's direction.
struct Landing {
    p: vec3<f32>,
    base: vec3<f32>,
    cos_sun: f32,
    cos_conn: f32,
    dist2: f32,
    d: vec3<f32>,
}

// connect_landing's tests for a landing at `p` (geometric normal `ng`, material `m`) of a sun
// sample toward `l` (radiance `radiance`, solid angle `omega`), seen from vertex `v`: false when
// it sends nothing to `v`; else `landing` holds what its connection needs.
fn landing_reaches(v: Vertex, p: vec3<f32>, ng: vec3<f32>, m: u32, flat: bool, l: vec3<f32>, radiance: vec3<f32>,
                   omega: f32, landing: ptr<function, Landing>) -> bool {
    let to = p - v.p;
    let dist2 = dot(to, to);
    if (dist2 <= 0.0) {
        return false;
    }
    let dist = sqrt(dist2);
    let d = to / dist;
    let f = diffuse_cos(v, d);
    if (!(max3(f) > 0.0)) {
        return false;
    }
    let ny = select(-ng, ng, dot(ng, d) < 0.0);
    let h = normal_at_hit(m, pattern_at(m, pattern_ray(d, p, ng, dist)), dot(ny, -d), flat);
    let coef = direct_coef(h, ny, d, l, omega);
    if (!(max3(coef) > 0.0)) {
        return false;
    }
    *landing = Landing(p, f * radiance * coef, abs(dot(ny, l)), abs(dot(ny, d)), dist2, d);
    return true;
}

// Tracer::sunlit_patch's first half for sun `sun` at vertex `v` (Tracer::land, then
// connect_landing's tests): a point on the portals (five draws: the direction within the disc,
// the portal point), the sun's ray followed inward through glass to the first normal surface,
// and that landing's ray back to the sun as the request (it must cross a portal); the landing
// goes into `landing`.
fn landing_request(v: Vertex, sun: u32, radiance: vec3<f32>, s: ptr<function, Sampler>,
                   landing: ptr<function, Landing>) -> ShadowRequest {
    let u12 = next_2d(s);
    let u34 = next_2d(s);
    let u5 = next_1d(s);
    let dd = distant_dir(sun);
    let l = uniform_cone(dd.xyz, distant_info(sun).x, u12);
    let q = portal_sample_point(u34.x, u34.y, u5);
    var origin = offset_point(q.p, select(q.n, -q.n, dot(q.n, l) > 0.0));
    for (var k = 0u; k < 8u; k++) {
        let hit = closest(origin, -l, INF);
        if (hit.inst == 0xffffffffu) {
            return no_request();
        }
        let p = origin - l * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let mesh = tri_mesh(hit.tri);
        let m = mesh_material(mesh);
        let kind = mat_kind(m);
        if (kind == M_GLASS) {
            origin = offset_point(p, select(ng, -ng, dot(ng, l) > 0.0));
            continue;
        }
        // Only a normal material (plastic, metal, trans) is a landing.
        if (kind > M_TRANS || !landing_reaches(v, p, ng, m, mesh_flat(mesh), l, radiance, dd.w, landing)) {
            return no_request();
        }
        // Tracer::landing_sun: no clip set (the strategy does not run with antimatter).
        var rq = request_from(p, ng, l, AIM_SOURCE, vec3<f32>(1.0), no_clip());
        rq.kind = REQ_LANDING_SUN;
        return rq;
    }
    return no_request();
}

// The landing a pass's set gives sun `ordinal` (in the suns' order) for the draw `u`
// (SunLandings::index and get): its index among the set's landings, or NO_LANDING for a portal
// point that found no sunlit surface.
const NO_LANDING: u32 = 0xffffffffu;

fn pass_landing_index(ordinal: u32, u: f32) -> u32 {
    let head = landing_record(ordinal);
    let k = min(u32(u * head.z), u32(head.z) - 1u);
    if (k >= u32(head.y)) {
        return NO_LANDING;
    }
    return u32(head.x) + k;
}

// The sunlit patch from a pass's set: landing `k` (its sun's transmittance traced with the set)
// connected to vertex `v`, for a sun of radiance `radiance` and solid angle `omega`.
fn set_landing_request(v: Vertex, k: u32, radiance: vec3<f32>, omega: f32) -> ShadowRequest {
    let base = u32(landing_record(0u).w) + 4u * k;
    let pm = landing_record(base);
    let ngf = landing_record(base + 1u);
    let lp = landing_record(base + 2u);
    let sun_t = landing_record(base + 3u).xyz;
    var landing: Landing;
    if (!landing_reaches(v, pm.xyz, ngf.xyz, u32(pm.w), ngf.w != 0.0, lp.xyz, radiance, omega, &landing)) {
        return no_request();
    }
    return connection_request(v, landing, sun_t, lp.w);
}

// connect_landing's second half: the landing's sun got through portals (transmittance `sun_t`,
// Σ 1/|cos| over the portals `portal_inv_cos`); the connection from `v` to it stands in for the
// diffuse ray from `v` (an ambient ray, so an illum's front blocks it), balanced against that ray.
fn connection_request(v: Vertex, landing: Landing, sun_t: vec3<f32>, portal_inv_cos: f32) -> ShadowRequest {
    let p_area = landing.cos_sun * portal_inv_cos / params.portal_area;
    let p_omega = p_area * landing.dist2 / max(landing.cos_conn, 1e-6);
    let p_b = diffuse_pdf(v, landing.d, portal_pdf(v.p, landing.d));
    return request_to(v, landing.p, AIM_ILLUM, landing.base * sun_t / (p_omega + p_b));
}

// The balance of a sun's disc sample toward `l` against the previous diffuse vertex's sunlit
// patch, which could have found this vertex (`portal_inv_cos` from the sample's shadow ray).
fn sun_patch_balance(v: Vertex, l: vec3<f32>, portal_inv_cos: f32) -> f32 {
    if (!(v.prev_pdf > 0.0) || params.n_portals == 0u || !(portal_inv_cos > 0.0)) {
        return 1.0;
    }
    let p_area = abs(dot(v.n, l)) * portal_inv_cos / params.portal_area;
    let p_patch = p_area * v.prev_dist * v.prev_dist / max(abs(dot(v.n, v.d)), 1e-6);
    return v.prev_pdf / (v.prev_pdf + p_patch);
}

// Where `direct` stands in its sequence of source samples.
const DIRECT_SUNS: u32 = 0u;
const DIRECT_LIGHTS: u32 = 1u;
const DIRECT_SKY: u32 = 2u;
const DIRECT_DONE: u32 = 3u;

// Tracer::direct (the tally's scene has no distant or light sources: its parameters carry none).
// The samples come in the CPU engine's order, with its draws: per sun its disc sample, its images
// in the mirror planes and (`sunlit_patch`) the sunlit patch's two rays; then the light surfaces; then
// the sky. Each is a request for one shadow ray, and the loop traces them all at one call site:
// Mesa's compiler inlines every call, so each call site of the shadow query costs the
// traversal's compile time again.
fn direct(v: Vertex, ambient: bool, sunlit_patch: bool, at_sensor: bool, throughput: vec3<f32>,
          s: ptr<function, Sampler>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    var phase = DIRECT_SUNS;
    var sun = 0u;
    // Per sun: 0 its disc sample; k + 1 its image in mirror plane k; then the sunlit patch's
    // landing-to-sun ray, then its connection (`pending`).
    var step = 0u;
    var l = vec3<f32>(0.0);
    var radiance = vec3<f32>(0.0);
    var omega = 0.0;
    var landing: Landing;
    var pending = no_request();
    // The sun's place among the suns (a pass's landing set is in that order), and the landing
    // its set gives this vertex.
    var ordinal = 0u;
    var set_landing = NO_LANDING;
    loop {
        var rq = no_request();
        if (phase == DIRECT_SUNS) {
            if (sun >= params.n_distant) {
                phase = DIRECT_LIGHTS;
                continue;
            }
            if (step == 0u) {
                let info = distant_info(sun);
                if (info.y == 0.0) {
                    sun += 1u;
                    continue;
                }
                let dd = distant_dir(sun);
                l = uniform_cone(dd.xyz, info.x, next_2d(s));
                radiance = tables[params.distant_off + 3u * sun + 2u].xyz;
                omega = dd.w;
                // With a pass's landing set the sunlit patch draws its landing now (the CPU's
                // order).
                if (sunlit_patch && pass_landings_on()) {
                    set_landing = pass_landing_index(ordinal, next_1d(s));
                }
                let coef = direct_coef(v.hit, v.n, v.d, l, omega);
                if (max3(coef) > 0.0) {
                    rq = request_from(v.p, v.n, l, AIM_SOURCE, radiance * coef, v.clip);
                    rq.kind = REQ_SUN;
                }
            } else if (step <= params.n_mirrors) {
                rq = image_request(v, l, radiance, omega, step - 1u);
            } else if (step == params.n_mirrors + 1u) {
                if (sunlit_patch && pass_landings_on()) {
                    if (set_landing != NO_LANDING) {
                        rq = set_landing_request(v, set_landing, radiance, omega);
                    }
                } else if (sunlit_patch) {
                    rq = landing_request(v, sun, radiance, s, &landing);
                }
            } else {
                rq = pending;
                pending = no_request();
            }
            step += 1u;
            if (step > params.n_mirrors + 2u) {
                step = 0u;
                sun += 1u;
                ordinal += 1u;
            }
        } else if (phase == DIRECT_LIGHTS) {
            phase = DIRECT_SKY;
            if (params.n_lights > 0u) {
                rq = light_request(v, s);
            }
        } else if (phase == DIRECT_SKY) {
            phase = DIRECT_DONE;
            if (ambient && has_diffuse(v.lobes)) {
                rq = sky_sample_request(v, s);
            }
        } else {
            break;
        }
        if (!rq.live) {
            continue;
        }
        let tr = shadow_query(rq.origin, rq.dir, rq.tmax, rq.aim, false, rq.clip);
        if (!tr.clear) {
            continue;
        }
        if (rq.kind == REQ_LANDING_SUN) {
            if (tr.portal_inv_cos > 0.0) {
                pending = connection_request(v, landing, tr.t, tr.portal_inv_cos);
            }
            continue;
        }
        var c = rq.weight * tr.t;
        if (rq.kind == REQ_SUN) {
            c *= sun_patch_balance(v, rq.dir, tr.portal_inv_cos);
        } else if (rq.kind == REQ_SKY) {
            sky_record(rq.dir, throughput * c, at_sensor && tr.only_glass);
        }
        sum += c;
    }
    return sum;
}

// Surfaces a ray may pass on its way (the CPU engine's MAX_CLIP_PASSES).
const MAX_PASSES: u32 = 1024u;

// Tracer::via_mirror: a shadow ray from vertex `v` toward a sun's image `lv` in mirror plane `k`:
// through glass and pure-specular trans to a front-facing mirror triangle of that plane, then,
// reflected there, along `l` to the sun (glass and trans passing). The first leg is traced here;
// the second is the request returned, its weight `weight` times the first leg's transmittance
// and the mirror's reflectance.
fn via_mirror(v: Vertex, lv: vec3<f32>, l: vec3<f32>, k: u32, weight: vec3<f32>) -> ShadowRequest {
    var origin = offset_point(v.p, select(-v.n, v.n, dot(lv, v.n) >= 0.0));
    var t = weight;
    var clip = v.clip;
    for (var crossing = 0u; crossing < MAX_PASSES; crossing++) {
        let hit = closest(origin, lv, INF);
        if (hit.inst == 0xffffffffu) {
            return no_request();
        }
        let p = origin + lv * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let cos = dot(ng, lv);
        let front = cos < 0.0;
        let n = select(-ng, ng, front);
        let mesh = tri_mesh(hit.tri);
        let hit_m = mesh_material(mesh);
        var m = hit_m;
        var straight_on = clip;
        if (clip_on()) {
            m = clip_surface(&clip, hit_m, front, &straight_on);
            if (m == CLIP_PASSES) {
                origin = offset_point(p, -n);
                continue;
            }
        }
        let kind = mat_kind(m);
        let r = pattern_ray(lv, p, ng, hit.t);
        if (kind == M_MIRROR && front && m == hit_m && mirror_contains(k, ng, p)) {
            // The reflected ray inherits the clip set of the ray that reached the mirror.
            return request_from(p, ng, l, AIM_SOURCE, t * materials[m].color.xyz * pattern_at(m, r), clip);
        }
        if (kind == M_GLASS) {
            t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, r);
        } else if (kind == M_TRANS) {
            if (trans_blocks(m, r, mesh_flat(mesh), &t)) {
                return no_request();
            }
        } else if (kind == M_ILLUM) {
            // A ray toward a virtual source passes an illum as its alternate (passillum).
            var only_glass = true;
            if (illum_blocks(m, r, mesh_flat(mesh), AIM_SOURCE, &t, &only_glass)) {
                return no_request();
            }
        } else {
            return no_request();
        }
        clip = straight_on;
        origin = offset_point(p, -n);
    }
    return no_request();
}

struct Path {
    throughput: vec3<f32>,
    l: vec3<f32>,
    depth: u32,
}

// Tracer::follow: through specular events to the next normal-material vertex (true) or the end
// of the path (false); emission met on the way goes into `path.l`. `hide_straight_suns`: a sun
// reached through glass transmission only is left out (a renderer adds it exactly).
// `from_sensor`: the ray leaves a sensor's surface (sky reached through glass only is direct).
fn follow(origin0: vec3<f32>, dir0: vec3<f32>, path: ptr<function, Path>, mis0: Mis, indirect: bool,
          hide_straight_suns: bool, from_sensor: bool, clip0: ClipState, s: ptr<function, Sampler>,
          out: ptr<function, Vertex>) -> bool {
    var origin = origin0;
    var dir = dir0;
    var mis = mis0;
    var clip = clip0;
    // Surfaces passed invisibly (antimatter, void alternates), bounded in case an offset fails
    // to advance.
    var passes = 0u;
    // Suns stay hidden only until something other than glass transmission, or a first
    // reflection in a plane mirror (whose sun image a renderer adds exactly), turns the path.
    var straight = hide_straight_suns;
    var mirrored = false;
    // Likewise the sky stays seen directly from the sensor.
    var direct = from_sensor;
    loop {
        let hit = closest(origin, dir, INF);
        if (hit.inst == 0xffffffffu) {
            let le = sky_radiance(dir, indirect || straight);
            var weight = 1.0;
            if (mis.on) {
                let q = sky_pdf(dir, mis.portal_pdf);
                weight = mis.bsdf_pdf / (mis.bsdf_pdf + q);
            }
            let c = (*path).throughput * le * weight;
            sky_record(dir, c, direct);
            (*path).l += c;
            return false;
        }
        let p = origin + dir * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let cos_in = dot(ng, dir);
        let front = cos_in < 0.0;
        let n = select(-ng, ng, front);
        if (mis.on) {
            mis.travelled += hit.t;
        }
        let mesh = tri_mesh(hit.tri);
        let hit_m = mesh_material(mesh);
        var m = hit_m;
        // The state a ray going straight on through this surface continues with.
        var straight_on = clip;
        if (clip_on()) {
            m = clip_surface(&clip, hit_m, front, &straight_on);
            if (m == CLIP_PASSES) {
                passes += 1u;
                if (passes > MAX_PASSES) {
                    return false;
                }
                origin = offset_point(p, -n);
                continue;
            }
        }
        // An illum (m_light.c): its light is counted by source sampling, so an indirect ray that
        // meets its front sees black (badcomponent); every other ray sees its alternate
        // (passillum).
        if (mat_kind(m) == M_ILLUM) {
            if (front && indirect) {
                return false;
            }
            if (alt_mode(m) == ALT_MATERIAL) {
                m = alt_material(m);
            } else {
                passes += 1u;
                if (passes > MAX_PASSES) {
                    return false;
                }
                origin = offset_point(p, -n);
                clip = straight_on;
                continue;
            }
        }
        // A mirror's alternate (m_mirror): seen from the back and by rays that made no diffuse
        // or rough event; later rays see it only if it is transparent, else the mirror (so the
        // sun's image is not counted twice).
        if (mat_kind(m) == M_MIRROR && alt_mode(m) != ALT_NONE) {
            let pass_ok = !front || !indirect;
            if (alt_mode(m) == ALT_MATERIAL) {
                let alt = alt_material(m);
                if (pass_ok || mat_kind(alt) == M_GLASS || mat_kind(alt) == M_TRANS) {
                    m = alt;
                }
            } else if (pass_ok) {
                passes += 1u;
                if (passes > MAX_PASSES) {
                    return false;
                }
                origin = offset_point(p, -n);
                continue;
            }
        }
        let kind = mat_kind(m);
        let pattern = pattern_at(m, pattern_ray(dir, p, ng, hit.t));
        // An illum or antimatter as a cut face's material: nothing to see (as on the CPU).
        if (kind == M_ILLUM || kind == M_ANTIMATTER) {
            return false;
        }
        if (kind == M_GLOW) {
            if (front && !tally_on()) {
                (*path).l += (*path).throughput * materials[m].color.xyz * pattern;
            }
            return false;
        }
        if (kind == M_LIGHT) {
            if (front && !indirect && !tally_on()) {
                (*path).l += (*path).throughput * materials[m].color.xyz * pattern;
            }
            return false;
        }
        if (kind == M_MIRROR) {
            if (!front) {
                return false;
            }
            (*path).throughput *= materials[m].color.xyz * pattern;
            // Tracer::mirror_sun_transmittance's conditions.
            straight = straight && !mirrored && !clip_on() && alt_mode(m) == ALT_NONE && m == hit_m
                && mirror_plane_of(ng, p) != NO_PLANE;
            mirrored = true;
            dir = reflect_dir(dir, n);
            mis.on = false;
            direct = false;
            origin = offset_point(p, n);
        } else if (kind == M_GLASS) {
            let g = glass_coefficients(m, abs(cos_in));
            let t = g.t * pattern;
            let bt = bright(t);
            let br = bright(g.r);
            if (bt + br <= 0.0) {
                return false;
            }
            if (next_1d(s) * (bt + br) < bt) {
                (*path).throughput *= t * ((bt + br) / bt);
                origin = offset_point(p, -n);
                clip = straight_on;
            } else {
                (*path).throughput *= g.r * ((bt + br) / br);
                dir = reflect_dir(dir, n);
                mis.on = false;
                straight = false;
                direct = false;
                origin = offset_point(p, n);
            }
        } else {
            let h = normal_at_hit(m, pattern, dot(n, -dir), mesh_flat(mesh));
            let prev_pdf = select(0.0, mis.bsdf_pdf, mis.on && mis.sunlit_patch);
            *out = Vertex(p, n, dir, h, lobes_of(h, params.specular_threshold), clip, prev_pdf, mis.travelled);
            return true;
        }
        (*path).depth += 1u;
        var tp = (*path).throughput;
        let alive = (*path).depth <= params.max_depth && roulette(&tp, 1.0, params.min_weight, s);
        (*path).throughput = tp;
        if (!alive) {
            return false;
        }
    }
    return false;
}

// Tracer::from_vertex_with: continue a path from vertex `v0`, reached with `throughput0` after
// `depth0` events and no diffuse one; `sensor`: `v0` is a sensor's surface.
fn from_vertex(v0: Vertex, throughput0: vec3<f32>, depth0: u32, indirect0: bool, sensor: bool,
               s: ptr<function, Sampler>) -> vec3<f32> {
    var v = v0;
    var at_sensor = sensor;
    var path = Path(throughput0, vec3<f32>(0.0), depth0);
    var diffuse = 0u;
    var indirect = indirect0;
    let direct_only = (params.flags & FLAG_DIRECT_ONLY) != 0u;
    let w0 = max(bright(path.throughput), 1e-30);
    loop {
        let ambient = diffuse < params.max_diffuse;
        let sunlit_patch = patch_active(v, diffuse);
        path.l += path.throughput * direct(v, ambient || direct_only, sunlit_patch, at_sensor, path.throughput, s);
        let amb_events = ambient && !direct_only;
        let total = event_total(v.lobes, amb_events);
        if (total <= 0.0) {
            return path.l;
        }
        var pick = next_1d(s) * total;
        var event = 0u;
        while (event < 5u && pick >= event_weight(v.lobes, amb_events, event)) {
            pick -= event_weight(v.lobes, amb_events, event);
            event += 1u;
        }
        let p_event = event_weight(v.lobes, amb_events, event) / total;
        var u = next_2d(s);
        var mis = no_mis();
        var dir: vec3<f32>;
        if (event <= 1u) {
            let side = select(-v.n, v.n, event == 0u);
            if (next_1d(s) < params.indirect_portal_fraction) {
                let u3 = next_1d(s);
                let q = portal_sample_point(u.x, u.y, u3);
                dir = normalize_or_zero(q.p - v.p);
            } else {
                dir = cosine_hemisphere(side, u);
            }
            let cos = dot(side, dir);
            if (cos <= 0.0) {
                return path.l;
            }
            let ppdf = portal_pdf(v.p, dir);
            let pdf = p_event * diffuse_direction_pdf(cos, ppdf);
            let coef = select(v.lobes.diffuse_transmit, v.lobes.diffuse_reflect, event == 0u);
            path.throughput *= coef * (cos / PI / pdf);
            mis = Mis(true, pdf, ppdf, 0.0, patch_active(v, diffuse));
            diffuse += 1u;
            indirect = true;
        } else if (event == 2u) {
            path.throughput *= v.lobes.specular_reflect / p_event;
            dir = reflect_dir(v.d, v.n);
        } else if (event == 3u) {
            path.throughput *= v.lobes.straight_transmit / p_event;
            dir = v.d;
        } else {
            let reflect_lobe = event == 4u;
            var out = vec4<f32>(0.0);
            for (var k = 0u; k < 10u; k++) {
                if (reflect_lobe) {
                    out = sample_glossy_reflect(v.n, v.d, v.lobes.alpha2, u);
                } else {
                    out = sample_glossy_transmit(v.n, v.d, v.lobes.alpha2, u);
                }
                if (out.w != 0.0) {
                    break;
                }
                u.x = next_1d(s);
                u.y = next_1d(s);
            }
            if (out.w == 0.0) {
                return path.l;
            }
            dir = out.xyz;
            let coef = select(v.lobes.glossy_transmit, v.lobes.glossy_reflect, reflect_lobe);
            path.throughput *= coef / p_event;
            indirect = true;
        }
        path.depth += 1u;
        if (event <= 1u && diffuse > params.deep_bounces && params.deep_survival < 1.0) {
            if (next_1d(s) >= params.deep_survival) {
                return path.l;
            }
            path.throughput /= params.deep_survival;
        }
        if (path.depth > params.max_depth) {
            return path.l;
        }
        var tp = path.throughput;
        if (!roulette(&tp, w0, params.min_weight, s)) {
            return path.l;
        }
        path.throughput = tp;
        let origin = offset_point(v.p, select(-v.n, v.n, dot(dir, v.n) >= 0.0));
        var next: Vertex;
        if (!follow(origin, dir, &path, mis, indirect, false, at_sensor, v.clip, s, &next)) {
            return path.l;
        }
        v = next;
        at_sensor = false;
    }
    return path.l;
}

// Tracer::irradiance_sample: rtrace -I's virtual Lambertian surface (colour π) at `p` facing `n`.
fn irradiance_sample(p: vec3<f32>, n: vec3<f32>, s: ptr<function, Sampler>) -> vec3<f32> {
    let h = normal_hit_of(M_PLASTIC, vec3<f32>(PI), 0.0, 0.0, 0.0, 0.0, vec3<f32>(1.0), 1.0, false);
    let v = Vertex(p + n * 1.1e-4, n, -n, h, lobes_of(h, params.specular_threshold), no_clip(), 0.0, 0.0);
    return from_vertex(v, vec3<f32>(1.0), 0u, true, true, s);
}

// Tracer::radiance_sample (`visible_suns`) and Tracer::radiance_sample_without_visible_suns:
// radiance along a primary ray from `origin` (scene frame) along unit `dir`, one sample.
fn radiance_sample(origin: vec3<f32>, dir: vec3<f32>, visible_suns: bool, s: ptr<function, Sampler>) -> vec3<f32> {
    var path = Path(vec3<f32>(1.0), vec3<f32>(0.0), 0u);
    var v: Vertex;
    if (!follow(origin, dir, &path, no_mis(), false, !visible_suns, false, no_clip(), s, &v)) {
        return path.l;
    }
    return path.l + from_vertex(v, path.throughput, path.depth, false, false, s);
}

// The last leg of a renderer's sun ray, which `glass_transmittance` traces: from `origin` along
// `dir`, what gets through scaled by `t` (zero: nothing reaches the sun).
struct SunLeg {
    origin: vec3<f32>,
    dir: vec3<f32>,
    t: vec3<f32>,
}

// Tracer::mirror_sun_transmittance: distant source `sun` seen from `origin` along `dir` as its
// image in mirror plane `k`: through glass only to a front-facing mirror triangle whose first
// plane is `k`, reflected there into the sun's disc, then through glass only to the sky (that
// leg returned, its `t` the first leg's transmittance times the mirror's reflectance). It is
// what `follow` hides after a first plane-mirror reflection, so the two conditions must stay
// the same.
fn mirror_sun_leg(origin0: vec3<f32>, dir: vec3<f32>, sun: u32, k: u32) -> SunLeg {
    var origin = origin0;
    var t = vec3<f32>(1.0);
    let none = SunLeg(origin0, dir, vec3<f32>(0.0));
    // Zero with antimatter, where `follow` hides nothing.
    if (clip_on()) {
        return none;
    }
    for (var crossing = 0u; crossing < MAX_PASSES; crossing++) {
        let hit = closest(origin, dir, INF);
        if (hit.inst == 0xffffffffu) {
            return none;
        }
        let p = origin + dir * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let cos = dot(ng, dir);
        let n = select(-ng, ng, cos < 0.0);
        let m = mesh_material(tri_mesh(hit.tri));
        let kind = mat_kind(m);
        let r = pattern_ray(dir, p, ng, hit.t);
        if (kind == M_GLASS) {
            t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, r);
        } else if (kind == M_MIRROR && alt_mode(m) != ALT_NONE) {
            if (alternate_blocks(m, r, &t)) {
                return none;
            }
        } else if (kind == M_MIRROR) {
            if (cos >= 0.0 || mirror_plane_of(ng, p) != k) {
                return none;
            }
            let refl = reflect_dir(dir, n);
            if (!distant_contains(sun, refl)) {
                return none;
            }
            return SunLeg(offset_point(p, n), refl, t * materials[m].color.xyz * pattern_at(m, r));
        } else {
            return none;
        }
        origin = offset_point(p, -n);
    }
    return none;
}

// Tracer::glass_transmittance: what reaches `origin` along `dir` through glass only (0 when
// anything else is in the way). A primary ray sees an illum's alternate (passillum).
fn glass_transmittance(origin: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    return shadow_query(origin, dir, INF, AIM_SOURCE, true, no_clip()).t;
}
