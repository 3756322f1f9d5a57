//! `solstice glare`: evalglare-compatible metrics of a picture, and the same for a render
//! (`solstice render --metrics`), with task-area luminance and contrast for named regions.

use serde_json::{Value, json};
use solstice::error::{Error, Result};
use solstice::image::{View, read_picture};
use solstice::metrics::glare::TaskArea;
use solstice::metrics::regions::{Region, region_luminance};
use solstice::metrics::uncertainty;
use solstice::metrics::{GlareOptions, GlareResult, LuminanceImage, PixelGeometry, evaluate};
use solstice::render::{Accumulation, Camera};

/// evalglare options and how many values each takes.
const EVALGLARE_OPTIONS: &[(&str, usize)] = &[
    ("-b", 1),
    ("-r", 1),
    ("-Y", 1),
    ("-y", 0),
    ("-x", 0),
    ("-C", 1),
    ("-4", 0),
    ("-q", 1),
    ("-P", 1),
    ("-t", 3),
    ("-T", 3),
    ("-w", 8),
    ("-i", 1),
    ("-k", 1),
    ("-f", 0),
    ("-d", 0),
];

/// A named region given on the command line.
struct NamedRegion {
    name: String,
    spec: RegionSpec,
}

enum RegionSpec {
    /// `rect X0 Y0 X1 Y1`: pixel columns X0 ≤ x < X1, rows Y0 ≤ y < Y1 from the top.
    Rect(usize, usize, usize, usize),
    /// `cone X Y DEG`: pixels within DEG degrees of the direction of pixel (X, Y from the top).
    Cone(usize, usize, f64),
}

/// Everything after the picture: glare options, regions and output choice.
pub struct MetricsRequest {
    pub options: GlareOptions,
    regions: Vec<NamedRegion>,
    /// Contrast ratios: (task region, surround region).
    contrasts: Vec<(String, String)>,
    /// `--task X Y DEG`: pixel column, row from the top, half-angle in degrees.
    task: Option<(usize, usize, f64)>,
    pub json: bool,
    pub detailed: bool,
}

impl MetricsRequest {
    pub fn new() -> MetricsRequest {
        MetricsRequest {
            options: GlareOptions::default(),
            regions: Vec::new(),
            contrasts: Vec::new(),
            task: None,
            json: false,
            detailed: false,
        }
    }
}

/// Parse the option at `args[*i]` if it is a metrics option (moving `*i` past its values);
/// false if it is not one.
pub fn metrics_option(
    args: &[String],
    i: &mut usize,
    req: &mut MetricsRequest,
    evalglare: &mut Vec<String>,
) -> Result<bool> {
    let a = args[*i].as_str();
    let take = |i: &mut usize, n: usize, opt: &str| -> Result<Vec<String>> {
        if *i + n >= args.len() {
            return Err(Error::invalid(format!("option {opt} needs {n} value{}", if n == 1 { "" } else { "s" })));
        }
        let v = args[*i + 1..*i + 1 + n].to_vec();
        *i += n;
        Ok(v)
    };
    let num = |s: &str, opt: &str| -> Result<f64> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| Error::invalid(format!("option {opt}: '{s}' is not a number")))
    };
    let pix = |s: &str, opt: &str| -> Result<usize> {
        s.parse::<usize>().map_err(|_| Error::invalid(format!("option {opt}: '{s}' is not a pixel index")))
    };
    match a {
        "--json" => req.json = true,
        "--detailed" => req.detailed = true,
        "--task" => {
            // evalglare's -t with the row from the top and the angle in degrees
            let v = take(i, 3, a)?;
            req.task = Some((pix(&v[0], a)?, pix(&v[1], a)?, num(&v[2], a)?));
        }
        "--region" => {
            if *i + 2 >= args.len() {
                return Err(Error::invalid("option --region needs NAME rect X0 Y0 X1 Y1 or NAME cone X Y DEG"));
            }
            let name = args[*i + 1].clone();
            let kind = args[*i + 2].clone();
            *i += 2;
            let spec = match kind.as_str() {
                "rect" => {
                    let v = take(i, 4, "--region NAME rect")?;
                    RegionSpec::Rect(pix(&v[0], a)?, pix(&v[1], a)?, pix(&v[2], a)?, pix(&v[3], a)?)
                }
                "cone" => {
                    let v = take(i, 3, "--region NAME cone")?;
                    let deg = num(&v[2], a)?;
                    if !(deg > 0.0 && deg <= 180.0) {
                        return Err(Error::invalid(format!(
                            "option --region {name} cone: angle {deg}° must be in (0, 180]"
                        )));
                    }
                    RegionSpec::Cone(pix(&v[0], a)?, pix(&v[1], a)?, deg)
                }
                other => {
                    return Err(Error::invalid(format!(
                        "option --region {name}: unknown region kind '{other}' (rect or cone)"
                    )));
                }
            };
            if req.regions.iter().any(|r| r.name == name) {
                return Err(Error::invalid(format!("option --region: region '{name}' given twice")));
            }
            req.regions.push(NamedRegion { name, spec });
        }
        "--contrast" => {
            let v = take(i, 2, a)?;
            req.contrasts.push((v[0].clone(), v[1].clone()));
        }
        _ => {
            let Some(&(_, n)) = EVALGLARE_OPTIONS.iter().find(|(o, _)| *o == a) else { return Ok(false) };
            let v = take(i, n, a)?;
            evalglare.push(a.to_string());
            evalglare.extend(v);
        }
    }
    Ok(true)
}

