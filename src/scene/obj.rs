//! OBJ input through `tobj`. `usemtl NAME` takes the RADIANCE material of that name when one has been
//! loaded (the obj2rad convention); otherwise the `.mtl` entry is converted: Kd → plastic reflectance,
//! d/Tr → glass transmissivity (from transmittance, as RADIANCE users convert Tvis).

use super::rad::mesh_from_triangles;
use super::{MaterialId, ModifierDef, Scene};
use crate::error::{Error, Result};
use crate::material::{Glass, Material, Normal, NormalKind};
use glam::{DVec3, Vec3};
use std::io::BufReader;
use std::path::Path;

/// Name of the synthetic material library that makes tobj keep every `usemtl` name.
const NAME_KEEPER: &str = "__solstice_usemtl_names__";

/// RADIANCE's conversion from normal-incidence transmittance to glass transmissivity (n = 1.52).
pub fn transmissivity_from_transmittance(tn: f64) -> f64 {
    if tn <= 0.0 {
        return 0.0;
    }
    ((0.8402528435 + 0.0072522239 * tn * tn).sqrt() - 0.9166530661) / 0.0036261119 / tn
}

pub fn load_obj(scene: &mut Scene, path: &Path) -> Result<()> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(format!("{shown}: cannot read OBJ file: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    load_obj_text(scene, &text, &shown, &|p| std::fs::read_to_string(dir.join(p)))
}

/// [`load_obj`] on text in memory; `shown` names it in messages and `read_mtl` gives the text of a
/// `mtllib` file (named as the OBJ names it). The fuzz tests feed both from memory.
pub fn load_obj_text(
    scene: &mut Scene,
    text: &str,
    shown: &str,
    read_mtl: &dyn Fn(&Path) -> std::io::Result<String>,
) -> Result<()> {
    let shown = shown.to_string();
    // Pre-scan: check vertices (tobj reports no line numbers) and collect the material names in use.
    let mut used_names: Vec<String> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("v ") {
            let values: Vec<&str> = rest.split_whitespace().collect();
            if values.len() < 3 {
                return Err(Error::parse(format!("{shown}:{}: vertex needs 3 coordinates", i + 1)));
            }
            for v in &values[..3] {
                match v.parse::<f64>() {
                    Ok(x) if x.is_finite() && x.abs() <= super::MAX_COORDINATE => {}
                    _ => return Err(Error::parse(format!("{shown}:{}: bad vertex coordinate '{v}'", i + 1))),
                }
            }
        } else if let Some(rest) = t.strip_prefix("usemtl") {
            let name = rest.trim().to_string();
            if !name.is_empty() && !used_names.contains(&name) {
                used_names.push(name);
            }
        }
    }
    let source = format!("mtllib {NAME_KEEPER}\n{text}");
    let opts = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    // A .mtl problem found before tobj sees the text (tobj panics on some), with its file and line.
    let mtl_error: std::cell::RefCell<Option<Error>> = std::cell::RefCell::new(None);
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut BufReader::new(source.as_bytes()), &opts, |p| {
            if p.to_str() == Some(NAME_KEEPER) {
                // Empty entries for every name in use; a real .mtl loaded later overrides them.
                let names: String = used_names.iter().map(|n| format!("newmtl {n}\n")).collect();
                return tobj::load_mtl_buf(&mut BufReader::new(names.as_bytes()));
            }
            let mtl = read_mtl(p).map_err(|_| tobj::LoadError::OpenFileFailed)?;
            if let Err(e) = check_mtl(&mtl, &p.display().to_string()) {
                mtl_error.borrow_mut().get_or_insert(e);
                return Err(tobj::LoadError::MaterialParseError);
            }
            tobj::load_mtl_buf(&mut BufReader::new(mtl.as_bytes()))
        })
    }));
    // tobj is a third-party parser: a panic in it is a parse error of this file, not a crash.
    let parsed = parsed.map_err(|_| Error::parse(format!("{shown}: OBJ parse error (the OBJ reader failed)")))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e.at(&shown));
    }
    let (models, materials) = parsed.map_err(|e| Error::parse(format!("{shown}: OBJ parse error: {e}")))?;
    let materials = materials.map_err(|e| Error::parse(format!("{shown}: material library: {e}")))?;

    for model in &models {
        let mesh = &model.mesh;
        let Some(mat_index) = mesh.material_id else {
            return Err(Error::parse(format!(
                "{shown}: object '{}' has faces without a `usemtl` material",
                model.name
            )));
        };
        let mat = &materials[mat_index];
        let material = material_for(scene, mat, &shown)?;
        let Some(material) = material else { continue };
        let pos = |i: u32| -> DVec3 {
            let k = 3 * i as usize;
            DVec3::new(mesh.positions[k] as f64, mesh.positions[k + 1] as f64, mesh.positions[k + 2] as f64)
        };
        let mut tris = Vec::with_capacity(mesh.indices.len() / 3);
        let mut degenerate = 0usize;
        for f in mesh.indices.chunks_exact(3) {
            let t = [pos(f[0]), pos(f[1]), pos(f[2])];
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            if n.length_squared() <= 0.0 || !n.is_finite() {
                degenerate += 1;
                continue;
            }
            tris.push(t);
        }
        if degenerate > 0 {
            scene
                .warnings
                .push(format!("{shown}: object '{}': {degenerate} degenerate triangle(s) dropped", model.name));
        }
        let name = format!("{shown}:{}:{}", model.name, mat.name);
        if let Some(m) = mesh_from_triangles(name, &tris, material, true) {
            scene.meshes.push(m);
        }
    }
    Ok(())
}

