//! Climate-based daylight metrics (IES LM-83, Honeybee conventions; reference §9), reduced from
//! hourly illuminance as it streams out of the product, so sensors × 8760 is never stored.
//!
//! Per sensor, over the occupied hours of an [`Occupancy`] schedule (N_occ of them):
//!
//! | metric | definition |
//! |---|---|
//! | DA | % of occupied hours with E ≥ 300 lx (Honeybee's `>=`) |
//! | cDA | Σ min(1, E/300) / N_occ × 100 |
//! | UDI low / mid / up | % with E < 100 / 100 ≤ E ≤ 3000 / E > 3000 (Honeybee's inclusive band) |
//! | ASE hours | occupied hours with *direct-sun-only* E > 1000 lx (strictly) |
//!
//! and over the grid: sDA₃₀₀/₅₀% = % of sensors (or of area) with DA ≥ 50 %, ASE₁₀₀₀,₂₅₀ = % with
//! ASE hours ≥ 250, and the means of DA, cDA and the three UDI bands. Occupied hours for which
//! the sky matrix has no column (gendaymtx `-u` drops the sun-down ones) count as 0 lx: they
//! lower DA and cDA and count as UDI low, as in Honeybee. All thresholds are [`MetricsOptions`].
//!
//! Annual glare ([`GlareAccumulator`]) uses the simplified daylight glare probability
//! DGPs = 6.22·10⁻⁵ E_v + 0.184 (Wienold 2007) on view-direction sensors: per view, the % of
//! occupied hours with DGPs above a threshold; per position (a group of view directions), whether
//! any direction exceeds an allowed % of hours.

use crate::error::{Error, Result};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::io::Write;
use std::ops::Range;
use std::path::Path;

/// Hours in a non-leap year, the length of Honeybee's schedules and of an EPW file.
pub const HOURS_PER_YEAR: usize = 8760;

/// Which hours of the series are occupied; only those count in the metrics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Occupancy {
    occupied: Vec<bool>,
}

impl Default for Occupancy {
    /// [`Occupancy::office_hours`].
    fn default() -> Self {
        Occupancy::office_hours()
    }
}

impl Occupancy {
    /// LM-83's and Honeybee's default: every day of an 8760-hour year from 08:00 to 18:00 local
    /// standard time (no daylight saving), i.e. hour indices 8–17 of each day, whose WEA stamps
    /// are 8.5 … 17.5: 3,650 hours.
    pub fn office_hours() -> Occupancy {
        Occupancy::daily(HOURS_PER_YEAR, 8, 18).expect("valid default schedule")
    }

    /// Every day occupied from hour `start` (inclusive) to `end` (exclusive), for a series of
    /// `hours` hourly values starting at midnight of the first day.
    pub fn daily(hours: usize, start: usize, end: usize) -> Result<Occupancy> {
        if start >= end || end > 24 {
            return Err(Error::invalid(format!("occupied hours {start}–{end} are not a range within a day")));
        }
        Ok(Occupancy { occupied: (0..hours).map(|h| (start..end).contains(&(h % 24))).collect() })
    }

    /// From the time stamps of a weather series (decimal standard time of day, e.g.
    /// [`crate::weather::HourRecord::standard_time`]: 8.5 for the hour 8–9): occupied if
    /// `start ≤ t < end`.
    pub fn from_standard_times(times: impl IntoIterator<Item = f64>, start: f64, end: f64) -> Occupancy {
        Occupancy { occupied: times.into_iter().map(|t| t >= start && t < end).collect() }
    }

    /// From one flag per hour.
    pub fn from_flags(occupied: Vec<bool>) -> Occupancy {
        Occupancy { occupied }
    }

