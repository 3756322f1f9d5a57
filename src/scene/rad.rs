//! RADIANCE scene description reader (.rad): primitives `modifier type identifier` + string, integer
//! and real argument lists, `#` comments, `!command` lines (gensky and gendaylit by Solstice's own sky
//! code; xform, genbox and genprism by [`super::xform`]), free-form whitespace. Every error names
//! file:line and the primitive.

use super::pattern::{self, CalKind, PatternFiles};
use super::tessellate::{self, Triangles};
use super::xform::Expander;
use super::{DistantSource, MaterialId, Mesh, ModifierDef, Pattern, Scene};
use crate::error::{Error, Result};
use crate::material::{Antimatter, IllumAlternate, Material, MirrorAlternate};
use crate::sky::SkyFunction;
use glam::{DMat4, DVec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A word and the line it starts on.
pub(super) struct Token {
    pub(super) text: String,
    pub(super) line: usize,
}

/// Splits RADIANCE text into primitives' words, comments and commands.
pub(super) struct Lexer<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
}

pub(super) enum Item {
    Word(Token),
    Command(Token),
}

impl<'a> Lexer<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Lexer { chars: text.chars().peekable(), line: 1 }
    }

    fn skip_space(&mut self) {
        while let Some(&c) = self.chars.peek() {
            if c == '\n' {
                self.line += 1;
            }
            if !c.is_whitespace() {
                break;
            }
            self.chars.next();
        }
    }

    fn rest_of_line(&mut self, continuation: bool) -> String {
        let mut s = String::new();
        for c in self.chars.by_ref() {
            if c == '\n' {
                self.line += 1;
                if continuation && s.ends_with('\\') {
                    s.pop();
                    s.push(' ');
                    continue;
                }
                break;
            }
            s.push(c);
        }
        s
    }

    /// Next item at a primitive boundary: comments are skipped, commands returned whole.
    pub(super) fn next_at_start(&mut self) -> Option<Item> {
        loop {
            self.skip_space();
            match self.chars.peek() {
                None => return None,
                Some('#') => {
                    self.rest_of_line(false);
                }
                Some('!') => {
                    let line = self.line;
                    self.chars.next();
                    let text = self.rest_of_line(true);
                    return Some(Item::Command(Token { text, line }));
                }
                _ => return self.word().map(Item::Word),
            }
        }
    }

    /// The next whitespace-separated word, or a "quoted string".
    fn word(&mut self) -> Option<Token> {
        self.skip_space();
        let line = self.line;
        let mut s = String::new();
        if self.chars.peek() == Some(&'"') {
            self.chars.next();
            for c in self.chars.by_ref() {
                if c == '"' {
                    return Some(Token { text: s, line });
                }
                if c == '\n' {
                    self.line += 1;
                }
                s.push(c);
            }
            return Some(Token { text: s, line });
        }
        while let Some(&c) = self.chars.peek() {
            if c.is_whitespace() {
                break;
            }
            s.push(c);
            self.chars.next();
        }
        if s.is_empty() { None } else { Some(Token { text: s, line }) }
    }
}

/// One parsed primitive before it is turned into scene content.
pub(super) struct Primitive {
    pub(super) modifier: String,
    pub(super) kind: String,
    pub(super) name: String,
    pub(super) strings: Vec<String>,
    pub(super) reals: Vec<f64>,
    pub(super) line: usize,
}

/// Surfaces waiting for tessellation (the tolerance depends on the finished scene's size).
enum Shape {
    Polygon(Vec<DVec3>),
    Sphere { center: DVec3, r: f64, inward: bool },
    Cone { p0: DVec3, p1: DVec3, r0: f64, r1: f64, inward: bool },
    Ring { center: DVec3, normal: DVec3, r0: f64, r1: f64 },
}

struct PendingSurface {
    shape: Shape,
    material: MaterialId,
    location: String,
}

/// Reader state shared by a file and the files/commands it pulls in.
pub struct RadReader<'s> {
    scene: &'s mut Scene,
    pending: Vec<PendingSurface>,
    degenerate: usize,
    /// Directory `!` commands run in (that of the file being read).
    dir: PathBuf,
    commands: Expander,
    /// `.cal` and data files read so far (patterns share them).
    pattern_files: PatternFiles,
}

