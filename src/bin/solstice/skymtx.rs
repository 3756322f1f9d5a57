//! `solstice skymtx`: a gendaymtx-compatible sky matrix of an EPW or `.wea` file, written to
//! standard output in gendaymtx's ASCII layout (see `solstice::annual::skymtx`).

use crate::args::Opts;
use solstice::annual::skymtx::{Output, PatchBasis, SkyMatrixOptions, sky_matrix, write_gendaymtx_ascii};
use solstice::error::{Error, Result};
use solstice::weather::WeatherData;
use std::io::{Read, Write};

const USAGE: &str =
    "usage: solstice skymtx [-m N] [-O0|-O1] [-d|-s] [-r deg] [-g r g b] [-c r g b] [-h] [-u] [-5 deg] WEATHER";

/// gendaymtx options this command does not implement, with what they do there.
const UNSUPPORTED: &[(&str, &str)] = &[
    ("-A", "average sky"),
    ("-D", "sun descriptions"),
    ("-M", "sun modifier list"),
    ("-n", "no matrix, suns only"),
    ("-i", "sunrise/sunset interval correction"),
    ("-of", "binary float output"),
    ("-od", "binary double output"),
    ("-v", "progress reports"),
];

pub fn cmd_skymtx(args: &[String]) -> Result<()> {
    let mut opts = SkyMatrixOptions::default();
    let mut header = true;
    let (mut sun_only, mut sky_only) = (false, false);
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() && args[o.i].starts_with('-') && args[o.i] != "-" {
        let a = args[o.i].as_str();
        match a {
            "-m" => {
                let n: u32 = o.number(a, "a whole number of subdivisions (1 = Tregenza's 145 patches)")?;
                opts.basis = PatchBasis::new(n).map_err(|e| Error::invalid(format!("option -m: {}", e.message)))?;
            }
            "-O0" => opts.output = Output::Visible,
            "-O1" => opts.output = Output::Solar,
            // as in gendaymtx, -d zeroes the sky colour and ground reflectance where it stands,
            // so a later -c or -g still applies
            "-d" => {
                opts = opts.sun_only();
                sun_only = true;
            }
            "-s" => {
                opts = opts.sky_only();
                sky_only = true;
            }
            "-r" | "-rz" => {
                let v: f64 = o.number(a, "a rotation in degrees")?;
                if !v.is_finite() {
                    return Err(Error::invalid(format!("option {a} must be a finite number of degrees, got {v}")));
                }
                opts.rotation = v;
            }
            "-g" => opts.ground_reflectance = colour(&mut o, a)?,
            "-c" => opts.sky_color = colour(&mut o, a)?,
            "-h" => header = false,
            "-u" => opts.sun_hours_only = true,
            "-5" => opts.sun_disc_diameter = Some(o.positive(a)?),
            _ => {
                if let Some((_, what)) = UNSUPPORTED.iter().find(|(name, _)| *name == a) {
                    return Err(Error::unsupported(format!(
                        "option {a} (gendaymtx's {what}) is not supported by solstice skymtx"
                    )));
                }
                return Err(Error::invalid(format!("unknown option '{a}'; {USAGE}")));
            }
        }
        o.i += 1;
    }
    if sun_only && sky_only {
        return Err(Error::invalid("options -d (sun only) and -s (sky only) exclude each other"));
    }
    let weather = match &args[o.i..] {
        [] => {
            return Err(Error::invalid(format!("no WEATHER file given (an EPW or .wea file); {USAGE}")));
        }
        [path] if path == "-" => {
            let mut text = String::new();
            std::io::stdin().read_to_string(&mut text).map_err(|e| Error::io(format!("standard input: {e}")))?;
            WeatherData::parse(&text, "standard input")?
        }
        [path] => WeatherData::read(path)?,
        [_, extra, ..] => {
            return Err(Error::invalid(format!(
                "unexpected argument '{extra}' after WEATHER (options come first); {USAGE}"
            )));
        }
    };
    let matrix = sky_matrix(&weather, &opts)?;
    for w in &matrix.warnings {
        eprintln!("solstice skymtx: warning: {w}");
    }
    let command = header.then(|| args.iter().fold("solstice skymtx".to_string(), |line, a| line + " " + &quote(a)));
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 20, stdout.lock());
    write_gendaymtx_ascii(&matrix, command.as_deref(), &mut out)
        .and_then(|()| out.flush())
        .map_err(|e| Error::io(format!("writing the sky matrix: {e}")))
}

/// Three non-negative numbers after option `opt`.
fn colour(o: &mut Opts, opt: &str) -> Result<[f32; 3]> {
    let mut c = [0f32; 3];
    for v in &mut c {
        let x: f64 = o.number(opt, "three numbers (r g b)")?;
        if !(x.is_finite() && x >= 0.0) {
            return Err(Error::invalid(format!("option {opt} takes three numbers >= 0 (r g b), got {x}")));
        }
        *v = x as f32;
    }
    Ok(c)
}

/// A command-line word as RADIANCE's `fputword` writes it in headers: quoted when empty or
/// containing white space.
fn quote(word: &str) -> String {
    if !(word.is_empty() || word.contains(char::is_whitespace)) {
        word.to_string()
    } else if word.contains('"') {
        format!("'{word}'")
    } else {
        format!("\"{word}\"")
    }
}
