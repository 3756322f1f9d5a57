//! What every expression can use without a file: the native functions (calcomp's calfunc.c list
//! and RADIANCE's ray functions `arg`, `erf`, `erfc`), the ray variables (`Dx` … `Kz`, as rt/func.c
//! defines them), the standard definitions that RADIANCE reads from rayinit.cal, and a fallback
//! for `illum.cal` (mkillum's coordinate functions). The two `.cal` texts are Solstice's own,
//! written from what the functions mean; RADIANCE's files are not copied.

/// A function computed natively. `If` and `Select` evaluate only the argument they return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Builtin {
    If,
    Select,
    Min,
    Max,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Exp,
    Log,
    Log10,
    Floor,
    Ceil,
    Rand,
    Erf,
    Erfc,
    /// `arg(n)`: the modifier's n-th real argument, `arg(0)` their count.
    Arg,
}

impl Builtin {
    pub fn from_name(name: &str) -> Option<Builtin> {
        Some(match name {
            "if" => Builtin::If,
            "select" => Builtin::Select,
            "min" => Builtin::Min,
            "max" => Builtin::Max,
            "sqrt" => Builtin::Sqrt,
            "sin" => Builtin::Sin,
            "cos" => Builtin::Cos,
            "tan" => Builtin::Tan,
            "asin" => Builtin::Asin,
            "acos" => Builtin::Acos,
            "atan" => Builtin::Atan,
            "atan2" => Builtin::Atan2,
            "exp" => Builtin::Exp,
            "log" => Builtin::Log,
            "log10" => Builtin::Log10,
            "floor" => Builtin::Floor,
            "ceil" => Builtin::Ceil,
            "rand" => Builtin::Rand,
            "erf" => Builtin::Erf,
            "erfc" => Builtin::Erfc,
            "arg" => Builtin::Arg,
            _ => return None,
        })
    }

    /// (fewest, most) arguments.
    pub fn arity(self) -> (usize, usize) {
        match self {
            Builtin::If => (3, 3),
            Builtin::Select | Builtin::Min | Builtin::Max => (1, usize::MAX),
            Builtin::Atan2 => (2, 2),
            _ => (1, 1),
        }
    }

    /// The value of a strict function (all but `If`, `Select` and `Arg`) of evaluated arguments;
    /// None for a domain or range error (calcomp's EDOM/ERANGE: not finite).
    pub fn apply(self, a: &[f64]) -> Option<f64> {
        let v = match self {
            Builtin::Min => a.iter().copied().fold(f64::INFINITY, f64::min),
            Builtin::Max => a.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Builtin::Sqrt => a[0].sqrt(),
            Builtin::Sin => a[0].sin(),
            Builtin::Cos => a[0].cos(),
            Builtin::Tan => a[0].tan(),
            Builtin::Asin => a[0].asin(),
            Builtin::Acos => a[0].acos(),
            Builtin::Atan => a[0].atan(),
            Builtin::Atan2 => a[0].atan2(a[1]),
            Builtin::Exp => a[0].exp(),
            Builtin::Log => a[0].ln(),
            Builtin::Log10 => a[0].log10(),
            Builtin::Floor => a[0].floor(),
            Builtin::Ceil => a[0].ceil(),
            Builtin::Rand => rand(a[0]),
            Builtin::Erf => libm::erf(a[0]),
            Builtin::Erfc => libm::erfc(a[0]),
            Builtin::If | Builtin::Select | Builtin::Arg => return None,
        };
        // log(0) is -inf and sqrt(-1) NaN: errors, as calcomp's libfunc reports them.
        v.is_finite().then_some(v)
    }
}

/// calcomp's `rand(x)`: a pseudo-random value in [0, 1) that depends only on x (the same hash as
/// calfunc.c's, so that textures made with it look the same).
fn rand(x: f64) -> f64 {
    let mut x = x * (1.0 / (1.0 + x * x) + std::f64::consts::E);
    x += std::f64::consts::FRAC_PI_4 - x.floor();
    let x = 1e5 / x;
    x - x.floor()
}

/// Ray variables, indices into [`super::program::Channels`].
pub fn channel(name: &str) -> Option<usize> {
    Some(match name {
        "Dx" => 0,
        "Dy" => 1,
        "Dz" => 2,
        "Nx" => 3,
        "Ny" => 4,
        "Nz" => 5,
        "Px" => 6,
        "Py" => 7,
        "Pz" => 8,
        "T" => 9,
        "Rdot" => 10,
        "S" => 11,
        "Tx" => 12,
        "Ty" => 13,
        "Tz" => 14,
        "Ix" => 15,
        "Iy" => 16,
        "Iz" => 17,
        "Jx" => 18,
        "Jy" => 19,
        "Jz" => 20,
        "Kx" => 21,
        "Ky" => 22,
        "Kz" => 23,
        "Ts" => 24,
        _ => return None,
    })
}

/// The channels that depend only on the pattern's transform (S, the origin and the unit
/// vectors): constant for a given modifier, so folded when it is linked.
pub const FIRST_FRAME_CHANNEL: usize = 11;
pub const LAST_FRAME_CHANNEL: usize = 23;

