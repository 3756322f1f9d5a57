//! Daylight coefficients and the exact direct-sun term.
//!
//! # Daylight coefficients
//!
//! [`daylight_coefficients`] computes, for every sensor (point and normal) and every patch of a
//! Reinhart sky subdivision, the irradiance (W/m² RGB) at the sensor per unit radiance
//! (1 W·sr⁻¹·m⁻² in each channel) of that patch. That is what
//! `rcontrib -I+ -e MF:N -f reinhart.cal -b rbin -bn Nrbins -m skyglow` gives for a unit `glow`
//! on a 360° `source`: the ground (every direction with Dz < 0, gendaymtx's ground glow) is patch
//! 0 and the sky patches follow in `reinhart.cal` order, which is the row order of
//! `gendaymtx -m N` ([`PatchBasis`]). So for a sky matrix `S` (patches × time steps) the product
//! `DC · S` is the irradiance that rcontrib + dctimestep give.
//!
//! The coefficients are path traced by the same integrator as
//! [`compute_sensors`](crate::trace::sensors::compute_sensors), with its settings, in one pass per
//! sensor: where the integrator would multiply a path's weight by the sky's radiance (rays that
//! escape the scene, and explicit sky samples, each with its MIS weight), the estimator here adds
//! the weight into the patch of that direction instead ([`SkyResponse`]). No sky's brightness may
//! shape the sampling, since the same coefficients serve every hour of the year: explicit sky
//! samples go through the window portals only, stratified over their area, and the cosine-sampled
//! indirect ray (the ideal sampling of a uniform sky) covers the rest, combined by MIS
//! ([`Tracer::for_uniform_sky`]). Suns, `light` surfaces and `glow` surfaces of the scene take no
//! part, and neither does any sky in the scene files: the scene of a daylight coefficient is its
//! geometry and materials.
//!
//! Each coefficient is also split by how the light arrived: [`DaylightCoefficients::indirect`]
//! holds the part of paths that reflected or scattered at least once (anything but straight
//! transmission through glass between the sensor and the sky). The rest, total − indirect, is the
//! sky seen straight through glazing. The five-phase split of the annual pipeline uses it:
//!
//! `E = DC_total · S_sky + DC_indirect · S_sun + C_sun`,
//!
//! where `S_sky` is the sky matrix without the sun, `S_sun` the sun alone spread into patches, and
//! `C_sun` the sun's direct contribution at its true position from [`direct_sun`]. The direct part
//! of the sun, which patches of 12° (MF 1) blur into a soft shadow, is thereby replaced by the
//! exact one, while its interreflected part keeps the patch approximation.
//!
//! # Direct sun
//!
//! [`direct_sun`] gives, per sensor and time step, the irradiance from the sun disc at its true
//! position: shadow rays to points of the 0.533° disc through glass (with its angle-dependent
//! transmittance; anything else blocks), each weighted by its cosine on the sensor's normal. It is
//! `C_sun · S_sun` above, and alone (no interreflection) the quantity ASE is defined on.
//!
//! Both are parallel over sensors and deterministic for a seed: every path depends only on (seed,
//! sensor, sample index), not on the number of threads.

use super::skymtx::{PatchBasis, TimeStep};
use crate::accel::offset_point;
use crate::color::{LUMINANCE_WEIGHTS, WHITE_EFFICACY};
use crate::error::{Error, ErrorKind, Result};
use crate::gpu::{self, AdapterChoice, Engine, Gpu};
use crate::material::Material;
use crate::trace::integrator::{PreparedScene, SkyResponse, TraceSettings, Tracer};
use crate::trace::rng::{Sampler, hash_combine};
use crate::trace::sampling::uniform_cone;
use crate::trace::sensors::{Sensor, validate_sensors};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

