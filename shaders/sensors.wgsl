// sensors.wgsl (stage): rtrace -I irradiance at sensors. One workgroup takes one chunk (a
// sensor and up to 64 consecutive sample indices); each invocation traces one path with the
// CPU engine's sampler for (seed, sensor, sample index), and the workgroup writes its sums
// (RGB, lux, lux²) for the host to accumulate in f64.

struct Chunks {
    // x: index of this dispatch's first chunk in `sums`.
    base: vec4<u32>,
    // (sensor, first sample index, sample count, 0)
    items: array<vec4<u32>, 4095>,
}

@group(0) @binding(7) var<storage, read> sensors: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> sums: array<vec4<f32>>;
@group(0) @binding(9) var<uniform> chunks: Chunks;

var<workgroup> part_rgb_lux: array<vec4<f32>, 64>;
var<workgroup> part_sq: array<vec2<f32>, 64>;

@compute @workgroup_size(64)
fn sensor_irradiance(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    let item = chunks.items[wg.x];
    var e = vec3<f32>(0.0);
    var lux = 0.0;
    if (li < item.z) {
        var s = sampler_new(params.seed, item.x, item.y + li);
        let p = sensors[2u * item.x].xyz;
        let n = sensors[2u * item.x + 1u].xyz;
        e = irradiance_sample(p, n, &s);
        lux = 179.0 * bright(e);
        // Never let one bad sample poison the mean (it counts as zero, as on the CPU).
        if (!(abs(lux) < INF)) {
            e = vec3<f32>(0.0);
            lux = 0.0;
        }
    }
    part_rgb_lux[li] = vec4<f32>(e, lux);
    part_sq[li] = vec2<f32>(lux * lux, select(0.0, 1.0, overflowed));
    workgroupBarrier();
    if (li == 0u) {
        var a = vec4<f32>(0.0);
        var b = vec2<f32>(0.0);
        for (var k = 0u; k < 64u; k++) {
            a += part_rgb_lux[k];
            b += part_sq[k];
        }
        let at = 2u * (chunks.base.x + wg.x);
        sums[at] = a;
        sums[at + 1u] = vec4<f32>(b.x, b.y, 0.0, 0.0);
    }
}

// The integrator's sky terms are already in the path's sum: nothing to tally here.
fn sky_record(dir: vec3<f32>, contribution: vec3<f32>, direct: bool) {}

// No per-pass set of sun landings here: the sunlit patch traces a landing per vertex.
fn pass_landings_on() -> bool {
    return false;
}

fn landing_record(i: u32) -> vec4<f32> {
    return vec4<f32>(0.0);
}