    /// From one 0/1 value per hour (Honeybee's schedule lists). Anything else is an error rather
    /// than a guess: Honeybee truncates to an integer, so a fractional 0.5 would silently mean
    /// "unoccupied" there.
    pub fn from_values(values: &[f64]) -> Result<Occupancy> {
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| match v {
                0.0 => Ok(false),
                1.0 => Ok(true),
                _ => Err(Error::invalid(format!("occupancy value {v} at hour {i} is neither 0 nor 1"))),
            })
            .collect::<Result<Vec<bool>>>()
            .map(Occupancy::from_flags)
    }

    /// Read a schedule CSV: one 0/1 value per line (the last field if a line has several, e.g.
    /// `hour,value`), blank lines skipped, and a first line that is not a number taken as a
    /// column header.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Occupancy> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("cannot read schedule '{}': {e}", path.display())))?;
        Occupancy::parse_csv(&text, &path.display().to_string())
    }

    /// [`Self::read_csv`] from text; `source` names it in messages (`file:line`).
    pub fn parse_csv(text: &str, source: &str) -> Result<Occupancy> {
        let mut occupied = Vec::with_capacity(HOURS_PER_YEAR);
        for (n, line) in text.lines().enumerate() {
            let field = line.rsplit(',').next().unwrap_or("").trim();
            if field.is_empty() {
                continue;
            }
            match field.parse::<f64>() {
                Ok(v) if v == 0.0 || v == 1.0 => occupied.push(v == 1.0),
                Ok(v) => {
                    return Err(Error::parse(format!("{source}:{}: occupancy value {v} is neither 0 nor 1", n + 1)));
                }
                Err(_) if occupied.is_empty() && n == 0 => {} // a header line
                Err(_) => {
                    return Err(Error::parse(format!("{source}:{}: '{field}' is not 0 or 1", n + 1)));
                }
            }
        }
        if occupied.is_empty() {
            return Err(Error::parse(format!("{source}: no schedule values")));
        }
        Ok(Occupancy { occupied })
    }

    /// Hours in the series.
    pub fn len(&self) -> usize {
        self.occupied.len()
    }
    pub fn is_empty(&self) -> bool {
        self.occupied.is_empty()
    }
    pub fn is_occupied(&self, hour: usize) -> bool {
        self.occupied.get(hour).copied().unwrap_or(false)
    }
    /// N_occ, the denominator of every percentage.
    pub fn occupied_hours(&self) -> usize {
        self.occupied.iter().filter(|&&o| o).count()
    }
    pub fn flags(&self) -> &[bool] {
        &self.occupied
    }
}

/// Thresholds of the daylight metrics; the defaults are LM-83's and Honeybee's
/// (`-t 300 -lt 100 -ut 3000`, ASE₁₀₀₀,₂₅₀, sDA at 50 %).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsOptions {
    /// DA and cDA threshold (lx); DA counts E ≥ this.
    pub da_threshold: f32,
    /// UDI band (lx), both ends inclusive in the useful band.
    pub udi_low: f32,
    pub udi_high: f32,
    /// ASE counts direct-sun E > this (lx).
    pub ase_threshold: f32,
    /// A sensor counts towards ASE with at least this many such hours.
    pub ase_hours: u32,
    /// A sensor counts towards sDA with DA ≥ this (percent).
    pub sda_percent: f64,
}

impl Default for MetricsOptions {
    fn default() -> Self {
        MetricsOptions {
            da_threshold: 300.0,
            udi_low: 100.0,
            udi_high: 3000.0,
            ase_threshold: 1000.0,
            ase_hours: 250,
            sda_percent: 50.0,
        }
    }
}

/// Which sky-matrix column is which hour of the occupancy series. `None` means column i is
/// hour i (a full 8760-column matrix); gendaymtx `-u` drops sun-down hours, and then the list
/// of kept hours is needed.
fn column_flags(occupancy: &Occupancy, column_hours: Option<&[usize]>) -> Result<Vec<bool>> {
    match column_hours {
        None => Ok(occupancy.flags().to_vec()),
        Some(hours) => {
            for (i, w) in hours.windows(2).enumerate() {
                if w[1] <= w[0] {
                    return Err(Error::invalid(format!(
                        "column hours must increase: column {} is hour {} after hour {}",
                        i + 1,
                        w[1],
                        w[0]
                    )));
                }
            }
            if let Some(&last) = hours.last().filter(|&&h| h >= occupancy.len()) {
                return Err(Error::invalid(format!(
                    "column hour {last} is beyond the {}-hour occupancy schedule",
                    occupancy.len()
                )));
            }
            Ok(hours.iter().map(|&h| occupancy.is_occupied(h)).collect())
        }
    }
}

