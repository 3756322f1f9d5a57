//! A linked [`Program`] flattened into straight-line code over numbered slots, for engines that
//! cannot recurse or walk a tree (the GPU engine's `shaders/pattern.wgsl` interprets it).
//!
//! Every call of a defined function or variable is inlined, its parameters bound to the slots
//! its arguments were evaluated into, so a definition that reaches itself cannot be flattened
//! (it is refused, and the CPU engine evaluates it). `if` and `select` stay lazy: forward jumps
//! skip the arguments not chosen, as calcomp evaluates only the one it returns. Slots are used
//! as a stack whose depth is known while compiling, so the code needs no stack pointer and its
//! slot count is a compile-time bound. [`FlatCode::eval`] is the reference the shader follows.

use super::data::DataArray;
use super::library::Builtin;
use super::parse::BinOp;
use super::program::{Body, Fault, NCHAN, Node, Program, arg_value, binop, select_index};

/// Most instructions in one pattern's code: inlining can grow a file's definitions
/// exponentially, and a pattern past this is left to the CPU engine.
pub const MAX_CODE: usize = 4096;
/// Most slots one pattern's code may use (the shader's slot array).
pub const MAX_SLOTS: usize = 32;

/// One instruction. `dst` is written; "in place" forms read it first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    Const {
        dst: u16,
        v: f64,
    },
    /// A ray variable ([`super::library::channel`]; never a frame channel, which linking folds).
    Chan {
        dst: u16,
        chan: u8,
    },
    Copy {
        dst: u16,
        src: u16,
    },
    /// In place: dst = −dst.
    Neg {
        dst: u16,
    },
    /// In place: dst = dst op b.
    Bin {
        op: BinOp,
        dst: u16,
        b: u16,
    },
    /// In place: dst = f(dst) for a strict one-argument function.
    Lib1 {
        f: Builtin,
        dst: u16,
    },
    /// In place: dst = f(dst, b) for `min`, `max` (folded pairwise) and `atan2`.
    Pair {
        f: Builtin,
        dst: u16,
        b: u16,
    },
    /// In place: dst = arg(dst), the modifier's real argument.
    Arg {
        dst: u16,
    },
    /// In place: dst = select's index of dst among `n` arguments (the index's included),
    /// a fault out of range.
    SelectIndex {
        dst: u16,
        n: u16,
    },
    /// Go to `to` unless slot `cond` is positive (`if`).
    JumpUnlessPositive {
        cond: u16,
        to: u32,
    },
    /// Go to `to` unless slot `a` holds `k` (a select index).
    JumpUnlessEqual {
        a: u16,
        k: u16,
        to: u32,
    },
    Jump {
        to: u32,
    },
    /// dst = data array `array` interpolated at the coordinates in slots `coords..`.
    Data {
        dst: u16,
        array: u8,
        coords: u16,
    },
    /// No value (a parameter past those bound).
    Fault,
}

/// Why a program cannot be flattened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlatError {
    /// A definition reaches itself.
    Recursive,
    /// More than [`MAX_CODE`] instructions.
    TooLong,
    /// More than [`MAX_SLOTS`] slots.
    TooManySlots,
}

impl std::fmt::Display for FlatError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FlatError::Recursive => write!(f, "a definition that calls itself (recursion)"),
            FlatError::TooLong => write!(f, "more than {MAX_CODE} operations once its definitions are inlined"),
            FlatError::TooManySlots => write!(f, "expressions nested deeper than {MAX_SLOTS} values"),
        }
    }
}

/// A pattern's flattened code: run it, then read the three colour channels from `out`.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatCode {
    pub code: Vec<Instr>,
    pub slots: usize,
    pub out: [u16; 3],
}

/// Flattens one program's roots into one piece of code.
pub struct Flattener<'p> {
    prog: &'p Program,
    code: Vec<Instr>,
    /// Slots held by the caller ([`Flattener::reserve`]); temporaries go above.
    reserved: usize,
    slots: usize,
    /// Bodies being inlined, to refuse recursion.
    open: Vec<u32>,
}

type Flat<T> = std::result::Result<T, FlatError>;

impl<'p> Flattener<'p> {
    pub fn new(prog: &'p Program) -> Self {
        Flattener { prog, code: Vec::new(), reserved: 0, slots: 0, open: Vec::new() }
    }