/// Turn the collected evalglare-style options into glare options; the task given with
/// `--task` becomes evalglare's task area once the image height is known.
fn finish_options(req: &mut MetricsRequest, evalglare: &[String], height: usize) -> Result<()> {
    let refs: Vec<&str> = evalglare.iter().map(String::as_str).collect();
    let detailed = req.detailed || refs.contains(&"-d");
    req.options = GlareOptions::from_evalglare_args(&refs)?;
    req.detailed = detailed;
    if let Some((x, row, deg)) = req.task {
        if row >= height {
            return Err(Error::invalid(format!("option --task: row {row} is outside the picture (height {height})")));
        }
        // evalglare's angle is the cone's full opening in radians
        req.options.task = Some(TaskArea::from_top(x, row, height, (2.0 * deg).to_radians() as f32));
    }
    Ok(())
}

fn build_region(r: &NamedRegion, geom: &PixelGeometry) -> Result<Region> {
    let (w, h) = (geom.width(), geom.height());
    match r.spec {
        RegionSpec::Rect(x0, y0, x1, y1) => {
            if x1 > w || y1 > h || x0 >= x1 || y0 >= y1 {
                return Err(Error::invalid(format!(
                    "region '{}': rect {x0} {y0} {x1} {y1} must be non-empty and inside the {w}×{h} picture",
                    r.name
                )));
            }
            Ok(Region::PixelRect { x0, row0: y0, x1, row1: y1 })
        }
        RegionSpec::Cone(x, y, deg) => {
            if x >= w || y >= h {
                return Err(Error::invalid(format!(
                    "region '{}': pixel ({x}, {y}) is outside the {w}×{h} picture",
                    r.name
                )));
            }
            Region::cone_at(geom, x, y, deg.to_radians())
                .ok_or_else(|| Error::invalid(format!("region '{}': pixel ({x}, {y}) is outside the view", r.name)))
        }
    }
}

/// Per-pixel variance of a rendered image's luminance, for uncertainties (None for files).
type Variance<'a> = Option<&'a [f32]>;

