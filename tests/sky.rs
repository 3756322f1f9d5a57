//! solstice::sky against RADIANCE 6.0a's gensky and gendaylit.
//!
//! tests/data/sky/reference.txt was written by tests/data/sky/make_reference.py
//! (which ran the real programs, then oconv + rtrace to evaluate the sky
//! functions at fixed directions); these tests only read it.

use glam::DVec3;
use solstice::sky::{SkyFunction, SkyOutput, run_sky_command};

const REFERENCE: &str = include_str!("data/sky/reference.txt");

/// Relative tolerance required by the acceptance criteria.
const REL_TOL: f64 = 0.005;

struct Case {
    name: String,
    command: String,
    output: String,
    /// (direction, rtrace radiance)
    evals: Vec<(DVec3, f64)>,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut lines = REFERENCE.lines().peekable();
    while let Some(line) = lines.next() {
        let Some(name) = line.strip_prefix("=== ") else {
            continue;
        };
        if name == "end" {
            continue;
        }
        let command = lines.next().unwrap().strip_prefix("command: ").unwrap().to_string();
        assert_eq!(lines.next(), Some("--- output"));
        let mut output = String::new();
        for l in lines.by_ref() {
            if l.starts_with("--- eval") {
                break;
            }
            output.push_str(l);
            output.push('\n');
        }
        let mut evals = Vec::new();
        for l in lines.by_ref() {
            if l == "=== end" {
                break;
            }
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            evals.push((DVec3::new(v[0], v[1], v[2]), v[3]));
        }
        out.push(Case { name: name.to_string(), command, output, evals });
    }
    assert!(out.len() >= 40, "reference file has only {} cases", out.len());
    out
}

/// The values in a gensky/gendaylit description.
#[derive(Debug)]
struct Parsed {
    sun_radiance: Option<f64>,
    sun: Option<(DVec3, f64)>,
    func: String,
    file: String,
    args: Vec<f64>,
}

fn parse_rad(text: &str) -> Parsed {
    let lines: Vec<&str> = text.lines().collect();
    let nums = |l: &str| -> Vec<f64> { l.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect() };
    let mut p = Parsed { sun_radiance: None, sun: None, func: String::new(), file: String::new(), args: vec![] };
    for (i, l) in lines.iter().enumerate() {
        if l.starts_with("void light solar") {
            p.sun_radiance = Some(nums(lines[i + 3])[0]);
        } else if l.starts_with("solar source sun") {
            let v = nums(lines[i + 3]);
            p.sun = Some((DVec3::new(v[0], v[1], v[2]), v[3]));
        } else if l.starts_with("void brightfunc skyfunc") {
            let f: Vec<&str> = lines[i + 1].split_whitespace().collect();
            p.func = f[1].to_string();
            p.file = f[2].to_string();
            p.args = nums(lines[i + 3]);
        }
    }
    p
}

fn run(command: &str) -> SkyOutput {
    let mut words = command.split_whitespace();
    let prog = words.next().unwrap();
    let args: Vec<String> = words.map(String::from).collect();
    run_sky_command(prog, &args).unwrap_or_else(|e| panic!("{command}: {e}"))
}

/// Relative difference with an absolute floor.
fn rel_diff(ours: f64, theirs: f64, floor: f64) -> f64 {
    (ours - theirs).abs() / theirs.abs().max(floor)
}

fn sky_args(sky: &SkyFunction) -> &[f64] {
    match sky {
        SkyFunction::SkyBright { args } | SkyFunction::PerezLum { args } => args,
    }
}

#[test]
fn text_matches_radiance_exactly() {
    let mut mismatches = Vec::new();
    for c in cases() {
        let ours = run(&c.command).to_rad();
        if ours != c.output {
            mismatches.push(format!("--- {} ({})\nRADIANCE:\n{}ours:\n{}", c.name, c.command, c.output, ours));
        }
    }
    assert!(mismatches.is_empty(), "{} cases differ:\n{}", mismatches.len(), mismatches.join("\n"));
}

