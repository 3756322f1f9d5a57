//! The scene: a material table, triangle meshes (one material and one layer each), and distant
//! sources (sun, sky and ground). Readers for RADIANCE `.rad` and OBJ files fill it; the C ABI edits it.
//!
//! Geometry is stored per mesh relative to a local origin in f64 and as f32 offsets, so that a
//! building 10 km from the world origin keeps millimetre precision (the single-precision trouble
//! Accelerad documents). Instance transforms are f64.

pub mod edit;
pub mod generators;
pub mod honeybee;
pub mod obj;
pub mod pattern;
pub mod rad;
pub mod tessellate;
pub mod xform;

use crate::error::{Error, Result};
use crate::material::Material;
use glam::{DMat4, DVec3, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Largest |coordinate| (metres) of any surface: far beyond any building or site, and well inside
/// what single-precision offsets and their products can hold.
pub(crate) const MAX_COORDINATE: f64 = 1e7;

/// Edge of the cells that mesh origins snap to (metres, a power of two so that snapping is exact).
const ANCHOR_CELL: f64 = 256.0;

/// The local origin of geometry spanning `lo`–`hi`: its centre snapped to a 256 m grid. Snapping,
/// instead of the centre itself, gives every mesh of a building (within ±128 m of a cell's
/// corner) the same origin and so the same single-precision offsets, however the surfaces are
/// split into meshes: a host's meshes and the `.rad` file exported from them give the same
/// triangles, bit for bit. Offsets stay below a few hundred metres, where f32 still resolves
/// 30 µm, so a building 10 km from the world origin keeps its millimetres.
pub fn anchor(lo: DVec3, hi: DVec3) -> DVec3 {
    ((lo + hi) * (0.5 / ANCHOR_CELL)).round() * ANCHOR_CELL
}

/// Index into `Scene::materials` (a resolved material: model + patterns).
pub type MaterialId = u32;

pub use pattern::{CalPattern, Pattern, PatternContext};

/// A RADIANCE modifier definition as read (before binding to surfaces).
#[derive(Clone, Debug)]
pub enum ModifierDef {
    Material {
        material: Material,
        parent: Option<String>,
    },
    Pattern {
        pattern: Pattern,
        parent: Option<String>,
    },
    /// `mod alias new old`: refers to another modifier by name.
    Alias {
        target: String,
        parent: Option<String>,
    },
}

/// A material as surfaces see it: the model plus the patterns of its modifier chain.
#[derive(Clone, Debug)]
pub struct SceneMaterial {
    pub name: String,
    pub material: Material,
    pub patterns: Vec<Pattern>,
    /// Where it was defined (file:line), for messages.
    pub origin: String,
}

impl SceneMaterial {
    /// Product of the chain's patterns (per colour channel) for the ray `ctx`.
    pub fn pattern_factor(&self, ctx: &PatternContext) -> DVec3 {
        self.patterns.iter().fold(DVec3::ONE, |f, p| f * p.eval(ctx))
    }

    /// `pattern_factor` for the tracer, skipping the work when there are no patterns.
    #[inline]
    pub fn pattern_at(&self, ctx: &PatternContext) -> Vec3 {
        if self.patterns.is_empty() { Vec3::ONE } else { self.pattern_factor(ctx).as_vec3() }
    }
}

/// A triangle mesh with one material and one layer.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    /// World position of the mesh's local origin (positions are offsets from it).
    pub local_origin: DVec3,
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Local-to-world transform applied after `local_origin` (identity for file geometry).
    pub transform: DMat4,
    pub material: MaterialId,
    pub layer: u32,
    /// Made of planar primitives (polygons, rings): RADIANCE's SP_FLAT source blur applies.
    pub flat: bool,
    /// Geometry revision, unique within the scene: bumped when the vertices or triangles change,
    /// so a cached bottom-level BVH is reused exactly as long as the geometry is the same.
    pub revision: u64,
    /// Removed by an edit: kept as an empty slot so that mesh ids stay stable.
    pub removed: bool,
    /// File geometry: shares one bottom-level BVH per layer with the other file meshes of that
    /// layer while it keeps the identity transform (see `accel`).
    pub grouped: bool,
}

impl Mesh {
    /// World-space vertex `i` (f64).
    pub fn world_vertex(&self, i: usize) -> DVec3 {
        self.transform.transform_point3(self.local_origin + self.positions[i].as_dvec3())
    }
}

/// A `source` primitive: a distant source of angular diameter `angle_deg` around `direction`.
#[derive(Clone, Debug)]
pub struct DistantSource {
    pub name: String,
    pub direction: DVec3,
    pub angle_deg: f64,
    pub material: MaterialId,
}

impl DistantSource {
    /// Solid angle 2π(1 − cos(angle/2)).
    pub fn solid_angle(&self) -> f64 {
        2.0 * std::f64::consts::PI * (1.0 - (self.angle_deg.to_radians() * 0.5).cos())
    }
    /// RADIANCE's `sourcehit` test: is `dir` inside the source's solid angle?
    pub fn contains(&self, dir: DVec3) -> bool {
        2.0 * std::f64::consts::PI * (1.0 - self.direction.dot(dir)) <= self.solid_angle()
    }
}

