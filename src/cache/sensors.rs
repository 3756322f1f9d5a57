//! Illuminance at sensors through a cache, with the cache's error stated.
//!
//! Each sample of a sensor is a path of the path tracer with all its strategies at the sensor
//! (sun, sky and portal sampling, the sunlit-patch connection, the diffuse ray), ended at the
//! first diffuse surface it reaches: that surface gives its direct light plus ρ/π × the records'
//! indirect irradiance, or, on a miss, the path goes on as without a cache. The sample variance gives the standard error as usual; it does not see
//! the cache's own error, which every sample shares. That error is measured separately:
//!
//! **How the cache bias is formed.** `validation_sensors` sensors are drawn at random (fixed seed,
//! without replacement) and computed again by unbiased path tracing to half the target error.
//! Over those of them above `absolute_error_lux`·10, the relative differences
//! r_j = (cached_j − traced_j) / traced_j give the mean relative bias b̄ and its standard error
//! SE(b̄) = sd(r)/√m, and the scatter of the cache's error from sensor to sensor
//! s² = max(0, var(r) − mean((SE_cached_j² + SE_traced_j²)/traced_j²)) (the sampling noise of both
//! estimates removed). Each sensor's result then carries `cache_bias` = b̄ × its lux and
//! `cache_bias_std_error` = √(SE(b̄)² + s²) × its lux: the error a sensor of this cache is expected
//! to have, and how far its own may stray from that. Its total error estimate is the bias with
//! √(cache_bias_std_error² + std_error²).

use super::{CacheLookup, IrradianceCache};
use crate::error::{Error, Result};
use crate::trace::rng::{Pcg32, Sampler, hash_combine};
use crate::trace::sensors::{Sensor, SensorOptions, SensorResult, compute_sensors, compute_sensors_by};
use crate::trace::{PreparedScene, Tracer};

/// One sensor's result through the cache.
#[derive(Clone, Debug, Default)]
pub struct CachedSensorResult {
    /// Estimate and its sampling standard error (which excludes the cache's error).
    pub result: SensorResult,
    /// Expected error of `result.lux` from the cache (lux; positive = reads high).
    pub cache_bias: f64,
    /// Standard uncertainty of `cache_bias` for this sensor (lux).
    pub cache_bias_std_error: f64,
}

/// The validation behind the stated bias.
#[derive(Clone, Debug, Default)]
pub struct CacheValidation {
    /// Sensors validated (drawn), and those bright enough to enter the figures.
    pub drawn: usize,
    pub used: usize,
    /// Mean relative bias b̄ and its standard error.
    pub relative_bias: f64,
    pub relative_bias_std_error: f64,
    /// Per-sensor scatter s of the relative cache error (noise removed).
    pub relative_scatter: f64,
    /// Indices of the validated sensors.
    pub sensors: Vec<usize>,
}

const CACHED_KEY: u32 = 0x0ca0_6a7e;

const VALIDATION_KEY: u64 = 0x0ca0_7a1d;

/// The validation subset: `count` distinct sensor indices drawn with the seed (partial
/// Fisher–Yates), in increasing order.
pub fn validation_subset(n: usize, count: usize, seed: u32) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    let mut rng = Pcg32::new(seed as u64, VALIDATION_KEY);
    let m = count.min(n);
    for i in 0..m {
        let j = i + (rng.next_u32() as usize % (n - i));
        idx.swap(i, j);
    }
    let mut v = idx[..m].to_vec();
    v.sort_unstable();
    v
}

/// Sensors through the cache (no validation): one result per sensor.
pub fn cached_sensor_values(
    scene: &PreparedScene,
    fingerprint: u64,
    cache: &IrradianceCache,
    sensors: &[Sensor],
    options: &SensorOptions,
) -> Result<Vec<SensorResult>> {
    if fingerprint != cache.scene_fingerprint {
        return Err(Error::new(
            crate::ErrorKind::SceneMismatch,
            format!(
                "cache built for another scene (fingerprint {:016x}, this scene's is {fingerprint:016x})",
                cache.scene_fingerprint
            ),
        ));
    }
    let lookup = CacheLookup { cache, accel: &scene.accel };
    let tracer = Tracer::new(scene, &options.trace).with_cache(Some(&lookup));
    let seed = options.seed;
    compute_sensors_by(scene, sensors, options, |i, k, p, n| {
        // Keys of their own: the validation run's path tracing must be independent of these.
        let mut s = Sampler::new(seed, hash_combine(CACHED_KEY, i as u32), k);
        tracer.irradiance_sample(p, n, &mut s)
    })
}

/// Sensors through the cache with the bias measured on `validation_sensors` of them (see the
/// module docs). `validation_sensors` 0 gives no figures (bias and its error 0, `used` 0).
pub fn compute_sensors_cached(
    scene: &PreparedScene,
    fingerprint: u64,
    cache: &IrradianceCache,
    sensors: &[Sensor],
    options: &SensorOptions,
    validation_sensors: usize,
) -> Result<(Vec<CachedSensorResult>, CacheValidation)> {
    let cached = cached_sensor_values(scene, fingerprint, cache, sensors, options)?;
    let subset = validation_subset(sensors.len(), validation_sensors, options.seed);
    let val_sensors: Vec<Sensor> = subset.iter().map(|&i| sensors[i]).collect();
    // Traced to half the target error, so that their own noise hides less of the cache's error.
    let val_options = SensorOptions { target_error: options.target_error / 2.0, ..options.clone() };
    let traced = if val_sensors.is_empty() { Vec::new() } else { compute_sensors(scene, &val_sensors, &val_options)? };
    let mut r = Vec::new();
    let mut noise = Vec::new();
    for (&i, u) in subset.iter().zip(&traced) {
        if u.lux <= 10.0 * options.absolute_error_lux {
            continue;
        }
        let c = &cached[i];
        r.push((c.lux - u.lux) / u.lux);
        noise.push((c.std_error_lux.powi(2) + u.std_error_lux.powi(2)) / (u.lux * u.lux));
    }
    let m = r.len();
    let mut v = CacheValidation { drawn: subset.len(), used: m, sensors: subset, ..Default::default() };
    if m >= 2 {
        let mean = r.iter().sum::<f64>() / m as f64;
        let var = r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m as f64 - 1.0);
        let mean_noise = noise.iter().sum::<f64>() / m as f64;
        v.relative_bias = mean;
        v.relative_bias_std_error = (var / m as f64).sqrt();
        v.relative_scatter = (var - mean_noise).max(0.0).sqrt();
    }
    let spread = (v.relative_bias_std_error.powi(2) + v.relative_scatter.powi(2)).sqrt();
    let results = cached
        .into_iter()
        .map(|result| CachedSensorResult {
            cache_bias: v.relative_bias * result.lux,
            cache_bias_std_error: spread * result.lux,
            result,
        })
        .collect();
    Ok((results, v))
}
