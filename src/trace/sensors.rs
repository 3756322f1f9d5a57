//! Illuminance at sensor points, rtrace -I style, and luminance along rays (rtrace -ov), computed
//! until each point's standard error is under a target (or a time budget is spent). Sensors are refined in rounds so that a time budget
//! is shared fairly, and every sample depends only on (seed, sensor, sample index): results do not
//! depend on the number of threads.

use super::integrator::{PreparedScene, TraceSettings, Tracer};
use super::rng::Sampler;
use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use crate::error::{Error, Result};
use crate::gpu::{AdapterChoice, Engine, Gpu};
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
    /// Which engine traces the samples (same seeds and options on either).
    pub engine: Engine,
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
            engine: Engine::Cpu,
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
    fn mean_rgb(&self) -> [f64; 3] {
        let n = self.n.max(1) as f64;
        [self.rgb[0] / n, self.rgb[1] / n, self.rgb[2] / n]
    }
    /// The standard error as reported: 0 when fewer than two samples give no estimate.
    fn reported_std_error(&self) -> f64 {
        if self.n >= 2 { self.std_error() } else { 0.0 }
    }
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

/// Illuminance at `sensors` on the engine `options.engine` names: `Gpu` fails with an error naming
/// what is missing when there is no GPU adapter; `Auto` uses a discrete or integrated GPU when
/// there is one and the CPU engine otherwise (and when the GPU fails or refuses the scene).
pub fn compute_sensors(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    validate_sensors(sensors)?;
    match options.engine {
        Engine::Cpu => compute_sensors_cpu(scene, sensors, options),
        Engine::Gpu => compute_sensors_on(&*Gpu::open(AdapterChoice::Any)?, scene, sensors, options),
        Engine::Auto => match Gpu::open(AdapterChoice::Hardware) {
            Ok(gpu) => match compute_sensors_on(&gpu, scene, sensors, options) {
                Err(e) if crate::gpu::auto_falls_back(e.kind) => compute_sensors_cpu(scene, sensors, options),
                r => r,
            },
            Err(_) => compute_sensors_cpu(scene, sensors, options),
        },
    }
}

fn sensor_results(sums: &[Accumulator]) -> Vec<SensorResult> {
    sums.iter()
        .map(|a| SensorResult {
            irradiance: a.mean_rgb(),
            lux: a.mean_lux(),
            std_error_lux: a.reported_std_error(),
            samples: a.n,
        })
        .collect()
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
/// (`absolute_error_lux` is read as the absolute target in cd/m²). The CPU engine computes it
/// whatever `options.engine` says: the GPU engine has no radiance kernel yet.
pub fn compute_luminance(scene: &PreparedScene, rays: &[Sensor], options: &SensorOptions) -> Result<Vec<RayLuminance>> {
    validate_sensors(rays)?;
    if options.engine == Engine::Gpu {
        return Err(Error::unsupported("luminance along rays runs on the CPU engine only (use engine cpu or auto)"));
    }
    let tracer = Tracer::new(scene, &options.trace);
    let sums = refine(
        rays.len(),
        options,
        cpu_samples(&sensor_frame(scene, rays), |i, k, p, d| {
            tracer.radiance_sample(p, d, &mut Sampler::new(options.seed, i as u32, k))
        }),
    )?;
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

/// The sensors' points in the scene frame with unit directions.
fn sensor_frame(scene: &PreparedScene, sensors: &[Sensor]) -> Vec<(glam::Vec3, glam::Vec3)> {
    sensors.iter().map(|s| (scene.accel.to_frame(s.position), s.direction.normalize().as_vec3())).collect()
}

fn compute_sensors_cpu(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    let tracer = Tracer::new(scene, &options.trace);
    compute_sensors_by(scene, sensors, options, |i, k, p, n| {
        tracer.irradiance_sample(p, n, &mut Sampler::new(options.seed, i as u32, k))
    })
}

/// [`compute_sensors`] on the CPU with another estimator: `sample(sensor, index, p, n)` returns
/// one irradiance sample (W/m² RGB) of sensor `sensor` at `p` facing `n` (scene frame), and must
/// depend only on its arguments (and the seed it captures) for results independent of threads.
pub fn compute_sensors_by(
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
    sample: impl Fn(usize, u32, glam::Vec3, glam::Vec3) -> glam::Vec3 + Sync,
) -> Result<Vec<SensorResult>> {
    validate_sensors(sensors)?;
    Ok(sensor_results(&refine(sensors.len(), options, cpu_samples(&sensor_frame(scene, sensors), sample))?))
}

/// One round's work for one point: (point index, first sample index, sample count).
type Plan = (usize, u32, u32);

/// The CPU engine's `evaluate` for [`refine`]: `sample(point, index, p, d)` in parallel over the
/// planned points and sample indices.
fn cpu_samples<'a>(
    frame: &'a [(glam::Vec3, glam::Vec3)],
    sample: impl Fn(usize, u32, glam::Vec3, glam::Vec3) -> glam::Vec3 + Sync + 'a,
) -> impl FnMut(&[Plan]) -> Result<Vec<[f64; 5]>> + 'a {
    move |plans| {
        Ok(plans
            .par_iter()
            .map(|&(i, start, more)| {
                let mut sums = [0.0f64; 5];
                let (p, n) = frame[i];
                for k in 0..more {
                    let e = sample(i, start + k, p, n);
                    let e = [e.x as f64, e.y as f64, e.z as f64];
                    let lux = WHITE_EFFICACY
                        * (LUMINANCE_WEIGHTS[0] * e[0] + LUMINANCE_WEIGHTS[1] * e[1] + LUMINANCE_WEIGHTS[2] * e[2]);
                    if !lux.is_finite() {
                        continue; // never let one bad sample poison the mean
                    }
                    for (sum, v) in sums.iter_mut().zip(e) {
                        *sum += v;
                    }
                    sums[3] += lux;
                    sums[4] += lux * lux;
                }
                sums
            })
            .collect())
    }
}

