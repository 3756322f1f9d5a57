// render.wgsl (stage): progressive rendering of a view (src/render/renderer.rs), one sample per
// pixel per pass, accumulated on the device. Three entry points, dispatched in this order each
// pass (src/gpu/render.rs), and a fourth for a session's frame-0 preview:
//
// 1. `render_sample`, per tile: pixel (i, j)'s sample of pass `tile.pass_no.x`, drawn with the CPU
//    renderer's sampler for (seed, pixel index, pass): a uniformly jittered point of the pixel
//    (its first 2D draw), RADIANCE's `viewray` for the camera (ViewFrame::ray, every view type),
//    then `radiance_sample`; written to `pass_rgb` (w: traversal-stack overflow flag).
// 2. `render_suns`: the sun pixels' exact sun term (Renderer::pass_in_blocks' last step) added
//    to `pass_rgb`, one invocation per pixel that sees a sun.
// 3. `render_accumulate`, per tile: the pass into the per-pixel sums of radiance and of
//    luminance² (Kahan-compensated f32, so that thousands of passes keep f32 precision, as the
//    CPU's f64 sums do).
// 4. `render_preview`, per tile, in place of `render_sample` (then `render_suns`): one sample per
//    block of `tile.pass_no.y`² pixels (Renderer::pass_in_blocks), bound with direct-only
//    parameters by the host.

struct Camera {
    // xyz: the view point in the scene frame; w: -vo.
    vp: vec4<f32>,
    // Unit view direction; w: -vh in degrees.
    vdir: vec4<f32>,
    // Image-plane vectors (ViewFrame::hvec, vvec); w: -vv in degrees, hn².
    hvec: vec4<f32>,
    vvec: vec4<f32>,
    // -vs, -vl, vn², 0.
    shift: vec4<f32>,
    // width, height, view type (0 v, 1 l, 2 h, 3 a, 4 s, 5 c), 1 when suns are seen directly
    // (no sun pixels).
    size: vec4<u32>,
    // Sun pixels: count, first record, first direction (in `suns`), 0.
    suns: vec4<u32>,
}

struct Tile {
    // First column and row, end column and row (exclusive).
    area: vec4<u32>,
    // x: the pass number; y: the preview's block side (render_preview only).
    pass_no: vec4<u32>,
}

const VIEW_PERSPECTIVE: u32 = 0u;
const VIEW_PARALLEL: u32 = 1u;
const VIEW_HEMISPHERICAL: u32 = 2u;
const VIEW_ANGULAR: u32 = 3u;
const VIEW_PLANISPHERE: u32 = 4u;
const VIEW_CYLINDRICAL: u32 = 5u;

// Sun pixels' exact sun term, in per-pass order of work (all u32; f32 values bitcast):
// [0, count): (pixel, first record, records, 0), records of 2 vec4 from `camera.suns.y`:
// (first direction, directions, mirror plane + 1 or 0 for the sun straight through glass, the
// sun's distant-source index) and (radiance × coverage, 0); unit directions from `camera.suns.z`.
@group(0) @binding(7) var<uniform> camera: Camera;
@group(0) @binding(8) var<uniform> tile: Tile;
@group(0) @binding(9) var<storage, read_write> pass_rgb: array<vec4<f32>>;
@group(0) @binding(10) var<storage, read_write> sums: array<vec4<f32>>;
@group(0) @binding(11) var<storage, read> suns: array<vec4<u32>>;
@group(0) @binding(12) var<storage, read_write> overflows: atomic<u32>;
// The pass's sun landings for the sunlit patch (SunLandings::gpu_records; render_sample and
// render_preview only), present when tile.pass_no.z is 1.
@group(0) @binding(13) var<storage, read> landings: array<vec4<f32>>;

struct CameraRay {
    o: vec3<f32>,
    d: vec3<f32>,
    ok: bool,
}

