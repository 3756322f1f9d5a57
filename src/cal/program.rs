//! Linking definitions into a program and evaluating it per ray.
//!
//! A [`Program`] is one modifier's expressions (its roots) with every name they reach resolved:
//! parameters to frame slots, definitions to bodies, ray variables to channels, library functions
//! to [`Builtin`]s. Only what the roots reach is linked, so a file may hold definitions Solstice
//! cannot evaluate as long as they are not used. Constant parts are folded while linking: the
//! modifier's real arguments (`arg(n)`, `A1`…), `:` constants, the transform's channels and any
//! operation on constants, so that `A7*Dx` costs one multiplication per ray.
//!
//! Names resolve as calcomp's contexts do: a body from a file sees the file's definitions first,
//! then the standard ones; a standard body sees only the standard ones. The last definition of a
//! name in a file wins. Evaluation is a walk of the tree; its stack is bounded by a budget
//! ([`MAX_STACK`]: the tree depth of each body entered is charged) and its work by [`MAX_STEPS`],
//! so that runaway recursion is refused instead of overflowing the stack or hanging.

use super::library::{self, Builtin};
use super::parse::{self, BinOp, Definition, Expr};
use crate::error::{Error, Result};
use std::cell::Cell;
use std::collections::HashMap;
use std::sync::OnceLock;

/// Evaluation stack budget: the sum of the tree depths of the bodies being evaluated.
pub const MAX_STACK: u32 = 1024;
/// Most function calls and variable evaluations in one evaluation.
pub const MAX_STEPS: u32 = 1_000_000;
/// Linking's stack bound: expression levels being linked at once, through all the definitions
/// entered (a chain a = b; b = c; … counts each).
const MAX_LINK_DEPTH: usize = 1000;

/// The number of ray variables ([`library::channel`]).
pub const NCHAN: usize = 25;

/// Why an evaluation has no value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// A domain or range error (calcomp's EDOM/ERANGE): sqrt(-1), division by zero, a real
    /// argument past the last.
    Domain,
    /// Recursion deeper than [`MAX_STACK`] allows.
    Depth,
    /// More than [`MAX_STEPS`] calls.
    Steps,
    /// `arg(n)` (or `An`) beyond the modifier's real arguments.
    Argument,
}

/// Parsed definitions of one `.cal` text, the last definition of each name kept.
#[derive(Clone, Debug)]
pub struct CalFile {
    /// The file's name in messages.
    pub source: String,
    defs: HashMap<String, Definition>,
}

impl CalFile {
    pub fn parse(text: &str, source: &str) -> Result<CalFile> {
        let mut defs = HashMap::new();
        for d in parse::parse_definitions(text, source)? {
            defs.insert(d.name.clone(), d);
        }
        Ok(CalFile { source: source.to_string(), defs })
    }

    /// Names defined, in no particular order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.defs.keys().map(String::as_str)
    }

    /// How many parameters `name` takes: Some(0) for a variable, None if it is not defined here.
    pub fn params(&self, name: &str) -> Option<usize> {
        self.defs.get(name).map(|d| d.params.as_ref().map_or(0, Vec::len))
    }
}

/// The standard definitions ([`library::STANDARD_CAL`]), parsed once.
pub fn standard() -> &'static CalFile {
    static STD: OnceLock<CalFile> = OnceLock::new();
    STD.get_or_init(|| {
        CalFile::parse(library::STANDARD_CAL, "standard definitions").expect("standard .cal text parses")
    })
}

/// The pattern's coordinate frame: RADIANCE's `funcxf`, the inverse of the modifier's transform
/// (world to pattern space, rows as in RADIANCE: p' = p·m), and its scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub m: [[f64; 4]; 4],
    pub sca: f64,
}

impl Frame {
    pub const IDENTITY: Frame =
        Frame { m: [[1., 0., 0., 0.], [0., 1., 0., 0.], [0., 0., 1., 0.], [0., 0., 0., 1.]], sca: 1.0 };

    /// The ray variables for a ray travelling along `dir` that met a surface with normal
    /// `normal` at `point` after `dist`; `rdot` = −dir·normal (rt/func.c's chanvalue).
    pub fn channels(&self, dir: [f64; 3], normal: [f64; 3], point: [f64; 3], dist: f64) -> [f64; NCHAN] {
        let m = &self.m;
        let mut c = [0.0; NCHAN];
        for k in 0..3 {
            c[k] = (dir[0] * m[0][k] + dir[1] * m[1][k] + dir[2] * m[2][k]) / self.sca;
            c[3 + k] = (normal[0] * m[0][k] + normal[1] * m[1][k] + normal[2] * m[2][k]) / self.sca;
            c[6 + k] = point[0] * m[0][k] + point[1] * m[1][k] + point[2] * m[2][k] + m[3][k];
        }
        c[9] = dist * self.sca;
        let rod = -(dir[0] * normal[0] + dir[1] * normal[1] + dir[2] * normal[2]);
        c[10] = rod.clamp(-1.0, 1.0);
        self.frame_channels(&mut c);
        c[24] = c[9];
        c
    }