/// [`compute_sensors`] on the GPU engine, on device `gpu` (sensors already validated).
pub fn compute_sensors_on(
    gpu: &Gpu,
    scene: &PreparedScene,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    validate_sensors(sensors)?;
    if sensors.len() > u32::MAX as usize {
        return Err(Error::invalid(format!("{} sensors: at most 2^32 on the GPU engine", sensors.len())));
    }
    let kernel = crate::gpu::sensors::SensorKernel::new(gpu, scene, &sensor_frame(scene, sensors), options)?;
    Ok(sensor_results(&refine(sensors.len(), options, |plans| kernel.run(plans))?))
}
/// Refine every sensor until it converges (or the budget is spent): each round plans how many
/// more samples each unconverged sensor gets, `evaluate` traces them, for (sensor, first sample
/// index, count) each, and returns their sums (RGB, lux, lux²) in the same order.
fn refine(
    n_sensors: usize,
    options: &SensorOptions,
    mut evaluate: impl FnMut(&[(usize, u32, u32)]) -> Result<Vec<[f64; 5]>>,
) -> Result<Vec<Accumulator>> {
    let start = Instant::now();
    let deadline = options.time_budget.map(|b| start + b);
    let mut acc = vec![Accumulator::default(); n_sensors];
    let round_samples = options.min_samples.max(2);
    loop {
        let todo: Vec<usize> = (0..n_sensors).filter(|&i| !acc[i].converged(options)).collect();
        if todo.is_empty() {
            break;
        }
        // How many more samples each sensor gets this round: enough to reach the target if the
        // variance estimate holds, at most 4× what it has, at least the first round's size.
        let plans: Vec<(usize, u32, u32)> = todo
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
                (i, a.n, more.min(options.max_samples - a.n))
            })
            .collect();
        let sums = evaluate(&plans)?;
        for (&(i, _, more), s) in plans.iter().zip(sums) {
            let a = &mut acc[i];
            for (sum, v) in a.rgb.iter_mut().zip(s) {
                *sum += v;
            }
            a.lux_sum += s[3];
            a.lux_sq += s[4];
            a.n += more;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
    }
    Ok(acc)
}
