//! `.cal` and data patterns (`brightfunc`, `colorfunc`, `brightdata`, `colordata`) for the GPU
//! engine: each pattern's flattened code ([`crate::cal::flat`]) and data arrays written into the
//! source tables, where `shaders/pattern.wgsl` interprets them.
//!
//! Layout, in vec4s from a pattern's base (its material record holds the base):
//! ```text
//! base+0      n_instr, out_r, out_g, out_b      (slots holding the result)
//! base+1..3   frame row k: m[0][k] m[1][k] m[2][k] m[3][k]   (world to pattern space)
//! base+4      sca, n_args, args (vec4 index), 0
//! base+5..    instructions: op, then three operands (see OP_* below and pattern.wgsl)
//! args        the real arguments, four to a vec4
//! ```
//! A data array, shared by the patterns that read it, is addressed in scalars (vec4 index × 4 +
//! lane) from its own base: `ndim, values`, then per dimension `org, siz, ne, points` (points
//! −1 for even spacing), then the uneven points and the values.
//!
//! Every number is an f32 here (the CPU engine computes in f64): a value past f32's range faults
//! where the CPU's would not, and `rand`'s hash of a coordinate differs (its fraction of 1e5/x
//! keeps about three digits). Indices and counts travel as exact f32 values.

use super::context::Gpu;
use crate::cal::DataArray;
use crate::cal::flat::Instr;
use crate::cal::library::Builtin;
use crate::cal::parse::BinOp;
use crate::error::{Error, Result};
use crate::scene::pattern::CalPattern;
use std::collections::HashMap;
use std::sync::Arc;

// Opcodes: keep in step with pattern.wgsl.
const OP_CONST: f32 = 0.0;
const OP_CHAN: f32 = 1.0;
const OP_COPY: f32 = 2.0;
const OP_NEG: f32 = 3.0;
const OP_BIN: f32 = 4.0; // + BinOp: 4 add, 5 sub, 6 mul, 7 div, 8 pow
const OP_LIB1: f32 = 10.0; // + function: see `lib1_code`
const OP_MIN: f32 = 30.0;
const OP_MAX: f32 = 31.0;
const OP_ATAN2: f32 = 32.0;
const OP_ARG: f32 = 40.0;
const OP_SELECT_INDEX: f32 = 41.0;
const OP_JUMP_UNLESS_POSITIVE: f32 = 42.0;
const OP_JUMP_UNLESS_EQUAL: f32 = 43.0;
const OP_JUMP: f32 = 44.0;
const OP_DATA: f32 = 45.0;
const OP_FAULT: f32 = 46.0;

/// Header vec4s before the instructions.
const HEADER: usize = 5;
/// Offsets travel as exact f32 values (scalar offsets into data arrays included).
const MAX_EXACT: usize = 1 << 24;

fn lib1_code(f: Builtin) -> f32 {
    let k = match f {
        Builtin::Sqrt => 0,
        Builtin::Sin => 1,
        Builtin::Cos => 2,
        Builtin::Tan => 3,
        Builtin::Asin => 4,
        Builtin::Acos => 5,
        Builtin::Atan => 6,
        Builtin::Exp => 7,
        Builtin::Log => 8,
        Builtin::Log10 => 9,
        Builtin::Floor => 10,
        Builtin::Ceil => 11,
        Builtin::Rand => 12,
        Builtin::Erf => 13,
        Builtin::Erfc => 14,
        other => unreachable!("{other:?} is not a strict one-argument function"),
    };
    OP_LIB1 + k as f32
}

fn bin_code(op: BinOp) -> f32 {
    OP_BIN
        + match op {
            BinOp::Add => 0.0,
            BinOp::Sub => 1.0,
            BinOp::Mul => 2.0,
            BinOp::Div => 3.0,
            BinOp::Pow => 4.0,
        }
}

/// A ray variable's lane in the shader's channel array: 0–10, `Ts` (24) at 11.
fn chan_lane(c: u8) -> f32 {
    if c == 24 { 11.0 } else { c as f32 }
}

/// An f64 as the f32 the shader computes with, refused past f32's range.
fn single(v: f64, who: &str, what: &str) -> Result<f32> {
    let s = v as f32;
    if s.is_finite() {
        Ok(s)
    } else {
        Err(Error::gpu(format!("{who}: {what} {v} is beyond single precision, which the GPU engine computes in")))
    }
}

fn exact(v: usize, who: &str, what: &str) -> Result<f32> {
    if v >= MAX_EXACT {
        return Err(Error::gpu(format!("{who}: {what} ({v}) is too large for the GPU engine's pattern tables")));
    }
    Ok(v as f32)
}

/// The patterns' records as they are written into the source tables.
#[derive(Default)]
pub struct PatternTables {
    /// Data arrays already written (by address; the Arc held so the address stays theirs):
    /// their base vec4.
    arrays: HashMap<*const DataArray, (Arc<DataArray>, usize)>,
    /// Patterns already written (a modifier shared by several materials), likewise.
    patterns: HashMap<*const CalPattern, (Arc<CalPattern>, usize)>,
}

