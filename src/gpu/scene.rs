//! A prepared scene flattened into the records the kernels read (layout documented in
//! `shaders/common.wgsl`; these structs are its authority). Building the records needs no GPU,
//! so their layout is unit-tested on any machine.

use super::pattern::PatternTables;
use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::material::{IllumAlternate, Material, MirrorAlternate, NormalKind};
use crate::scene::Pattern;
use crate::sky::SkyFunction;
use crate::sky::skyfunc::{check_perezlum_args, check_skybright_args};
use crate::trace::{PreparedScene, TraceSettings};
use bytemuck::{Pod, Zeroable};

/// The kernels' uniform parameters (`Params` in common.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Params {
    pub seed: u32,
    pub n_instances: u32,
    pub tlas_root: u32,
    pub tlas_prims: u32,
    pub n_distant: u32,
    pub distant_off: u32,
    pub sky_off: u32,
    pub n_portals: u32,
    pub portal_off: u32,
    pub n_lights: u32,
    pub light_off: u32,
    pub max_depth: u32,
    pub max_diffuse: u32,
    pub flags: u32,
    pub deep_bounces: u32,
    pub n_sky: u32,
    pub specular_threshold: f32,
    pub min_weight: f32,
    pub deep_survival: f32,
    pub portal_area: f32,
    pub portal_fraction: f32,
    pub indirect_portal_fraction: f32,
    pub sky_total: f32,
    pub light_total: f32,
    /// Mirror planes with virtual sun sources (`PreparedScene::mirrors`) and their first vec4 in
    /// the source tables.
    pub n_mirrors: u32,
    pub mirror_off: u32,
    /// Last diffuse depth at which the sunlit-patch strategy runs (`TraceSettings::sunlit_patch_depth`).
    pub patch_depth: u32,
    /// Padding to a multiple of 16 bytes.
    pub pad: u32,
}

pub const FLAG_PORTALS: u32 = 1;
pub const FLAG_DIRECT_ONLY: u32 = 2;
pub const FLAG_SKY_MIXTURE: u32 = 4;
/// Daylight coefficients: unit sky, sky terms tallied per patch (`FLAG_SKY_TALLY` in common.wgsl).
pub const FLAG_SKY_TALLY: u32 = 8;
/// The scene has antimatter: rays carry clip sets, shadow rays meet surfaces in order.
pub const FLAG_CLIP: u32 = 16;
/// The sunlit-patch strategy may run (`Tracer::patch_possible`; a direct-only pass turns it off).
pub const FLAG_SUNLIT_PATCH: u32 = 32;

/// `Instance` in common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct InstanceRecord {
    pub to_local: [[f32; 4]; 3],
    pub normal_rows: [[f32; 4]; 3],
    pub lo: [f32; 4],
    pub hi: [f32; 4],
    /// Node offset, triangle offset, translation-only flag, node count.
    pub info: [u32; 4],
}

/// `Material` in common.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct MaterialRecord {
    pub head: [u32; 4],
    pub color: [f32; 4],
    pub p: [f32; 4],
    pub pat: [[f32; 4]; 6],
    /// Antimatter (clip.wgsl): the material's clip slot bit; for antimatter, the slots it lists
    /// and its cut-face material + 1 (0: `void`); 0.
    pub clip: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<Params>() == 112);
const _: () = assert!(std::mem::size_of::<InstanceRecord>() == 144);
const _: () = assert!(std::mem::size_of::<MaterialRecord>() == 160);
const _: () = assert!(std::mem::size_of::<obvhs::cwbvh::node::CwBvhNode>() == 80);

/// Everything the kernels read about a scene, ready to upload.
pub struct SceneRecords {
    pub params: Params,
    /// CWBVH nodes (20 words each) of every bottom level, then the top level's nodes and its
    /// primitive indices.
    pub nodes: Vec<u32>,
    pub tris: Vec<[f32; 4]>,
    pub instances: Vec<InstanceRecord>,
    pub meshes: Vec<u32>,
    pub materials: Vec<MaterialRecord>,
    pub tables: Vec<[f32; 4]>,
}

impl SceneRecords {
    /// The path-tracing stages' variant these records need.
    pub fn specialization(&self) -> super::shaders::Specialization {
        let cal = |kind: u32| kind == PATTERN_CAL;
        super::shaders::Specialization {
            cal_patterns: self
                .materials
                .iter()
                .any(|m| (m.head[1] > 0 && cal(m.head[2])) || (m.head[1] > 1 && cal(m.head[3]))),
        }
    }

