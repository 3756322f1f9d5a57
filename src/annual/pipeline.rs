//! The annual run: weather → sky matrices, scene → daylight coefficients and the exact direct
//! sun, their product streamed hour block by hour block into the climate-based metrics.
//!
//! The illuminance of sensor s at hour t is split as the five-phase method does:
//!
//!   E = DC_total · S_sky  +  DC_indirect · S_sunpatches  +  C_sun · S_sun
//!
//! - `S_sky`: gendaymtx `-s` (sky and ground patches without the sun; the ground patch keeps the
//!   sunlit ground, as gendaymtx's does);
//! - `S_sunpatches`: gendaymtx `-d` (the sun spread over its four nearest patches), seen only
//!   through `DC_indirect` — the part of the coefficients that reflected on the way — so the sun
//!   reaches sensors after a bounce from where the patch basis puts it;
//! - `C_sun · S_sun`: the direct sun at each hour's true position, by shadow rays over the disc,
//!   so shadows stay sharp; alone, it is the direct-sun illuminance of ASE.
//!
//! The two products are one: `[DC_total | DC_indirect] · [S_sky ; S_sunpatches]`, so one
//! packed, blocked product streams hour blocks and memory stays O(sensors × patches) unless the
//! hourly matrix is asked for.

use super::coefficients::{DcOptions, SunOptions, SunStep, daylight_coefficients, direct_sun_rows, lux};
use super::matrix::Matrix;
use super::metrics::{
    AnnualGlare, AnnualGlareOptions, AnnualMetrics, GlareAccumulator, MetricsAccumulator, MetricsOptions, Occupancy,
};
use super::product::PhotopicSky;
use super::skymtx::{PatchBasis, SkyMatrixOptions, sky_matrix, sky_only_matrix, time_steps};
use crate::error::{Error, Result};
use crate::trace::integrator::PreparedScene;
use crate::trace::sensors::Sensor;
use crate::weather::WeatherData;
use glam::DVec3;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct AnnualOptions {
    /// Paths per sensor, path settings and the Reinhart subdivision (`mf`) of the coefficients.
    pub dc: DcOptions,
    /// Shadow rays per sensor and hour for the direct sun.
    pub sun: SunOptions,
    pub metrics: MetricsOptions,
    /// Occupied hours; None = every day 8:00–18:00 (3,650 h).
    pub occupancy: Option<Occupancy>,
    /// Ground reflectance of the sky matrix (gendaymtx `-g`).
    pub ground_reflectance: f32,
    /// Keep the hourly illuminance matrix (sensors × hours, lux).
    pub hourly: bool,
    /// Hours per product block.
    pub block_hours: usize,
    /// Annual glare (DGPs from vertical eye illuminance) at view sensors, if asked for.
    pub glare: Option<GlareViews>,
}

/// View sensors for annual glare: eye positions, each with `options.directions` consecutive view
/// directions. They are traced with the grid sensors (same coefficients, same direct sun) and
/// reduced to glare hours only.
#[derive(Clone, Debug)]
pub struct GlareViews {
    pub views: Vec<Sensor>,
    pub options: AnnualGlareOptions,
}

impl GlareViews {
    /// `directions` horizontal views at each position, the first toward +Y (north) and then
    /// clockwise seen from above (east second for 4), as Honeybee's view grids turn.
    pub fn horizontal(positions: &[DVec3], options: AnnualGlareOptions) -> Result<GlareViews> {
        let n = options.directions;
        if n == 0 {
            return Err(Error::invalid("annual glare: at least one view direction per position"));
        }
        let views = positions
            .iter()
            .flat_map(|&p| {
                (0..n).map(move |k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    Sensor { position: p, direction: DVec3::new(a.sin(), a.cos(), 0.0) }
                })
            })
            .collect();
        Ok(GlareViews { views, options })
    }
}