#[test]
fn sun_and_parameters_within_tolerance() {
    let mut worst: f64 = 0.0;
    for c in cases() {
        let ours = run(&c.command);
        let theirs = parse_rad(&c.output);
        // the sun
        match (&ours.sun, theirs.sun) {
            (None, None) => {}
            (Some(sun), Some((dir, angle))) => {
                let r = theirs.sun_radiance.unwrap();
                for ch in sun.radiance {
                    let d = rel_diff(ch, r, 1.0);
                    worst = worst.max(d);
                    assert!(d < REL_TOL, "{}: sun radiance {ch} vs {r}", c.name);
                }
                assert!((sun.direction - dir).abs().max_element() < 1e-3, "{}: sun dir", c.name);
                assert!((sun.angle_deg - angle).abs() < 1e-6, "{}: sun angle", c.name);
            }
            (a, b) => panic!("{}: sun presence differs: ours {a:?}, RADIANCE {b:?}", c.name),
        }
        // the brightfunc
        let expected_kind = match &ours.sky {
            SkyFunction::SkyBright { .. } => ("skybr", "skybright.cal"),
            SkyFunction::PerezLum { .. } => ("skybright", "perezlum.cal"),
        };
        assert_eq!((theirs.func.as_str(), theirs.file.as_str()), expected_kind, "{}", c.name);
        let args = sky_args(&ours.sky);
        assert_eq!(args.len(), theirs.args.len(), "{}: argument count", c.name);
        let printed_e = |i: usize| match &ours.sky {
            SkyFunction::SkyBright { .. } => (1..=3).contains(&i),
            SkyFunction::PerezLum { .. } => i < 2,
        };
        for (i, (&a, &b)) in args.iter().zip(&theirs.args).enumerate() {
            // %.3e values: relative; %f values (direction cosines, Perez
            // coefficients, the sky type): relative with a 1e-3 absolute floor.
            let d = if printed_e(i) {
                rel_diff(a, b, 1e-9)
            } else if (a - b).abs() <= 1e-3 {
                0.0
            } else {
                rel_diff(a, b, 1e-9)
            };
            worst = worst.max(d);
            assert!(d < REL_TOL, "{}: argument {} is {a}, RADIANCE {b}", c.name, i + 1);
        }
    }
    eprintln!("worst relative difference of sun/brightfunc values: {worst:.2e}");
}

#[test]
fn sky_functions_match_rtrace() {
    let mut worst_ours: f64 = 0.0;
    let mut worst_func: f64 = 0.0;
    let mut n = 0;
    for c in cases() {
        let ours = run(&c.command);
        let theirs = parse_rad(&c.output);
        // RADIANCE's own printed arguments through our evaluator: tests skyfunc alone.
        let func = SkyFunction::from_rad(&theirs.func, &theirs.file, &theirs.args)
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        // the largest value seen sets the absolute floor for this sky
        let scale = c.evals.iter().map(|e| e.1.abs()).fold(0.0, f64::max).max(1e-30);
        for &(dir, value) in &c.evals {
            let f = rel_diff(func.eval(dir), value, 1e-6 * scale);
            assert!(f < REL_TOL, "{}: {dir} skyfunc {} vs rtrace {value}", c.name, func.eval(dir));
            let o = rel_diff(ours.sky.eval(dir), value, 1e-6 * scale);
            assert!(o < REL_TOL, "{}: {dir} ours {} vs rtrace {value}", c.name, ours.sky.eval(dir));
            worst_func = worst_func.max(f);
            worst_ours = worst_ours.max(o);
            n += 1;
        }
    }
    eprintln!("{n} directions: worst relative difference, RADIANCE args {worst_func:.2e}, our args {worst_ours:.2e}");
}

#[test]
fn output_round_trips_through_from_rad() {
    for c in cases() {
        let ours = run(&c.command);
        let args = sky_args(&ours.sky);
        let (func, file) = match &ours.sky {
            SkyFunction::SkyBright { .. } => ("skybr", "skybright.cal"),
            SkyFunction::PerezLum { .. } => ("skybright", "perezlum.cal"),
        };
        assert_eq!(SkyFunction::from_rad(func, file, args).unwrap(), ours.sky, "{}", c.name);
    }
}

#[test]
fn errors_are_reported_not_panicked() {
    let bad: &[(&str, &[&str])] = &[
        ("gensky", &["3", "21", "10", "-a", "abc"]),
        ("gensky", &["3", "40", "10"]),
        ("gensky", &["3", "21", "10XYZ"]),
        ("gensky", &["-ang", "x", "0"]),
        ("gendaylit", &["3", "21", "10", "-W", "800"]),
        ("gendaylit", &["3", "21", "10", "-O", "7", "-W", "800", "100"]),
        ("gendaylit", &["3", "21"]),
        ("genfoo", &["3", "21", "10"]),
    ];
    for (prog, args) in bad {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let e = run_sky_command(prog, &args).unwrap_err();
        assert!(e.starts_with(prog) || e.contains(prog), "{prog}: {e}");
    }
    assert!(SkyFunction::from_rad("skybr", "skybright.cal", &[1.0, 2.0, 3.0]).is_err());
    assert!(SkyFunction::from_rad("skybright", "perezlum.cal", &[1.0; 7]).is_err());
    assert!(SkyFunction::from_rad("foo", "bar.cal", &[]).is_err());
    assert!(SkyFunction::from_rad("skybr", "/usr/lib/ray/skybright.cal", &[3.0, 1.0, 1.0]).is_ok());
}