    /// `n` consecutive slots for the caller's values (outputs, data values); the first.
    pub fn reserve(&mut self, n: usize) -> Flat<u16> {
        let first = self.reserved;
        self.reserved += n;
        self.touch(self.reserved)?;
        Ok(first as u16)
    }

    /// Evaluate root `root` into `dst`, its parameters bound to `params`.
    pub fn root(&mut self, root: usize, dst: u16, params: &[u16]) -> Flat<()> {
        let node = &self.prog.roots[root].node;
        self.node(node, dst, self.reserved as u16, params)
    }

    /// Interpolate data array `array` at the coordinates in `coords..` into `dst`.
    pub fn data(&mut self, dst: u16, array: u8, coords: u16) -> Flat<()> {
        self.emit(Instr::Data { dst, array, coords })
    }

    pub fn finish(self, out: [u16; 3]) -> FlatCode {
        FlatCode { code: self.code, slots: self.slots, out }
    }

    fn emit(&mut self, i: Instr) -> Flat<()> {
        if self.code.len() >= MAX_CODE {
            return Err(FlatError::TooLong);
        }
        self.code.push(i);
        Ok(())
    }

    /// Slots `..n` are in use.
    fn touch(&mut self, n: usize) -> Flat<()> {
        if n > MAX_SLOTS {
            return Err(FlatError::TooManySlots);
        }
        self.slots = self.slots.max(n);
        Ok(())
    }

    /// A jump whose target is patched by [`Flattener::land`].
    fn jump(&mut self, i: Instr) -> Flat<usize> {
        self.emit(i)?;
        Ok(self.code.len() - 1)
    }

    /// Point the jump at `at` to the next instruction.
    fn land(&mut self, at: usize) {
        let here = self.code.len() as u32;
        match &mut self.code[at] {
            Instr::Jump { to } | Instr::JumpUnlessPositive { to, .. } | Instr::JumpUnlessEqual { to, .. } => *to = here,
            other => unreachable!("not a jump: {other:?}"),
        }
    }

    fn body(&mut self, i: u32, dst: u16, free: u16, params: &[u16]) -> Flat<()> {
        if self.open.contains(&i) {
            return Err(FlatError::Recursive);
        }
        self.open.push(i);
        let Body { node, .. } = &self.prog.bodies[i as usize];
        self.node(node, dst, free, params)?;
        self.open.pop();
        Ok(())
    }

    /// Evaluate the arguments into `free..`; the slot after the last.
    fn args(&mut self, args: &[Node], free: u16, params: &[u16]) -> Flat<u16> {
        for (k, a) in args.iter().enumerate() {
            let slot = free + k as u16;
            self.node(a, slot, slot + 1, params)?;
        }
        Ok(free + args.len() as u16)
    }

    /// Evaluate `n` into `dst`, using slots from `free` (> dst) for temporaries.
    fn node(&mut self, n: &Node, dst: u16, free: u16, params: &[u16]) -> Flat<()> {
        self.touch(free as usize)?;
        match n {
            Node::Num(v) => self.emit(Instr::Const { dst, v: *v }),
            Node::Chan(c) => self.emit(Instr::Chan { dst, chan: *c }),
            Node::Param(i) => match params.get(*i as usize) {
                Some(&src) => self.emit(Instr::Copy { dst, src }),
                None => self.emit(Instr::Fault),
            },
            Node::Var(i) => self.body(*i, dst, free, &[]),
            Node::Call(i, args) => {
                let end = self.args(args, free, params)?;
                let bound: Vec<u16> = (free..end).collect();
                self.body(*i, dst, end, &bound)
            }
            Node::Neg(a) => {
                self.node(a, dst, free, params)?;
                self.emit(Instr::Neg { dst })
            }
            Node::Bin(op, ab) => {
                self.node(&ab[0], dst, free, params)?;
                self.node(&ab[1], free, free + 1, params)?;
                self.emit(Instr::Bin { op: *op, dst, b: free })
            }
            Node::Lib1(f, a) => {
                self.node(a, dst, free, params)?;
                self.emit(Instr::Lib1 { f: *f, dst })
            }
            Node::Lib(f, args) => self.library(*f, args, dst, free, params),
        }
    }