    /// S, the origin T and the unit vectors I, J, K.
    fn frame_channels(&self, c: &mut [f64; NCHAN]) {
        let m = &self.m;
        c[11] = self.sca;
        for k in 0..3 {
            c[12 + k] = m[3][k];
            c[15 + k] = m[0][k] / self.sca;
            c[18 + k] = m[1][k] / self.sca;
            c[21 + k] = m[2][k] / self.sca;
        }
    }
}

/// A linked expression node.
#[derive(Clone, Debug)]
pub(super) enum Node {
    Num(f64),
    Chan(u8),
    Param(u16),
    /// A non-constant variable: index into `Program::bodies`.
    Var(u32),
    /// A call of a defined function.
    Call(u32, Box<[Node]>),
    Lib(Builtin, Box<[Node]>),
    /// A strict one-argument library function (sqrt, cos, …): the common case, without an
    /// argument array.
    Lib1(Builtin, Box<Node>),
    Neg(Box<Node>),
    Bin(BinOp, Box<[Node; 2]>),
}

#[derive(Clone, Debug)]
pub(super) struct Body {
    pub(super) node: Node,
    /// Tree depth of `node`, charged against the stack budget when it is entered.
    pub(super) depth: u32,
}

/// One expression to link: `expr`, whose names `params` are the evaluation's parameters (the
/// value handed to brightdata's function, say); `source` names it in messages.
#[derive(Clone, Debug)]
pub struct Root {
    pub expr: Expr,
    pub params: Vec<String>,
    pub source: String,
}

impl Root {
    /// An expression with no parameters (a brightfunc argument, a data coordinate).
    pub fn expression(text: &str, source: &str) -> Result<Root> {
        Ok(Root { expr: parse::parse_expression(text, source)?, params: Vec::new(), source: source.to_string() })
    }

    /// `name(x1, …, xn)` of the evaluation's n values (brightdata's `noneg`, colordata's `red`).
    pub fn call(name: &str, n: usize, source: &str) -> Root {
        let params: Vec<String> = (1..=n).map(|i| format!("$x{i}")).collect();
        let args = params.iter().map(|p| Expr::Name(p.clone(), 0)).collect();
        Root { expr: Expr::Call(name.to_string(), args, 0), params, source: source.to_string() }
    }
}

/// A modifier's linked expressions, ready to evaluate per ray.
#[derive(Clone, Debug)]
pub struct Program {
    pub(super) bodies: Vec<Body>,
    pub(super) roots: Vec<Body>,
    /// How many parameters each root takes.
    root_params: Vec<usize>,
    pub(super) args: Vec<f64>,
    pub frame: Frame,
}

/// Where a name is looked up: the file (if any) then the standard definitions; `level` 1 skips
/// the file (for bodies of standard definitions).
struct Linker<'a> {
    tables: [Option<&'a CalFile>; 2],
    args: &'a [f64],
    frame_consts: [f64; NCHAN],
    bodies: Vec<Option<Body>>,
    index: HashMap<(usize, String), u32>,
    nesting: usize,
}

/// What a body's names may refer to besides definitions.
struct Scope<'s> {
    level: usize,
    params: &'s [String],
    source: &'s str,
}

fn depth_of(n: &Node) -> u32 {
    match n {
        Node::Num(_) | Node::Chan(_) | Node::Param(_) | Node::Var(_) => 1,
        Node::Call(_, a) | Node::Lib(_, a) => 1 + a.iter().map(depth_of).max().unwrap_or(0),
        Node::Neg(a) | Node::Lib1(_, a) => 1 + depth_of(a),
        Node::Bin(_, ab) => 1 + depth_of(&ab[0]).max(depth_of(&ab[1])),
    }
}

pub(super) fn binop(op: BinOp, a: f64, b: f64) -> std::result::Result<f64, Fault> {
    let v = match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => {
            if b == 0.0 {
                return Err(Fault::Domain);
            }
            a / b
        }
        BinOp::Pow => a.powf(b),
    };
    if v.is_finite() { Ok(v) } else { Err(Fault::Domain) }
}

