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
    fn mean_rgb(&self) -> [f64; 3] {
        let n = self.n.max(1) as f64;
        [self.rgb[0] / n, self.rgb[1] / n, self.rgb[2] / n]
    }
    /// The standard error as reported: 0 when fewer than two samples give no estimate.
    fn reported_std_error(&self) -> f64 {
        if self.n >= 2 { self.std_error() } else { 0.0 }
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

/// Illuminance at each sensor (rtrace -I): irradiance over the hemisphere its direction faces.
pub fn compute_sensors(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    let sums = refine(scene, sensors, options, |tracer, p, d, sampler| tracer.irradiance_sample(p, d, sampler))?;
    Ok(sums
        .iter()
        .map(|a| SensorResult {
            irradiance: a.mean_rgb(),
            lux: a.mean_lux(),
            std_error_lux: a.reported_std_error(),
            samples: a.n,
        })
        .collect())
}

/// Luminance along a ray (rtrace without -I: a point luminance meter), for contrast and
/// luminance-based criteria.
#[derive(Clone, Debug, Default)]
pub struct RayLuminance {
    /// Mean radiance, W·sr⁻¹·m⁻² per channel.
    pub radiance: [f64; 3],
    /// Luminance, cd/m².
    pub luminance: f64,
    /// Standard error of `luminance` from the sample variance.
    pub std_error: f64,
    pub samples: u32,
}

/// Luminance seen along each ray: `position` is the ray's origin and `direction` where it looks
/// (rtrace -ov on `x y z dx dy dz`). The options' error targets apply in cd/m²
/// (`absolute_error_lux` is read as the absolute target in cd/m²).
pub fn compute_luminance(scene: &PreparedScene, rays: &[Sensor], options: &SensorOptions) -> Result<Vec<RayLuminance>> {
    let sums = refine(scene, rays, options, |tracer, p, d, sampler| tracer.radiance_sample(p, d, sampler))?;
    Ok(sums
        .iter()
        .map(|a| RayLuminance {
            radiance: a.mean_rgb(),
            luminance: a.mean_lux(),
            std_error: a.reported_std_error(),
            samples: a.n,
        })
        .collect())
}

/// Refine per-point estimates of `sample` (W/m² or W·sr⁻¹·m⁻² per channel) in rounds until each
/// point's standard error (in lm units: ×179 with RADIANCE's weights) meets the options' target.
fn refine(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
    sample: impl Fn(&Tracer, glam::Vec3, glam::Vec3, &mut Sampler) -> glam::Vec3 + Sync,
) -> Result<Vec<Accumulator>> {
    validate_sensors(sensors)?;
    let start = Instant::now();
    let deadline = options.time_budget.map(|b| start + b);
    let tracer = Tracer::new(scene, &options.trace);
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
                    let mut sampler = Sampler::new(options.seed, i as u32, a.n + k);
                    let e = sample(&tracer, p, n, &mut sampler);
                    let e = [e.x as f64, e.y as f64, e.z as f64];
                    let lux = WHITE_EFFICACY
                        * (LUMINANCE_WEIGHTS[0] * e[0] + LUMINANCE_WEIGHTS[1] * e[1] + LUMINANCE_WEIGHTS[2] * e[2]);
                    if !lux.is_finite() {
                        continue; // never let one bad sample poison the mean
                    }
                    for (sum, v) in a.rgb.iter_mut().zip(e) {
                        *sum += v;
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
    Ok(acc)
}
