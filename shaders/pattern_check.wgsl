// pattern_check.wgsl (stage, tests only): `.cal` patterns already written into the source
// tables (binding 6), evaluated for given rays, so that a test can compare the interpreter with
// the CPU engine's evaluation. Per ray three vec4: (dir, dist), (point, 0), (normal, pattern
// base).

@group(0) @binding(7) var<storage, read> check_rays: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> check_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn pattern_check(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    pattern_lane(li);
    if (id.x >= arrayLength(&check_out)) {
        return;
    }
    let a = check_rays[3u * id.x];
    let b = check_rays[3u * id.x + 1u];
    let c = check_rays[3u * id.x + 2u];
    check_out[id.x] = vec4<f32>(cal_pattern(u32(c.w), a.xyz, b.xyz, c.xyz, a.w), 0.0);
}