impl<'s> RadReader<'s> {
    pub fn new(scene: &'s mut Scene) -> Self {
        RadReader {
            scene,
            pending: Vec::new(),
            degenerate: 0,
            dir: PathBuf::new(),
            commands: Expander::new(),
            pattern_files: PatternFiles::default(),
        }
    }

    /// Parse RADIANCE text; `source_name` is used in messages (a path or "gensky output").
    pub fn read_text(&mut self, text: &str, source_name: &str) -> Result<()> {
        let mut lex = Lexer::new(text);
        while let Some(item) = lex.next_at_start() {
            match item {
                Item::Command(cmd) => self.run_command(&cmd.text, &format!("{source_name}:{}", cmd.line))?,
                Item::Word(modifier) => {
                    let prim = read_primitive(&mut lex, modifier, source_name)?;
                    let loc = format!("{source_name}:{}", prim.line);
                    self.add_primitive(prim, &loc).map_err(|e| e.at(&loc))?;
                }
            }
        }
        Ok(())
    }

    fn run_command(&mut self, command: &str, location: &str) -> Result<()> {
        let program = command.split_whitespace().next().unwrap_or("").to_string();
        let text = self.commands.command(command, &self.dir).map_err(|e| e.at(location))?;
        self.read_text(&text, &format!("{location} (!{program} output)"))
    }