/// Check a block's shape against the accumulator; returns its width (hours).
fn check_block(
    what: &str,
    sensors: &Range<usize>,
    hours: &Range<usize>,
    values: &[f32],
    n_sensors: usize,
    n_cols: usize,
) -> Result<usize> {
    if sensors.end > n_sensors || sensors.start > sensors.end || hours.end > n_cols || hours.start > hours.end {
        return Err(Error::invalid(format!(
            "{what} block sensors {sensors:?} × hours {hours:?} is outside {n_sensors} sensors × {n_cols} hours"
        )));
    }
    if values.len() != sensors.len() * hours.len() {
        return Err(Error::invalid(format!(
            "{what} block sensors {sensors:?} × hours {hours:?} needs {} values, got {}",
            sensors.len() * hours.len(),
            values.len()
        )));
    }
    Ok(hours.len())
}

/// Per-sensor running counts.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    da: u32,
    cda: f64,
    udi_low: u32,
    udi_mid: u32,
    udi_up: u32,
    ase: u32,
    /// Columns seen, to catch missing or repeated blocks.
    seen_total: u32,
    seen_direct: u32,
}

/// Streaming reducer of hourly illuminance to [`AnnualMetrics`]. Feed it blocks (any sensor
/// range × column range, each (sensor, column) exactly once) of total illuminance with
/// [`Self::add_total`] and, for ASE, of direct-sun-only illuminance with [`Self::add_direct`];
/// then [`Self::finish`]. Memory is a few counters per sensor.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    options: MetricsOptions,
    occupied_hours: u32,
    /// Occupancy of each matrix column.
    columns: Vec<bool>,
    tallies: Vec<Tally>,
}

impl MetricsAccumulator {
    /// `sensors` sensors whose matrix columns are the hours of `occupancy`, one for one.
    pub fn new(sensors: usize, occupancy: &Occupancy, options: MetricsOptions) -> Result<MetricsAccumulator> {
        MetricsAccumulator::with_columns(sensors, occupancy, None, options)
    }

    /// As [`Self::new`], with column `i` being hour `column_hours[i]` of `occupancy` (see
    /// gendaymtx `-u`); occupied hours without a column count as 0 lx.
    pub fn with_columns(
        sensors: usize,
        occupancy: &Occupancy,
        column_hours: Option<&[usize]>,
        options: MetricsOptions,
    ) -> Result<MetricsAccumulator> {
        let occupied_hours = occupancy.occupied_hours();
        if occupied_hours == 0 {
            return Err(Error::invalid("the occupancy schedule has no occupied hours"));
        }
        if options.da_threshold.is_nan() || options.da_threshold <= 0.0 {
            return Err(Error::invalid(format!("DA threshold {} lx must be positive", options.da_threshold)));
        }
        if options.udi_low.is_nan() || options.udi_high.is_nan() || options.udi_low > options.udi_high {
            return Err(Error::invalid(format!("UDI band {}–{} lx is empty", options.udi_low, options.udi_high)));
        }
        Ok(MetricsAccumulator {
            options,
            occupied_hours: occupied_hours as u32,
            columns: column_flags(occupancy, column_hours)?,
            tallies: vec![Tally::default(); sensors],
        })
    }

