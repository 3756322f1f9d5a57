// sampler_check.wgsl (stage, tests only): the first draws of the sample sequence for
// (seed, key, index), so that a test can compare them with the CPU engine's Sampler.

@group(0) @binding(0) var<storage, read> keys: array<vec4<u32>>;
@group(0) @binding(1) var<storage, read_write> draws: array<vec4<f32>>;

@compute @workgroup_size(64)
fn sampler_check(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= arrayLength(&keys)) {
        return;
    }
    let k = keys[id.x];
    var s = sampler_new(k.x, k.y, k.z);
    let a = next_2d(&s);
    let b = next_1d(&s);
    let c = next_1d(&s);
    draws[2u * id.x] = vec4<f32>(a, b, c);
    for (var i = 0u; i < 12u; i++) {
        next_2d(&s);
    }
    let d = next_2d(&s);
    draws[2u * id.x + 1u] = vec4<f32>(d, next_1d(&s), 0.0);
}