/// Options of [`daylight_coefficients`].
#[derive(Clone, Debug)]
pub struct DcOptions {
    /// Reinhart subdivision `MF` (`gendaymtx -m`): 1 gives 145 sky patches, 4 gives 2305.
    pub mf: u32,
    /// Paths per sensor. Each path gives one estimate of every coefficient, so the noise of
    /// `DC · S` falls as 1/√samples whatever the sky.
    pub samples: u32,
    pub seed: u32,
    /// Path-tracing settings, as for sensors (`-ab`, `-lw`, `-lr`, `-st`, portals).
    pub trace: TraceSettings,
    /// Which engine traces the paths (same seeds, same paths, same estimator on either): `Gpu`
    /// fails with an error naming what is missing when there is no adapter; `Auto` uses a
    /// discrete or integrated GPU when there is one and the CPU engine otherwise (and when the
    /// GPU fails or refuses the scene, [`gpu::auto_falls_back`]).
    pub engine: Engine,
}

impl Default for DcOptions {
    fn default() -> Self {
        DcOptions { mf: 1, samples: 4096, seed: 1, trace: TraceSettings::default(), engine: Engine::Cpu }
    }
}

/// Sensor × patch daylight coefficients: irradiance (W/m² RGB) per unit patch radiance.
///
/// Both matrices are row-major, one row of [`DaylightCoefficients::patches`] entries per sensor,
/// in the sensors' order: entry `sensor * patches + patch`. Patch 0 is the ground, then the sky
/// patches in `gendaymtx -m MF` row order (see [`PatchBasis`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DaylightCoefficients {
    pub mf: u32,
    pub sensors: usize,
    /// Patches per row, the ground included (146 for MF 1, 2306 for MF 4).
    pub patches: usize,
    /// Paths per sensor that went into each row.
    pub samples: u32,
    /// Everything that reaches the sensor from each patch.
    pub total: Vec<[f32; 3]>,
    /// The part of `total` that reflected or scattered on the way (everything but the sky seen
    /// straight through glass): `DC_indirect` of the five-phase split.
    pub indirect: Vec<[f32; 3]>,
}

impl DaylightCoefficients {
    /// The row of `sensor` in [`DaylightCoefficients::total`].
    pub fn row(&self, sensor: usize) -> &[[f32; 3]] {
        &self.total[sensor * self.patches..(sensor + 1) * self.patches]
    }

    /// The row of `sensor` in [`DaylightCoefficients::indirect`].
    pub fn indirect_row(&self, sensor: usize) -> &[[f32; 3]] {
        &self.indirect[sensor * self.patches..(sensor + 1) * self.patches]
    }

    /// The direct part (sky seen straight through glass) of one coefficient: total − indirect.
    pub fn direct(&self, sensor: usize, patch: usize) -> [f32; 3] {
        let k = sensor * self.patches + patch;
        let (t, i) = (self.total[k], self.indirect[k]);
        [t[0] - i[0], t[1] - i[1], t[2] - i[2]]
    }
}

/// One time step of the direct-sun term: where the sun is and how much arrives on a surface
/// facing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunStep {
    /// Toward the centre of the sun disc (scene axes, +X east, +Y north, +Z up; need not be unit).
    pub direction: DVec3,
    /// Direct-normal irradiance per channel, W/m² (for a gendaymtx-style step with direct-normal
    /// illuminance DN in lux: DN/179 times the sun colour). Zero for a step without sun.
    pub normal_irradiance: [f32; 3],
}

impl SunStep {
    /// The sun of one sky-matrix column, in the matrix's units (visible watts for `-O0`, solar
    /// W/m² for `-O1`), coloured by `sun_color` (gendaymtx's is 1 1 1); no sun where the column
    /// has none (night, or a direct-normal value ≤ 1e-4).
    pub fn from_time_step(step: &TimeStep, sun_color: [f32; 3]) -> SunStep {
        let dn = if step.has_sun() { (step.direct_normal / WHITE_EFFICACY) as f32 } else { 0.0 };
        SunStep { direction: step.sun_direction, normal_irradiance: sun_color.map(|c| c * dn) }
    }
}

/// Options of [`direct_sun`].
#[derive(Clone, Debug)]
pub struct SunOptions {
    /// Shadow rays per sensor and time step, spread over the disc by a stratified (scrambled
    /// Sobol) pattern: enough for the penumbra of window edges and mullions. 1 traces the disc's
    /// centre only (a point sun).
    pub rays: u32,
    /// Angular diameter of the sun disc in degrees (RADIANCE's and gendaymtx's 0.533).
    pub disc_diameter: f64,
    pub seed: u32,
}

