// integrator.wgsl: the CPU engine's path tracer (src/trace/integrator.rs, SceneSky only),
// step for step and drawing from the sample sequence in the same order: source sampling at each
// vertex with a diffuse part (suns by their disc, light surfaces by power, the sky by the
// mixture of portal and sky-brightness sampling, balanced against the indirect ray), one
// scattering event chosen by brightness, glass and mirrors followed specularly, RADIANCE's
// -lw roulette and -lr depth cap, and the suns' virtual images in planar mirrors (rtrace -dr 1).
// Not carried over yet: the sunlit-patch strategy (its MIS partner weight is then 1, which keeps
// the estimate unbiased) and pre-traced sun landings.
//
// Entry points for the stages: `irradiance_sample` (sensors, daylight coefficients),
// `radiance_sample` (a primary ray: renders), `glass_transmittance` and
// `mirror_sun_transmittance` (a renderer's sun pixels).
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
}

struct ShadowState {
    t: vec3<f32>,
    // Only glass passes (Tracer::glass_transmittance): trans surfaces block too.
    glass_only: bool,
    // Nothing but glass was passed (Transmission::only_glass: a trans surface clears it).
    only_glass: bool,
}

// Tracer::transmit_from's Transmission: `clear` false when something opaque is in the way.
struct Transmission {
    t: vec3<f32>,
    clear: bool,
    only_glass: bool,
}

struct Mis {
    on: bool,
    bsdf_pdf: f32,
    portal_pdf: f32,
}

fn mesh_material(mesh: u32) -> u32 {
    return meshes[mesh] & 0x3fffffffu;
}

fn mesh_flat(mesh: u32) -> bool {
    return (meshes[mesh] & 0x40000000u) != 0u;
}

// The per-surface step of a shadow query (Tracer::transmit_from's visitor): glass and
// pure-specular trans pass with their transmittance; anything else is opaque (returns true).
fn shadow_visit(inst: u32, tri: u32, dir: vec3<f32>, st: ptr<function, ShadowState>) -> bool {
    let mesh = tri_mesh(tri);
    let m = mesh_material(mesh);
    let kind = materials[m].head.x;
    if (kind == M_GLASS) {
        let cos = dot(tri_normal(inst, tri), dir);
        (*st).t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, dir);
        return false;
    }
    if (kind == M_TRANS && !(*st).glass_only) {
        let ng = tri_normal(inst, tri);
        let cos = dot(ng, dir);
        let n = select(-ng, ng, cos < 0.0);
        let h = normal_at_hit(m, pattern_at(m, dir), dot(n, -dir), mesh_flat(mesh));
        if (!h.pure_spec || h.tspec <= FTINY) {
            return true;
        }
        (*st).t *= h.color * h.tspec;
        (*st).only_glass = false;
        return false;
    }
    return true;
}

