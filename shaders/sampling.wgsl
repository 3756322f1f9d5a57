// sampling.wgsl: direction and area sampling (src/trace/sampling.rs).

const PI: f32 = 3.14159265358979;
const FTINY: f32 = 1e-6;
const INF: f32 = 3.0e38;

fn basis_u(n: vec3<f32>) -> vec3<f32> {
    let sign = select(1.0, -1.0, (bitcast<u32>(n.z) >> 31u) != 0u);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
}

fn basis_v(n: vec3<f32>) -> vec3<f32> {
    let sign = select(1.0, -1.0, (bitcast<u32>(n.z) >> 31u) != 0u);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return vec3<f32>(b, sign + n.y * n.y * a, -n.y);
}

fn square_to_disk(u: vec2<f32>) -> vec2<f32> {
    let a = 2.0 * u.x - 1.0;
    let b = 2.0 * u.y - 1.0;
    if (a == 0.0 && b == 0.0) {
        return vec2<f32>(0.0, 0.0);
    }
    var r: f32;
    var phi: f32;
    if (a * a > b * b) {
        r = a;
        phi = (PI / 4.0) * (b / a);
    } else {
        r = b;
        phi = PI / 2.0 - (PI / 4.0) * (a / b);
    }
    return vec2<f32>(r * cos(phi), r * sin(phi));
}

fn cosine_hemisphere(n: vec3<f32>, u: vec2<f32>) -> vec3<f32> {
    let d = square_to_disk(u);
    let z = sqrt(max(1.0 - d.x * d.x - d.y * d.y, 0.0));
    return normalize(basis_u(n) * d.x + basis_v(n) * d.y + n * z);
}

fn uniform_cone(axis: vec3<f32>, cos_max: f32, u: vec2<f32>) -> vec3<f32> {
    let cos_t = 1.0 - u.x * (1.0 - cos_max);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let phi = 2.0 * PI * u.y;
    return normalize(basis_u(axis) * (sin_t * cos(phi)) + basis_v(axis) * (sin_t * sin(phi)) + axis * cos_t);
}

fn triangle_point(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, u1: f32, u2: f32) -> vec3<f32> {
    let s = sqrt(u1);
    return a * (1.0 - s) + b * (s * (1.0 - u2)) + c * (s * u2);
}

fn bright(c: vec3<f32>) -> f32 {
    return 0.265074126 * c.x + 0.670114631 * c.y + 0.064811243 * c.z;
}

fn max3(c: vec3<f32>) -> f32 {
    return max(c.x, max(c.y, c.z));
}

fn reflect_dir(d: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return d - n * (2.0 * dot(d, n));
}

// Wächter & Binder's offset of a point off a surface (accel::offset_point).
fn offset_point(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let off = vec3<i32>(n * 256.0);
    var out: vec3<f32>;
    for (var k = 0u; k < 3u; k++) {
        if (abs(p[k]) < 1.0 / 32.0) {
            out[k] = p[k] + (1.0 / 65536.0) * n[k];
        } else {
            let bits = bitcast<i32>(p[k]);
            out[k] = bitcast<f32>(select(bits + off[k], bits - off[k], p[k] < 0.0));
        }
    }
    return out;
}