impl<'a> Linker<'a> {
    fn err(&self, scope: &Scope, line: u32, what: impl std::fmt::Display) -> Error {
        if line == 0 {
            Error::parse(format!("{}: {what}", scope.source))
        } else {
            Error::parse(format!("{}:{line}: {what}", scope.source))
        }
    }

    /// The definition of `name` visible from `level`, and the level it was found at.
    fn find(&self, level: usize, name: &str) -> Option<(usize, &'a Definition)> {
        (level..2).find_map(|l| self.tables[l].and_then(|t| t.defs.get(name)).map(|d| (l, d)))
    }

    /// Link definition `name` found at `level`; its body index.
    fn definition(&mut self, level: usize, def: &'a Definition) -> Result<u32> {
        let key = (level, def.name.clone());
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let source = self.tables[level].map_or("", |t| t.source.as_str());
        if self.nesting > MAX_LINK_DEPTH {
            return Err(Error::parse(format!(
                "{source}:{}: definitions nested too deeply (more than {MAX_LINK_DEPTH} levels) at '{}'",
                def.line, def.name
            )));
        }
        let i = self.bodies.len() as u32;
        self.bodies.push(None);
        self.index.insert(key, i);
        let empty = Vec::new();
        let params = def.params.as_ref().unwrap_or(&empty);
        let scope = Scope { level, params, source };
        let node = self.expr(&def.body, &scope)?;
        let depth = depth_of(&node);
        self.bodies[i as usize] = Some(Body { node, depth });
        Ok(i)
    }

    fn expr(&mut self, e: &Expr, scope: &Scope) -> Result<Node> {
        self.nesting += 1;
        if self.nesting > MAX_LINK_DEPTH {
            return Err(self.err(
                scope,
                0,
                format!("definitions nested too deeply (more than {MAX_LINK_DEPTH} levels)"),
            ));
        }
        let node = self.expr_inner(e, scope);
        self.nesting -= 1;
        node
    }

    fn expr_inner(&mut self, e: &Expr, scope: &Scope) -> Result<Node> {
        Ok(match e {
            Expr::Num(v) => Node::Num(*v),
            Expr::Name(name, line) => self.name(name, *line, scope)?,
            Expr::Call(name, args, line) => self.call(name, args, *line, scope)?,
            Expr::Neg(a) => match self.expr(a, scope)? {
                Node::Num(v) => Node::Num(-v),
                n => Node::Neg(Box::new(n)),
            },
            Expr::Binary(op, a, b) => {
                let (a, b) = (self.expr(a, scope)?, self.expr(b, scope)?);
                if let (Node::Num(x), Node::Num(y)) = (&a, &b) {
                    let v = binop(*op, *x, *y).map_err(|_| {
                        self.err(scope, 0, format!("constant expression {x} {op:?} {y} has no finite value"))
                    })?;
                    return Ok(Node::Num(v));
                }
                Node::Bin(*op, Box::new([a, b]))
            }
        })
    }

    fn name(&mut self, name: &str, line: u32, scope: &Scope) -> Result<Node> {
        if let Some(i) = scope.params.iter().position(|p| p == name) {
            return Ok(Node::Param(i as u16));
        }
        if let Some((level, def)) = self.find(scope.level, name) {
            if def.params.is_some() {
                return Err(self.err(
                    scope,
                    line,
                    format!("function '{name}' is used as a variable (without arguments)"),
                ));
            }
            let i = self.definition(level, def)?;
            return Ok(match &self.bodies[i as usize] {
                Some(Body { node: Node::Num(v), .. }) => Node::Num(*v),
                _ => Node::Var(i),
            });
        }
        if let Some(c) = library::channel(name) {
            if (library::FIRST_FRAME_CHANNEL..=library::LAST_FRAME_CHANNEL).contains(&c) {
                return Ok(Node::Num(self.frame_consts[c]));
            }
            return Ok(Node::Chan(c as u8));
        }
        Err(self.err(scope, line, format!("undefined variable '{name}'")))
    }

