//! `solstice session`: a progressive session as a CAD host would run it — frames stepped by a
//! time budget, glare metrics with standard errors after every frame.

use crate::args::{Opts, trace_option};
use solstice::error::{Error, Result};
use solstice::image::View;
use solstice::session::{LiveScene, Session, SessionOptions};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a progressive run reports.
pub struct Report {
    /// Print one line per frame (else one per second).
    pub every_frame: bool,
}

/// Step `session` for `seconds`, printing frame times and glare figures.
pub fn run(session: &Session, seconds: f64, report: &Report) -> Result<()> {
    let start = Instant::now();
    let mut next_print = 1.0;
    println!("{:>6} {:>9} {:>9} {:>16} {:>16} {:>8}", "frame", "ms", "t (s)", "Ev (lux)", "DGP", "sources");
    loop {
        let t = Instant::now();
        let info = session.step(Duration::ZERO)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let g = session.glare()?;
        let elapsed = start.elapsed().as_secs_f64();
        if report.every_frame || elapsed >= next_print || info.converged {
            println!(
                "{:>6} {:>9.1} {:>9.2} {:>8.0} ± {:<5.0} {:>7.4} ± {:<6.4} {:>8}",
                info.frames_total - 1,
                ms,
                elapsed,
                g.ev,
                g.ev_se,
                g.dgp,
                g.dgp_se,
                g.sources
            );
            while next_print <= elapsed {
                next_print += 1.0;
            }
        }
        if elapsed >= seconds || info.converged {
            return Ok(());
        }
    }
}

pub fn cmd_session(args: &[String]) -> Result<()> {
    let mut files = Vec::new();
    let mut view = View::default();
    let mut view_given = false;
    let mut opts = SessionOptions::default();
    let mut seconds = 5.0;
    let mut out: Option<String> = None;
    let mut o = Opts { args, i: 0 };
    while o.i < args.len() {
        let a = args[o.i].as_str();
        if trace_option(&mut o, &mut opts.trace)? {
        } else if a.starts_with("-v") && a.len() > 2 {
            let n = view.apply_args(&args[o.i..])?;
            if n == 0 {
                return Err(Error::invalid(format!("unknown view option '{a}'")));
            }
            view_given = true;
            o.i += n;
            continue;
        } else {
            match a {
                "-x" => opts.width = o.number(a, "a picture width")?,
                "-y" => opts.height = o.number(a, "a picture height")?,
                "--seconds" => seconds = o.positive(a)?,
                "--deep-bounces" => opts.trace.deep_bounces = o.number(a, "an integer")?,
                "--deep-survival" => opts.trace.deep_survival = o.positive(a)?.min(1.0) as f32,
                "--patch-depth" => opts.trace.sunlit_patch_depth = o.number(a, "an integer")?,
                "--seed" => opts.seed = o.number(a, "an integer")?,
                "--frames" => opts.max_frames = o.number::<u32>(a, "a frame count")?.saturating_add(1),
                "-o" => out = Some(o.value(a)?.to_string()),
                _ if a.starts_with('-') => return Err(Error::invalid(format!("unknown option '{a}' for 'solstice session'"))),
                _ => files.push(PathBuf::from(a)),
            }
        }
        o.i += 1;
    }
    if !view_given {
        return Err(Error::invalid("no view given: use view options (-vt? -vp -vd …) or -vf FILE"));
    }
    if files.is_empty() {
        return Err(Error::invalid("no SCENE_FILE given"));
    }
    let live = Arc::new(LiveScene::new());
    for f in &files {
        live.load(f, 0)?;
    }
    let session = Session::new(live, view, opts)?;
    run(&session, seconds, &Report { every_frame: true })?;
    if let Some(path) = out {
        solstice::image::write_picture(&path, &session.picture()?)?;
        eprintln!("solstice: wrote {path}");
    }
    Ok(())
}