    /// Add total illuminance (lx): `values` is row-major `sensors.len() × hours.len()`, `hours`
    /// being matrix columns.
    pub fn add_total(&mut self, sensors: Range<usize>, hours: Range<usize>, values: &[f32]) -> Result<()> {
        let width = check_block("illuminance", &sensors, &hours, values, self.tallies.len(), self.columns.len())?;
        if width == 0 {
            return Ok(());
        }
        let occ = &self.columns[hours];
        let o = self.options;
        self.tallies[sensors].par_iter_mut().zip(values.par_chunks(width)).for_each(|(t, row)| {
            let (mut da, mut low, mut up, mut n) = (0u32, 0u32, 0u32, 0u32);
            let mut cda = 0.0f64;
            for (&e, _) in row.iter().zip(occ).filter(|(_, o)| **o) {
                n += 1;
                da += u32::from(e >= o.da_threshold);
                low += u32::from(e < o.udi_low);
                up += u32::from(e > o.udi_high);
                cda += (f64::from(e) / f64::from(o.da_threshold)).min(1.0);
            }
            t.da += da;
            t.cda += cda;
            t.udi_low += low;
            t.udi_up += up;
            t.udi_mid += n - low - up;
            t.seen_total += width as u32;
        });
        Ok(())
    }

    /// Add direct-sun-only illuminance (lx) for ASE, shaped as in [`Self::add_total`].
    pub fn add_direct(&mut self, sensors: Range<usize>, hours: Range<usize>, values: &[f32]) -> Result<()> {
        let width =
            check_block("direct illuminance", &sensors, &hours, values, self.tallies.len(), self.columns.len())?;
        if width == 0 {
            return Ok(());
        }
        let occ = &self.columns[hours];
        let threshold = self.options.ase_threshold;
        self.tallies[sensors].par_iter_mut().zip(values.par_chunks(width)).for_each(|(t, row)| {
            t.ase += row.iter().zip(occ).filter(|&(&e, &o)| o && e > threshold).count() as u32;
            t.seen_direct += width as u32;
        });
        Ok(())
    }

    /// The metrics. An error if some sensor did not get every column exactly once (of total
    /// illuminance; of direct illuminance too, unless no direct block came at all, in which case
    /// ASE is absent).
    pub fn finish(self) -> Result<AnnualMetrics> {
        let cols = self.columns.len() as u32;
        let occupied_columns = self.columns.iter().filter(|&&o| o).count() as u32;
        let any_direct = self.tallies.iter().any(|t| t.seen_direct > 0);
        for (i, t) in self.tallies.iter().enumerate() {
            if t.seen_total != cols {
                return Err(Error::invalid(format!(
                    "sensor {i} got {} hours of illuminance, expected {cols}",
                    t.seen_total
                )));
            }
            if any_direct && t.seen_direct != cols {
                return Err(Error::invalid(format!(
                    "sensor {i} got {} hours of direct illuminance, expected {cols}",
                    t.seen_direct
                )));
            }
        }
        let n = f64::from(self.occupied_hours);
        // Occupied hours with no column: 0 lx, i.e. below every threshold.
        let dark = self.occupied_hours - occupied_columns;
        let pct = |v: f64| 100.0 * v / n;
        let sensors = self
            .tallies
            .iter()
            .map(|t| SensorMetrics {
                da: pct(f64::from(t.da)),
                cda: pct(t.cda),
                udi_low: pct(f64::from(t.udi_low + dark)),
                udi_mid: pct(f64::from(t.udi_mid)),
                udi_up: pct(f64::from(t.udi_up)),
                ase_hours: any_direct.then_some(t.ase),
            })
            .collect();
        Ok(AnnualMetrics { sensors, occupied_hours: self.occupied_hours, options: self.options })
    }
}

/// One sensor's metrics; percentages of occupied hours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorMetrics {
    pub da: f64,
    pub cda: f64,
    pub udi_low: f64,
    pub udi_mid: f64,
    pub udi_up: f64,
    /// Occupied hours with direct-sun E above the ASE threshold; `None` without direct data.
    pub ase_hours: Option<u32>,
}

/// Grid-wide figures; all percentages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialMetrics {
    /// % of sensors (or area) with DA ≥ [`MetricsOptions::sda_percent`].
    pub sda: f64,
    /// % of sensors (or area) with at least [`MetricsOptions::ase_hours`] ASE hours.
    pub ase: Option<f64>,
    pub da_mean: f64,
    pub cda_mean: f64,
    /// Mean UDI low, mid (useful band), up.
    pub udi: [f64; 3],
}