    fn call(&mut self, name: &str, args: &[Expr], line: u32, scope: &Scope) -> Result<Node> {
        if scope.params.iter().any(|p| p == name) {
            return Err(self.err(
                scope,
                line,
                format!("parameter '{name}' is called as a function (functions passed as arguments are not supported)"),
            ));
        }
        if let Some((level, def)) = self.find(scope.level, name) {
            let Some(params) = &def.params else {
                // calcomp evaluates a variable called with arguments as the variable.
                return self.name(name, line, scope);
            };
            if args.len() < params.len() {
                return Err(self.err(
                    scope,
                    line,
                    format!("'{name}' takes {} arguments, called with {}", params.len(), args.len()),
                ));
            }
            let linked: Vec<Node> = args.iter().map(|a| self.expr(a, scope)).collect::<Result<_>>()?;
            let i = self.definition(level, def)?;
            return Ok(Node::Call(i, linked.into_boxed_slice()));
        }
        let Some(f) = Builtin::from_name(name) else {
            return Err(self.err(scope, line, format!("undefined function '{name}'")));
        };
        let (lo, hi) = f.arity();
        if args.len() < lo || args.len() > hi {
            let want = if lo == hi { format!("{lo}") } else { format!("at least {lo}") };
            return Err(self.err(scope, line, format!("{name}() takes {want} arguments, called with {}", args.len())));
        }
        let num = |n: &Node| if let Node::Num(v) = n { Some(*v) } else { None };
        // A constant condition or index links only the argument chosen, as calcomp evaluates
        // only that one (`if(AC - .5, A1*v, v)` with no real arguments never reads A1).
        if matches!(f, Builtin::If | Builtin::Select) {
            let first = self.expr(&args[0], scope)?;
            if let Some(c) = num(&first) {
                let k = if f == Builtin::If {
                    if c > 0.0 { 1 } else { 2 }
                } else {
                    select_index(c, args.len())
                        .map_err(|_| self.err(scope, line, format!("select({c}, …) with {} choices", args.len() - 1)))?
                };
                if k == 0 {
                    return Ok(Node::Num((args.len() - 1) as f64));
                }
                return self.expr(&args[k], scope);
            }
        }
        let linked: Vec<Node> = args.iter().map(|a| self.expr(a, scope)).collect::<Result<_>>()?;
        match f {
            Builtin::Arg => {
                // Past the last argument stays a node that faults: an error only if evaluated.
                if let Some(Ok(v)) = num(&linked[0]).map(|n| arg_value(self.args, n)) {
                    return Ok(Node::Num(v));
                }
            }
            _ => {
                let values: Option<Vec<f64>> = linked.iter().map(num).collect();
                if let Some(values) = values {
                    let v = f.apply(&values).ok_or_else(|| {
                        self.err(scope, line, format!("{name}({values:?}) has no finite value (a constant expression)"))
                    })?;
                    return Ok(Node::Num(v));
                }
            }
        }
        if f.arity() == (1, 1) && f != Builtin::Arg {
            let mut linked = linked;
            return Ok(Node::Lib1(f, Box::new(linked.swap_remove(0))));
        }
        Ok(Node::Lib(f, linked.into_boxed_slice()))
    }
}

/// select's index rounded as calcomp rounds it: 0 asks for the count.
pub(super) fn select_index(n: f64, nargs: usize) -> std::result::Result<usize, Fault> {
    let k = (n + 0.5).floor();
    if n < -0.5 || k >= nargs as f64 { Err(Fault::Domain) } else { Ok(k as usize) }
}

/// arg(n) rounded as rt/func.c rounds it: below 1 the count.
pub(super) fn arg_value(args: &[f64], n: f64) -> std::result::Result<f64, Fault> {
    let k = (n + 0.5).floor();
    if k < 1.0 {
        return Ok(args.len() as f64);
    }
    if k > args.len() as f64 { Err(Fault::Argument) } else { Ok(args[k as usize - 1]) }
}

impl Program {
    /// Link `roots` against `file` (None: RADIANCE's `.`, no file) and the standard definitions,
    /// with the modifier's real `args` and coordinate `frame`.
    pub fn link(file: Option<&CalFile>, roots: &[Root], args: &[f64], frame: Frame) -> Result<Program> {
        let mut frame_consts = [0.0; NCHAN];
        frame.frame_channels(&mut frame_consts);
        let mut l = Linker {
            tables: [file, Some(standard())],
            args,
            frame_consts,
            bodies: Vec::new(),
            index: HashMap::new(),
            nesting: 0,
        };
        let mut linked = Vec::with_capacity(roots.len());
        for r in roots {
            let scope = Scope { level: 0, params: &r.params, source: &r.source };
            let node = l.expr(&r.expr, &scope)?;
            linked.push(Body { depth: depth_of(&node), node });
        }
        let bodies = l.bodies.into_iter().map(|b| b.expect("every linked body is finished")).collect();
        let root_params = roots.iter().map(|r| r.params.len()).collect();
        Ok(Program { bodies, roots: linked, root_params, args: args.to_vec(), frame })
    }