/// Evaluate and print (or return as JSON) the metrics of one luminance image.
fn report(img: &LuminanceImage, req: &MetricsRequest, variance: Variance) -> Result<()> {
    let geom = PixelGeometry::for_image(img)?;
    let r = evaluate(img, &geom, &req.options)?;
    let mut regions = serde_json::Map::new();
    let mut region_means = std::collections::HashMap::new();
    for nr in &req.regions {
        let region = build_region(nr, &geom)?;
        let st = region_luminance(img, &geom, &region).map_err(|e| e.at(&format!("region '{}'", nr.name)))?;
        let mut entry = json!({
            "luminance": st.mean, "spread_std_error": st.std_error, "std_dev": st.std_dev,
            "pixels": st.npix, "omega": st.omega,
        });
        if let Some(var) = variance {
            entry["render_std_error"] = json!(uncertainty::region_std_error(&geom, var, &region));
        }
        region_means.insert(nr.name.clone(), st.mean);
        regions.insert(nr.name.clone(), entry);
    }
    // Per --contrast pair: "contrast" L_t/L_s (the first name, kept), "crv" L_high/L_low and
    // "crd" L_surround/L_task (the thesis' CRv and CRd), keyed "task/surround".
    let (mut contrasts, mut crv, mut crd) = (serde_json::Map::new(), serde_json::Map::new(), serde_json::Map::new());
    for (t, s) in &req.contrasts {
        let (Some(lt), Some(ls)) = (region_means.get(t), region_means.get(s)) else {
            return Err(Error::invalid(format!("option --contrast {t} {s}: both must be regions given with --region")));
        };
        if *ls <= 0.0 {
            return Err(Error::invalid(format!("option --contrast {t} {s}: region '{s}' is black")));
        }
        if *lt <= 0.0 {
            return Err(Error::invalid(format!("option --contrast {t} {s}: region '{t}' is black")));
        }
        contrasts.insert(format!("{t}/{s}"), json!(lt / ls));
        crv.insert(format!("{t}/{s}"), json!(lt.max(*ls) / lt.min(*ls)));
        crd.insert(format!("{t}/{s}"), json!(ls / lt));
    }
    let ev_se = variance.map(|var| uncertainty::ev_std_error(&geom, var));
    let source_se = variance.map(|var| uncertainty::source_std_errors(&geom, var, &r));
    for n in &r.notices {
        eprintln!("solstice glare: {n}");
    }
    if req.json {
        let mut v = result_json(&r);
        if let (Some(ses), Some(list)) = (&source_se, v["sources"].as_array_mut()) {
            for (src, se) in list.iter_mut().zip(ses) {
                src["luminance_std_error"] = json!(se);
            }
        }
        if let Some(se) = ev_se {
            v["ev_std_error"] = json!(se);
            // DGP's Ev terms move with Ev: first-order propagation (sources held fixed)
            v["dgp_std_error_ev_only"] = json!(5.87e-5 * se);
        }
        if !regions.is_empty() {
            v["regions"] = Value::Object(regions);
        }
        if !contrasts.is_empty() {
            v["contrast"] = Value::Object(contrasts);
            v["crv"] = Value::Object(crv);
            v["crd"] = Value::Object(crd);
        }
        println!("{}", serde_json::to_string_pretty(&v).map_err(|e| Error::io(e.to_string()))?);
    } else {
        if req.detailed {
            println!("{}", r.evalglare_detailed().trim_end_matches('\n'));
        } else {
            println!("{}", r.evalglare_line());
        }
        if let Some(se) = ev_se {
            println!("Ev: {:.1} ± {:.1} lux (render noise, 1 standard error)", r.ev, se);
        }
        if let Some(ses) = &source_se {
            for (k, (src, se)) in r.sources.iter().zip(ses).enumerate() {
                println!(
                    "source {}: {:.1} ± {:.1} cd/m², {:.3e} sr, {} pixels",
                    k + 1,
                    src.luminance,
                    se,
                    src.omega,
                    src.npix
                );
            }
        }
        for (name, e) in &regions {
            let se = e.get("render_std_error").and_then(Value::as_f64);
            let lum = e["luminance"].as_f64().unwrap_or(0.0);
            match se {
                Some(se) => println!("region {name}: {lum:.2} ± {se:.2} cd/m², {} pixels", e["pixels"]),
                None => println!("region {name}: {lum:.2} cd/m², {} pixels", e["pixels"]),
            }
        }
        for (name, c) in &contrasts {
            let f = |m: &serde_json::Map<String, Value>| m[name].as_f64().unwrap_or(0.0);
            println!("contrast {name}: {:.4} (CRv {:.4}, CRd {:.4})", c.as_f64().unwrap_or(0.0), f(&crv), f(&crd));
        }
    }
    Ok(())
}