    fn library(&mut self, f: Builtin, args: &[Node], dst: u16, free: u16, params: &[u16]) -> Flat<()> {
        match f {
            Builtin::If => {
                self.node(&args[0], free, free + 1, params)?;
                let to_else = self.jump(Instr::JumpUnlessPositive { cond: free, to: 0 })?;
                self.node(&args[1], dst, free, params)?;
                let to_end = self.jump(Instr::Jump { to: 0 })?;
                self.land(to_else);
                self.node(&args[2], dst, free, params)?;
                self.land(to_end);
                Ok(())
            }
            Builtin::Select => {
                let k = free;
                self.node(&args[0], k, k + 1, params)?;
                self.emit(Instr::SelectIndex { dst: k, n: args.len() as u16 })?;
                let mut ends = Vec::new();
                for (i, a) in args.iter().enumerate() {
                    let next = self.jump(Instr::JumpUnlessEqual { a: k, k: i as u16, to: 0 })?;
                    if i == 0 {
                        self.emit(Instr::Const { dst, v: (args.len() - 1) as f64 })?;
                    } else {
                        self.node(a, dst, k + 1, params)?;
                    }
                    ends.push(self.jump(Instr::Jump { to: 0 })?);
                    self.land(next);
                }
                // SelectIndex faults on an index out of range, so one case always runs.
                for e in ends {
                    self.land(e);
                }
                Ok(())
            }
            Builtin::Arg => {
                self.node(&args[0], dst, free, params)?;
                self.emit(Instr::Arg { dst })
            }
            Builtin::Min | Builtin::Max | Builtin::Atan2 => {
                self.node(&args[0], dst, free, params)?;
                for a in &args[1..] {
                    self.node(a, free, free + 1, params)?;
                    self.emit(Instr::Pair { f, dst, b: free })?;
                }
                Ok(())
            }
            // Linking turns strict one-argument calls into Lib1.
            f => {
                self.node(&args[0], dst, free, params)?;
                self.emit(Instr::Lib1 { f, dst })
            }
        }
    }
}