impl Default for AnnualOptions {
    fn default() -> Self {
        AnnualOptions {
            // 4096: sDA within ~2 points of a converged run on the sample office, and a
            // 10,000-sensor year in under 5 minutes on two cores (BENCHMARKS.md §8).
            dc: DcOptions { samples: 4096, ..DcOptions::default() },
            sun: SunOptions::default(),
            metrics: MetricsOptions::default(),
            occupancy: None,
            ground_reflectance: 0.2,
            hourly: false,
            block_hours: 256,
            glare: None,
        }
    }
}

/// Wall-clock time of each stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct AnnualTimings {
    pub sky: Duration,
    pub coefficients: Duration,
    pub direct_sun: Duration,
    pub product: Duration,
}

pub struct AnnualResult {
    pub metrics: AnnualMetrics,
    /// With [`AnnualOptions::glare`].
    pub glare: Option<AnnualGlare>,
    /// Sensors × hours total illuminance (lux), with `AnnualOptions::hourly`.
    pub hourly: Option<Matrix>,
    pub hours: usize,
    pub timings: AnnualTimings,
}

/// Progress stages reported to the callback: (stage, fraction done of that stage).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Coefficients,
    /// The direct sun and the product, streamed together sensor chunk by sensor chunk.
    SunAndProduct,
}

/// Sensors per streamed chunk: its direct sun (chunk × hours) and one product block are what
/// the streaming holds besides the coefficients (1024 × 8760 lux: 36 MB).
const SENSOR_CHUNK: usize = 1024;