    /// The modifier's real arguments.
    pub fn args(&self) -> &[f64] {
        &self.args
    }

    pub fn root_count(&self) -> usize {
        self.roots.len()
    }

    /// How many real arguments the modifier has.
    pub fn arg_count(&self) -> usize {
        self.args.len()
    }

    /// How many parameter values root `root` takes.
    pub fn param_count(&self, root: usize) -> usize {
        self.root_params[root]
    }

    /// The value of root `root` for the ray variables `channels` and parameter values `params`.
    pub fn eval(&self, root: usize, channels: &[f64; NCHAN], params: &[f64]) -> std::result::Result<f64, Fault> {
        let body = &self.roots[root];
        if let Node::Num(v) = body.node {
            return Ok(v);
        }
        let e = Evaluator { prog: self, ch: channels, steps: Cell::new(0) };
        let budget = MAX_STACK.checked_sub(body.depth).ok_or(Fault::Depth)?;
        e.eval(&body.node, params, budget)
    }

    /// Whether root `root` is a constant (no ray variable reaches it), and its value.
    pub fn constant(&self, root: usize) -> Option<f64> {
        if let Node::Num(v) = self.roots[root].node { Some(v) } else { None }
    }
}

struct Evaluator<'p> {
    prog: &'p Program,
    ch: &'p [f64; NCHAN],
    steps: Cell<u32>,
}

/// Arguments evaluated into a small array, or a vector for long lists.
const INLINE_ARGS: usize = 8;

impl Evaluator<'_> {
    fn step(&self) -> std::result::Result<(), Fault> {
        let s = self.steps.get() + 1;
        self.steps.set(s);
        if s > MAX_STEPS { Err(Fault::Steps) } else { Ok(()) }
    }

    fn enter(&self, body: &Body, params: &[f64], budget: u32) -> std::result::Result<f64, Fault> {
        self.step()?;
        let budget = budget.checked_sub(body.depth).ok_or(Fault::Depth)?;
        self.eval(&body.node, params, budget)
    }

    fn with_args<T>(
        &self,
        args: &[Node],
        frame: &[f64],
        budget: u32,
        f: impl FnOnce(&[f64]) -> std::result::Result<T, Fault>,
    ) -> std::result::Result<T, Fault> {
        if args.len() <= INLINE_ARGS {
            let mut buf = [0.0; INLINE_ARGS];
            for (slot, a) in buf.iter_mut().zip(args) {
                *slot = self.eval(a, frame, budget)?;
            }
            f(&buf[..args.len()])
        } else {
            let v: Vec<f64> =
                args.iter().map(|a| self.eval(a, frame, budget)).collect::<std::result::Result<_, _>>()?;
            f(&v)
        }
    }

    fn eval(&self, n: &Node, frame: &[f64], budget: u32) -> std::result::Result<f64, Fault> {
        match n {
            Node::Num(v) => Ok(*v),
            Node::Chan(c) => Ok(self.ch[*c as usize]),
            Node::Param(i) => frame.get(*i as usize).copied().ok_or(Fault::Domain),
            Node::Var(i) => self.enter(&self.prog.bodies[*i as usize], &[], budget),
            Node::Neg(a) => Ok(-self.eval(a, frame, budget)?),
            Node::Lib1(f, a) => {
                let x = self.eval(a, frame, budget)?;
                f.apply(&[x]).ok_or(Fault::Domain)
            }
            Node::Bin(op, ab) => {
                let a = self.eval(&ab[0], frame, budget)?;
                let b = self.eval(&ab[1], frame, budget)?;
                binop(*op, a, b)
            }
            Node::Call(i, args) => {
                let body = &self.prog.bodies[*i as usize];
                self.with_args(args, frame, budget, |values| self.enter(body, values, budget))
            }
            Node::Lib(f, args) => match f {
                Builtin::If => {
                    let c = self.eval(&args[0], frame, budget)?;
                    self.eval(&args[if c > 0.0 { 1 } else { 2 }], frame, budget)
                }
                Builtin::Select => {
                    let k = select_index(self.eval(&args[0], frame, budget)?, args.len())?;
                    if k == 0 { Ok((args.len() - 1) as f64) } else { self.eval(&args[k], frame, budget) }
                }
                Builtin::Arg => arg_value(&self.prog.args, self.eval(&args[0], frame, budget)?),
                f => self.with_args(args, frame, budget, |values| f.apply(values).ok_or(Fault::Domain)),
            },
        }
    }
}