impl PatternTables {
    /// Write `p` into `tables`; its base vec4. `who` names the material in messages. Errors are
    /// GPU errors, so that `auto` falls back to the CPU engine.
    pub fn push(&mut self, p: &Arc<CalPattern>, tables: &mut Vec<[f32; 4]>, who: &str) -> Result<usize> {
        if let Some((_, base)) = self.patterns.get(&Arc::as_ptr(p)) {
            return Ok(*base);
        }
        let who = format!("{who}: its {} pattern", p.kind.type_name());
        let code =
            p.flatten().map_err(|e| Error::gpu(format!("{who} is not on the GPU engine: {e} (use the CPU engine)")))?;
        let arrays: Vec<usize> = p.data().iter().map(|d| self.array(d, tables, &who)).collect::<Result<_>>()?;
        let base = tables.len();
        exact(base, &who, "the tables' size")?;
        let f = p.frame();
        let args_at = base + HEADER + code.code.len();
        tables.push([code.code.len() as f32, code.out[0] as f32, code.out[1] as f32, code.out[2] as f32]);
        for k in 0..3 {
            tables.push([f.m[0][k] as f32, f.m[1][k] as f32, f.m[2][k] as f32, f.m[3][k] as f32]);
        }
        tables.push([f.sca as f32, p.args().len() as f32, exact(args_at, &who, "the tables' size")?, 0.0]);
        for i in &code.code {
            tables.push(instruction(i, &arrays, &who)?);
        }
        let args: Vec<f32> = p.args().iter().map(|&a| single(a, &who, "real argument")).collect::<Result<_>>()?;
        push_scalars(tables, &args);
        self.patterns.insert(Arc::as_ptr(p), (p.clone(), base));
        Ok(base)
    }

    fn array(&mut self, d: &Arc<DataArray>, tables: &mut Vec<[f32; 4]>, who: &str) -> Result<usize> {
        if let Some((_, at)) = self.arrays.get(&Arc::as_ptr(d)) {
            return Ok(*at);
        }
        let base = tables.len();
        let nd = d.dimensions();
        // Scalars: header 2, 4 per dimension, the points, the values.
        let mut s: Vec<f32> = vec![nd as f32, 0.0];
        let mut points = Vec::new();
        let first_points = 2 + 4 * nd;
        for (org, siz, ne, pts) in d.dims() {
            let at = match pts {
                Some(p) => {
                    let at = first_points + points.len();
                    for &x in p {
                        points.push(single(x, who, "data point")?);
                    }
                    exact(base * 4 + at, who, "a data array's offset")?
                }
                None => -1.0,
            };
            s.extend([single(org, who, "data point")?, single(siz, who, "data span")?, exact(ne, who, "points")?, at]);
        }
        s.extend(points);
        s[1] = exact(base * 4 + s.len(), who, "a data array's offset")?;
        for &v in d.values() {
            s.push(single(v, who, "data value")?);
        }
        exact(base * 4 + s.len(), who, "a data array's size")?;
        push_scalars(tables, &s);
        self.arrays.insert(Arc::as_ptr(d), (d.clone(), base));
        Ok(base)
    }
}

/// `values` four to a vec4, the last padded with zeros.
fn push_scalars(tables: &mut Vec<[f32; 4]>, values: &[f32]) {
    for c in values.chunks(4) {
        let mut v = [0.0; 4];
        v[..c.len()].copy_from_slice(c);
        tables.push(v);
    }
}

fn instruction(i: &Instr, arrays: &[usize], who: &str) -> Result<[f32; 4]> {
    let s = |x: u16| x as f32;
    Ok(match *i {
        Instr::Const { dst, v } => [OP_CONST, s(dst), single(v, who, "constant")?, 0.0],
        Instr::Chan { dst, chan } => [OP_CHAN, s(dst), chan_lane(chan), 0.0],
        Instr::Copy { dst, src } => [OP_COPY, s(dst), s(src), 0.0],
        Instr::Neg { dst } => [OP_NEG, s(dst), 0.0, 0.0],
        Instr::Bin { op, dst, b } => [bin_code(op), s(dst), s(b), 0.0],
        Instr::Lib1 { f, dst } => [lib1_code(f), s(dst), 0.0, 0.0],
        Instr::Pair { f, dst, b } => {
            let op = match f {
                Builtin::Min => OP_MIN,
                Builtin::Max => OP_MAX,
                Builtin::Atan2 => OP_ATAN2,
                other => unreachable!("{other:?} is not a pair function"),
            };
            [op, s(dst), s(b), 0.0]
        }
        Instr::Arg { dst } => [OP_ARG, s(dst), 0.0, 0.0],
        Instr::SelectIndex { dst, n } => [OP_SELECT_INDEX, s(dst), s(n), 0.0],
        Instr::JumpUnlessPositive { cond, to } => [OP_JUMP_UNLESS_POSITIVE, to as f32, s(cond), 0.0],
        Instr::JumpUnlessEqual { a, k, to } => [OP_JUMP_UNLESS_EQUAL, to as f32, s(a), s(k)],
        Instr::Jump { to } => [OP_JUMP, to as f32, 0.0, 0.0],
        Instr::Data { dst, array, coords } => [OP_DATA, s(dst), s(coords), arrays[array as usize] as f32],
        Instr::Fault => [OP_FAULT, 0.0, 0.0, 0.0],
    })
}