/// The result of [`MetricsAccumulator::finish`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnnualMetrics {
    pub sensors: Vec<SensorMetrics>,
    /// N_occ.
    pub occupied_hours: u32,
    pub options: MetricsOptions,
}

impl AnnualMetrics {
    /// Grid figures, each sensor weighted equally or by `weights` (e.g. mesh face areas, for
    /// LM-83's "% of area").
    pub fn spatial(&self, weights: Option<&[f64]>) -> Result<SpatialMetrics> {
        let n = self.sensors.len();
        if let Some(w) = weights {
            if w.len() != n {
                return Err(Error::invalid(format!("{} weights for {n} sensors", w.len())));
            }
            if w.iter().any(|&v| !(v >= 0.0 && v.is_finite())) {
                return Err(Error::invalid("sensor weights must be finite and non-negative"));
            }
        }
        let weight = |i: usize| weights.map_or(1.0, |w| w[i]);
        let total: f64 = (0..n).map(weight).sum();
        if total <= 0.0 {
            return Err(Error::invalid("no sensors (or zero total weight) for spatial metrics"));
        }
        let mean = |f: &dyn Fn(&SensorMetrics) -> f64| -> f64 {
            self.sensors.iter().enumerate().map(|(i, s)| weight(i) * f(s)).sum::<f64>() / total
        };
        let o = &self.options;
        let ase = self
            .sensors
            .iter()
            .all(|s| s.ase_hours.is_some())
            .then(|| 100.0 * mean(&|s| f64::from(u8::from(s.ase_hours.unwrap_or(0) >= o.ase_hours))));
        Ok(SpatialMetrics {
            sda: 100.0 * mean(&|s| f64::from(u8::from(s.da >= o.sda_percent))),
            ase,
            da_mean: mean(&|s| s.da),
            cda_mean: mean(&|s| s.cda),
            udi: [mean(&|s| s.udi_low), mean(&|s| s.udi_mid), mean(&|s| s.udi_up)],
        })
    }

    /// The `metrics.json` object:
    ///
    /// ```json
    /// { "sensors": 100, "occupied_hours": 3650, "weighting": "sensor",
    ///   "sda": 62.0, "ase": 11.0, "da_mean": 55.1, "cda_mean": 71.3,
    ///   "udi": { "low": 20.5, "mid": 70.1, "up": 9.4 },
    ///   "thresholds": { "da": 300, "udi_low": 100, "udi_high": 3000, "ase": 1000,
    ///                   "ase_hours": 250, "sda_percent": 50 } }
    /// ```
    ///
    /// `sda`, `ase` are % of sensors (of area with weights); `ase` is null without direct-sun
    /// data. `udi` is an object, not an array, so no reader has to know an order: `low` is
    /// E < udi_low (plus sun-down occupied hours), `mid` the useful band udi_low ≤ E ≤ udi_high
    /// (Honeybee's "UDI"; the name matches the `udi_mid` column of `sensors.csv`), `up`
    /// E > udi_high.
    pub fn to_json(&self, weights: Option<&[f64]>) -> Result<Value> {
        let s = self.spatial(weights)?;
        let o = &self.options;
        Ok(json!({
            "sensors": self.sensors.len(),
            "occupied_hours": self.occupied_hours,
            "weighting": if weights.is_some() { "area" } else { "sensor" },
            "sda": s.sda,
            "ase": s.ase,
            "da_mean": s.da_mean,
            "cda_mean": s.cda_mean,
            "udi": { "low": s.udi[0], "mid": s.udi[1], "up": s.udi[2] },
            "thresholds": {
                "da": o.da_threshold,
                "udi_low": o.udi_low,
                "udi_high": o.udi_high,
                "ase": o.ase_threshold,
                "ase_hours": o.ase_hours,
                "sda_percent": o.sda_percent,
            },
        }))
    }