    fn add_primitive(&mut self, p: Primitive, location: &str) -> Result<()> {
        let what = format!("{} '{}'", p.kind, p.name);
        let need = |n: usize| -> Result<()> {
            if p.reals.len() != n {
                return Err(Error::parse(format!("{what} needs {n} real arguments, got {}", p.reals.len())));
            }
            Ok(())
        };
        let v = |i: usize| DVec3::new(p.reals[i], p.reals[i + 1], p.reals[i + 2]);
        let parent = if p.modifier == "void" { None } else { Some(p.modifier.clone()) };
        let location = location.to_string();
        match p.kind.as_str() {
            "mirror" if !p.strings.is_empty() => {
                if p.strings.len() != 1 {
                    return Err(Error::parse(format!(
                        "{what}: takes at most one string argument (its alternate material)"
                    )));
                }
                let mut material = Material::from_rad(&p.kind, &[], &p.reals)
                    .map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
                let alternate = match self.alternate_material(&p.strings[0], &what)? {
                    None => MirrorAlternate::Void,
                    Some(id) => MirrorAlternate::Material(id),
                };
                if let Material::Mirror(m) = &mut material {
                    m.alternate = alternate;
                }
                self.check_parent(&p.modifier, &what)?;
                self.scene.define_modifier(&p.name, ModifierDef::Material { material, parent }, location);
            }
            "illum" => {
                // m_light.c: sarg[0] is the alternate material; none at all means `void`.
                if p.strings.len() > 1 {
                    return Err(Error::parse(format!(
                        "{what}: takes at most one string argument (its alternate material), got {}",
                        p.strings.len()
                    )));
                }
                let mut material = Material::from_rad(&p.kind, &[], &p.reals)
                    .map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
                let alternate = match p.strings.first() {
                    None => None,
                    Some(alt) => self.alternate_material(alt, &what)?,
                };
                if let Material::Illum(il) = &mut material {
                    il.alternate = alternate.map_or(IllumAlternate::Void, IllumAlternate::Material);
                }
                self.check_parent(&p.modifier, &what)?;
                self.scene.define_modifier(&p.name, ModifierDef::Material { material, parent }, location);
            }
            "plastic" | "metal" | "trans" | "glass" | "mirror" | "light" | "glow" => {
                let material = Material::from_rad(&p.kind, &p.strings, &p.reals)
                    .map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })?;
                self.check_parent(&p.modifier, &what)?;
                self.scene.define_modifier(&p.name, ModifierDef::Material { material, parent }, location);
            }
            "antimatter" => {
                let antimatter = self.antimatter(&p, &what)?;
                self.check_parent(&p.modifier, &what)?;
                self.scene.define_modifier(
                    &p.name,
                    ModifierDef::Material { material: Material::Antimatter(antimatter), parent },
                    location,
                );
            }
            "brightfunc" if is_sky_function(&p.strings) => {
                let func = SkyFunction::from_rad(&p.strings[0], &p.strings[1], &p.reals)
                    .map_err(|e| Error::unsupported(format!("{what}: {e}")))?;
                self.check_parent(&p.modifier, &what)?;
                self.scene.define_modifier(
                    &p.name,
                    ModifierDef::Pattern { pattern: Pattern::Sky(func), parent },
                    location,
                );
            }
            "brightfunc" | "colorfunc" | "brightdata" | "colordata" => {
                self.check_parent(&p.modifier, &what)?;
                let kind = CalKind::from_type(&p.kind).expect("a function or data pattern type");
                let scene_dir = (!self.dir.as_os_str().is_empty()).then_some(self.dir.as_path());
                let pattern = pattern::cal_pattern(
                    kind,
                    &what,
                    &p.strings,
                    &p.reals,
                    scene_dir,
                    &mut self.pattern_files,
                    &mut self.scene.warnings,
                )?;
                self.scene.define_modifier(
                    &p.name,
                    ModifierDef::Pattern { pattern: Pattern::Cal(std::sync::Arc::new(pattern)), parent },
                    location,
                );
            }
            "alias" => {
                let target = p.strings.first().cloned().ok_or_else(|| Error::parse(format!("{what} has no target")))?;
                if !self.scene.modifiers.contains_key(&target) && target != "void" {
                    return Err(Error::parse(format!("{what} refers to unknown modifier '{target}'")));
                }
                self.scene.define_modifier(&p.name, ModifierDef::Alias { target, parent }, location);
            }
            "source" => {
                need(4)?;
                let material = self.surface_material(&p.modifier, &what)?;
                let dir = v(0);
                if unit(dir).is_none() {
                    return Err(Error::parse(format!("{what} has a zero direction")));
                }
                if let Some(id) = material
                    && matches!(self.scene.materials[id as usize].material, Material::Illum(_))
                {
                    return Err(Error::unsupported(format!(
                        "{what}: an illum on a distant source (modifier '{}') is not supported; \
                         mkillum's illums on polygons, spheres and rings are",
                        p.modifier
                    )));
                }
                if let Some(material) = material {
                    self.scene.distant.push(DistantSource {
                        name: p.name.clone(),
                        direction: unit(dir).unwrap_or(DVec3::Z),
                        angle_deg: p.reals[3],
                        material,
                    });
                }
            }
            "polygon" => {
                if p.reals.len() < 9 || !p.reals.len().is_multiple_of(3) {
                    return Err(Error::parse(format!(
                        "{what} needs 3n real arguments with n >= 3, got {}",
                        p.reals.len()
                    )));
                }
                let pts = (0..p.reals.len() / 3).map(|i| v(3 * i)).collect();
                self.push_surface(&p, &what, Shape::Polygon(pts))?;
            }
            "sphere" | "bubble" => {
                need(4)?;
                if p.reals[3] <= 0.0 {
                    return Err(Error::parse(format!("{what} has a non-positive radius {}", p.reals[3])));
                }
                let shape = Shape::Sphere { center: v(0), r: p.reals[3], inward: p.kind == "bubble" };
                self.push_surface(&p, &what, shape)?;
            }
            "cone" | "cup" => {
                need(8)?;
                let (r0, r1) = (p.reals[6], p.reals[7]);
                if r0 < 0.0 || r1 < 0.0 || (r0 == 0.0 && r1 == 0.0) {
                    return Err(Error::parse(format!("{what} has illegal radii {r0} {r1}")));
                }
                self.push_axis_shape(&p, &what, v(0), v(3), r0, r1, p.kind == "cup")?;
            }
            "cylinder" | "tube" => {
                need(7)?;
                let r = p.reals[6];
                if r <= 0.0 {
                    return Err(Error::parse(format!("{what} has a non-positive radius {r}")));
                }
                self.push_axis_shape(&p, &what, v(0), v(3), r, r, p.kind == "tube")?;
            }
            "ring" => {
                need(8)?;
                let (r0, r1) = (p.reals[6], p.reals[7]);
                let Some(normal) = unit(v(3)).filter(|_| r0 >= 0.0 && r1 > r0) else {
                    return Err(Error::parse(format!("{what} has illegal radii {r0} {r1} or a zero normal")));
                };
                let shape = Shape::Ring { center: v(0), normal, r0, r1 };
                self.push_surface(&p, &what, shape)?;
            }
            "mesh" | "instance" => {
                return Err(Error::unsupported(format!("{what}: {} primitives are not supported yet", p.kind)));
            }
            kind if is_known_radiance_type(kind) => {
                return Err(Error::unsupported(format!("{what}: RADIANCE type '{kind}' is not supported yet")));
            }
            kind => return Err(Error::parse(format!("{what}: unknown primitive type '{kind}'"))),
        }
        Ok(())
    }

    /// `void antimatter name N mod1 .. modN 0 0`: the listed modifiers resolved as RADIANCE's
    /// m_clip does (the definition current when the antimatter is read; an unknown one is skipped
    /// with a warning, `void` skipped), mod1 also the material of cut faces unless it is `void`.
    fn antimatter(&mut self, p: &Primitive, what: &str) -> Result<Antimatter> {
        if p.strings.is_empty() {
            return Err(Error::parse(format!("{what} needs at least one modifier name (mod1 shades its cut faces)")));
        }
        if !p.reals.is_empty() {
            return Err(Error::parse(format!("{what} takes no real arguments, got {}", p.reals.len())));
        }
        let mut clipped = Vec::new();
        for name in &p.strings {
            if name == "void" {
                continue;
            }
            if !self.scene.modifiers.contains_key(name) {
                self.scene.warnings.push(format!("{what}: unknown modifier '{name}' ignored (as RADIANCE does)"));
                continue;
            }
            if let Some(id) = self.surface_material(name, what)?
                && !clipped.contains(&id)
            {
                clipped.push(id);
            }
        }
        let shade = match p.strings[0].as_str() {
            "void" => None,
            first => {
                if !self.scene.modifiers.contains_key(first) {
                    return Err(Error::parse(format!(
                        "{what}: its first modifier '{first}' (which shades cut faces) is unknown"
                    )));
                }
                let id = self.surface_material(first, what)?;
                if let Some(id) = id
                    && matches!(self.scene.materials[id as usize].material, Material::Antimatter(_))
                {
                    return Err(Error::unsupported(format!(
                        "{what}: a cut face shaded by another antimatter '{first}' is not supported"
                    )));
                }
                id
            }
        };
        Ok(Antimatter { clipped, shade })
    }

    /// A mirror's or illum's alternate material, resolved when it is read as RADIANCE's
    /// `lastmod` does: None for `void`, else a plastic, metal, trans or glass material (the ones
    /// the tracer can show in its place).
    fn alternate_material(&mut self, alt: &str, what: &str) -> Result<Option<MaterialId>> {
        if alt == "void" {
            return Ok(None);
        }
        if !self.scene.modifiers.contains_key(alt) {
            return Err(Error::parse(format!("{what}: unknown alternate material '{alt}'")));
        }
        match self.surface_material(alt, what)? {
            Some(id)
                if matches!(self.scene.materials[id as usize].material, Material::Normal(_) | Material::Glass(_)) =>
            {
                Ok(Some(id))
            }
            _ => Err(Error::unsupported(format!(
                "{what}: alternate material '{alt}' must be plastic, metal, trans or glass"
            ))),
        }
    }

    fn check_parent(&self, modifier: &str, what: &str) -> Result<()> {
        if modifier != "void" && !self.scene.modifiers.contains_key(modifier) {
            return Err(Error::parse(format!("{what} uses unknown modifier '{modifier}'")));
        }
        Ok(())
    }

    fn surface_material(&mut self, modifier: &str, what: &str) -> Result<Option<MaterialId>> {
        self.scene.resolve_material(modifier).map_err(|e| Error { message: format!("{what}: {}", e.message), ..e })
    }

    #[allow(clippy::too_many_arguments)]
    fn push_axis_shape(
        &mut self,
        p: &Primitive,
        what: &str,
        p0: DVec3,
        p1: DVec3,
        r0: f64,
        r1: f64,
        inward: bool,
    ) -> Result<()> {
        if (p1 - p0).length() == 0.0 {
            return Err(Error::parse(format!("{what} has zero length")));
        }
        // source.c's marksources: cones, cylinders, cups and tubes cannot be light sources.
        if let Some(id) = self.surface_material(&p.modifier, what)?
            && matches!(self.scene.materials[id as usize].material, Material::Illum(_))
        {
            return Err(Error::parse(format!(
                "{what}: illum '{}' on a {} (RADIANCE's illegal material: an illum must be a polygon, sphere or ring)",
                p.modifier, p.kind
            )));
        }
        self.push_surface(p, what, Shape::Cone { p0, p1, r0, r1, inward })
    }

    fn push_surface(&mut self, p: &Primitive, what: &str, shape: Shape) -> Result<()> {
        // Beyond this the single-precision geometry would hold infinities (1e308 is finite in f64).
        let (lo, hi) = shape_bounds(&shape);
        let reach = lo.abs().max(hi.abs()).max_element();
        if reach.is_nan() || reach > super::MAX_COORDINATE {
            return Err(Error::parse(format!(
                "{what}: reaches {reach:e} m from the origin (coordinates and sizes must stay within ±{:e} m)",
                super::MAX_COORDINATE
            )));
        }
        let Some(material) = self.surface_material(&p.modifier, what)? else {
            return Ok(()); // `void` surfaces are invisible in RADIANCE too
        };
        self.pending.push(PendingSurface { shape, material, location: what.to_string() });
        Ok(())
    }

    /// Tessellate the collected surfaces and add them to the scene, one mesh per (material, flatness).
    pub fn finish(mut self, source_name: &str) -> Result<()> {
        let pending = std::mem::take(&mut self.pending);
        // Chord tolerance tied to the size of what was read (and of the existing scene).
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for s in &pending {
            let (a, b) = shape_bounds(&s.shape);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        if let Some((a, b)) = self.scene.bounds() {
            lo = lo.min(a);
            hi = hi.max(b);
        }
        let size = if lo.x <= hi.x { (hi - lo).max_element() } else { 1.0 };
        let tol = curved_tolerance(&pending, (size * 2e-4).max(1e-6), &mut self.scene.warnings, source_name)?;
        let mut groups: HashMap<(MaterialId, bool), Triangles> = HashMap::new();
        let mut order: Vec<(MaterialId, bool)> = Vec::new();
        for s in pending {
            let (tris, flat) = match s.shape {
                Shape::Polygon(pts) => {
                    let (t, dropped) = tessellate::triangulate_polygon(&pts);
                    self.degenerate += dropped;
                    if t.is_empty() {
                        self.scene.warnings.push(format!("{source_name}: {} has no area and was dropped", s.location));
                    }
                    (t, true)
                }
                Shape::Sphere { center, r, inward } => (tessellate::sphere(center, r, tol, inward), false),
                Shape::Cone { p0, p1, r0, r1, inward } => (tessellate::cone(p0, p1, r0, r1, tol, inward), false),
                Shape::Ring { center, normal, r0, r1 } => (tessellate::ring(center, normal, r0, r1, tol), true),
            };
            let key = (s.material, flat);
            if !groups.contains_key(&key) {
                order.push(key);
            }
            groups.entry(key).or_default().extend(tris);
        }
        let slots = crate::trace::clip::clipped_materials(&self.scene.materials).len();
        if slots > crate::trace::clip::MAX_CLIPPED {
            return Err(Error::unsupported(format!(
                "{source_name}: antimatter clips {slots} different modifiers; at most {} are supported",
                crate::trace::clip::MAX_CLIPPED
            )));
        }
        if self.degenerate > 0 {
            self.scene.warnings.push(format!("{source_name}: {} degenerate triangle(s) dropped", self.degenerate));
        }
        for key in order {
            let tris = groups.remove(&key).unwrap_or_default();
            let name = format!("{source_name}:{}", self.scene.materials[key.0 as usize].name);
            if let Some(mesh) = mesh_from_triangles(name, &tris, key.0, key.1) {
                self.scene.meshes.push(mesh);
            }
        }
        Ok(())
    }
}