/// Run the annual simulation of `sensors` in `scene` under `weather`.
pub fn annual(
    scene: &PreparedScene,
    sensors: &[Sensor],
    weather: &WeatherData,
    opts: &AnnualOptions,
    progress: &mut dyn FnMut(Stage, f64),
    cancel: &AtomicBool,
) -> Result<AnnualResult> {
    let mut timings = AnnualTimings::default();
    let t = Instant::now();
    let g = opts.ground_reflectance;
    if !(g.is_finite() && (0.0..=1.0).contains(&g)) {
        return Err(Error::invalid(format!("ground reflectance {g} must be 0 to 1")));
    }
    let sky_opts = SkyMatrixOptions {
        basis: PatchBasis::new(opts.dc.mf)?,
        ground_reflectance: [g; 3],
        ..SkyMatrixOptions::default()
    };
    let sky = sky_only_matrix(weather, &sky_opts)?;
    let sun_patches = sky_matrix(weather, &sky_opts.clone().sun_only())?;
    let steps = time_steps(weather, &sky_opts)?;
    let hours = sky.hours;
    let occupancy = match &opts.occupancy {
        Some(o) => o.clone(),
        None => Occupancy::office_hours(),
    };
    if occupancy.len() != hours {
        return Err(Error::invalid(format!(
            "the occupancy schedule has {} hours but the weather file has {hours}",
            occupancy.len()
        )));
    }
    // [S_sky ; S_sunpatches]: patches × hours each, stacked.
    let patches = sky.patches;
    let mut stacked = Vec::with_capacity(2 * patches * hours * 3);
    for m in [&sky, &sun_patches] {
        for v in &m.data {
            stacked.extend_from_slice(v);
        }
    }
    let stacked = Matrix::from_vec(2 * patches, hours, 3, stacked)?;
    drop((sky, sun_patches));
    timings.sky = t.elapsed();

    // Grid sensors first, then the view sensors of annual glare: one set of coefficients and one
    // stream; rows at or past `grid` go to the glare reducer.
    let grid = sensors.len();
    let all: Vec<Sensor>;
    let sensors: &[Sensor] = match &opts.glare {
        Some(g) if !g.views.is_empty() => {
            all = sensors.iter().chain(&g.views).copied().collect();
            &all
        }
        _ => sensors,
    };
    let mut glare = match &opts.glare {
        Some(g) => Some(GlareAccumulator::new(g.views.len(), &occupancy, g.options)?),
        None => None,
    };
    let t = Instant::now();
    let dc = daylight_coefficients(scene, sensors, &opts.dc, &mut |f| progress(Stage::Coefficients, f), cancel)?;
    let mut combined = Vec::with_capacity(sensors.len() * 2 * patches * 3);
    for s in 0..sensors.len() {
        for v in dc.row(s).iter().chain(dc.indirect_row(s)) {
            combined.extend_from_slice(v);
        }
    }
    drop(dc);
    let combined = Matrix::from_vec(sensors.len(), 2 * patches, 3, combined)?;
    timings.coefficients = t.elapsed();

    // The direct sun is traced one sensor chunk at a time, as the product reaches the chunk, so
    // memory stays O(sensors × patches): sensors × hours of it would be 1 GB at 10,000 sensors.
    let suns: Vec<SunStep> = steps.iter().map(|s| SunStep::from_time_step(s, [1.0; 3])).collect();
    let t = Instant::now();
    let product = PhotopicSky::new(&stacked, 3, opts.block_hours)?;
    drop(stacked);
    let mut acc = MetricsAccumulator::new(grid, &occupancy, opts.metrics)?;
    let mut hourly = if opts.hourly { Some(Matrix::zeros(grid, hours, 1)?) } else { None };
    let mut done = 0usize;
    let total_cells = (sensors.len() * hours).max(1);
    let mut total = Vec::new();
    let mut direct = Vec::new();
    // Sensor chunk × hours direct-sun illuminance (lux) of the chunk being streamed.
    let mut sun_lux: Vec<f32> = Vec::new();
    let mut sun_time = Duration::ZERO;
    product.for_each_block(&combined, Some(SENSOR_CHUNK), |srange, hrange, values| {
        if hrange.start == 0 {
            let ts = Instant::now();
            let rgb = direct_sun_rows(scene, sensors, srange.clone(), &suns, &opts.sun, &mut |_| {}, cancel)?;
            sun_lux.clear();
            sun_lux.extend(rgb.iter().map(|&c| lux(c) as f32));
            sun_time += ts.elapsed();
        }
        let width = hrange.len();
        total.clear();
        direct.clear();
        for r in 0..srange.len() {
            let sun_row = &sun_lux[r * hours + hrange.start..r * hours + hrange.end];
            direct.extend_from_slice(sun_row);
            total.extend(values[r * width..(r + 1) * width].iter().zip(sun_row).map(|(a, b)| a + b));
        }
        // Rows of this chunk that are grid sensors, and those that are view sensors.
        let split = grid.clamp(srange.start, srange.end) - srange.start;
        let grid_rows = srange.start..srange.start + split;
        if !grid_rows.is_empty() {
            acc.add_total(grid_rows.clone(), hrange.clone(), &total[..split * width])?;
            acc.add_direct(grid_rows.clone(), hrange.clone(), &direct[..split * width])?;
            if let Some(m) = hourly.as_mut() {
                let data = m.data_mut();
                for (r, s) in grid_rows.enumerate() {
                    data[s * hours + hrange.start..s * hours + hrange.end]
                        .copy_from_slice(&total[r * width..(r + 1) * width]);
                }
            }
        }
        if split < srange.len()
            && let Some(g) = glare.as_mut()
        {
            g.add_ev(srange.start + split - grid..srange.end - grid, hrange.clone(), &total[split * width..])?;
        }
        done += srange.len() * width;
        progress(Stage::SunAndProduct, done as f64 / total_cells as f64);
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(Error::new(crate::ErrorKind::Cancelled, "annual run cancelled"));
        }
        Ok(())
    })?;
    timings.direct_sun = sun_time;
    timings.product = t.elapsed() - sun_time;
    let glare = glare.map(GlareAccumulator::finish).transpose()?;
    Ok(AnnualResult { metrics: acc.finish()?, glare, hourly, hours, timings })
}
