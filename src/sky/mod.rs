//! Sky generators compatible with RADIANCE 6.0a.
//!
//! * [`solar`]: solar position (the IES formulas and, with `-y`, Michalsky's),
//!   in RADIANCE's frame (+X east, +Y north, +Z up; azimuth from south,
//!   positive toward west).
//! * [`gensky`]: CIE clear / intermediate / overcast / uniform skies.
//! * [`gendaylit`]: the Perez all-weather sky.
//! * [`skyfunc`]: evaluation of the brightness functions the generated
//!   descriptions name (`skybr` in skybright.cal, `skybright` in perezlum.cal).
//!
//! The generators return a [`SkyOutput`] holding full-precision values; its
//! [`SkyOutput::to_rad`] prints the same text the RADIANCE programs print, with
//! the same number formats, so a scene built from it matches one built from
//! the real programs.

pub mod gendaylit;
pub mod gensky;
pub mod skyfunc;
pub mod solar;

mod cli;
mod format;

use glam::DVec3;

/// A distant sun as gensky/gendaylit write it (`void light solar 0 0 3 r g b` + `solar source sun 0 0 4 dx dy dz angle`).
#[derive(Clone, Debug, PartialEq)]
pub struct SunOutput {
    pub radiance: [f64; 3],
    pub direction: DVec3,
    pub angle_deg: f64,
}

/// Which brightness function a sky uses, with its real arguments in RADIANCE order.
#[derive(Clone, Debug, PartialEq)]
pub enum SkyFunction {
    SkyBright { args: Vec<f64> },
    PerezLum { args: Vec<f64> },
}

impl SkyFunction {
    /// Sky radiance (W/sr/m², or whatever unit the generator was asked for)
    /// seen looking along the unit direction `dir`. Arguments are validated
    /// by [`SkyFunction::from_rad`] and the generators; a function built by
    /// hand with bad arguments evaluates to 0 rather than panicking.
    pub fn eval(&self, dir: DVec3) -> f64 {
        let value = match self {
            SkyFunction::SkyBright { args } => skyfunc::skybright(args, dir),
            SkyFunction::PerezLum { args } => skyfunc::perezlum(args, dir),
        };
        value.unwrap_or(0.0)
    }

    /// Build from a scene's `brightfunc` (function name, file name, real
    /// arguments): `("skybr", "skybright.cal")` or `("skybright", "perezlum.cal")`.
    /// The file may carry a directory; only its last component is compared.
    pub fn from_rad(func: &str, file: &str, args: &[f64]) -> Result<Self, String> {
        let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
        match (func, base) {
            ("skybr", "skybright.cal") => {
                skyfunc::check_skybright_args(args)?;
                Ok(SkyFunction::SkyBright { args: args.to_vec() })
            }
            ("skybright", "perezlum.cal") => {
                skyfunc::check_perezlum_args(args)?;
                Ok(SkyFunction::PerezLum { args: args.to_vec() })
            }
            _ => Err(format!(
                "sky function '{func}' from '{file}' is not supported \
                 (expected 'skybr' from skybright.cal or 'skybright' from perezlum.cal)"
            )),
        }
    }
}

/// What gensky or gendaylit prints, as values.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyOutput {
    /// The command line, as echoed on the first comment line (`gensky 3 21 10 +s`).
    pub command: String,
    /// The other comment lines, in order, without the leading `# `.
    pub comments: Vec<String>,
    pub sun: Option<SunOutput>,
    pub sky: SkyFunction,
}

impl SkyOutput {
    /// The text gensky/gendaylit print for this sky.
    pub fn to_rad(&self) -> String {
        format::sky_output_to_rad(self)
    }
}

/// Run `gensky` or `gendaylit` with its command-line arguments (not including
/// the program name), as `!gensky ...` lines in scene files do.
pub fn run_sky_command(program: &str, args: &[String]) -> Result<SkyOutput, String> {
    let base = program.rsplit(['/', '\\']).next().unwrap_or(program);
    let base = base.strip_suffix(".exe").unwrap_or(base);
    match base {
        "gensky" => gensky::gensky(args),
        "gendaylit" => gendaylit::gendaylit(args),
        _ => Err(format!("unknown sky program '{program}' (expected gensky or gendaylit)")),
    }
}