/// Triangles that curved primitives may tessellate into per file read: a few `!xform -a` copies
/// of a rounded `!genbox` (thousands of triangles each) reached 6 million, seconds of work for a
/// 200-byte file (the fuzzer's find). Beyond the budget the chord tolerance grows instead.
pub(super) const CURVED_TRIANGLE_BUDGET: usize = 1_000_000;

/// Triangles `tessellate` makes of a curved shape at chord tolerance `tol` (0 for polygons).
fn curved_triangles(s: &Shape, tol: f64) -> usize {
    match s {
        Shape::Polygon(_) => 0,
        Shape::Sphere { r, .. } => {
            let n = tessellate::segments_for(*r, tol);
            2 * n * (n / 2).max(4)
        }
        Shape::Cone { r0, r1, .. } => 2 * tessellate::segments_for(r0.abs().max(r1.abs()), tol),
        Shape::Ring { r1, .. } => 2 * tessellate::segments_for(*r1, tol),
    }
}

/// The chord tolerance for `pending`: `tol`, or coarser so that its curved surfaces stay within
/// [`CURVED_TRIANGLE_BUDGET`] triangles (said in a warning). A count still 4x over it at the
/// coarsest tessellation (8 segments a circle) is refused.
fn curved_tolerance(pending: &[PendingSurface], tol: f64, warnings: &mut Vec<String>, source: &str) -> Result<f64> {
    let count = |t: f64| pending.iter().map(|p| curved_triangles(&p.shape, t)).sum::<usize>();
    let first = count(tol);
    if first <= CURVED_TRIANGLE_BUDGET {
        return Ok(tol);
    }
    // Triangles scale about as 1/tol (segments as 1/sqrt(tol), a sphere's as their square).
    let mut t = tol;
    let mut n = first;
    for _ in 0..8 {
        if n <= CURVED_TRIANGLE_BUDGET {
            break;
        }
        t *= 1.2 * n as f64 / CURVED_TRIANGLE_BUDGET as f64;
        n = count(t);
    }
    if n > 4 * CURVED_TRIANGLE_BUDGET {
        return Err(Error::parse(format!(
            "{source}: its spheres, cones, cylinders and rings would make {n} triangles even at 8 segments a \
             circle (at most {} are allowed); refused",
            4 * CURVED_TRIANGLE_BUDGET
        )));
    }
    warnings.push(format!(
        "{source}: curved surfaces tessellated with a chord tolerance of {t:.3e} m instead of {tol:.3e} m, \
         {n} triangles instead of {first} (at most {CURVED_TRIANGLE_BUDGET})"
    ));
    Ok(t)
}