/// One ray of [`pattern_check`]: the pattern at `base` in the tables, for a ray along `dir`
/// that met a surface of normal `normal` (as the surface defines it) at `point` after `dist`.
#[derive(Clone, Copy, Debug)]
pub struct PatternProbe {
    pub base: usize,
    pub dir: glam::Vec3,
    pub point: glam::Vec3,
    pub normal: glam::Vec3,
    pub dist: f32,
}

/// For tests: the interpreter's colour for each probe, patterns already written into `tables`
/// ([`PatternTables::push`]), run by the `pattern_check` stage.
pub fn pattern_check(gpu: &Gpu, tables: &[[f32; 4]], probes: &[PatternProbe]) -> Result<Vec<[f32; 3]>> {
    use super::sensors::{pipeline, run_check};
    use super::shaders::Stage;
    let pipeline = pipeline(gpu, Stage::PatternCheck, &Stage::PatternCheck.source(), &[])?;
    let rays: Vec<[f32; 4]> = probes
        .iter()
        .flat_map(|r| {
            let v = |v: glam::Vec3, w: f32| [v.x, v.y, v.z, w];
            [v(r.dir, r.dist), v(r.point, 0.0), v(r.normal, r.base as f32)]
        })
        .collect();
    let table_buf = gpu.storage("the pattern tables", bytemuck::cast_slice(tables))?;
    let ray_buf = gpu.storage("the pattern probes", bytemuck::cast_slice(&rays))?;
    let inputs = [(6, &table_buf), (7, &ray_buf)];
    let values = run_check(gpu, &pipeline, &inputs, 8, probes.len(), 1, "the pattern check")?;
    Ok(values[..probes.len()].iter().map(|v| [v[0], v[1], v[2]]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(kind: &str, strings: &str, reals: &[f64]) -> CalPattern {
        crate::scene::pattern::tests::pattern(kind, strings, reals, "tests/data/cal")
    }

    /// The layout pattern.wgsl reads: header, frame rows, instructions, arguments; data arrays
    /// once each, addressed in scalars.
    #[test]
    fn records_follow_the_documented_layout() {
        let mut tables = vec![[9.0; 4]; 3];
        let mut pt = PatternTables::default();
        let p = Arc::new(pattern(
            "colordata",
            "boost boost boost lamp.dat lamp.dat lamp.dat lamp.cal lamp_alt lamp_azi",
            &[2.0],
        ));
        let base = pt.push(&p, &mut tables, "material 'm'").unwrap();
        // The one array (read three times) comes first, at vec4 3.
        let array = 3;
        assert_eq!(tables[array][0], 2.0, "two dimensions");
        let s = |i: usize| tables[i / 4][i % 4];
        // Dimension 1 is even (0 to 1, 5 points), dimension 2 uneven (5 points listed).
        assert_eq!([s(array * 4 + 2), s(array * 4 + 3), s(array * 4 + 4), s(array * 4 + 5)], [0.0, 1.0, 5.0, -1.0]);
        let points = s(array * 4 + 9) as usize;
        // lamp.dat's azimuths run from 0 to 6.28319 (written to 6 digits).
        assert_eq!((s(points), s(points + 3)), (0.0, 4.7));
        let values = s(array * 4 + 1) as usize;
        assert_eq!((s(values), s(values + 24)), (0.1, 2.5), "lamp.dat's first and last value");
        let code = p.flatten().unwrap();
        assert_eq!(tables[base][0] as usize, code.code.len());
        assert_eq!(tables[base + 4][..2], [1.0, 1.0], "scale 1, one real argument");
        let data_ops: Vec<[f32; 4]> = tables[base + HEADER..base + HEADER + code.code.len()]
            .iter()
            .copied()
            .filter(|i| i[0] == OP_DATA)
            .collect();
        assert_eq!(data_ops.len(), 3);
        assert!(data_ops.iter().all(|i| i[3] == array as f32), "all three read the one array");
        let args_at = tables[base + 4][2] as usize;
        assert_eq!((args_at, tables[args_at][0]), (base + HEADER + code.code.len(), 2.0));
        assert_eq!(tables.len(), args_at + 1);
        // The same pattern again (a modifier of several materials) is written once.
        assert_eq!(pt.push(&p, &mut tables, "material 'n'").unwrap(), base);
        assert_eq!(tables.len(), args_at + 1);
    }

    #[test]
    fn values_past_single_precision_are_refused() {
        let p = Arc::new(pattern("brightfunc", "Dz*1e300 .", &[]));
        let e = PatternTables::default().push(&p, &mut Vec::new(), "material 'm'").unwrap_err();
        assert!(e.message.contains("material 'm'") && e.message.contains("single precision"), "{}", e.message);
    }
}