    /// `sensors.csv`: a header line, then one row per sensor
    /// `index,x,y,z,da,cda,ase_hours,udi_low,udi_mid,udi_up` (percentages to 4 decimals, i.e.
    /// finer than one hour in 3,650); x, y, z are empty without `positions`, `ase_hours` without
    /// direct-sun data.
    pub fn write_sensors_csv(&self, w: &mut impl Write, positions: Option<&[[f64; 3]]>) -> Result<()> {
        if let Some(p) = positions.filter(|p| p.len() != self.sensors.len()) {
            return Err(Error::invalid(format!("{} positions for {} sensors", p.len(), self.sensors.len())));
        }
        let io = |e: std::io::Error| Error::io(format!("cannot write sensors.csv: {e}"));
        writeln!(w, "index,x,y,z,da,cda,ase_hours,udi_low,udi_mid,udi_up").map_err(io)?;
        for (i, s) in self.sensors.iter().enumerate() {
            let xyz = positions.map_or_else(|| ",,".to_string(), |p| format!("{},{},{}", p[i][0], p[i][1], p[i][2]));
            let ase = s.ase_hours.map_or_else(String::new, |h| h.to_string());
            writeln!(w, "{i},{xyz},{:.4},{:.4},{ase},{:.4},{:.4},{:.4}", s.da, s.cda, s.udi_low, s.udi_mid, s.udi_up)
                .map_err(io)?;
        }
        Ok(())
    }

    /// [`Self::write_sensors_csv`] to a file.
    pub fn save_sensors_csv(&self, path: impl AsRef<Path>, positions: Option<&[[f64; 3]]>) -> Result<()> {
        crate::atomic::write_with(path, |w| self.write_sensors_csv(w, positions))
    }
}

/// Simplified daylight glare probability from vertical eye illuminance (lx), Wienold 2007.
/// Valid without direct sun or specular reflections in view; it ignores contrast entirely.
pub fn dgps(ev: f64) -> f64 {
    6.22e-5 * ev + 0.184
}

/// Options of annual glare.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnnualGlareOptions {
    /// An hour is a glare hour when DGPs is strictly above this (0.35: "perceptible" glare, the
    /// lower bound of EN 17037's medium class; Honeybee's glare-autonomy default is 0.40).
    pub dgp_threshold: f64,
    /// A view fails when glare hours are strictly more than this % of occupied hours (EN 17037
    /// allows 5 %).
    pub max_percent: f64,
    /// View directions per position, consecutive in the sensor list (8: every 45°).
    pub directions: usize,
}

impl Default for AnnualGlareOptions {
    fn default() -> Self {
        AnnualGlareOptions { dgp_threshold: 0.35, max_percent: 5.0, directions: 8 }
    }
}

/// Streaming reducer of vertical illuminance at view sensors to [`AnnualGlare`]; blocks as for
/// [`MetricsAccumulator`]. Sun-down occupied hours count as no glare (E_v = 0, DGPs = 0.184).
#[derive(Clone, Debug)]
pub struct GlareAccumulator {
    options: AnnualGlareOptions,
    occupied_hours: u32,
    columns: Vec<bool>,
    glare: Vec<u32>,
    seen: Vec<u32>,
}

impl GlareAccumulator {
    pub fn new(views: usize, occupancy: &Occupancy, options: AnnualGlareOptions) -> Result<GlareAccumulator> {
        GlareAccumulator::with_columns(views, occupancy, None, options)
    }

    /// See [`MetricsAccumulator::with_columns`].
    pub fn with_columns(
        views: usize,
        occupancy: &Occupancy,
        column_hours: Option<&[usize]>,
        options: AnnualGlareOptions,
    ) -> Result<GlareAccumulator> {
        let occupied_hours = occupancy.occupied_hours();
        if occupied_hours == 0 {
            return Err(Error::invalid("the occupancy schedule has no occupied hours"));
        }
        if options.directions == 0 || !views.is_multiple_of(options.directions) {
            return Err(Error::invalid(format!(
                "{views} view sensors are not a whole number of positions of {} directions",
                options.directions
            )));
        }
        Ok(GlareAccumulator {
            options,
            occupied_hours: occupied_hours as u32,
            columns: column_flags(occupancy, column_hours)?,
            glare: vec![0; views],
            seen: vec![0; views],
        })
    }

