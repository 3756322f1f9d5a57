//! Edits a host makes to a live scene: meshes added, replaced, moved, re-materialed or removed,
//! layers shown and hidden, materials defined from RADIANCE text, the sky replaced. Every edit
//! validates all of its input before it changes anything (a failed edit leaves the scene as it
//! was) and bumps `Scene::version`, which sessions watch.

use super::MAX_COORDINATE;
use super::{MaterialId, Mesh, ModifierDef, Scene};
use crate::error::{Error, Result};
use glam::{DMat4, DVec3};

/// A validated mesh: its local origin, vertices relative to it, triangles, and how many
/// degenerate triangles were dropped.
type MeshGeometry = (DVec3, Vec<glam::Vec3>, Vec<[u32; 3]>, usize);

impl Scene {
    fn check_mesh_id(&self, id: usize) -> Result<()> {
        match self.meshes.get(id) {
            Some(m) if !m.removed => Ok(()),
            Some(_) => Err(Error::invalid(format!("mesh {id} was removed"))),
            None => Err(Error::invalid(format!("no mesh {id} (the scene has {} meshes)", self.meshes.len()))),
        }
    }

    fn check_material_id(&self, material: MaterialId) -> Result<()> {
        if (material as usize) < self.materials.len() {
            Ok(())
        } else {
            Err(Error::invalid(format!("no material {material} (the scene has {} materials)", self.materials.len())))
        }
    }