impl Default for SunOptions {
    fn default() -> Self {
        SunOptions { rays: 8, disc_diameter: 0.533, seed: 1 }
    }
}

/// Illuminance in lux of an irradiance (W/m² RGB), RADIANCE's 179·(0.265 R + 0.670 G + 0.065 B).
pub fn lux(rgb: [f32; 3]) -> f64 {
    WHITE_EFFICACY
        * (LUMINANCE_WEIGHTS[0] * f64::from(rgb[0])
            + LUMINANCE_WEIGHTS[1] * f64::from(rgb[1])
            + LUMINANCE_WEIGHTS[2] * f64::from(rgb[2]))
}

/// The daylight-coefficient estimator's [`SkyResponse`]: every direction has unit radiance, so a
/// sky term's contribution is the path weight, and it goes into the patch of its direction.
struct PatchTally<'b> {
    basis: &'b PatchBasis,
    /// Σ contributions per patch, RGB interleaved (f64: millions of small terms per patch).
    total: Vec<f64>,
    /// The same for contributions that are not direct.
    indirect: Vec<f64>,
}

impl SkyResponse for PatchTally<'_> {
    const SCENE_SOURCES: bool = false;

    #[inline]
    fn radiance(&self, _dir: Vec3, _indirect: bool) -> Vec3 {
        Vec3::ONE
    }

    #[inline]
    fn record(&mut self, dir: Vec3, contribution: Vec3, direct: bool) {
        if !contribution.is_finite() {
            return; // never let one bad sample poison a coefficient
        }
        let k = 3 * self.basis.patch_of_direction(dir.as_dvec3());
        let c = contribution.as_dvec3();
        for (a, v) in self.total[k..k + 3].iter_mut().zip(c.to_array()) {
            *a += v;
        }
        if !direct {
            for (a, v) in self.indirect[k..k + 3].iter_mut().zip(c.to_array()) {
                *a += v;
            }
        }
    }
}

/// Sensor positions in the scene's frame and unit normals.
fn sensor_frames(scene: &PreparedScene, sensors: &[Sensor]) -> Vec<(Vec3, Vec3)> {
    sensors.iter().map(|s| (scene.accel.to_frame(s.position), s.direction.normalize().as_vec3())).collect()
}

/// Runs `work` on consecutive chunks of the `n` sensors (each chunk in parallel inside), reporting
/// the fraction done after each and checking `cancel` before each: a small chunk keeps both
/// responsive without costing parallelism.
fn by_chunks(
    n: usize,
    what: &str,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
    mut work: impl FnMut(Range<usize>),
) -> Result<()> {
    let chunk = (4 * rayon::current_num_threads()).max(1);
    if n == 0 {
        progress(1.0);
    }
    let mut start = 0;
    while start < n {
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::new(ErrorKind::Cancelled, format!("{what} cancelled after {start} of {n} sensors")));
        }
        let end = (start + chunk).min(n);
        work(start..end);
        start = end;
        progress(end as f64 / n as f64);
    }
    Ok(())
}