/// Checks what tobj's .mtl reader would panic on: a colour (`Ka`, `Kd`, `Ks`, `Ke`) with fewer
/// than three values.
fn check_mtl(text: &str, source: &str) -> Result<()> {
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            let n = words.take(3).count();
            if n < 3 {
                return Err(Error::parse(format!("{source}:{}: `{key}` needs 3 values, got {n}", i + 1)));
            }
        }
    }
    Ok(())
}

/// The scene material for an OBJ material: a RADIANCE definition of that name, else its .mtl values.
fn material_for(scene: &mut Scene, mat: &tobj::Material, shown: &str) -> Result<Option<MaterialId>> {
    if scene.modifiers.contains_key(&mat.name) || mat.name == "void" {
        return scene.resolve_material(&mat.name).map_err(|e| e.at(shown));
    }
    let Some(kd) = mat.diffuse else {
        return Err(Error::parse(format!(
            "{shown}: `usemtl {}` names no RADIANCE material loaded before this file and no .mtl entry",
            mat.name
        )));
    };
    // `d` is opacity (1 = opaque); `Tr` is its complement, which tobj leaves among unknown parameters.
    let transmittance = match (mat.dissolve, mat.unknown_param.get("Tr")) {
        (Some(d), _) => 1.0 - d as f64,
        (None, Some(tr)) => tr
            .trim()
            .parse::<f64>()
            .map_err(|_| Error::parse(format!("{shown}: material '{}': bad Tr value '{tr}'", mat.name)))?,
        (None, None) => 0.0,
    };
    let material = if transmittance > 0.0 {
        let tn = transmissivity_from_transmittance(transmittance) as f32;
        Material::Glass(Glass::new(Vec3::splat(tn), 1.52))
    } else {
        Material::Normal(Normal::new(NormalKind::Plastic, Vec3::from(kd), 0.0, 0.0, 0.0, 0.0))
    };
    let origin = format!("{shown} (.mtl '{}')", mat.name);
    scene.define_modifier(&mat.name, ModifierDef::Material { material, parent: None }, origin);
    scene.resolve_material(&mat.name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fuzz finding: tobj's .mtl reader panicked (`unwrap` on a short array) on a colour with fewer
    /// than three values, e.g. a file cut off after `Kd 0.4 0.4`.
    #[test]
    fn short_mtl_colour_is_a_parse_error() {
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl desk\nf 1 2 3\n";
        for mtl in ["newmtl desk\nKd 0.4 0.4", "newmtl desk\nKd 1 1 1\nKs\n", "newmtl desk\nKa 1\nKd 1 1 1\n"] {
            let mut s = Scene::new();
            let e = load_obj_text(&mut s, obj, "t.obj", &|_| Ok(mtl.to_string())).unwrap_err();
            assert!(e.message.contains("t.obj: m.mtl:") && e.message.contains("needs 3 values"), "{}", e.message);
        }
        let mut s = Scene::new();
        load_obj_text(&mut s, obj, "t.obj", &|_| Ok("newmtl desk\nKd 0.4 0.4 0.4\n".into())).unwrap();
        assert_eq!(s.meshes.len(), 1);
    }

    #[test]
    fn transmissivity_conversion_matches_rule_of_thumb() {
        // reference.md §2.2: Tn = 0.88 gives tn = 0.95842.
        assert!((transmissivity_from_transmittance(0.88) - 0.95842).abs() < 1e-4);
    }
}