/// `v` scaled to unit length, or None for a zero vector. Scaled by its largest component first:
/// a normal of (0, 1e308, 0) is finite but its squared length is not (the fuzzer's find).
fn unit(v: DVec3) -> Option<DVec3> {
    let m = v.abs().max_element();
    (m > 0.0 && m.is_finite()).then(|| (v / m).normalize())
}

fn shape_bounds(s: &Shape) -> (DVec3, DVec3) {
    match s {
        Shape::Polygon(pts) => pts.iter().fold((pts[0], pts[0]), |(a, b), &p| (a.min(p), b.max(p))),
        Shape::Sphere { center, r, .. } => (*center - *r, *center + *r),
        Shape::Cone { p0, p1, r0, r1, .. } => {
            let r = r0.max(*r1);
            (p0.min(*p1) - r, p0.max(*p1) + r)
        }
        Shape::Ring { center, r1, .. } => (*center - *r1, *center + *r1),
    }
}

/// Build a mesh with vertices stored relative to its anchor ([`super::anchor`]).
pub fn mesh_from_triangles(name: String, tris: &[[DVec3; 3]], material: MaterialId, flat: bool) -> Option<Mesh> {
    if tris.is_empty() {
        return None;
    }
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for t in tris {
        for p in t {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    let origin = super::anchor(lo, hi);
    let mut positions = Vec::with_capacity(tris.len() * 3);
    let mut triangles = Vec::with_capacity(tris.len());
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    for t in tris {
        let mut ids = [0u32; 3];
        for (k, p) in t.iter().enumerate() {
            let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            ids[k] = *index.entry(key).or_insert_with(|| {
                positions.push((*p - origin).as_vec3());
                (positions.len() - 1) as u32
            });
        }
        triangles.push(ids);
    }
    Some(Mesh {
        name,
        local_origin: origin,
        positions,
        triangles,
        transform: DMat4::IDENTITY,
        material,
        layer: 0,
        flat,
        revision: 0,
        removed: false,
        grouped: false,
    })
}

pub(super) fn read_primitive(lex: &mut Lexer, modifier: Token, source: &str) -> Result<Primitive> {
    let at = |line: usize| format!("{source}:{line}");
    let line = modifier.line;
    let kind = lex.word().ok_or_else(|| {
        Error::parse(format!("{}: unexpected end of file after modifier '{}'", at(line), modifier.text))
    })?;
    let name = lex
        .word()
        .ok_or_else(|| Error::parse(format!("{}: unexpected end of file after type '{}'", at(line), kind.text)))?;
    let what = format!("{} '{}'", kind.text, name.text);
    if kind.text == "alias" {
        // `mod alias new old`: the target follows directly, no argument lists.
        let target = lex.word().ok_or_else(|| Error::parse(format!("{}: {what} has no target", at(line))))?;
        return Ok(Primitive {
            modifier: modifier.text,
            kind: kind.text,
            name: name.text,
            strings: vec![target.text],
            reals: vec![],
            line,
        });
    }
    let count = |lex: &mut Lexer, label: &str| -> Result<usize> {
        let t =
            lex.word().ok_or_else(|| Error::parse(format!("{}: {what}: missing {label} argument count", at(line))))?;
        t.text.parse::<usize>().map_err(|_| {
            Error::parse(format!("{}: {what}: expected the number of {label} arguments, got '{}'", at(t.line), t.text))
        })
    };
    let ns = count(lex, "string")?;
    // Reserve no more than a sane primitive needs: the count is the file's word, and a huge one
    // (`0 0 103079215104`) must end in 'file ends inside…', not in an allocation that aborts.
    let mut strings = Vec::with_capacity(ns.min(64));
    for _ in 0..ns {
        let t = lex
            .word()
            .ok_or_else(|| Error::parse(format!("{}: {what}: file ends inside its string arguments", at(line))))?;
        strings.push(t.text);
    }
    let ni = count(lex, "integer")?;
    for _ in 0..ni {
        lex.word()
            .ok_or_else(|| Error::parse(format!("{}: {what}: file ends inside its integer arguments", at(line))))?;
    }
    let nr = count(lex, "real")?;
    let mut reals = Vec::with_capacity(nr.min(1024));
    for _ in 0..nr {
        let t = lex
            .word()
            .ok_or_else(|| Error::parse(format!("{}: {what}: file ends inside its real arguments", at(line))))?;
        let v: f64 = t
            .text
            .parse()
            .map_err(|_| Error::parse(format!("{}: {what}: '{}' is not a real number", at(t.line), t.text)))?;
        if !v.is_finite() {
            return Err(Error::parse(format!("{}: {what}: non-finite value '{}'", at(t.line), t.text)));
        }
        reals.push(v);
    }
    if ni != 0 {
        return Err(Error::unsupported(format!("{}: {what}: integer arguments are not supported", at(line))));
    }
    Ok(Primitive { modifier: modifier.text, kind: kind.text, name: name.text, strings, reals, line })
}

fn is_known_radiance_type(kind: &str) -> bool {
    matches!(
        kind,
        "plastic2"
            | "metal2"
            | "trans2"
            | "dielectric"
            | "interface"
            | "spotlight"
            | "mist"
            | "prism1"
            | "prism2"
            | "plasfunc"
            | "metfunc"
            | "transfunc"
            | "BRTDfunc"
            | "plasdata"
            | "metdata"
            | "transdata"
            | "BSDF"
            | "aBSDF"
            | "ashik2"
            | "WGMDfunc"
            | "texfunc"
            | "texdata"
            | "colorpict"
            | "colortext"
            | "brighttext"
            | "mixfunc"
            | "mixdata"
            | "mixpict"
            | "mixtext"
            | "specfunc"
            | "specdata"
            | "specpict"
    )
}

/// gensky's `skybr skybright.cal` or gendaylit's `skybright perezlum.cal` (read natively, with
/// any directory on the file name), which keep their fast [`Pattern::Sky`] form.
fn is_sky_function(strings: &[String]) -> bool {
    let [func, file] = strings else { return false };
    let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
    matches!((func.as_str(), base), ("skybr", "skybright.cal") | ("skybright", "perezlum.cal"))
}

/// Load a .rad file into the scene.
pub fn load_rad_file(scene: &mut Scene, path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::io(format!("{}: cannot read scene file: {e}", path.display())))?;
    let mut reader = RadReader::new(scene);
    reader.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    reader.commands.enter_file(path);
    let name = path.display().to_string();
    reader.read_text(&text, &name)?;
    reader.finish(&name)
}

/// Load RADIANCE text into the scene; `source_name` names it in messages.
pub fn load_rad_text(scene: &mut Scene, text: &str, source_name: &str) -> Result<()> {
    let mut reader = RadReader::new(scene);
    reader.read_text(text, source_name)?;
    reader.finish(source_name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_materials_and_polygon() {
        let mut s = Scene::new();
        let text = "# comment\nvoid plastic white 0 0 5 .5 .5 .5 0 0\nwhite polygon floor\n0\n0\n12 0 0 0  1 0 0  1 1 0  0 1 0\n";
        load_rad_text(&mut s, text, "t.rad").unwrap();
        assert_eq!(s.meshes.len(), 1);
        assert_eq!(s.meshes[0].triangles.len(), 2);
    }

    #[test]
    fn unknown_modifier_names_file_and_line() {
        let mut s = Scene::new();
        let e = load_rad_text(&mut s, "\n\nnope polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n", "x.rad").unwrap_err();
        assert!(e.message.contains("x.rad:3") && e.message.contains("unknown modifier 'nope'"), "{}", e.message);
    }

    #[test]
    fn bad_real_and_count_errors() {
        let mut s = Scene::new();
        let e = load_rad_text(&mut s, "void plastic w 0 0 5 .5 .5 abc 0 0", "m.rad").unwrap_err();
        assert!(e.message.contains("m.rad:1") && e.message.contains("'abc'"), "{}", e.message);
        let e = load_rad_text(&mut s, "void plastic w 0 0 4 .5 .5 .5 0", "m.rad").unwrap_err();
        assert!(e.message.contains("needs 5 real arguments"), "{}", e.message);
        let e = load_rad_text(&mut s, "void plastic w 0 0 5 .5 .5 nan 0 0", "m.rad").unwrap_err();
        assert!(e.message.contains("nan"), "{}", e.message);
    }

    #[test]
    fn unsupported_things_are_errors() {
        let mut s = Scene::new();
        let e = load_rad_text(&mut s, "!rtrace -h scene.oct\n", "a.rad").unwrap_err();
        assert!(e.message.contains("a.rad:1") && e.message.contains("!rtrace"), "{}", e.message);
        let e = load_rad_text(&mut s, "void texfunc wave 0 0 0\n", "a.rad").unwrap_err();
        assert!(e.message.contains("texfunc"), "{}", e.message);
    }

    #[test]
    fn most_recent_definition_wins_for_later_surfaces() {
        let mut s = Scene::new();
        let text = "void plastic m 0 0 5 .2 .2 .2 0 0\nm sphere a 0 0 4 0 0 0 1\nvoid plastic m 0 0 5 .8 .8 .8 0 0\nm sphere b 0 0 4 5 0 0 1\n";
        load_rad_text(&mut s, text, "t.rad").unwrap();
        assert_eq!(s.materials.len(), 2);
    }
}