    /// Validate flat `xyz` (3 per vertex) and `indices` (3 per triangle) and build the mesh's
    /// local frame; degenerate triangles (zero area) are dropped and counted.
    fn mesh_geometry(xyz: &[f64], indices: &[u32]) -> Result<MeshGeometry> {
        if !xyz.len().is_multiple_of(3) || !indices.len().is_multiple_of(3) {
            return Err(Error::invalid("vertex and index arrays must hold 3 values per vertex / triangle"));
        }
        let n = xyz.len() / 3;
        if n > u32::MAX as usize {
            return Err(Error::invalid(format!("{n} vertices: at most {} per mesh", u32::MAX)));
        }
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (i, v) in xyz.chunks_exact(3).enumerate() {
            if let Some(k) = v.iter().position(|c| !c.is_finite() || c.abs() > MAX_COORDINATE) {
                return Err(Error::invalid(format!(
                    "vertex {i} coordinate {} is {} (must be finite, |x| ≤ {MAX_COORDINATE:e} m)",
                    ["x", "y", "z"][k],
                    v[k]
                )));
            }
            let p = DVec3::new(v[0], v[1], v[2]);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        for (t, tri) in indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = tri.iter().find(|&&k| k as usize >= n) {
                return Err(Error::invalid(format!(
                    "triangle {t} index {bad} is out of range (the mesh has {n} vertices)"
                )));
            }
        }
        let origin = if n > 0 { super::anchor(lo, hi) } else { DVec3::ZERO };
        let positions: Vec<glam::Vec3> =
            xyz.chunks_exact(3).map(|v| (DVec3::new(v[0], v[1], v[2]) - origin).as_vec3()).collect();
        let mut triangles = Vec::with_capacity(indices.len() / 3);
        let mut degenerate = 0;
        for tri in indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|k| {
                let v = &xyz[3 * k as usize..3 * k as usize + 3];
                DVec3::new(v[0], v[1], v[2])
            });
            if (b - a).cross(c - a).length_squared() > 0.0 {
                triangles.push([tri[0], tri[1], tri[2]]);
            } else {
                degenerate += 1;
            }
        }
        Ok((origin, positions, triangles, degenerate))
    }

    /// Add a triangle mesh (world coordinates, metres) with one material on one layer; returns
    /// its id. The mesh gets its own bottom-level BVH, so moving it later rebuilds only the top.
    pub fn add_mesh(
        &mut self,
        name: &str,
        xyz: &[f64],
        indices: &[u32],
        material: MaterialId,
        layer: u32,
    ) -> Result<usize> {
        self.check_material_id(material)?;
        let (local_origin, positions, triangles, degenerate) = Self::mesh_geometry(xyz, indices)?;
        if degenerate > 0 {
            self.warnings.push(format!("mesh '{name}': {degenerate} degenerate triangle(s) dropped"));
        }
        let revision = self.take_revision();
        let flat = is_planar(&positions, &triangles);
        self.meshes.push(Mesh {
            name: name.to_string(),
            local_origin,
            positions,
            triangles,
            transform: DMat4::IDENTITY,
            material,
            layer,
            flat,
            revision,
            removed: false,
            grouped: false,
        });
        self.version += 1;
        Ok(self.meshes.len() - 1)
    }

    /// Replace a mesh's vertices and triangles (material, layer and transform stay).
    pub fn replace_mesh(&mut self, id: usize, xyz: &[f64], indices: &[u32]) -> Result<()> {
        self.check_mesh_id(id)?;
        let (local_origin, positions, triangles, _) = Self::mesh_geometry(xyz, indices)?;
        let revision = self.take_revision();
        let flat = is_planar(&positions, &triangles);
        let m = &mut self.meshes[id];
        m.local_origin = local_origin;
        m.positions = positions;
        m.triangles = triangles;
        m.flat = flat;
        m.revision = revision;
        // Host-edited geometry leaves the shared per-layer bottom level.
        m.grouped = false;
        self.version += 1;
        Ok(())
    }

    /// Set a mesh's local-to-world transform (affine, invertible, finite).
    pub fn set_mesh_transform(&mut self, id: usize, transform: DMat4) -> Result<()> {
        self.check_mesh_id(id)?;
        let cols = transform.to_cols_array();
        if cols.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid("transform has a non-finite element"));
        }
        let last_row = [transform.x_axis.w, transform.y_axis.w, transform.z_axis.w, transform.w_axis.w];
        if last_row != [0.0, 0.0, 0.0, 1.0] {
            return Err(Error::invalid(format!(
                "transform's last row is {last_row:?}: only affine transforms (last row 0 0 0 1) are supported"
            )));
        }
        let det = transform.determinant();
        if det.abs() < 1e-12 || !det.is_finite() {
            return Err(Error::invalid(format!("transform is singular (determinant {det:e})")));
        }
        self.meshes[id].transform = transform;
        self.version += 1;
        Ok(())
    }

    pub fn set_mesh_material(&mut self, id: usize, material: MaterialId) -> Result<()> {
        self.check_mesh_id(id)?;
        self.check_material_id(material)?;
        self.meshes[id].material = material;
        self.version += 1;
        Ok(())
    }

    /// Remove a mesh; its id is not reused.
    pub fn remove_mesh(&mut self, id: usize) -> Result<()> {
        self.check_mesh_id(id)?;
        let m = &mut self.meshes[id];
        m.removed = true;
        m.positions = Vec::new();
        m.triangles = Vec::new();
        self.version += 1;
        Ok(())
    }

    /// Show or hide every mesh on `layer`.
    pub fn set_layer_visible(&mut self, layer: u32, visible: bool) {
        let changed = if visible { self.hidden_layers.remove(&layer) } else { self.hidden_layers.insert(layer) };
        if changed {
            self.version += 1;
        }
    }

    /// Define one RADIANCE material from its text (`void plastic grey 0 0 5 .5 .5 .5 0 0`) and
    /// return its id; a later definition of the same name replaces it for later lookups.
    pub fn define_material_text(&mut self, text: &str) -> Result<MaterialId> {
        // Read into a scratch scene that sees the existing modifiers, so that a material may be
        // modified by an existing pattern and nothing changes here if the text is bad.
        let mut scratch = Scene { modifiers: self.modifiers.clone(), ..Scene::default() };
        let before: std::collections::HashSet<String> = scratch.modifiers.keys().cloned().collect();
        super::rad::load_rad_text(&mut scratch, text, "material text")?;
        if !scratch.meshes.is_empty() || !scratch.distant.is_empty() {
            return Err(Error::invalid("material text defines a surface, not only a material"));
        }
        let name = text
            .split_whitespace()
            .nth(2)
            .ok_or_else(|| Error::parse("material text: expected 'modifier type name'"))?;
        let Some((def, origin)) = scratch.modifiers.get(name).cloned() else {
            return Err(Error::parse(format!("material text: no definition of '{name}' found")));
        };
        let added = scratch.modifiers.keys().filter(|k| !before.contains(*k) || k.as_str() == name).count();
        if added != 1 {
            return Err(Error::invalid(format!("material text must hold exactly one definition (found {added})")));
        }
        if !matches!(def, ModifierDef::Material { .. }) {
            return Err(Error::invalid(format!("'{name}' is a pattern or alias, not a material")));
        }
        let previous = self.modifiers.insert(name.to_string(), (def, origin));
        match self.resolve_material(name) {
            Ok(Some(id)) => {
                self.version += 1;
                Ok(id)
            }
            Ok(None) => unreachable!("a named material is never void"),
            Err(e) => {
                match previous {
                    Some(p) => self.modifiers.insert(name.to_string(), p),
                    None => self.modifiers.remove(name),
                };
                Err(e)
            }
        }
    }

    /// The id of a defined material (resolving its modifier chain), or an error naming it.
    pub fn find_material(&mut self, name: &str) -> Result<MaterialId> {
        if !self.modifiers.contains_key(name) {
            return Err(Error::invalid(format!("no material named '{name}'")));
        }
        match self.resolve_material(name)? {
            Some(id) => Ok(id),
            None => Err(Error::invalid("'void' is not a material")),
        }
    }

    /// Replace every distant source (sun, sky, ground) by the sky in `rad_text` (gensky or
    /// gendaylit output, or any `source` primitives with their glows).
    pub fn set_sky_text(&mut self, rad_text: &str) -> Result<()> {
        let mut scratch =
            Scene { modifiers: self.modifiers.clone(), materials: self.materials.clone(), ..Scene::default() };
        super::rad::load_rad_text(&mut scratch, rad_text, "sky")?;
        if !scratch.meshes.is_empty() {
            return Err(Error::invalid("sky text defines surfaces"));
        }
        self.modifiers = scratch.modifiers;
        self.materials = scratch.materials;
        self.distant = scratch.distant;
        self.version += 1;
        Ok(())
    }
}

