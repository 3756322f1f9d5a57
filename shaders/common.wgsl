// common.wgsl: the scene as the kernels read it (written by src/gpu/scene.rs; the Rust records
// there are the authority on layout) and the bindings every stage shares.
//
// Layout of the two-level BVH:
// - `nodes`: the obvhs CWBVH nodes (80 bytes = 20 words each, exactly as obvhs stores them) of
//   every bottom level, one after the other, then the top level's nodes, then the top level's
//   primitive indices (instance of each top-level leaf slot). Node indices inside a bottom level
//   are relative to its instance's `info.x`.
// - `tris`: per leaf slot of every bottom level (in leaf order, so a leaf's slot indexes it
//   directly) three vec4: v0 (w = mesh id as an exact f32), e1 = v1 − v0, e2 = v2 − v0.
// - `instances`: scene-to-local affine rows, normal-matrix rows, scene-frame bounds, and
//   (node offset, triangle offset, translation-only flag, 0).
// - `meshes`: per scene mesh, material index (bits 0–29), flat (bit 30), portal (bit 31).

struct Params {
    seed: u32,
    n_instances: u32,
    tlas_root: u32,
    tlas_prims: u32,
    n_distant: u32,
    distant_off: u32,
    sky_off: u32,
    n_portals: u32,
    portal_off: u32,
    n_lights: u32,
    light_off: u32,
    max_depth: u32,
    max_diffuse: u32,
    flags: u32,
    deep_bounces: u32,
    n_sky: u32,
    specular_threshold: f32,
    min_weight: f32,
    deep_survival: f32,
    portal_area: f32,
    portal_fraction: f32,
    indirect_portal_fraction: f32,
    sky_total: f32,
    light_total: f32,
    // Planar mirror planes (virtual sun sources, rtrace -dr 1) and their first vec4 in `tables`.
    n_mirrors: u32,
    mirror_off: u32,
    // Last diffuse depth at which the sunlit-patch strategy runs (0 = primary surfaces only).
    patch_depth: u32,
    // Padding to a multiple of 16 bytes.
    pad: u32,
}

const FLAG_PORTALS: u32 = 1u;
const FLAG_DIRECT_ONLY: u32 = 2u;
const FLAG_SKY_MIXTURE: u32 = 4u;
// Daylight coefficients: unit sky everywhere, tallied per patch by the stage (integrator.wgsl).
const FLAG_SKY_TALLY: u32 = 8u;
// The scene has antimatter: rays carry clip sets and shadow rays meet surfaces in order (clip.wgsl).
const FLAG_CLIP: u32 = 16u;
// The sunlit-patch strategy may run (Tracer::patch_possible, decided on the host: portals the
// settings use, no antimatter, -ab above 0, not direct-only; a direct-only pass also sets
// FLAG_DIRECT_ONLY on top).
const FLAG_SUNLIT_PATCH: u32 = 32u;

struct Instance {
    to_local: array<vec4<f32>, 3>,
    normal_rows: array<vec4<f32>, 3>,
    lo: vec4<f32>,
    hi: vec4<f32>,
    info: vec4<u32>,
}

// kind: 0 plastic, 1 metal, 2 trans, 3 glass, 4 mirror, 5 light, 6 glow, 7 illum, 8 antimatter.
// color: rgb (colour, glass transmissivity, mirror colour or emitted radiance), w = spec.
// p: rough, trans, tspec, glass index; for a mirror or an illum: how other rays pass it (x: 0 the
// mirror itself, 1 nothing (`void`), 2 the material whose index is y, exact f32 values).
// Patterns: head.y of them (at most 2), kinds in head.z and head.w (1 skybr, 2 perezlum,
// 3 evaluates to 0), 12 arguments each in pat[3k..3k+3].
// clip (antimatter, clip.wgsl): x the material's clip slot bit (0 when no antimatter lists it);
// for an antimatter material y the slots it lists and z its cut-face material + 1 (0: `void`,
// never a cut face).
struct Material {
    head: vec4<u32>,
    color: vec4<f32>,
    p: vec4<f32>,
    pat: array<vec4<f32>, 6>,
    clip: vec4<u32>,
}

const M_PLASTIC: u32 = 0u;
const M_METAL: u32 = 1u;
const M_TRANS: u32 = 2u;
const M_GLASS: u32 = 3u;
const M_MIRROR: u32 = 4u;
const M_LIGHT: u32 = 5u;
const M_GLOW: u32 = 6u;
const M_ILLUM: u32 = 7u;
const M_ANTIMATTER: u32 = 8u;

const ALT_NONE: u32 = 0u;
const ALT_VOID: u32 = 1u;
const ALT_MATERIAL: u32 = 2u;

fn mat_kind(m: u32) -> u32 {
    return materials[m].head.x;
}

// A mirror's or an illum's alternate (ALT_*) and its material.
fn alt_mode(m: u32) -> u32 {
    return u32(materials[m].p.x);
}

fn alt_material(m: u32) -> u32 {
    return u32(materials[m].p.y);
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> nodes: array<u32>;
@group(0) @binding(2) var<storage, read> tris: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> instances: array<Instance>;
@group(0) @binding(4) var<storage, read> meshes: array<u32>;
@group(0) @binding(5) var<storage, read> materials: array<Material>;
// Sources: distant sources (3 vec4 each: dir + solid angle; cos_half, is_light, material index,
// 0 (exact f32 values); sun radiance), the sky's cumulative distribution (4 per vec4), portal
// triangles (4 vec4: v0, v1, v2 with w = cdf, unit normal), light triangles (5 vec4: v0 +
// material index, v1 + 1 for an illum (0 for a light), v2, normal + area, radiance + cdf),
// and mirror planes (3 vec4: unit front normal + offset n·x of the plane's points; bounds' low
// corner + the aperture test's padding; bounds' high corner + 0), at the offsets in `params`.
@group(0) @binding(6) var<storage, read> tables: array<vec4<f32>>;