#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Named modifier definitions; the most recent definition of a name wins for later surfaces.
    pub modifiers: HashMap<String, (ModifierDef, String)>,
    /// Resolved materials referenced by meshes and sources.
    pub materials: Vec<SceneMaterial>,
    pub meshes: Vec<Mesh>,
    pub distant: Vec<DistantSource>,
    /// Warnings collected while reading (degenerate triangles dropped, ...).
    pub warnings: Vec<String>,
    /// Bumped by every edit.
    pub version: u64,
    /// Layers switched off by `set_layer_visible` (their meshes are not traced).
    pub hidden_layers: std::collections::HashSet<u32>,
    /// Source of `Mesh::revision` values.
    pub next_revision: u64,
}

impl Scene {
    pub fn new() -> Scene {
        Scene::default()
    }

    /// Read a `.rad` or `.obj` file into the scene (adds to what is there).
    pub fn load(&mut self, path: &Path) -> Result<()> {
        self.load_into_layer(path, 0)
    }

    /// Read a `.rad` or `.obj` file, putting its geometry on `layer`.
    pub fn load_into_layer(&mut self, path: &Path, layer: u32) -> Result<()> {
        let first_new = self.meshes.len();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        match ext.as_str() {
            "obj" => obj::load_obj(self, path)?,
            "rad" | "mat" | "sky" | "" => rad::load_rad_file(self, path)?,
            other => {
                return Err(Error::invalid(format!(
                    "{}: unknown scene file type '.{other}' (expected .rad or .obj)",
                    path.display()
                )));
            }
        }
        for i in first_new..self.meshes.len() {
            let revision = self.take_revision();
            let m = &mut self.meshes[i];
            m.layer = layer;
            m.grouped = true;
            m.revision = revision;
        }
        self.version += 1;
        Ok(())
    }

    /// A fresh geometry revision number.
    pub fn take_revision(&mut self) -> u64 {
        self.next_revision += 1;
        self.next_revision
    }

    /// Whether mesh `i` is traced: present, non-empty and on a visible layer.
    pub fn mesh_is_live(&self, i: usize) -> bool {
        let m = &self.meshes[i];
        !m.removed && !m.triangles.is_empty() && !self.hidden_layers.contains(&m.layer)
    }

    /// Define a modifier by name (most recent definition wins).
    pub fn define_modifier(&mut self, name: &str, def: ModifierDef, origin: String) {
        self.modifiers.insert(name.to_string(), (def, origin));
    }

    /// Bind a modifier name to a resolved material, walking its chain of patterns and aliases.
    /// Returns None for `void` (invisible surface).
    pub fn resolve_material(&mut self, name: &str) -> Result<Option<MaterialId>> {
        if name == "void" {
            return Ok(None);
        }
        let mut patterns = Vec::new();
        let mut current = name.to_string();
        for _ in 0..64 {
            let Some((def, origin)) = self.modifiers.get(&current) else {
                return Err(Error::parse(format!("unknown modifier '{current}'")));
            };
            match def {
                ModifierDef::Material { material, parent } => {
                    let material = material.clone();
                    let origin = origin.clone();
                    let mut parent = parent.clone();
                    // Patterns modifying the material itself come after it in the chain.
                    while let Some(p) = parent.take() {
                        if p == "void" {
                            break;
                        }
                        match self.modifiers.get(&p) {
                            Some((ModifierDef::Pattern { pattern, parent: pp }, _)) => {
                                patterns.push(pattern.clone());
                                parent = pp.clone();
                            }
                            Some((ModifierDef::Alias { target, .. }, _)) => parent = Some(target.clone()),
                            Some((ModifierDef::Material { .. }, _)) => {
                                return Err(Error::unsupported(format!(
                                    "material '{current}' is modified by another material '{p}'"
                                )));
                            }
                            None => return Err(Error::parse(format!("unknown modifier '{p}'"))),
                        }
                    }
                    return Ok(Some(self.intern_material(name, material, patterns, origin)));
                }
                ModifierDef::Pattern { pattern, parent } => {
                    patterns.push(pattern.clone());
                    match parent {
                        Some(p) if p != "void" => current = p.clone(),
                        _ => {
                            return Err(Error::parse(format!(
                                "modifier '{name}' is a pattern with no material at the end of its chain"
                            )));
                        }
                    }
                }
                ModifierDef::Alias { target, .. } => current = target.clone(),
            }
        }
        Err(Error::parse(format!("modifier chain of '{name}' is too long or circular")))
    }

    fn intern_material(
        &mut self,
        name: &str,
        material: Material,
        patterns: Vec<Pattern>,
        origin: String,
    ) -> MaterialId {
        if let Some(i) =
            self.materials.iter().position(|m| m.name == name && m.material == material && m.patterns == patterns)
        {
            return i as MaterialId;
        }
        self.materials.push(SceneMaterial { name: name.to_string(), material, patterns, origin });
        (self.materials.len() - 1) as MaterialId
    }

    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    /// World-space bounding box of all geometry (None if there is none).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for m in self.meshes.iter().filter(|m| !m.removed) {
            for i in 0..m.positions.len() {
                let p = m.world_vertex(i);
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if lo.x <= hi.x { Some((lo, hi)) } else { None }
    }
}