/// The standard definitions every expression sees (what RADIANCE loads from rayinit.cal),
/// Solstice's own text. Not here: the noise functions (noise3, fnoise3, turbulence), the
/// texture-only variables (NxP, RdotP, Idx, …) and functions that take functions as arguments
/// (dot, cross).
pub const STANDARD_CAL: &str = r#"
{ Solstice's standard definitions, written from what RADIANCE's rayinit.cal provides. }

{ The modifier's real arguments by their old names. }
AC = arg(0);
A1 = arg(1); A2 = arg(2); A3 = arg(3); A4 = arg(4); A5 = arg(5);
A6 = arg(6); A7 = arg(7); A8 = arg(8); A9 = arg(9); A10 = arg(10);

{ Vector components by index (1, 2, 3). }
D(i) = select(i, Dx, Dy, Dz);
N(i) = select(i, Nx, Ny, Nz);
P(i) = select(i, Px, Py, Pz);

{ Constants. }
PI : 3.14159265358979323846;
DEGREE : PI / 180;
FTINY : 1e-7;

{ x limited to [lo, hi]. }
bound(lo, x, hi) : if(lo - x, lo, if(x - hi, hi, x));

{ Library functions that do not fail at the edges of their domain. }
Acos(x) : acos(bound(-1, x, 1));
Asin(x) : asin(bound(-1, x, 1));
Atan2(y, x) : if(x*x + y*y, atan2(y, x), 0);
Exp(x) : if(-100 - x, 0, exp(x));
Sqrt(x) : if(x, sqrt(x), 0);

{ Logic on signs: positive is true. }
and(a, b) : if(a, b, a);
or(a, b) : if(a, a, b);
not(a) : if(a, -1, 1);
xor(a, b) : if(a, not(b), b);
inside(lo, x, hi) : and(x - lo, hi - x);

{ Arithmetic. }
abs(x) : if(x, x, -x);
sgn(x) : if(x, 1, if(-x, -1, 0));
sq(x) : x*x;
frac(x) : x - floor(x);
mod(n, d) : n - d*floor(n/d);
tri(n, d) : abs(d - mod(n - d, 2*d));
linterp(t, a, b) : a + t*(b - a);
noop(v) : v;
clip(v) : bound(0, v, 1);
noneg(v) : max(v, 0);

{ Colour channels and their combinations (the arguments of colordata and colorpict). }
red(r, g, b) : noneg(r);
green(r, g, b) : noneg(g);
blue(r, g, b) : noneg(b);
grey(r, g, b) : noneg(.265074126*r + .670114631*g + .064811243*b);
clip_r(r, g, b) : clip(r);
clip_g(r, g, b) : clip(g);
clip_b(r, g, b) : clip(b);
clipgrey(r, g, b) : min(grey(r, g, b), 1);

{ Blends and curves. }
fade(near, far, dist) : far + if(16 - dist, (near - far)/(1 + dist*dist), 0);
hermite(p0, p1, r0, r1, t) : p0*(1 + t*t*(2*t - 3)) + p1*t*t*(3 - 2*t)
		+ r0*t*(1 + t*(t - 2)) + r1*t*t*(t - 1);
bezier(p1, p2, p3, p4, t) : p1*(1 - t)^3 + 3*p2*t*(1 - t)^2 + 3*p3*t*t*(1 - t) + p4*t^3;
bspline(pp, p0, p1, pn, t) : (pp*(1 - t)^3 + p0*(4 - 6*t*t + 3*t^3)
		+ p1*(1 + 3*t + 3*t*t - 3*t^3) + pn*t^3) / 6;

{ Normally distributed values from uniform ones (a rational approximation of the inverse). }
normal_tail(t) : t - (2.515517 + t*(.802853 + t*.010328))
		/ (1 + t*(1.432788 + t*(.189269 + t*.001308)));
normal_of(p) : normal_tail(sqrt(-2*log(p)));
unif2norm(p) : if(.5 - p, -normal_of(p), normal_of(1 - p));
nrand(x) = unif2norm(rand(x));

{ Planar (u, v) coordinates: U from the projected z axis, V so that N = U x V. }
uv_cross = Nx*Nx + Ny*Ny;
U = if(uv_cross - FTINY, (Py*Nx - Px*Ny)/uv_cross, Px);
V = if(uv_cross - FTINY, Pz - Nz*(Px*Nx + Py*Ny)/uv_cross, Py);
"#;

/// Used for `illum.cal` when no such file is found: the coordinates of mkillum's distributions.
/// Spherical: `il_alt` (Dz, 1 to -1) and `il_azi` (0 to 2π). Hemispherical, with A1–A9 the
/// hemisphere's u, v, w axes: `il_alth` (the squared cosine to w, 1 to 0, of the direction light
/// leaves in, −D) and `il_azih` (its azimuth from u toward v, 0 to 2π).
pub const ILLUM_CAL: &str = r#"
{ Solstice's fallback for mkillum's illum.cal. }
il_turn(a) : if(a, a, a + 2*PI);

il_alt = Dz;
il_azi = il_turn(Atan2(Dy, Dx));

il_alth = sq(Dx*A7 + Dy*A8 + Dz*A9);
il_azih = il_turn(Atan2(-(Dx*A4 + Dy*A5 + Dz*A6), -(Dx*A1 + Dy*A2 + Dz*A3)));
"#;