// Transmittance from `p` (surface normal `n`, either side) along `dir` up to `tmax`.
fn transmit_from(p: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, tmax: f32) -> Transmission {
    let origin = offset_point(p, select(-n, n, dot(dir, n) >= 0.0));
    var st = ShadowState(vec3<f32>(1.0), false, true);
    if (!unoccluded(origin, dir, tmax, &st) || max3(st.t) <= 0.0) {
        return Transmission(vec3<f32>(0.0), false, false);
    }
    return Transmission(st.t, true, st.only_glass);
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

fn portals_on() -> bool {
    return params.n_portals > 0u;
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

// Tracer::sky_sample: one explicit sky sample toward `dir`, balanced against the diffuse
// continuation; recorded with the path's `throughput` (direct when seen from the sensor's own
// surface through glass only) and returned.
fn sky_term(v: Vertex, dir: vec3<f32>, at_sensor: bool, throughput: vec3<f32>) -> vec3<f32> {
    let f = diffuse_cos(v, dir);
    if (!(max3(f) > 0.0)) {
        return vec3<f32>(0.0);
    }
    let tr = transmit_from(v.p, v.n, dir, INF);
    if (!tr.clear) {
        return vec3<f32>(0.0);
    }
    let le = sky_radiance(dir, true);
    if (!(max3(le) > 0.0)) {
        return vec3<f32>(0.0);
    }
    let ppdf = portal_pdf(v.p, dir);
    let q = sky_pdf(dir, ppdf);
    var p_b = 0.0;
    if ((params.flags & FLAG_DIRECT_ONLY) == 0u) {
        p_b = diffuse_pdf(v, dir, ppdf);
    }
    if (!(q + p_b > 0.0)) {
        return vec3<f32>(0.0);
    }
    let c = le * tr.t * f / (q + p_b);
    sky_record(dir, throughput * c, at_sensor && tr.only_glass);
    return c;
}

// Tracer::direct without the sunlit patch (the tally's scene has no distant or light sources:
// its parameters carry none).
fn direct(v: Vertex, ambient: bool, at_sensor: bool, throughput: vec3<f32>, s: ptr<function, Sampler>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    for (var i = 0u; i < params.n_distant; i++) {
        let info = distant_info(i);
        if (info.y == 0.0) {
            continue;
        }
        let dd = distant_dir(i);
        let l = uniform_cone(dd.xyz, info.x, next_2d(s));
        let radiance = tables[params.distant_off + 3u * i + 2u].xyz;
        let coef = direct_coef(v.hit, v.n, v.d, l, dd.w);
        if (max3(coef) > 0.0) {
            let tr = transmit_from(v.p, v.n, l, INF);
            if (tr.clear) {
                sum += radiance * coef * tr.t;
            }
        }
        // The sun's images in the mirror planes (virtual sources, RADIANCE's -dr 1): the disc
        // sample reflected, no draw of its own. Paths that reach the sun by way of a mirror after
        // the first vertex are indirect and see it black, so nothing is counted twice.
        for (var k = 0u; k < params.n_mirrors; k++) {
            let pl = mirror_plane(k);
            let ln = dot(l, pl.xyz);
            if (ln <= 0.0 || dot(pl.xyz, v.p) <= pl.w) {
                continue; // the sun or the vertex behind the mirror
            }
            let lv = l - pl.xyz * (2.0 * ln);
            let cv = direct_coef(v.hit, v.n, v.d, lv, dd.w);
            if (max3(cv) > 0.0 && mirror_aperture_hit(k, v.p, lv)) {
                sum += radiance * cv * via_mirror(v, lv, l, k);
            }
        }
    }
    if (params.n_lights > 0u) {
        let u = next_2d(s);
        let u3 = next_1d(s);
        let ls = light_sample(u.x, u.y, u3);
        let to = ls.point - v.p;
        let dist2 = dot(to, to);
        let dist = sqrt(dist2);
        let l = to / dist;
        let cos_l = -dot(ls.normal, l);
        if (cos_l > 0.0 && dist > 0.0) {
            let omega = cos_l / (dist2 * ls.pdf_area);
            let coef = direct_coef(v.hit, v.n, v.d, l, omega);
            if (max3(coef) > 0.0) {
                let tr = transmit_from(v.p, v.n, l, dist * (1.0 - 1e-4));
                if (tr.clear) {
                    sum += ls.radiance * coef * tr.t;
                }
            }
        }
    }
    if (ambient && has_diffuse(v.lobes) && tally_on()) {
        // SkySampling::Portals: one point stratified over the portals' area.
        if (portals_on()) {
            let u = next_2d(s);
            let dir = normalize_or_zero(portal_sample_point_2d(u.x, u.y) - v.p);
            sum += sky_term(v, dir, at_sensor, throughput);
        }
    } else if (ambient && has_diffuse(v.lobes) && (params.flags & FLAG_SKY_MIXTURE) != 0u) {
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
        sum += sky_term(v, dir, at_sensor, throughput);
    }
    return sum;
}

// Surfaces a ray may pass on its way (the CPU engine's MAX_CLIP_PASSES).
const MAX_PASSES: u32 = 1024u;

// Tracer::via_mirror: a shadow ray from vertex `v` toward a sun's image `lv` in mirror plane `k`:
// through glass and pure-specular trans to a front-facing mirror triangle of that plane, then,
// reflected there, along `l` to the sun (glass and trans passing). The transmittance including
// the mirror's reflectance, or zero.
fn via_mirror(v: Vertex, lv: vec3<f32>, l: vec3<f32>, k: u32) -> vec3<f32> {
    var origin = offset_point(v.p, select(-v.n, v.n, dot(lv, v.n) >= 0.0));
    var t = vec3<f32>(1.0);
    for (var crossing = 0u; crossing < MAX_PASSES; crossing++) {
        let hit = closest(origin, lv, INF);
        if (hit.inst == 0xffffffffu) {
            return vec3<f32>(0.0);
        }
        let p = origin + lv * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let cos = dot(ng, lv);
        let front = cos < 0.0;
        let n = select(-ng, ng, front);
        let mesh = tri_mesh(hit.tri);
        let m = mesh_material(mesh);
        let kind = materials[m].head.x;
        if (kind == M_MIRROR && front && mirror_contains(k, ng, p)) {
            let tr = transmit_from(p, ng, l, INF);
            if (!tr.clear) {
                return vec3<f32>(0.0);
            }
            return t * materials[m].color.xyz * pattern_at(m, lv) * tr.t;
        }
        if (kind == M_GLASS) {
            t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, lv);
        } else if (kind == M_TRANS) {
            let h = normal_at_hit(m, pattern_at(m, lv), dot(n, -lv), mesh_flat(mesh));
            if (!h.pure_spec || h.tspec <= FTINY) {
                return vec3<f32>(0.0);
            }
            t *= h.color * h.tspec;
        } else {
            return vec3<f32>(0.0);
        }
        origin = offset_point(p, -n);
    }
    return vec3<f32>(0.0);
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
          hide_straight_suns: bool, from_sensor: bool, s: ptr<function, Sampler>,
          out: ptr<function, Vertex>) -> bool {
    var origin = origin0;
    var dir = dir0;
    var mis = mis0;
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
        let mesh = tri_mesh(hit.tri);
        let m = mesh_material(mesh);
        let kind = materials[m].head.x;
        let pattern = pattern_at(m, dir);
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
            // Tracer::mirror_sun_transmittance's conditions (no antimatter or mirror alternates
            // on the GPU engine).
            straight = straight && !mirrored && mirror_plane_of(ng, p) != NO_PLANE;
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
            *out = Vertex(p, n, dir, h, lobes_of(h, params.specular_threshold));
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
        path.l += path.throughput * direct(v, ambient || direct_only, at_sensor, path.throughput, s);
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
        var mis = Mis(false, 0.0, 0.0);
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
            mis = Mis(true, pdf, ppdf);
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
        if (!follow(origin, dir, &path, mis, indirect, false, at_sensor, s, &next)) {
            return path.l;
        }
        v = next;
        at_sensor = false;
    }
    return path.l;
}