    /// The storage buffers every stage binds at 1–6: BVH nodes, triangles, instances, meshes,
    /// materials, source tables (binding 0 holds the parameters, which stages adjust).
    pub fn upload_buffers(&self, gpu: &super::context::Gpu) -> Result<[wgpu::Buffer; 6]> {
        Ok([
            gpu.storage("the BVH nodes", bytemuck::cast_slice(&self.nodes))?,
            gpu.storage("the triangles", bytemuck::cast_slice(&self.tris))?,
            gpu.storage("the instances", bytemuck::cast_slice(&self.instances))?,
            gpu.storage("the meshes", bytemuck::cast_slice(&self.meshes))?,
            gpu.storage("the materials", bytemuck::cast_slice(&self.materials))?,
            gpu.storage("the source tables", bytemuck::cast_slice(&self.tables))?,
        ])
    }
}

/// Mesh and material ids travel as exact f32 values.
const MAX_EXACT: usize = 1 << 24;

fn v4(v: glam::Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

/// Pattern kinds in a material record (`eval_pattern` in materials.wgsl).
const PATTERN_SKYBRIGHT: u32 = 1;
const PATTERN_PEREZLUM: u32 = 2;
const PATTERN_ZERO: u32 = 3;
/// A `.cal` or data pattern: its base in the source tables in the first argument.
const PATTERN_CAL: u32 = 4;

fn pattern_record(
    p: &Pattern,
    who: &str,
    tables: &mut Vec<[f32; 4]>,
    cal: &mut PatternTables,
) -> Result<(u32, [f32; 12])> {
    let f = match p {
        Pattern::Sky(f) => f,
        Pattern::Cal(c) => {
            let base = cal.push(c, tables, who)?;
            let mut a = [0.0f32; 12];
            a[0] = base as f32;
            return Ok((PATTERN_CAL, a));
        }
    };
    let (kind, args, ok) = match f {
        SkyFunction::SkyBright { args } => (PATTERN_SKYBRIGHT, args, check_skybright_args(args).is_ok()),
        SkyFunction::PerezLum { args } => (PATTERN_PEREZLUM, args, check_perezlum_args(args).is_ok()),
    };
    if args.len() > 12 {
        return Err(Error::unsupported(format!("{who}: a pattern with {} arguments on the GPU engine", args.len())));
    }
    let mut a = [0.0f32; 12];
    for (k, v) in args.iter().enumerate() {
        a[k] = *v as f32;
    }
    // A function with bad arguments evaluates to 0, as on the CPU.
    Ok((if ok { kind } else { PATTERN_ZERO }, a))
}

/// How a mirror or an illum passes other rays on (`p.x` of its record; the alternate's material
/// index in `p.y`): MirrorAlternate / IllumAlternate.
const ALT_NONE: f32 = 0.0;
const ALT_VOID: f32 = 1.0;
const ALT_MATERIAL: f32 = 2.0;

/// The material records; `.cal` and data patterns are written into `tables`.
fn material_records(scene: &PreparedScene, tables: &mut Vec<[f32; 4]>) -> Result<Vec<MaterialRecord>> {
    let mut out = Vec::with_capacity(scene.materials.len());
    let mut cal = PatternTables::default();
    for m in &scene.materials {
        let who = format!("material '{}' ({})", m.name, m.origin);
        let mut r = MaterialRecord::default();
        match &m.material {
            Material::Normal(n) => {
                r.head[0] = match n.kind {
                    NormalKind::Plastic => 0,
                    NormalKind::Metal => 1,
                    NormalKind::Trans => 2,
                };
                r.color = v4(n.color, n.spec);
                r.p = [n.rough, n.trans, n.tspec, 0.0];
            }
            Material::Glass(g) => {
                r.head[0] = 3;
                r.color = v4(g.transmissivity, 0.0);
                r.p = [0.0, 0.0, 0.0, g.index];
            }
            Material::Mirror(mi) => {
                r.head[0] = 4;
                r.color = v4(mi.color, 0.0);
                r.p[..2].copy_from_slice(&match mi.alternate {
                    MirrorAlternate::None => [ALT_NONE, 0.0],
                    MirrorAlternate::Void => [ALT_VOID, 0.0],
                    MirrorAlternate::Material(alt) => [ALT_MATERIAL, alt as f32],
                });
            }
            Material::Light(l) => {
                r.head[0] = 5;
                r.color = v4(l.radiance, 0.0);
            }
            Material::Glow(g) => {
                r.head[0] = 6;
                r.color = v4(g.radiance, 0.0);
            }
            Material::Illum(il) => {
                r.head[0] = 7;
                r.color = v4(il.radiance, 0.0);
                r.p[..2].copy_from_slice(&match il.alternate {
                    IllumAlternate::Void => [ALT_VOID, 0.0],
                    IllumAlternate::Material(alt) => [ALT_MATERIAL, alt as f32],
                });
            }
            // Its rules are the clip table's, written below.
            Material::Antimatter(_) => r.head[0] = 8,
        }
        if let Some(table) = &scene.clip {
            let id = out.len() as u32;
            r.clip[0] = table.slot_bit(id) as u32;
            if let Some((mask, shade)) = table.antimatter(id) {
                r.clip[1] = mask as u32;
                r.clip[2] = shade.map_or(0, |m| m + 1);
            }
        }
        if m.patterns.len() > 2 {
            return Err(Error::unsupported(format!(
                "{who}: {} patterns in its modifier chain; the GPU engine takes at most 2",
                m.patterns.len()
            )));
        }
        r.head[1] = m.patterns.len() as u32;
        for (k, p) in m.patterns.iter().enumerate() {
            let (kind, args) = pattern_record(p, &who, tables, &mut cal)?;
            r.head[2 + k] = kind;
            for j in 0..3 {
                r.pat[3 * k + j] = [args[4 * j], args[4 * j + 1], args[4 * j + 2], args[4 * j + 3]];
            }
        }
        out.push(r);
    }
    Ok(out)
}

fn rows(m: glam::Mat3A, t: glam::Vec3A) -> [[f32; 4]; 3] {
    [
        [m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x],
        [m.x_axis.y, m.y_axis.y, m.z_axis.y, t.y],
        [m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z],
    ]
}

fn push_nodes(nodes: &mut Vec<u32>, bvh: &obvhs::cwbvh::CwBvh) {
    nodes.extend_from_slice(bytemuck::cast_slice(&bvh.nodes));
}

fn geometry(accel: &Accel, rec: &mut SceneRecords) -> Result<()> {
    let mut node_offsets = Vec::new();
    let mut tri_offsets = Vec::new();
    for b in &accel.blas {
        node_offsets.push((rec.nodes.len() / 20) as u32);
        tri_offsets.push((rec.tris.len() / 3) as u32);
        push_nodes(&mut rec.nodes, &b.bvh);
        for (t, &mesh) in b.triangles.iter().zip(&b.mesh_of_slot) {
            if mesh as usize >= MAX_EXACT {
                return Err(Error::unsupported(format!("mesh {mesh}: more than {MAX_EXACT} meshes on the GPU engine")));
            }
            rec.tris.push(v4(t.v0.into(), mesh as f32));
            rec.tris.push(v4(t.e1.into(), 0.0));
            rec.tris.push(v4(t.e2.into(), 0.0));
        }
    }
    for inst in &accel.instances {
        let b = inst.blas as usize;
        let n = inst.normal_matrix;
        rec.instances.push(InstanceRecord {
            to_local: rows(inst.to_local.matrix3, inst.to_local.translation),
            normal_rows: rows(n, glam::Vec3A::ZERO),
            lo: v4(inst.bounds.min.into(), 0.0),
            hi: v4(inst.bounds.max.into(), 0.0),
            info: [node_offsets[b], tri_offsets[b], inst.translation_only as u32, accel.blas[b].bvh.nodes.len() as u32],
        });
    }
    rec.params.n_instances = accel.instances.len() as u32;
    rec.params.tlas_root = (rec.nodes.len() / 20) as u32;
    push_nodes(&mut rec.nodes, &accel.tlas);
    rec.params.tlas_prims = rec.nodes.len() as u32;
    rec.nodes.extend_from_slice(&accel.tlas.primitive_indices);
    Ok(())
}

/// Flatten `scene` for the kernels, with the tracer settings that the parameters carry.
pub fn build(scene: &PreparedScene, settings: &TraceSettings, seed: u32) -> Result<SceneRecords> {
    // Material indices travel as exact f32 values (distant sources, lights, alternates) and in
    // 30 bits of a mesh word.
    if scene.materials.len() > MAX_EXACT {
        return Err(Error::unsupported(format!(
            "{} materials: the GPU engine takes at most {MAX_EXACT}",
            scene.materials.len()
        )));
    }
    let mut rec = SceneRecords {
        params: Params::default(),
        nodes: Vec::new(),
        tris: Vec::new(),
        instances: Vec::new(),
        meshes: Vec::new(),
        materials: Vec::new(),
        tables: Vec::new(),
    };
    rec.materials = material_records(scene, &mut rec.tables)?;
    geometry(&scene.accel, &mut rec)?;
    let portals = scene.portals.as_ref();
    rec.meshes = (0..scene.accel.mesh_material.len())
        .map(|i| {
            let portal = scene.portals.as_ref().is_some_and(|p| p.is_portal[i]);
            (scene.accel.mesh_material[i] & 0x3fff_ffff)
                | ((scene.accel.mesh_flat[i] as u32) << 30)
                | ((portal as u32) << 31)
        })
        .collect();
    let p = &mut rec.params;
    p.seed = seed;
    // Distant sources.
    p.distant_off = rec.tables.len() as u32;
    p.n_distant = scene.env.distant.len() as u32;
    for d in &scene.env.distant {
        rec.tables.push(v4(d.dir, d.solid_angle));
        rec.tables.push([d.cos_half, d.is_light as u32 as f32, d.material as f32, 0.0]);
        let sun = if d.is_light { scene.env.emitted(d, d.dir) } else { glam::Vec3::ZERO };
        rec.tables.push(v4(sun, 0.0));
    }
    // Sky distribution.
    p.sky_off = rec.tables.len() as u32;
    if let Some(sky) = &scene.sky {
        let cdf = sky.cdf_values();
        p.n_sky = cdf.len() as u32;
        p.sky_total = *cdf.last().unwrap_or(&0.0);
        p.flags |= FLAG_SKY_MIXTURE;
        for c in cdf.chunks(4) {
            let mut v = [0.0; 4];
            v[..c.len()].copy_from_slice(c);
            rec.tables.push(v);
        }
    }
    // Portals: the table whenever the scene has them (the sunlit patch samples it); sky and
    // indirect sampling through them (FLAG_PORTALS, the CPU engine's fractions) only when the
    // settings use them.
    p.portal_off = rec.tables.len() as u32;
    if let Some(portals) = portals {
        for (t, n, c) in portals.triangles() {
            rec.tables.push(v4(t[0], c));
            rec.tables.push(v4(t[1], 0.0));
            rec.tables.push(v4(t[2], 0.0));
            rec.tables.push(v4(n, 0.0));
            p.n_portals += 1;
        }
        p.portal_area = portals.total_area;
        if settings.use_portals {
            p.portal_fraction = 0.6;
            p.indirect_portal_fraction = 0.1;
            p.flags |= FLAG_PORTALS;
        }
    }
    // Light surfaces.
    p.light_off = rec.tables.len() as u32;
    if let Some(lights) = &scene.lights {
        for (t, c) in lights.triangles() {
            rec.tables.push(v4(t.v[0], t.material as f32));
            rec.tables.push(v4(t.v[1], t.illum as u32 as f32));
            rec.tables.push(v4(t.v[2], 0.0));
            rec.tables.push(v4(t.normal, t.area));
            rec.tables.push(v4(t.radiance, c));
            p.n_lights += 1;
            p.light_total = c;
        }
    }
    // Mirror planes (at most MAX_MIRROR_PLANES, as the CPU engine keeps them): the virtual
    // sources of every sun, in the CPU engine's order.
    p.mirror_off = rec.tables.len() as u32;
    p.n_mirrors = scene.mirrors.len() as u32;
    for m in &scene.mirrors {
        rec.tables.push(v4(m.normal, m.offset));
        // MirrorPlane::aperture_hit's padding of the bounds, in f32 as there.
        let pad = 1e-3 * (1.0 + (m.hi - m.lo).max_element());
        rec.tables.push(v4(m.lo, pad));
        rec.tables.push(v4(m.hi, 0.0));
    }
    if scene.clip.is_some() {
        p.flags |= FLAG_CLIP;
    }
    // Tracer::patch_possible (with or without `use_portals`, as on the CPU).
    if portals.is_some() && scene.clip.is_none() && !settings.direct_only && settings.max_diffuse_bounces > 0 {
        p.flags |= FLAG_SUNLIT_PATCH;
    }
    p.patch_depth = settings.sunlit_patch_depth;
    // Settings.
    p.max_depth = settings.max_depth;
    p.max_diffuse = settings.max_diffuse_bounces;
    p.deep_bounces = settings.deep_bounces;
    p.deep_survival = settings.deep_survival;
    p.specular_threshold = settings.specular_threshold;
    p.min_weight = settings.min_weight;
    if settings.direct_only {
        p.flags |= FLAG_DIRECT_ONLY;
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn records_of_a_small_room() {
        let text = "void plastic wall 0 0 5 .5 .5 .5 0 0\n\
                    void glass pane 0 0 3 .9 .9 .9\n\
                    wall polygon floor 0 0 12 0 0 0  4 0 0  4 4 0  0 4 0\n\
                    pane polygon win 0 0 12 0 0 1  0 4 1  0 4 2  0 0 2\n\
                    void glow skyglow 0 0 4 1 1 1 0\n\
                    skyglow source sky 0 0 4 0 0 1 180\n";
        let mut scene = Scene::new();
        crate::scene::rad::load_rad_text(&mut scene, text, "room.rad").unwrap();
        let prepared = PreparedScene::new(&scene);
        let rec = build(&prepared, &TraceSettings::default(), 7).unwrap();
        // Whole 80-byte nodes (20 words) first, then the TLAS's primitive list.
        assert_eq!(rec.params.tlas_prims as usize % 20, 0);
        assert_eq!(rec.nodes.len() - rec.params.tlas_prims as usize, prepared.accel.tlas.primitive_indices.len());
        assert_eq!(rec.tris.len(), 3 * 4, "two quads, two triangles each");
        assert_eq!(rec.params.n_portals, 2);
        assert_eq!(rec.params.n_distant, 1);
        assert_eq!(rec.params.n_sky, 8192);
        assert_eq!(rec.materials[1].head[0], 3);
        assert!((rec.params.portal_area - 4.0).abs() < 1e-5);
        // Every triangle's mesh id is a real mesh.
        assert!(rec.tris.chunks(3).all(|t| (t[0][3] as usize) < rec.meshes.len()));
        // The sunlit patch may run (portals), to the settings' depth; not where the CPU's would not.
        assert_eq!(rec.params.flags & FLAG_SUNLIT_PATCH, FLAG_SUNLIT_PATCH);
        assert_eq!(rec.params.patch_depth, TraceSettings::default().sunlit_patch_depth);
        // Without `use_portals`: no sampling through them, but the table stays for the patch.
        let no_portals =
            build(&prepared, &TraceSettings { use_portals: false, ..TraceSettings::default() }, 7).unwrap();
        assert_eq!(no_portals.params.flags & (FLAG_PORTALS | FLAG_SUNLIT_PATCH), FLAG_SUNLIT_PATCH);
        assert_eq!((no_portals.params.n_portals, no_portals.params.portal_fraction), (2, 0.0));
        for settings in [
            TraceSettings { direct_only: true, ..TraceSettings::default() },
            TraceSettings { max_diffuse_bounces: 0, ..TraceSettings::default() },
        ] {
            assert_eq!(build(&prepared, &settings, 7).unwrap().params.flags & FLAG_SUNLIT_PATCH, 0, "{settings:?}");
        }
    }

    #[test]
    fn illum_light_and_antimatter_records() {
        let text = "void plastic wall 0 0 5 .5 .5 .5 0 0\nvoid glass pane 0 0 3 .9 .9 .9\n\
                    void illum win 1 pane 0 3 10 20 30\n\
                    wall polygon floor 0 0 12 0 0 0  4 0 0  4 4 0  0 4 0\n\
                    win polygon w 0 0 12 0 0 1  0 4 1  0 4 2  0 0 2\n";
        let mut scene = Scene::new();
        crate::scene::rad::load_rad_text(&mut scene, text, "illum.rad").unwrap();
        let prepared = PreparedScene::new(&scene);
        let rec = build(&prepared, &TraceSettings::default(), 7).unwrap();
        let id = |name: &str| scene.materials.iter().position(|m| m.name == name).unwrap();
        let (pane, win) = (id("pane"), id("win"));
        // The illum: radiance, and its glass alternate.
        assert_eq!(rec.materials[win].head[0], 7);
        assert_eq!(rec.materials[win].color[..3], [10.0, 20.0, 30.0]);
        assert_eq!(rec.materials[win].p[..2], [2.0, pane as f32]);
        // Its two triangles are light triangles that carry the material and the illum flag.
        assert_eq!(rec.params.n_lights, 2);
        let l = rec.params.light_off as usize;
        assert_eq!((rec.tables[l][3], rec.tables[l + 1][3]), (win as f32, 1.0));
        // Antimatter: the clip flag, its kind, the slots it lists and its cut-face material.
        let mut scene = Scene::new();
        let text =
            format!("{text}void antimatter hole 1 wall 0 0\nhole polygon h 0 0 12 1 1 -1  2 1 -1  2 2 -1  1 2 -1\n");
        crate::scene::rad::load_rad_text(&mut scene, &text, "hole.rad").unwrap();
        let rec = build(&PreparedScene::new(&scene), &TraceSettings::default(), 7).unwrap();
        assert_eq!(rec.params.flags & FLAG_CLIP, FLAG_CLIP);
        let (wall, hole) = (id("wall"), scene.materials.iter().position(|m| m.name == "hole").unwrap());
        assert_eq!(rec.materials[hole].head[0], 8);
        assert_eq!(rec.materials[wall].clip, [1, 0, 0, 0], "the wall holds slot 0");
        assert_eq!(rec.materials[hole].clip, [0, 1, wall as u32 + 1, 0], "lists slot 0, cut faces shaded as wall");
        assert_eq!(rec.materials[pane].clip, [0; 4]);
        let plain = build(&prepared, &TraceSettings::default(), 7).unwrap();
        assert_eq!(plain.params.flags & FLAG_CLIP, 0);
    }

    #[test]
    fn mirror_planes_with_a_sun() {
        let room = |mirror: &str, sun: bool| {
            let text = format!(
                "void plastic grey 0 0 5 .5 .5 .5 0 0\n{mirror}\n\
                 grey polygon floor 0 0 12 -5 -5 0  5 -5 0  5 5 0  -5 5 0\n\
                 silver polygon wall 0 0 12 -2 3 0  2 3 0  2 3 2  -2 3 2\n{}",
                if sun { "void light solar 0 0 3 6e6 6e6 6e6\nsolar source sun 0 0 4 .3 -.5 .8 .533\n" } else { "" }
            );
            let mut scene = Scene::new();
            crate::scene::rad::load_rad_text(&mut scene, &text, "mirror.rad").unwrap();
            let prepared = PreparedScene::new(&scene);
            build(&prepared, &TraceSettings::default(), 7).map(|rec| (prepared, rec))
        };
        let (prepared, rec) = room("void mirror silver 0 0 3 .9 .9 .9", true).unwrap();
        assert_eq!(rec.params.n_mirrors, 1);
        let plane = &prepared.mirrors[0];
        let at = rec.params.mirror_off as usize;
        assert_eq!(rec.tables.len(), at + 3, "the planes are the tables' last records");
        assert_eq!(rec.tables[at], [plane.normal.x, plane.normal.y, plane.normal.z, plane.offset]);
        assert!((rec.tables[at][1] + 1.0).abs() < 1e-6 && (rec.tables[at][3] + 3.0).abs() < 1e-5, "y = 3, facing −y");
        assert_eq!(rec.tables[at + 1][3], 1e-3 * (1.0 + (plane.hi - plane.lo).max_element()));
        assert_eq!(rec.tables[at + 2][..3], plane.hi.to_array());
        // A mirror's alternate: how other rays pass it, and the alternate's material index.
        let (_, rec) = room("void mirror silver 1 grey 0 3 .9 .9 .9", false).unwrap();
        assert_eq!((rec.materials[1].head[0], rec.materials[1].p[0], rec.materials[1].p[1]), (4, 2.0, 0.0));
        let (_, rec) = room("void mirror silver 1 void 0 3 .9 .9 .9", false).unwrap();
        assert_eq!(rec.materials[1].p[0], 1.0);
    }
}