/// Sensor × patch daylight coefficients (rcontrib `-I+` semantics) by path tracing, on the engine
/// `opts.engine` names; see the module documentation. Memory is O(sensors × patches).
///
/// Errors: invalid sensors, `mf` outside 1..=32, `samples` 0, `trace.direct_only` (a preview mode
/// that drops the indirect ray, which here is the only sampling of sky outside the portals),
/// `cancel` set (checked between chunks of sensors; [`ErrorKind::Cancelled`]), or on
/// [`Engine::Gpu`] no adapter or a GPU failure ([`ErrorKind::Gpu`]).
pub fn daylight_coefficients(
    scene: &PreparedScene,
    sensors: &[Sensor],
    opts: &DcOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<DaylightCoefficients> {
    check_dc_options(sensors, opts)?;
    check_dc_scene(scene)?;
    match opts.engine {
        Engine::Cpu => daylight_coefficients_cpu(scene, sensors, opts, progress, cancel),
        Engine::Gpu => {
            daylight_coefficients_on(&*Gpu::open(AdapterChoice::Any)?, scene, sensors, opts, progress, cancel)
        }
        Engine::Auto => match Gpu::open(AdapterChoice::Hardware) {
            Ok(g) => match daylight_coefficients_on(&g, scene, sensors, opts, progress, cancel) {
                Err(e) if gpu::auto_falls_back(e.kind) => {
                    daylight_coefficients_cpu(scene, sensors, opts, progress, cancel)
                }
                r => r,
            },
            Err(_) => daylight_coefficients_cpu(scene, sensors, opts, progress, cancel),
        },
    }
}

/// [`daylight_coefficients`] on the GPU engine, on device `gpu` (whatever `opts.engine` says):
/// the same paths as the CPU engine's, tallied by `shaders/coefficients.wgsl`.
pub fn daylight_coefficients_on(
    gpu: &Gpu,
    scene: &PreparedScene,
    sensors: &[Sensor],
    opts: &DcOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<DaylightCoefficients> {
    check_dc_options(sensors, opts)?;
    check_dc_scene(scene)?;
    let frames = sensor_frames(scene, sensors);
    let (total, indirect) = gpu::coefficients::daylight_coefficients_on(
        gpu,
        scene,
        &frames,
        opts.mf,
        opts.samples,
        opts.seed,
        &opts.trace,
        progress,
        cancel,
    )?;
    let patches = PatchBasis::new(opts.mf)?.count();
    Ok(DaylightCoefficients { mf: opts.mf, sensors: sensors.len(), patches, samples: opts.samples, total, indirect })
}

/// A scene with an illum is refused: mkillum computed the illum's radiance under one sky, so it
/// answers neither a sky patch of the basis (it is not the sky) nor another hour's sky (as a
/// constant term it would bring that one sky's window light into every hour), and its front is
/// black to the indirect rays that carry the sky patches (RADIANCE's badcomponent), so the
/// window would let no patch in. rcontrib likewise gives an illum's light to no sky patch.
fn check_dc_scene(scene: &PreparedScene) -> Result<()> {
    let used = |id: usize| scene.accel.mesh_material.iter().any(|&m| m as usize == id);
    match scene.materials.iter().enumerate().find(|(i, m)| matches!(m.material, Material::Illum(_)) && used(*i)) {
        Some((_, m)) => Err(Error::invalid(format!(
            "daylight coefficients: material '{}' ({}) is an illum, mkillum's secondary source computed for one \
             sky; it cannot respond to the sky patches (use the window's original material, the illum's alternate)",
            m.name, m.origin
        ))),
        None => Ok(()),
    }
}

fn check_dc_options(sensors: &[Sensor], opts: &DcOptions) -> Result<()> {
    validate_sensors(sensors)?;
    if !(1..=32).contains(&opts.mf) {
        return Err(Error::invalid(format!(
            "daylight coefficients: the Reinhart subdivision MF must be 1..=32 (1 = 145 sky patches), got {}",
            opts.mf
        )));
    }
    if opts.samples == 0 {
        return Err(Error::invalid("daylight coefficients: samples per sensor must be at least 1"));
    }
    if opts.trace.direct_only {
        return Err(Error::invalid(
            "daylight coefficients: direct_only tracing cannot be used (it drops the indirect ray, \
             which samples the sky outside the window portals)",
        ));
    }
    Ok(())
}

/// [`daylight_coefficients`] on the CPU engine (options checked).
fn daylight_coefficients_cpu(
    scene: &PreparedScene,
    sensors: &[Sensor],
    opts: &DcOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<DaylightCoefficients> {
    let basis = PatchBasis::new(opts.mf)?;
    let patches = basis.count();
    let tracer = Tracer::for_uniform_sky(scene, &opts.trace);
    let frames = sensor_frames(scene, sensors);
    let mut total = vec![[0f32; 3]; sensors.len() * patches];
    let mut indirect = vec![[0f32; 3]; sensors.len() * patches];
    let scale = 1.0 / f64::from(opts.samples);
    by_chunks(sensors.len(), "daylight coefficients", progress, cancel, |range| {
        let rows = range.start * patches..range.end * patches;
        total[rows.clone()].par_chunks_mut(patches).zip(indirect[rows].par_chunks_mut(patches)).zip(range).for_each(
            |((total_row, indirect_row), i)| {
                let (p, n) = frames[i];
                let mut tally =
                    PatchTally { basis: &basis, total: vec![0.0; 3 * patches], indirect: vec![0.0; 3 * patches] };
                for k in 0..opts.samples {
                    let mut sampler = Sampler::new(opts.seed, i as u32, k);
                    tracer.irradiance_sample_with(p, n, &mut sampler, &mut tally);
                }
                let to_f32 = |a: &[f64]| [(a[0] * scale) as f32, (a[1] * scale) as f32, (a[2] * scale) as f32];
                for (out, a) in total_row.iter_mut().zip(tally.total.chunks_exact(3)) {
                    *out = to_f32(a);
                }
                for (out, a) in indirect_row.iter_mut().zip(tally.indirect.chunks_exact(3)) {
                    *out = to_f32(a);
                }
            },
        );
    })?;
    Ok(DaylightCoefficients { mf: opts.mf, sensors: sensors.len(), patches, samples: opts.samples, total, indirect })
}

/// Direct irradiance (W/m² RGB) from the sun disc at each sensor and time step, no interreflection:
/// `normal_irradiance` × the mean over the disc of glass transmittance × cosine on the sensor's
/// normal. Row-major, sensor × step: entry `sensor * suns.len() + step`. Steps without sun, or with
/// the whole disc behind the sensor's surface, are zero and cost nothing. [`lux`] converts an entry.
///
/// Errors: invalid sensors, a sun with a zero or non-finite direction or a negative or non-finite
/// irradiance, `rays` 0, a disc diameter outside [0°, 10°], or `cancel` set (checked between
/// chunks of sensors).
pub fn direct_sun(
    scene: &PreparedScene,
    sensors: &[Sensor],
    suns: &[SunStep],
    opts: &SunOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<Vec<[f32; 3]>> {
    direct_sun_rows(scene, sensors, 0..sensors.len(), suns, opts, progress, cancel)
}

/// [`direct_sun`] for the sensors `rows` of `sensors` only (entry `(sensor - rows.start) *
/// suns.len() + step`), with the same values the whole run gives them (sample keys use the
/// sensor's index in `sensors`), so an annual run can stream the direct sun sensor block by
/// sensor block instead of holding sensors × hours of it.
pub fn direct_sun_rows(
    scene: &PreparedScene,
    sensors: &[Sensor],
    rows: Range<usize>,
    suns: &[SunStep],
    opts: &SunOptions,
    progress: &mut dyn FnMut(f64),
    cancel: &AtomicBool,
) -> Result<Vec<[f32; 3]>> {
    if rows.start > rows.end || rows.end > sensors.len() {
        return Err(Error::invalid(format!("direct sun: sensor rows {rows:?} outside 0..{}", sensors.len())));
    }
    let sensors = &sensors[rows.clone()];
    validate_sensors(sensors)?;
    for (t, s) in suns.iter().enumerate() {
        if !s.direction.is_finite() || s.direction.length() == 0.0 {
            return Err(Error::invalid(format!(
                "sun step {t}: direction {:?} must be finite and non-zero",
                s.direction
            )));
        }
        if s.normal_irradiance.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(Error::invalid(format!(
                "sun step {t}: direct-normal irradiance {:?} must be finite and not negative",
                s.normal_irradiance
            )));
        }
    }
    if opts.rays == 0 {
        return Err(Error::invalid("direct sun: rays per sun must be at least 1"));
    }
    if !(opts.disc_diameter.is_finite() && (0.0..=10.0).contains(&opts.disc_diameter)) {
        return Err(Error::invalid(format!(
            "direct sun: the sun disc diameter must be 0° to 10°, got {}",
            opts.disc_diameter
        )));
    }
    let half = (opts.disc_diameter * 0.5).to_radians();
    let cos_half = half.cos() as f32;
    let sin_half = half.sin() as f32;
    let settings = TraceSettings::default();
    let tracer = Tracer::new(scene, &settings);
    let frames = sensor_frames(scene, sensors);
    let axes: Vec<Vec3> = suns.iter().map(|s| s.direction.normalize().as_vec3()).collect();
    let steps = suns.len();
    let mut out = vec![[0f32; 3]; sensors.len() * steps];
    if steps == 0 {
        progress(1.0);
        return Ok(out);
    }
    by_chunks(sensors.len(), "direct sun", progress, cancel, |range| {
        out[range.start * steps..range.end * steps].par_chunks_mut(steps).zip(range).for_each(|(row, r)| {
            let (p, n) = frames[r];
            let i = rows.start + r;
            // The sensor's virtual surface as the path tracer places it (rtrace -I), and the
            // shadow-ray origin off it as for any source sample there.
            let origin = offset_point(p + n * 1.1e-4, n);
            for (t, (sun, &axis)) in suns.iter().zip(&axes).enumerate() {
                let e = Vec3::from(sun.normal_irradiance);
                // The disc lies wholly behind the surface when its centre is more than a
                // radius below the sensor's plane.
                if e.max_element() <= 0.0 || n.dot(axis) <= -sin_half {
                    continue;
                }
                let key = hash_combine(i as u32, t as u32);
                let mut sum = Vec3::ZERO;
                for j in 0..opts.rays {
                    let l = if opts.rays == 1 {
                        axis
                    } else {
                        let (u1, u2) = Sampler::new(opts.seed, key, j).next_2d();
                        uniform_cone(axis, cos_half, u1, u2)
                    };
                    let cos = n.dot(l);
                    if cos > 0.0 {
                        // + 0 turns −0.0 components into +0.0: the BVH (obvhs 0.4) takes the sign
                        // of a −0.0 component inconsistently and misses everything along such a
                        // ray, and axis-aligned suns (patch centres, the zenith) produce them.
                        sum += tracer.glass_transmittance(origin, l + Vec3::ZERO) * cos;
                    }
                }
                row[t] = (e * sum / opts.rays as f32).to_array();
            }
        });
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tally_bins_like_reinhart_cal() {
        let basis = PatchBasis::new(1).unwrap();
        let mut t = PatchTally { basis: &basis, total: vec![0.0; 3 * 146], indirect: vec![0.0; 3 * 146] };
        // North at 6° altitude is patch 1, the next one east is 2; the zenith is 145; down is 0.
        let alt = 6f32.to_radians();
        t.record(Vec3::new(0.0, alt.cos(), alt.sin()), Vec3::ONE, true);
        let az = 12f32.to_radians();
        t.record(Vec3::new(alt.cos() * az.sin(), alt.cos() * az.cos(), alt.sin()), Vec3::splat(2.0), false);
        t.record(Vec3::Z, Vec3::splat(3.0), true);
        t.record(-Vec3::Z, Vec3::splat(4.0), false);
        t.record(Vec3::Z, Vec3::splat(f32::NAN), false);
        assert_eq!(t.total[3], 1.0);
        assert_eq!(t.total[6], 2.0);
        assert_eq!(t.total[3 * 145], 3.0);
        assert_eq!(t.total[0], 4.0);
        assert_eq!((t.indirect[3], t.indirect[6], t.indirect[3 * 145], t.indirect[0]), (0.0, 2.0, 0.0, 4.0));
        assert_eq!(t.total.iter().sum::<f64>(), 3.0 * 10.0);
    }

    #[test]
    fn sun_step_from_a_sky_matrix_column() {
        let step = TimeStep {
            record: 0,
            month: 3,
            day: 21,
            hour: 12.0,
            julian_day: 80,
            solar_time: 12.0,
            altitude: 0.8,
            azimuth: 3.1,
            sun_direction: DVec3::new(0.0, -0.7, 0.7),
            sun_in_sky: true,
            night: false,
            direct_normal: 179.0 * 500.0,
            diffuse_horizontal: 179.0 * 100.0,
            clearness: 5.0,
            brightness: 0.2,
            dew_point: 11.0,
        };
        let s = SunStep::from_time_step(&step, [1.0, 0.5, 0.0]);
        assert_eq!(s.normal_irradiance, [500.0, 250.0, 0.0]);
        assert_eq!(s.direction, step.sun_direction);
        let night = TimeStep { night: true, ..step };
        assert_eq!(SunStep::from_time_step(&night, [1.0; 3]).normal_irradiance, [0.0; 3]);
    }
}