// Tracer::irradiance_sample: rtrace -I's virtual Lambertian surface (colour π) at `p` facing `n`.
fn irradiance_sample(p: vec3<f32>, n: vec3<f32>, s: ptr<function, Sampler>) -> vec3<f32> {
    let h = normal_hit_of(M_PLASTIC, vec3<f32>(PI), 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, false);
    let v = Vertex(p + n * 1.1e-4, n, -n, h, lobes_of(h, params.specular_threshold));
    return from_vertex(v, vec3<f32>(1.0), 0u, true, true, s);
}

// Tracer::radiance_sample (`visible_suns`) and Tracer::radiance_sample_without_visible_suns:
// radiance along a primary ray from `origin` (scene frame) along unit `dir`, one sample.
fn radiance_sample(origin: vec3<f32>, dir: vec3<f32>, visible_suns: bool, s: ptr<function, Sampler>) -> vec3<f32> {
    var path = Path(vec3<f32>(1.0), vec3<f32>(0.0), 0u);
    var v: Vertex;
    if (!follow(origin, dir, &path, Mis(false, 0.0, 0.0), false, !visible_suns, false, s, &v)) {
        return path.l;
    }
    return path.l + from_vertex(v, path.throughput, path.depth, false, false, s);
}

// Tracer::mirror_sun_transmittance: distant source `sun` seen from `origin` along `dir` as its
// image in mirror plane `k`: through glass only to a front-facing mirror triangle whose first
// plane is `k`, reflected there into the sun's disc, then through glass only to the sky. The
// transmittance times the mirror's reflectance, or zero. It is what `follow` hides after a first
// plane-mirror reflection, so the two conditions must stay the same.
fn mirror_sun_transmittance(origin0: vec3<f32>, dir: vec3<f32>, sun: u32, k: u32) -> vec3<f32> {
    var origin = origin0;
    var t = vec3<f32>(1.0);
    for (var crossing = 0u; crossing < MAX_PASSES; crossing++) {
        let hit = closest(origin, dir, INF);
        if (hit.inst == 0xffffffffu) {
            return vec3<f32>(0.0);
        }
        let p = origin + dir * hit.t;
        let ng = tri_normal(hit.inst, hit.tri);
        let cos = dot(ng, dir);
        let n = select(-ng, ng, cos < 0.0);
        let m = mesh_material(tri_mesh(hit.tri));
        let kind = materials[m].head.x;
        if (kind == M_GLASS) {
            t *= glass_coefficients(m, abs(cos)).t * pattern_at(m, dir);
        } else if (kind == M_MIRROR) {
            if (cos >= 0.0 || mirror_plane_of(ng, p) != k) {
                return vec3<f32>(0.0);
            }
            let r = reflect_dir(dir, n);
            if (!distant_contains(sun, r)) {
                return vec3<f32>(0.0);
            }
            return t * materials[m].color.xyz * pattern_at(m, dir) * glass_transmittance(offset_point(p, n), r);
        } else {
            return vec3<f32>(0.0);
        }
        origin = offset_point(p, -n);
    }
    return vec3<f32>(0.0);
}

// Tracer::glass_transmittance: what reaches `origin` along `dir` through glass only (0 when
// anything else is in the way).
fn glass_transmittance(origin: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    var st = ShadowState(vec3<f32>(1.0), true, true);
    if (!unoccluded(origin, dir, INF, &st)) {
        return vec3<f32>(0.0);
    }
    return st.t;
}