// ViewFrame::ray at image coordinates x, y ∈ [0, 1] (y up): origin (scene frame) and unit
// direction; ok = false outside a fisheye's circle.
fn camera_ray(x0: f32, y0: f32) -> CameraRay {
    let x = x0 + camera.shift.x - 0.5;
    let y = y0 + camera.shift.y - 0.5;
    let vd = camera.vdir.xyz;
    let hv = camera.hvec.xyz;
    let vv = camera.vvec.xyz;
    let vo = camera.vp.w;
    var d: vec3<f32>;
    switch camera.size.z {
        case VIEW_PARALLEL: {
            return CameraRay(camera.vp.xyz + vo * vd + x * hv + y * vv, vd, true);
        }
        case VIEW_HEMISPHERICAL: {
            let z = 1.0 - x * x * camera.vvec.w - y * y * camera.shift.z;
            if (z < 0.0) {
                return CameraRay(vec3<f32>(0.0), vec3<f32>(0.0), false);
            }
            d = sqrt(z) * vd + x * hv + y * vv;
        }
        case VIEW_CYLINDRICAL: {
            let a = x * camera.vdir.w * (PI / 180.0);
            d = cos(a) * vd + sin(a) * hv + y * vv;
        }
        case VIEW_ANGULAR: {
            let xa = x * camera.vdir.w / 180.0;
            let ya = y * camera.hvec.w / 180.0;
            let r2 = xa * xa + ya * ya;
            if (r2 > 1.0) {
                return CameraRay(vec3<f32>(0.0), vec3<f32>(0.0), false);
            }
            let r = sqrt(r2);
            // sin(πr)/r is the CPU's √(1 − cos²(πr))/r without its cancellation in f32.
            var s = PI;
            if (r > 1e-6) {
                s = sin(PI * r) / r;
            }
            d = cos(PI * r) * vd + (xa * s) * hv + (ya * s) * vv;
        }
        case VIEW_PLANISPHERE: {
            let xp = x * sqrt(camera.vvec.w);
            let yp = y * sqrt(camera.shift.z);
            let r2 = xp * xp + yp * yp;
            let z = (1.0 - r2) / (1.0 + r2);
            d = z * vd + (xp * (1.0 + z)) * hv + (yp * (1.0 + z)) * vv;
        }
        default: {
            d = vd + x * hv + y * vv;
        }
    }
    return CameraRay(camera.vp.xyz + vo * d, normalize(d), true);
}

@compute @workgroup_size(8, 8)
fn render_sample(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    let i = tile.area.x + gid.x;
    let j = tile.area.y + gid.y;
    if (i >= tile.area.z || j >= tile.area.w) {
        return;
    }
    let w = camera.size.x;
    let h = camera.size.y;
    let pixel = j * w + i;
    var s = sampler_new(params.seed, pixel, tile.pass_no.x);
    let uv = next_2d(&s);
    // Camera::image_point: x right, y up, from the top row j.
    let x = (f32(i) + uv.x) / f32(w);
    let y = (f32(h - 1u - j) + (1.0 - uv.y)) / f32(h);
    let l = trace_image_point(x, y, &s);
    pass_rgb[pixel] = vec4<f32>(l, select(0.0, 1.0, overflowed));
}

// One radiance sample through image point (x, y): black outside the view and for a non-finite
// sample (never expected), as on the CPU.
fn trace_image_point(x: f32, y: f32, s: ptr<function, Sampler>) -> vec3<f32> {
    let ray = camera_ray(x, y);
    if (!ray.ok) {
        return vec3<f32>(0.0);
    }
    let l = radiance_sample(ray.o, ray.d, camera.size.w != 0u, s);
    if (!all(abs(l) < vec3<f32>(INF))) {
        return vec3<f32>(0.0);
    }
    return l;
}