/// Whether all triangles lie in one plane (RADIANCE's SP_FLAT applies to planar surfaces).
fn is_planar(positions: &[glam::Vec3], triangles: &[[u32; 3]]) -> bool {
    let Some(first) = triangles.first() else { return true };
    let p = |k: u32| positions[k as usize].as_dvec3();
    let n = (p(first[1]) - p(first[0])).cross(p(first[2]) - p(first[0])).normalize_or_zero();
    let d = n.dot(p(first[0]));
    let scale = positions.iter().map(|v| v.as_dvec3().length()).fold(1e-9, f64::max);
    positions.iter().all(|v| (n.dot(v.as_dvec3()) - d).abs() <= 1e-6 * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_with_grey() -> (Scene, MaterialId) {
        let mut s = Scene::new();
        let id = s.define_material_text("void plastic grey 0 0 5 .5 .5 .5 0 0").unwrap();
        (s, id)
    }

    const QUAD: [f64; 12] = [0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.];
    const QUAD_TRIS: [u32; 6] = [0, 1, 2, 0, 2, 3];

    #[test]
    fn add_edit_remove_bump_versions_and_validate() {
        let (mut s, grey) = scene_with_grey();
        let v0 = s.version;
        let id = s.add_mesh("q", &QUAD, &QUAD_TRIS, grey, 3).unwrap();
        assert!(s.version > v0 && s.meshes[id].flat && s.meshes[id].triangles.len() == 2);
        let v1 = s.version;
        // Bad input changes nothing.
        assert!(
            s.add_mesh("bad", &[0., 0., f64::NAN], &[0, 0, 0], grey, 0)
                .unwrap_err()
                .to_string()
                .contains("vertex 0 coordinate z")
        );
        assert!(
            s.add_mesh("bad", &QUAD, &[0, 1, 4], grey, 0).unwrap_err().to_string().contains("index 4 is out of range")
        );
        assert!(s.add_mesh("bad", &QUAD, &QUAD_TRIS, 99, 0).is_err());
        assert!(s.set_mesh_transform(id, DMat4::ZERO).is_err());
        assert_eq!(s.version, v1);
        s.set_mesh_transform(id, DMat4::from_translation(DVec3::X)).unwrap();
        s.set_layer_visible(3, false);
        assert!(!s.mesh_is_live(id));
        s.set_layer_visible(3, true);
        assert!(s.mesh_is_live(id));
        s.remove_mesh(id).unwrap();
        assert!(s.remove_mesh(id).unwrap_err().to_string().contains("removed"));
        assert!(s.set_mesh_material(id, grey).is_err());
    }

    #[test]
    fn material_text_is_checked() {
        let (mut s, grey) = scene_with_grey();
        assert_eq!(s.find_material("grey").unwrap(), grey);
        assert!(s.find_material("nothing").is_err());
        assert!(s.define_material_text("void plastic broken 0 0 2 1 1").is_err());
        assert!(s.define_material_text("void polygon p 0 0 9 0 0 0 1 0 0 0 1 0").is_err());
        assert!(s.meshes.is_empty());
        let glass = s.define_material_text("void glass clear 0 0 3 .9 .9 .9").unwrap();
        assert_ne!(glass, grey);
    }
}