fn result_json(r: &GlareResult) -> Value {
    let sources: Vec<Value> = r
        .sources
        .iter()
        .map(|s| {
            json!({
                "luminance": s.luminance, "omega": s.omega, "direction": s.direction,
                "x": s.x, "y": s.y, "pixels": s.npix, "position_index": s.position_index,
                "e_glare": s.e_glare, "lum_min": s.lum_min, "lum_max": s.lum_max,
            })
        })
        .collect();
    json!({
        "dgp": r.dgp, "ev": r.ev, "dgps": r.dgps, "ugr": r.ugr, "dgi": r.dgi, "cgi": r.cgi, "vcp": r.vcp,
        "lveil": r.lveil, "lveil_cie": r.lveil_cie, "dgi_mod": r.dgi_mod, "ugr_exp": r.ugr_exp, "ugp": r.ugp,
        "dgr": r.dgr, "avlum": r.avlum, "lum_backg": r.lum_backg, "e_dir": r.e_dir, "lum_task": r.lum_task,
        "threshold": r.threshold, "omega_total": r.omega_total, "lum_sources": r.lum_sources,
        "omega_sources": r.omega_sources, "sources": sources, "notices": r.notices,
    })
}

pub fn cmd_glare(args: &[String]) -> Result<()> {
    let mut req = MetricsRequest::new();
    let mut evalglare = Vec::new();
    let mut view_args: Vec<String> = Vec::new();
    let mut image: Option<String> = None;
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        if a.starts_with("-v") && a.len() >= 3 {
            let mut probe = View::default();
            let n = probe.apply_args(&args[i..])?;
            if n > 0 {
                view_args.extend_from_slice(&args[i..i + n]);
                i += n;
                continue;
            }
        }
        if !metrics_option(args, &mut i, &mut req, &mut evalglare)? {
            if a.starts_with('-') && a.len() > 1 {
                return Err(Error::invalid(format!("unknown option '{a}' for 'solstice glare'")));
            }
            if image.replace(a.to_string()).is_some() {
                return Err(Error::invalid(format!("more than one picture given ('{a}')")));
            }
        }
        i += 1;
    }
    let path = image.ok_or_else(|| {
        Error::invalid("usage: solstice glare IMAGE [view options] [--json] [--task X Y DEG] [--region NAME …]")
    })?;
    let pic = read_picture(&path)?;
    // Command-line view options apply on top of the picture's own view.
    let view = if view_args.is_empty() {
        None
    } else {
        let mut v = View::default();
        if let Some(h) = &pic.view {
            v.apply_options_str(h)?;
        }
        v.apply_args(&view_args)?;
        v.validate()?;
        Some(v)
    };
    finish_options(&mut req, &evalglare, pic.height)?;
    let img = LuminanceImage::from_picture(&pic, view.as_ref()).map_err(|e| e.at(&path))?;
    report(&img, &req, None)
}

/// `solstice render --metrics`: the rendered image's metrics, with render-noise errors.
pub fn print_render_metrics(
    acc: &Accumulation,
    camera: &Camera,
    req: &mut MetricsRequest,
    evalglare: &[String],
) -> Result<()> {
    finish_options(req, evalglare, camera.height)?;
    let img = LuminanceImage::new(camera.width, camera.height, acc.luminance_image(), camera.frame)?;
    let var = acc.variance_image();
    report(&img, req, Some(&var))
}