// Renderer::pass_in_blocks: invocation (bx, by) of the tile traces the block whose first pixel
// is (i0, j0), keyed by that pixel, through a jittered point of the whole block (its clipped
// size at the picture's right and bottom edges, Camera::image_point with u·cols, v·rows), and
// copies the sample to the block's pixels. Blocks divide the tile side, so none straddles two
// tiles.
@compute @workgroup_size(8, 8)
fn render_preview(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    let block = tile.pass_no.y;
    let i0 = tile.area.x + gid.x * block;
    let j0 = tile.area.y + gid.y * block;
    if (i0 >= tile.area.z || j0 >= tile.area.w) {
        return;
    }
    let w = camera.size.x;
    let h = camera.size.y;
    let cols = min(block, w - i0);
    let rows = min(block, h - j0);
    var s = sampler_new(params.seed, j0 * w + i0, tile.pass_no.x);
    let uv = next_2d(&s);
    let x = (f32(i0) + uv.x * f32(cols)) / f32(w);
    let y = (f32(h - 1u - j0) + (1.0 - uv.y * f32(rows))) / f32(h);
    let l = trace_image_point(x, y, &s);
    let flag = select(0.0, 1.0, overflowed);
    for (var r = 0u; r < rows; r++) {
        for (var c = 0u; c < cols; c++) {
            pass_rgb[(j0 + r) * w + i0 + c] = vec4<f32>(l, flag);
        }
    }
}

// The suns' straight-through part and their images in plane mirrors, of each sun pixel:
// coverage × mean transmittance over SUN_RAYS_PER_PASS of its covered sub-pixel directions,
// chosen as the CPU renderer does.
const SUN_RAYS_PER_PASS: u32 = 4u;

@compute @workgroup_size(64)
fn render_suns(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    if (gid.x >= camera.suns.x) {
        return;
    }
    let entry = suns[gid.x];
    let pixel = entry.x;
    let origin = camera.vp.xyz;
    var add = vec3<f32>(0.0);
    for (var r = 0u; r < entry.z; r++) {
        let rec = camera.suns.y + 2u * (entry.y + r);
        let first = suns[rec].x;
        let n = suns[rec].y;
        let radiance = bitcast<vec3<f32>>(suns[rec + 1u].xyz);
        var t = vec3<f32>(0.0);
        for (var k = 0u; k < SUN_RAYS_PER_PASS; k++) {
            // ((pass·4 + k)·7919 + pixel) mod n, in u32 without overflow (n ≤ 128²) for every
            // pass number (a session's preview and refinement passes are ≥ 2³⁰).
            let a = ((tile.pass_no.x % n) * SUN_RAYS_PER_PASS + k) % n;
            let idx = (a * (7919u % n) + pixel % n) % n;
            let dir = bitcast<vec3<f32>>(suns[camera.suns.z + first + idx].xyz);
            // Seen straight or as its image in a mirror, the last leg traced at one call site.
            var leg = SunLeg(origin, dir, vec3<f32>(1.0));
            if (suns[rec].z != 0u) {
                leg = mirror_sun_leg(origin, dir, suns[rec].w, suns[rec].z - 1u);
            }
            if (max3(leg.t) > 0.0) {
                t += leg.t * glass_transmittance(leg.origin, leg.dir);
            }
        }
        add += radiance * t / f32(SUN_RAYS_PER_PASS);
    }
    let px = pass_rgb[pixel];
    pass_rgb[pixel] = vec4<f32>(px.xyz + add, max(px.w, select(0.0, 1.0, overflowed)));
}

// sums[2p]: Σ (RGB radiance, luminance²); sums[2p + 1]: the Kahan compensation of those.
// `overflows` counts samples whose traversal overflowed its stack (the host refuses such an
// image).
@compute @workgroup_size(8, 8)
fn render_accumulate(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = tile.area.x + gid.x;
    let j = tile.area.y + gid.y;
    if (i >= tile.area.z || j >= tile.area.w) {
        return;
    }
    let pixel = j * camera.size.x + i;
    let p = pass_rgb[pixel];
    if (p.w != 0.0) {
        atomicAdd(&overflows, 1u);
    }
    let lum = 179.0 * bright(p.xyz);
    let y = vec4<f32>(p.xyz, lum * lum) - sums[2u * pixel + 1u];
    let sum = sums[2u * pixel];
    let t = sum + y;
    sums[2u * pixel + 1u] = (t - sum) - y;
    sums[2u * pixel] = t;
}

// The integrator's sky terms are already in the path's sum: nothing to tally here.
fn sky_record(dir: vec3<f32>, contribution: vec3<f32>, direct: bool) {}

// The integrator's hooks for a pass's set of sun landings (see `landings`).
fn pass_landings_on() -> bool {
    return tile.pass_no.z != 0u;
}

fn landing_record(i: u32) -> vec4<f32> {
    return landings[i];
}
