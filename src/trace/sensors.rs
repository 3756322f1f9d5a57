//! Illuminance at sensor points, rtrace -I style, computed until each sensor's standard error is
//! under a target (or a time budget is spent). Sensors are refined in rounds so that a time budget
//! is shared fairly, and every sample depends only on (seed, sensor, sample index): results do not
//! depend on the number of threads.

use super::integrator::{PreparedScene, TraceSettings, Tracer};
use super::rng::Sampler;
use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use crate::error::{Error, Result};
use glam::DVec3;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// A measurement point and the direction its surface faces (rtrace -I input).
#[derive(Clone, Copy, Debug)]
pub struct Sensor {
    pub position: DVec3,
    pub direction: DVec3,
}

#[derive(Clone, Debug)]
pub struct SensorOptions {
    pub trace: TraceSettings,
    /// Relative standard error to reach per sensor (e.g. 0.01 = 1 %).
    pub target_error: f64,
    /// Absolute standard error (lux) that is always good enough (dark sensors).
    pub absolute_error_lux: f64,
    pub min_samples: u32,
    pub max_samples: u32,
    pub time_budget: Option<Duration>,
    pub seed: u32,
}

impl Default for SensorOptions {
    fn default() -> Self {
        SensorOptions {
            trace: TraceSettings::default(),
            target_error: 0.03,
            absolute_error_lux: 0.5,
            min_samples: 128,
            max_samples: 1 << 20,
            time_budget: None,
            seed: 1,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct SensorResult {
    /// Mean irradiance, W/m² per channel.
    pub irradiance: [f64; 3],
    /// Illuminance, lux.
    pub lux: f64,
    /// Standard error of `lux` from the sample variance.
    pub std_error_lux: f64,
    pub samples: u32,
}

/// Running sums for one sensor.
#[derive(Clone, Default)]
struct Accumulator {
    rgb: [f64; 3],
    lux_sum: f64,
    lux_sq: f64,
    n: u32,
}

impl Accumulator {
    fn mean_lux(&self) -> f64 {
        if self.n == 0 { 0.0 } else { self.lux_sum / self.n as f64 }
    }
    fn std_error(&self) -> f64 {
        if self.n < 2 {
            return f64::INFINITY;
        }
        let n = self.n as f64;
        let mean = self.lux_sum / n;
        let var = ((self.lux_sq / n) - mean * mean).max(0.0) * n / (n - 1.0);
        (var / n).sqrt()
    }
    fn converged(&self, o: &SensorOptions) -> bool {
        self.n >= o.max_samples
            || (self.n >= o.min_samples
                && self.std_error() <= (o.target_error * self.mean_lux()).max(o.absolute_error_lux))
    }
}

/// Validate sensors: finite positions, non-zero finite directions.
pub fn validate_sensors(sensors: &[Sensor]) -> Result<()> {
    for (i, s) in sensors.iter().enumerate() {
        if !s.position.is_finite() || !s.direction.is_finite() || s.direction.length() == 0.0 {
            return Err(Error::invalid(format!(
                "sensor {}: position {:?} / direction {:?} must be finite with a non-zero direction",
                i + 1,
                s.position,
                s.direction
            )));
        }
    }
    Ok(())
}

pub fn compute_sensors(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    let tracer = Tracer::new(scene, &options.trace);
    compute_sensors_by(scene, sensors, options, |i, k, p, n| {
        let mut sampler = Sampler::new(options.seed, i as u32, k);
        tracer.irradiance_sample(p, n, &mut sampler)
    })
}

/// [`compute_sensors`] with another estimator: `sample(sensor, index, p, n)` returns one
/// irradiance sample (W/m² RGB) of sensor `sensor` at `p` facing `n` (scene frame), and must
/// depend only on its arguments (and the seed it captures) for results independent of threads.
pub fn compute_sensors_by<F>(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
    sample: F,
) -> Result<Vec<SensorResult>>
where
    F: Fn(usize, u32, glam::Vec3, glam::Vec3) -> glam::Vec3 + Sync,
{
    validate_sensors(sensors)?;
    let start = Instant::now();
    let deadline = options.time_budget.map(|b| start + b);
    let frame: Vec<(glam::Vec3, glam::Vec3)> =
        sensors.iter().map(|s| (scene.accel.to_frame(s.position), s.direction.normalize().as_vec3())).collect();
    let mut acc = vec![Accumulator::default(); sensors.len()];
    let round_samples = options.min_samples.max(2);
    loop {
        let todo: Vec<usize> = (0..sensors.len()).filter(|&i| !acc[i].converged(options)).collect();
        if todo.is_empty() {
            break;
        }
        // How many more samples each sensor gets this round: enough to reach the target if the
        // variance estimate holds, at most 4× what it has, at least the first round's size.
        let plans: Vec<(usize, u32)> = todo
            .iter()
            .map(|&i| {
                let a = &acc[i];
                let more = if a.n == 0 {
                    round_samples
                } else {
                    let target = (options.target_error * a.mean_lux()).max(options.absolute_error_lux);
                    let ratio = (a.std_error() / target).powi(2);
                    let needed = (a.n as f64 * ratio * 1.1).ceil() as u64;
                    (needed.saturating_sub(a.n as u64).min(u32::MAX as u64) as u32)
                        .min(a.n.saturating_mul(4))
                        .max(round_samples / 2)
                };
                (i, more.min(options.max_samples - a.n))
            })
            .collect();
        let updates: Vec<(usize, Accumulator)> = plans
            .par_iter()
            .map(|&(i, more)| {
                let mut a = acc[i].clone();
                let (p, n) = frame[i];
                for k in 0..more {
                    let e = sample(i, a.n + k, p, n);
                    let e = [e.x as f64, e.y as f64, e.z as f64];
                    let lux = WHITE_EFFICACY
                        * (LUMINANCE_WEIGHTS[0] * e[0] + LUMINANCE_WEIGHTS[1] * e[1] + LUMINANCE_WEIGHTS[2] * e[2]);
                    if !lux.is_finite() {
                        continue; // never let one bad sample poison the mean
                    }
                    for c in 0..3 {
                        a.rgb[c] += e[c];
                    }
                    a.lux_sum += lux;
                    a.lux_sq += lux * lux;
                }
                a.n += more;
                (i, a)
            })
            .collect();
        for (i, a) in updates {
            acc[i] = a;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
    }
    Ok(acc
        .iter()
        .map(|a| {
            let n = a.n.max(1) as f64;
            SensorResult {
                irradiance: [a.rgb[0] / n, a.rgb[1] / n, a.rgb[2] / n],
                lux: a.mean_lux(),
                std_error_lux: if a.n >= 2 { a.std_error() } else { 0.0 },
                samples: a.n,
            }
        })
        .collect())
}