    /// Add vertical illuminance (lx) at the view sensors, row-major `sensors × hours`.
    pub fn add_ev(&mut self, sensors: Range<usize>, hours: Range<usize>, values: &[f32]) -> Result<()> {
        let width =
            check_block("vertical illuminance", &sensors, &hours, values, self.glare.len(), self.columns.len())?;
        if width == 0 {
            return Ok(());
        }
        let occ = &self.columns[hours];
        let t = self.options.dgp_threshold;
        let counts = self.glare[sensors.clone()].par_iter_mut().zip(&mut self.seen[sensors]);
        counts.zip(values.par_chunks(width)).for_each(|((g, seen), row)| {
            *g += row.iter().zip(occ).filter(|&(&e, &o)| o && dgps(f64::from(e)) > t).count() as u32;
            *seen += width as u32;
        });
        Ok(())
    }

    pub fn finish(self) -> Result<AnnualGlare> {
        let cols = self.columns.len() as u32;
        if let Some(i) = self.seen.iter().position(|&s| s != cols) {
            return Err(Error::invalid(format!(
                "view sensor {i} got {} hours of vertical illuminance, expected {cols}",
                self.seen[i]
            )));
        }
        Ok(AnnualGlare { glare_hours: self.glare, occupied_hours: self.occupied_hours, options: self.options })
    }
}

/// One position's worst view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositionGlare {
    /// Index (0-based, within the position) of the direction with most glare hours.
    pub worst_direction: usize,
    /// Its glare hours as % of occupied hours.
    pub worst_percent: f64,
    /// Whether that exceeds [`AnnualGlareOptions::max_percent`].
    pub exceeds: bool,
}

/// The result of [`GlareAccumulator::finish`].
#[derive(Clone, Debug, PartialEq)]
pub struct AnnualGlare {
    /// Per view sensor: occupied hours with DGPs above the threshold.
    pub glare_hours: Vec<u32>,
    pub occupied_hours: u32,
    pub options: AnnualGlareOptions,
}

impl AnnualGlare {
    /// Per view sensor: glare hours as % of occupied hours (100 − glare autonomy).
    pub fn glare_percent(&self) -> Vec<f64> {
        let n = f64::from(self.occupied_hours);
        self.glare_hours.iter().map(|&h| 100.0 * f64::from(h) / n).collect()
    }

    /// Per position (consecutive groups of `directions` views). A position is judged by its worst
    /// direction because the occupant's seating direction is not known: if any way they may face
    /// has glare too often, the position is not glare-free.
    pub fn positions(&self) -> Vec<PositionGlare> {
        let pct = self.glare_percent();
        pct.chunks(self.options.directions)
            .map(|dirs| {
                let (worst_direction, &worst_percent) =
                    dirs.iter().enumerate().fold((0, &dirs[0]), |best, cur| if cur.1 > best.1 { cur } else { best });
                PositionGlare { worst_direction, worst_percent, exceeds: worst_percent > self.options.max_percent }
            })
            .collect()
    }

    /// % of positions where some direction exceeds the allowed % of hours.
    pub fn positions_exceeding_percent(&self) -> f64 {
        let p = self.positions();
        if p.is_empty() {
            return 0.0;
        }
        100.0 * p.iter().filter(|p| p.exceeds).count() as f64 / p.len() as f64
    }