impl FlatCode {
    /// Run the code for the ray variables `ch` with the modifier's real arguments `args` and its
    /// data arrays: the three channels, or the fault that stopped it.
    pub fn eval(&self, ch: &[f64; NCHAN], args: &[f64], data: &[&DataArray]) -> Result<[f64; 3], Fault> {
        let mut s = vec![0.0f64; self.slots];
        let mut pc = 0usize;
        let ok = |v: f64| if v.is_finite() { Ok(v) } else { Err(Fault::Domain) };
        while pc < self.code.len() {
            let i = self.code[pc];
            pc += 1;
            match i {
                Instr::Const { dst, v } => s[dst as usize] = v,
                Instr::Chan { dst, chan } => s[dst as usize] = ch[chan as usize],
                Instr::Copy { dst, src } => s[dst as usize] = s[src as usize],
                Instr::Neg { dst } => s[dst as usize] = -s[dst as usize],
                Instr::Bin { op, dst, b } => s[dst as usize] = binop(op, s[dst as usize], s[b as usize])?,
                Instr::Lib1 { f, dst } => s[dst as usize] = f.apply(&[s[dst as usize]]).ok_or(Fault::Domain)?,
                Instr::Pair { f, dst, b } => {
                    s[dst as usize] = f.apply(&[s[dst as usize], s[b as usize]]).ok_or(Fault::Domain)?
                }
                Instr::Arg { dst } => s[dst as usize] = arg_value(args, s[dst as usize])?,
                Instr::SelectIndex { dst, n } => s[dst as usize] = select_index(s[dst as usize], n as usize)? as f64,
                Instr::JumpUnlessPositive { cond, to } => {
                    if s[cond as usize] <= 0.0 {
                        pc = to as usize;
                    }
                }
                Instr::JumpUnlessEqual { a, k, to } => {
                    if s[a as usize] != k as f64 {
                        pc = to as usize;
                    }
                }
                Instr::Jump { to } => pc = to as usize,
                Instr::Data { dst, array, coords } => {
                    let d = data[array as usize];
                    let c = coords as usize;
                    s[dst as usize] = ok(d.value(&s[c..c + d.dimensions()]))?;
                }
                Instr::Fault => return Err(Fault::Domain),
            }
        }
        Ok(self.out.map(|o| s[o as usize]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cal::{CalFile, Frame, Root};

    /// Definitions the random expressions call: functions of one, two and three parameters
    /// (one lazy through `if`, one through `select`), and a variable of the ray.
    const DEFS: &str = "f(a, b) = a*b - sin(a);\n\
                        g(x) = if(x, f(x, 2), -x);\n\
                        h = g(Dx) + Py;\n\
                        k(x, y, z) = select(1 + floor(3*abs(x)), y, z, x*y);\n";

    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            // SplitMix64: a fixed, portable sequence.
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A random expression `depth` levels deep over every construct the flattener handles.
    fn expr(r: &mut Rng, depth: u32) -> String {
        const LEAVES: [&str; 14] = ["Dx", "Dy", "Dz", "Nx", "Px", "Py", "Pz", "T", "Rdot", "Ts", "A1", "A2", "h", "S"];
        const FN1: [&str; 15] = [
            "sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "exp", "log", "log10", "floor", "ceil", "rand", "erf",
            "erfc",
        ];
        if depth == 0 || r.below(5) == 0 {
            return match r.below(3) {
                0 => format!("({:.3})", r.unit() * 4.0 - 2.0),
                _ => LEAVES[r.below(LEAVES.len() as u64) as usize].to_string(),
            };
        }
        let pick = r.below(14);
        let mut e = || expr(r, depth - 1);
        let (a, b) = (e(), e());
        match pick {
            0 => format!("({a} + {b})"),
            1 => format!("({a} - {b})"),
            2 => format!("({a} * {b})"),
            3 => format!("({a} / {b})"),
            4 => format!("({a} ^ {b})"),
            5 => format!("(-{a})"),
            6 => format!("{}({a})", FN1[(a.len() + b.len()) % FN1.len()]),
            7 => format!("if({a}, {b}, {})", e()),
            8 => format!("select({a}, {b}, {}, {})", e(), e()),
            9 => format!("min({a}, {b}, {})", e()),
            10 => format!("max({a}, {b})"),
            11 => format!("atan2({a}, {b})"),
            12 => format!("arg({a})"),
            _ => match (a.len() + b.len()) % 3 {
                0 => format!("f({a}, {b})"),
                1 => format!("g({a})"),
                _ => format!("k({a}, {b}, {})", e()),
            },
        }
    }

    /// 2,000 random expressions × 8 rays: the flattened code's value (or fault) is the tree
    /// walk's, exactly.
    #[test]
    fn random_expressions_flatten_to_the_tree_walk() {
        let file = CalFile::parse(DEFS, "defs.cal").unwrap();
        let mut r = Rng(2026);
        let (mut compared, mut faults, mut refused) = (0, 0, 0);
        for n in 0..2000 {
            let text = expr(&mut r, 4);
            let root = Root::expression(&text, "random").unwrap();
            // A constant part without a finite value is refused when linking, as it should be.
            let Ok(prog) = Program::link(Some(&file), &[root], &[0.7, -1.3], Frame::IDENTITY) else { continue };
            let mut f = Flattener::new(&prog);
            let out = f.reserve(1).unwrap();
            match f.root(0, out, &[]) {
                Ok(()) => {}
                Err(FlatError::TooManySlots | FlatError::TooLong) => {
                    refused += 1;
                    continue;
                }
                Err(e) => panic!("{text}: {e}"),
            }
            let code = f.finish([out; 3]);
            for _ in 0..8 {
                let mut v = || r.unit() * 2.0 - 1.0;
                let (d, nrm, p) = ([v(), v(), v()], [v(), v(), v()], [3.0 * v(), 3.0 * v(), 3.0 * v()]);
                let ch = Frame::IDENTITY.channels(d, nrm, p, 1.0 + v().abs());
                let tree = prog.eval(0, &ch, &[]);
                let flat = code.eval(&ch, prog.args(), &[]).map(|c| c[0]);
                assert_eq!(tree.map(f64::to_bits), flat.map(f64::to_bits), "expression {n}: {text}");
                compared += 1;
                faults += tree.is_err() as usize;
            }
        }
        println!("{compared} evaluations, {faults} faults, {refused} expressions past the bounds");
        assert!(compared > 10_000 && faults > 500 && faults < compared / 2, "{compared} compared, {faults} faults");
    }
}
