//! Printing sky descriptions the way gensky and gendaylit print them
//! (C `printf` number formats), so the text matches RADIANCE's byte for byte.

use super::{SkyFunction, SkyOutput};

/// C's `%.{prec}e`: mantissa, `e`, sign, at least two exponent digits.
pub(crate) fn c_exp(x: f64, prec: usize) -> String {
    if !x.is_finite() {
        return c_nonfinite(x);
    }
    let s = format!("{x:.prec$e}");
    let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let (sign, digits) = match exp.strip_prefix('-') {
        Some(d) => ('-', d),
        None => ('+', exp),
    };
    format!("{mant}e{sign}{digits:0>2}")
}

/// C's `%.{prec}f`.
pub(crate) fn c_fixed(x: f64, prec: usize) -> String {
    if !x.is_finite() {
        return c_nonfinite(x);
    }
    format!("{x:.prec$}")
}

fn c_nonfinite(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// C's `%f` (six decimals).
pub(crate) fn c_f(x: f64) -> String {
    c_fixed(x, 6)
}

/// gendaylit prints an all-zero "error sky" (night, bad input, b > 0) in a
/// format of its own; it is recognisable by its seven zero coefficients.
fn is_error_sky(args: &[f64]) -> bool {
    args.len() == 10 && args[..7].iter().all(|&a| a == 0.0)
}

/// gendaylit prints a sun with no direct component as `0.0` when the sky
/// clearness is 1 (its epsilon comment reads 1.0000), but with `%.3e` when a
/// clearer sky just has zero direct efficacy.
fn perez_sun_is_literal_zero(out: &SkyOutput, radiance: &[f64; 3]) -> bool {
    if radiance.iter().any(|&r| r != 0.0) {
        return false;
    }
    let eps = out.comments.iter().find_map(|c| {
        c.strip_prefix("epsilon, delta, atmospheric precipitable water content : ")
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|e| e.parse::<f64>().ok())
    });
    eps.is_none_or(|e| e <= 1.0)
}

pub(crate) fn sky_output_to_rad(out: &SkyOutput) -> String {
    let mut s = String::new();
    s.push_str("# ");
    s.push_str(&out.command);
    s.push('\n');
    for c in &out.comments {
        s.push_str("# ");
        s.push_str(c);
        s.push('\n');
    }
    let perez = matches!(out.sky, SkyFunction::PerezLum { .. });
    if let Some(sun) = &out.sun {
        let [r, g, b] = sun.radiance;
        s.push_str("\nvoid light solar\n0\n0\n");
        if perez && perez_sun_is_literal_zero(out, &sun.radiance) {
            s.push_str("3 0.0 0.0 0.0\n");
        } else {
            s.push_str(&format!("3 {} {} {}\n", c_exp(r, 3), c_exp(g, 3), c_exp(b, 3)));
        }
        let d = sun.direction;
        // gensky writes the angle as the literal "0.5", gendaylit with %f.
        let angle = if perez { c_f(sun.angle_deg) } else { format!("{}", sun.angle_deg) };
        s.push_str(&format!("\nsolar source sun\n0\n0\n4 {} {} {} {}\n", c_f(d.x), c_f(d.y), c_f(d.z), angle));
    }
    match &out.sky {
        SkyFunction::SkyBright { args } => {
            s.push_str("\nvoid brightfunc skyfunc\n2 skybr skybright.cal\n0\n");
            let ty = args.first().copied().unwrap_or(0.0);
            s.push_str(&format!("{} {}", args.len(), ty.round() as i64));
            for (i, a) in args.iter().enumerate().skip(1) {
                // zenith, ground, F2 with %.3e; the sun direction with %f.
                let v = if i <= 3 { c_exp(*a, 3) } else { c_f(*a) };
                s.push(' ');
                s.push_str(&v);
            }
            s.push('\n');
        }
        SkyFunction::PerezLum { args } => {
            s.push_str("\nvoid brightfunc skyfunc\n2 skybright perezlum.cal\n0\n");
            if is_error_sky(args) {
                s.push_str(&format!(
                    "10 0.00 0.00  0.000 0.000 0.000 0.000 0.000  {} {} {} \n",
                    c_f(args[7]),
                    c_f(args[8]),
                    c_f(args[9])
                ));
            } else {
                s.push_str(&args.len().to_string());
                for (i, a) in args.iter().enumerate() {
                    // diffuse normalisation and ground with %.3e, the rest %f;
                    // gendaylit leaves a space before the newline.
                    let v = if i < 2 { c_exp(*a, 3) } else { c_f(*a) };
                    s.push(' ');
                    s.push_str(&v);
                }
                s.push_str(" \n");
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_formats() {
        assert_eq!(c_exp(6636000.0, 3), "6.636e+06");
        assert_eq!(c_exp(0.5053, 3), "5.053e-01");
        assert_eq!(c_exp(0.0, 3), "0.000e+00");
        assert_eq!(c_exp(1.0e-120, 3), "1.000e-120");
        assert_eq!(c_exp(-2.5e10, 2), "-2.50e+10");
        assert_eq!(c_f(0.4680824), "0.468082");
        assert_eq!(c_f(-0.0), "-0.000000");
        assert_eq!(c_fixed(10.145, 1), "10.1");
    }
}