    /// The `glare` object of `metrics.json`: thresholds, the spatial figure, and the mean glare
    /// % over all views.
    pub fn to_json(&self) -> Value {
        let pct = self.glare_percent();
        let mean = if pct.is_empty() { 0.0 } else { pct.iter().sum::<f64>() / pct.len() as f64 };
        json!({
            "metric": "DGPs",
            "dgp_threshold": self.options.dgp_threshold,
            "max_percent": self.options.max_percent,
            "directions": self.options.directions,
            "views": self.glare_hours.len(),
            "positions": self.glare_hours.len() / self.options.directions,
            "occupied_hours": self.occupied_hours,
            "positions_exceeding_percent": self.positions_exceeding_percent(),
            "glare_percent_mean": mean,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_schedule_is_ten_hours_a_day() {
        let occ = Occupancy::office_hours();
        assert_eq!((occ.len(), occ.occupied_hours()), (8760, 3650));
        assert!(!occ.is_occupied(7) && occ.is_occupied(8) && occ.is_occupied(17) && !occ.is_occupied(18));
        assert!(occ.is_occupied(24 + 8));
    }

    #[test]
    fn schedule_csv_header_fields_and_errors() {
        let occ = Occupancy::parse_csv("occupancy\n0\n1\n\n1\n", "s.csv").unwrap();
        assert_eq!(occ.flags(), &[false, true, true]);
        let occ = Occupancy::parse_csv("hour,value\n0,1\n1,0.0\n", "s.csv").unwrap();
        assert_eq!(occ.flags(), &[true, false]);
        let err = Occupancy::parse_csv("0\n0.5\n", "s.csv").unwrap_err();
        assert_eq!(err.message, "s.csv:2: occupancy value 0.5 is neither 0 nor 1");
        assert!(Occupancy::from_values(&[0.0, 2.0]).is_err());
    }

    #[test]
    fn sun_down_occupied_hours_are_udi_low() {
        // 4 hours, all occupied; the matrix has only hours 1 and 2.
        let occ = Occupancy::from_flags(vec![true; 4]);
        let mut acc = MetricsAccumulator::with_columns(1, &occ, Some(&[1, 2]), MetricsOptions::default()).unwrap();
        acc.add_total(0..1, 0..2, &[500.0, 50.0]).unwrap();
        let m = acc.finish().unwrap();
        let s = m.sensors[0];
        assert_eq!((s.da, s.udi_low, s.udi_mid, s.udi_up), (25.0, 75.0, 25.0, 0.0));
        assert!((s.cda - 100.0 * (1.0 + 50.0 / 300.0) / 4.0).abs() < 1e-9);
        assert_eq!(s.ase_hours, None);
    }

    #[test]
    fn missing_or_repeated_blocks_are_errors() {
        let occ = Occupancy::from_flags(vec![true; 4]);
        let mut acc = MetricsAccumulator::new(2, &occ, MetricsOptions::default()).unwrap();
        acc.add_total(0..2, 0..2, &[1.0; 4]).unwrap();
        assert!(acc.clone().finish().unwrap_err().message.contains("sensor 0 got 2 hours"));
        acc.add_total(0..2, 2..4, &[1.0; 4]).unwrap();
        acc.add_direct(0..1, 0..4, &[1.0; 4]).unwrap();
        assert!(acc.finish().unwrap_err().message.contains("sensor 1 got 0 hours of direct"));
        let mut acc = MetricsAccumulator::new(2, &occ, MetricsOptions::default()).unwrap();
        assert!(acc.add_total(0..2, 0..3, &[1.0; 4]).is_err());
        assert!(acc.add_total(1..3, 0..2, &[1.0; 4]).is_err());
    }

    #[test]
    fn glare_positions_take_the_worst_direction() {
        let occ = Occupancy::from_flags(vec![true; 100]);
        let options = AnnualGlareOptions { directions: 2, ..Default::default() };
        let mut acc = GlareAccumulator::new(4, &occ, options).unwrap();
        // DGPs > 0.35 ⇔ Ev > 2668.8 lx. View 1: 6 glare hours (6 % > 5 %); view 2: exactly 5.
        let ev_glare = 2700.0f32;
        let mut v = vec![0.0f32; 4 * 100];
        v[100..106].fill(ev_glare);
        v[200..205].fill(ev_glare);
        acc.add_ev(0..4, 0..100, &v).unwrap();
        let g = acc.finish().unwrap();
        assert_eq!(g.glare_hours, vec![0, 6, 5, 0]);
        let p = g.positions();
        assert_eq!((p[0].worst_direction, p[0].exceeds, p[1].exceeds), (1, true, false));
        assert_eq!(g.positions_exceeding_percent(), 50.0);
        assert!(dgps(2668.0) < 0.35 && dgps(2669.0) > 0.35);
    }
}
