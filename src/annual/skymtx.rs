//! Sky matrices from weather data, as RADIANCE's `gendaymtx` computes them
//! (src/gen/gendaymtx.c, 6.0a): one column per weather record, one row per
//! sky patch, each entry the patch's RGB radiance in W·sr⁻¹·m⁻².
//!
//! # Conventions
//!
//! * **Frame**: +X east, +Y north, +Z zenith (RADIANCE's).
//! * **Patches** ([`PatchBasis`]): Reinhart's subdivision `MF` of the
//!   Tregenza sky (`MF = 1` is Tregenza's 145 patches), with the **ground
//!   first**: row 0 of a matrix is the ground, rows 1..=N the sky patches in
//!   `reinhart.cal` order (by altitude row from the horizon up, then by
//!   azimuth from north toward **east**), the last row the zenith cap.
//! * **Azimuth** here is measured from north toward east (gendaymtx's
//!   convention), not RADIANCE's solar azimuth (from south toward west) that
//!   [`crate::sky::solar`] returns.
//! * **Storage**: [`SkyMatrix::data`] is patch-major (`data[patch * hours +
//!   step]`), the order gendaymtx prints.
//! * **Units**: with [`Output::Visible`] (`-O0`) values are "visible watts"
//!   (lux or cd/m² divided by 179), with [`Output::Solar`] (`-O1`) solar
//!   radiance in W·sr⁻¹·m⁻². [`TimeStep`] illuminances are lux for `-O0` and
//!   179 × W/m² for `-O1` (gendaymtx's own trick for solar output).
//! * **Time**: each record's sun is placed at [`HourRecord::standard_time`]
//!   (mid-hour for EPW) with RADIANCE's simple solar-position formulas
//!   (gendaymtx never uses another), day numbers from
//!   [`WeatherData::gendaymtx_day_numbers`].
//!
//! # What gendaymtx does that this module reproduces
//!
//! * Perez all-weather sky (1993) with the Perez (1990) luminous efficacies;
//!   clearness ε clamped to [1, 11.9] (12 for illuminance input), brightness Δ
//!   to [0.01, 0.6]; sun zenith clamped to [3°, 90°] for the sky model only.
//! * Normalisation by the exact patch solid angles: N = E_dh / Σ lᵢ·sin(hᵢ)·Ωᵢ.
//!   gendaymtx.c writes `tsin(hᵢ)`, RADIANCE's 1024-step table sine, but the
//!   6.0a binaries (pyradiance's, the reference of the tests) are built with
//!   `__FAST_MATH__`, where rtmath.h makes `tsin` the library `sin` (they
//!   contain no `tcos`). The library sine is used here; with the table the
//!   sky patches would come out ≈0.03% brighter for `MF = 1`.
//! * The sun spread over the 4 patches nearest to it, weights 1/(1.002 − cos),
//!   each share divided by that patch's solid angle (or, with `-5 d`, all in
//!   the nearest patch over the solid angle of a `d`° disc). The sun is added
//!   whenever the direct-normal value exceeds 1e-4, wherever the sun is (even
//!   below the horizon, where gendaymtx warns if the record is bright); `-s`
//!   removes it from the sky patches but **not** from the ground, whose
//!   radiance always includes the direct-horizontal light of a risen sun.
//! * A record with direct + diffuse ≤ 1e-4 is an all-zero column ("night").
//! * Dew point (EPW only) averaged over the record and the two before it for
//!   the precipitable water (a missing one restarts the average and keeps
//!   the last value); `.wea` input keeps gendaymtx's 11 °C.
//! * Single-precision storage where gendaymtx stores `float` (patch angles,
//!   solid angles, colours, weather values, the matrix itself).
//!
//! Not implemented: `-A` (average sky), `-i` (sunrise/sunset interval
//! correction), `-D`/`-M`/`-n` (sun descriptions), binary output (`-of`/`-od`).

use crate::color::{WHITE_EFFICACY, bright};
use crate::error::{Error, Result};
use crate::sky::solar::{Site, salt, sazi, sdec, stadj};
use crate::weather::{HourRecord, WeaUnits, WeatherData, WeatherFormat};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::io::Write;

// ---------------------------------------------------------------------------
// Patch basis
// ---------------------------------------------------------------------------

/// Tregenza's patches per altitude band, horizon band first.
const TREGENZA_ROWS: [usize; 7] = [30, 30, 24, 24, 18, 12, 6];

/// Reinhart/Tregenza sky patches with subdivision `MF` (`gendaymtx -m`,
/// `reinhart.cal`'s `MF`), plus the ground as patch 0.
///
/// Geometry (gendaymtx's `rh_init`): band height α = 90°/(7·MF + ½); sky band
/// `r` (0 at the horizon) spans altitudes [rα, (r+1)α] and holds
/// `MF × TREGENZA_ROWS[r / MF]` patches, patch `j` centred at azimuth
/// 360°·j/n east of north and spanning ± half a step; the zenith cap spans
/// [90° − α/2, 90°]. The ground's "solid angle" is 2π.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PatchBasis {
    mf: u32,
}

/// Where a patch lies in its basis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PatchPlace {
    Ground,
    /// Sky band `row` (0 = horizon band; `7·MF` = zenith cap), patch `index`
    /// of `count` in that band.
    Sky {
        row: usize,
        index: usize,
        count: usize,
    },
}

impl PatchBasis {
    /// The basis for subdivision `mf` (≥ 1).
    pub fn new(mf: u32) -> Result<Self> {
        if mf == 0 {
            return Err(Error::invalid("the Reinhart subdivision MF must be at least 1 (1 = Tregenza's 145 patches)"));
        }
        Ok(PatchBasis { mf })
    }

    /// Tregenza's 145 sky patches plus the ground (`MF = 1`).
    pub fn tregenza() -> Self {
        PatchBasis { mf: 1 }
    }

    /// The subdivision `MF`.
    pub fn mf(&self) -> u32 {
        self.mf
    }

    /// Number of patches **including** the ground (146 for `MF = 1`, 2306 for
    /// `MF = 4`): the number of matrix rows.
    pub fn count(&self) -> usize {
        self.sky_count() + 1
    }

    /// Number of sky patches (144·MF² + 1).
    pub fn sky_count(&self) -> usize {
        let mf = self.mf as usize;
        TREGENZA_ROWS.iter().sum::<usize>() * mf * mf + 1
    }

    /// Band height α in radians.
    pub fn band_height(&self) -> f64 {
        (PI / 2.0) / (7.0 * f64::from(self.mf) + 0.5)
    }

    /// Patches in sky band `row` (0..7·MF; the zenith cap, band 7·MF, has 1).
    pub(crate) fn band_count(&self, row: usize) -> usize {
        let mf = self.mf as usize;
        if row >= 7 * mf { 1 } else { mf * TREGENZA_ROWS[row / mf] }
    }

    /// Sky patches in the bands below band `row`.
    pub(crate) fn patches_below(&self, row: usize) -> usize {
        let mf = self.mf as usize;
        let group = row.min(7 * mf) / mf;
        let full: usize = TREGENZA_ROWS[..group].iter().sum();
        let partial = TREGENZA_ROWS.get(group).map_or(0, |n| (row - group * mf) * n);
        mf * (mf * full + partial)
    }

    fn place(&self, patch: usize) -> PatchPlace {
        assert!(patch < self.count(), "patch {patch} is outside the basis (0..{})", self.count());
        if patch == 0 {
            return PatchPlace::Ground;
        }
        let mut first = 1;
        let mut row = 0;
        loop {
            let count = self.band_count(row);
            if patch < first + count {
                return PatchPlace::Sky { row, index: patch - first, count };
            }
            first += count;
            row += 1;
        }
    }

    /// Centre altitude of `patch` in radians, as gendaymtx stores it (single
    /// precision): (row + ½)·α, π/2 for the zenith cap, −π/2 for the ground.
    pub fn altitude(&self, patch: usize) -> f64 {
        let mf = self.mf as usize;
        f64::from(match self.place(patch) {
            PatchPlace::Ground => (-PI / 2.0) as f32,
            PatchPlace::Sky { row, .. } if row == 7 * mf => (PI / 2.0) as f32,
            PatchPlace::Sky { row, .. } => (self.band_height() * (row as f64 + 0.5)) as f32,
        })
    }

    /// Centre azimuth of `patch` in radians east of north (single precision, as
    /// gendaymtx stores it); 0 for the ground and the zenith cap.
    pub fn azimuth(&self, patch: usize) -> f64 {
        match self.place(patch) {
            PatchPlace::Ground => 0.0,
            PatchPlace::Sky { index, count, .. } => f64::from((2.0 * PI * index as f64 / count as f64) as f32),
        }
    }

    /// Unit vector toward the centre of `patch` (straight down for the ground).
    pub fn direction(&self, patch: usize) -> DVec3 {
        direction(self.altitude(patch), self.azimuth(patch))
    }

    /// Solid angle of `patch` in steradians (single precision, as gendaymtx
    /// stores it): 2π(sin((r+1)α) − sin(rα))/n for band patches,
    /// 2π(1 − cos(α/2)) for the zenith cap, 2π for the ground.
    pub fn solid_angle(&self, patch: usize) -> f64 {
        let mf = self.mf as usize;
        let alpha = self.band_height();
        f64::from(match self.place(patch) {
            PatchPlace::Ground => (2.0 * PI) as f32,
            PatchPlace::Sky { row, .. } if row == 7 * mf => (2.0 * PI * (1.0 - (alpha * 0.5).cos())) as f32,
            PatchPlace::Sky { row, count, .. } => {
                let r = row as f64;
                (2.0 * PI * ((alpha * (r + 1.0)).sin() - (alpha * r).sin()) / count as f64) as f32
            }
        })
    }

    /// The patch a direction falls in, exactly as `reinhart.cal` bins it for
    /// rcontrib: 0 (ground) when the direction points below the horizon
    /// (`Dz < 0`), else 1 + the patches of the lower bands + the azimuth step
    /// nearest to the direction's azimuth (the last half step wraps to 0).
    /// `dir` need not be normalised (rcontrib normalises it); a zero or
    /// non-finite direction gives 0.
    pub fn patch_of_direction(&self, dir: DVec3) -> usize {
        const DEGREE: f64 = PI / 180.0;
        let len = dir.length();
        if !(len.is_finite() && len > 0.0) {
            return 0;
        }
        let d = dir / len;
        let alt = if d.z > 1.0 {
            PI / 2.0
        } else if d.z < -1.0 {
            -PI / 2.0
        } else {
            d.z.asin()
        } / DEGREE;
        if alt < 0.0 {
            return 0;
        }
        let mut azi = d.x.atan2(d.y);
        if azi < 0.0 {
            azi += 2.0 * PI;
        }
        let azi = azi / DEGREE;
        let alpha = 90.0 / (f64::from(self.mf) * 7.0 + 0.5);
        let row = (alt / alpha).floor() as usize;
        let below = self.patches_below(row);
        let inc = 360.0 / self.band_count(row) as f64;
        let step = if 359.9999 - 0.5 * inc - azi > 0.0 { ((azi + 0.5 * inc) / inc).floor() as usize } else { 0 };
        below + step + 1
    }
}

/// gendaymtx's `vector()`: altitude and azimuth (east of north) to a unit vector.
fn direction(altitude: f64, azimuth: f64) -> DVec3 {
    let c = altitude.cos();
    DVec3::new(c * azimuth.sin(), c * azimuth.cos(), altitude.sin())
}

/// Per-patch values the sky computation needs, built once per basis.
struct PatchTable {
    /// Centre direction (from the single-precision angles).
    direction: Vec<DVec3>,
    /// Azimuth east of north (single precision, widened).
    azimuth: Vec<f64>,
    /// cos and sin of the centre's zenith angle.
    cos_zenith: Vec<f64>,
    sin_zenith: Vec<f64>,
    /// sin(altitude), the weight of the patch in horizontal illuminance.
    sin_altitude: Vec<f64>,
    /// Solid angle (single precision, widened).
    solid_angle: Vec<f64>,
}

impl PatchTable {
    fn new(basis: PatchBasis) -> Self {
        let n = basis.count();
        let mut t = PatchTable {
            direction: Vec::with_capacity(n),
            azimuth: Vec::with_capacity(n),
            cos_zenith: Vec::with_capacity(n),
            sin_zenith: Vec::with_capacity(n),
            sin_altitude: Vec::with_capacity(n),
            solid_angle: Vec::with_capacity(n),
        };
        for p in 0..n {
            let (alt, azi) = (basis.altitude(p), basis.azimuth(p));
            let zenith = PI * 0.5 - alt;
            t.direction.push(direction(alt, azi));
            t.azimuth.push(azi);
            t.cos_zenith.push(zenith.cos());
            t.sin_zenith.push(zenith.sin());
            t.sin_altitude.push(alt.sin());
            t.solid_angle.push(basis.solid_angle(p));
        }
        t
    }

    fn len(&self) -> usize {
        self.direction.len()
    }
}

// ---------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------

/// What the matrix values measure (`gendaymtx -O`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Output {
    /// `-O0`: visible radiance, i.e. luminance / 179 (the default).
    #[default]
    Visible,
    /// `-O1`: solar (full-spectrum) radiance, W·sr⁻¹·m⁻².
    Solar,
}

/// gendaymtx's options that shape the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyMatrixOptions {
    /// Patch basis (`-m N`; default Tregenza, `-m 1`).
    pub basis: PatchBasis,
    /// `-O0` / `-O1`.
    pub output: Output,
    /// Sky patch colour (`-c r g b`; default 0.96 1.004 1.118). Zero (`-d`)
    /// leaves the sky patches black. Not applied to the ground or the sun.
    pub sky_color: [f32; 3],
    /// Sun colour (1 1 1; zero with `-s`, which removes the sun from the sky
    /// patches; the ground keeps its direct-horizontal part).
    pub sun_color: [f32; 3],
    /// Ground reflectance (`-g r g b`; default 0.2 0.2 0.2; zero with `-d`).
    pub ground_reflectance: [f32; 3],
    /// `-r deg`: rotate the sky (degrees; the sun's azimuth becomes A − deg).
    pub rotation: f64,
    /// `-u`: drop time steps with the sun's centre more than a solar radius
    /// (0.2665°) below the horizon.
    pub sun_hours_only: bool,
    /// `-5 d`: put each sun in its single nearest patch with the solid angle of
    /// a `d`-degree disc instead of the patch's (5-phase sun matrices).
    pub sun_disc_diameter: Option<f64>,
}

impl Default for SkyMatrixOptions {
    fn default() -> Self {
        SkyMatrixOptions {
            basis: PatchBasis::tregenza(),
            output: Output::Visible,
            sky_color: [0.96, 1.004, 1.118],
            sun_color: [1.0; 3],
            ground_reflectance: [0.2; 3],
            rotation: 0.0,
            sun_hours_only: false,
            sun_disc_diameter: None,
        }
    }
}

impl SkyMatrixOptions {
    /// `-d`: the sun only (black sky and ground).
    pub fn sun_only(mut self) -> Self {
        self.sky_color = [0.0; 3];
        self.ground_reflectance = [0.0; 3];
        self
    }

    /// `-s`: sky and ground only, no sun in the sky patches.
    pub fn sky_only(mut self) -> Self {
        self.sun_color = [0.0; 3];
        self
    }

    fn check(&self) -> Result<()> {
        if !self.rotation.is_finite() {
            return Err(Error::invalid(format!(
                "sky rotation must be a finite number of degrees, got {}",
                self.rotation
            )));
        }
        let colours = [
            ("sky colour", self.sky_color),
            ("sun colour", self.sun_color),
            ("ground reflectance", self.ground_reflectance),
        ];
        for (name, c) in colours {
            if c.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(format!("{name} must be finite numbers, got {c:?}")));
            }
        }
        if let Some(d) = self.sun_disc_diameter
            && !(d.is_finite() && d > 0.0)
        {
            return Err(Error::invalid(format!(
                "the sun disc diameter (-5) must be a positive number of degrees, got {d}"
            )));
        }
        Ok(())
    }
}

fn bright3(c: [f32; 3]) -> f64 {
    bright(c.map(f64::from))
}

// ---------------------------------------------------------------------------
// Perez all-weather model (gendaymtx's copy: double-precision tables)
// ---------------------------------------------------------------------------

const SOLAR_CONSTANT_E: f64 = 1367.0; // W/m²
const SOLAR_CONSTANT_L: f64 = 127.5; // klux
/// Half the sun's full angle of 0.533°, in degrees.
const SUN_HALF_ANGLE: f64 = 0.533 / 2.0;
/// Patches gendaymtx spreads each sun over (`NSUNPATCH`).
const SUN_PATCHES: usize = 4;
/// gendaymtx's default dew point (°C) when the input has none.
const DEFAULT_DEW_POINT: f64 = 11.0;
/// rtmath.h `FTINY`.
const FTINY: f64 = 1e-6;

/// Perez 1993 Table 1: a, b, c, d, e as (x1, x2, x3, x4) per clearness bin.
#[rustfmt::skip]
const PEREZ: [[f64; 20]; 8] = [
    [1.3525, -0.2576, -0.2690, -1.4366, -0.7670, 0.0007, 1.2734, -0.1233, 2.8000, 0.6004,
     1.2375, 1.0000, 1.8734, 0.6297, 0.9738, 0.2809, 0.0356, -0.1246, -0.5718, 0.9938],
    [-1.2219, -0.7730, 1.4148, 1.1016, -0.2054, 0.0367, -3.9128, 0.9156, 6.9750, 0.1774,
     6.4477, -0.1239, -1.5798, -0.5081, -1.7812, 0.1080, 0.2624, 0.0672, -0.2190, -0.4285],
    [-1.1000, -0.2515, 0.8952, 0.0156, 0.2782, -0.1812, -4.5000, 1.1766, 24.7219, -13.0812,
     -37.7000, 34.8438, -5.0000, 1.5218, 3.9229, -2.6204, -0.0156, 0.1597, 0.4199, -0.5562],
    [-0.5484, -0.6654, -0.2672, 0.7117, 0.7234, -0.6219, -5.6812, 2.6297, 33.3389, -18.3000,
     -62.2500, 52.0781, -3.5000, 0.0016, 1.1477, 0.1062, 0.4659, -0.3296, -0.0876, -0.0329],
    [-0.6000, -0.3566, -2.5000, 2.3250, 0.2937, 0.0496, -5.6812, 1.8415, 21.0000, -4.7656,
     -21.5906, 7.2492, -3.5000, -0.1554, 1.4062, 0.3988, 0.0032, 0.0766, -0.0656, -0.1294],
    [-1.0156, -0.3670, 1.0078, 1.4051, 0.2875, -0.5328, -3.8500, 3.3750, 14.0000, -0.9999,
     -7.1406, 7.5469, -3.4000, -0.1078, -1.0750, 1.5702, -0.0672, 0.4016, 0.3017, -0.4844],
    [-1.0000, 0.0211, 0.5025, -0.5119, -0.3000, 0.1922, 0.7023, -1.6317, 19.0000, -5.0000,
     1.2438, -1.9094, -4.0000, 0.0250, 0.3844, 0.2656, 1.0468, -0.3788, -2.4517, 1.4656],
    [-1.0500, 0.0289, 0.4260, 0.3590, -0.3250, 0.1156, 0.7781, 0.0025, 31.0625, -14.5000,
     -46.1148, 55.3750, -7.2312, 0.4050, 13.3500, 0.6234, 1.5000, -0.6426, 1.8564, 0.5636],
];

/// Clearness bin bounds: bin `i` is [BOUNDS[i], BOUNDS[i+1]).
const CLEARNESS_BOUNDS: [f64; 9] = [1.0, 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200, 12.01];

/// Perez 1990 diffuse luminous efficacy (a, b, c, d) per bin (Table 4, eqn. 7).
const DIFFUSE_EFFICACY: [[f64; 4]; 8] = [
    [97.24, -0.46, 12.00, -8.91],
    [107.22, 1.15, 0.59, -3.95],
    [104.97, 2.96, -5.53, -8.77],
    [102.39, 5.59, -13.95, -13.90],
    [100.71, 5.94, -22.75, -23.74],
    [106.42, 3.83, -36.15, -28.83],
    [141.88, 1.90, -53.24, -14.03],
    [152.23, 0.35, -45.27, -7.98],
];

/// Perez 1990 direct luminous efficacy (a, b, c, d) per bin (Table 4, eqn. 8).
const DIRECT_EFFICACY: [[f64; 4]; 8] = [
    [57.20, -4.55, -2.98, 117.12],
    [98.99, -3.46, -1.21, 12.38],
    [109.83, -4.90, -1.71, -8.81],
    [110.34, -5.84, -1.99, -4.56],
    [106.36, -3.97, -1.75, -6.16],
    [107.19, -1.25, -1.51, -26.73],
    [105.75, 0.77, -1.26, -34.44],
    [101.18, 1.58, -1.10, -8.29],
];

/// Clearness bin of ε (gendaymtx's `GetCategoryIndex`; the clamps keep ε
/// inside the bins, and anything else gets the last one).
fn clearness_bin(epsilon: f64) -> usize {
    (0..8).find(|&i| epsilon >= CLEARNESS_BOUNDS[i] && epsilon < CLEARNESS_BOUNDS[i + 1]).unwrap_or(7)
}

/// The scalar part of one time step's sky: everything but the patches.
#[derive(Clone, Copy, Debug)]
struct PerezSky {
    /// Sun zenith for the sky model (clamped to [3°, 90°]), radians.
    sun_zenith: f64,
    epsilon: f64,
    delta: f64,
    bin: usize,
    diffuse_illum: f64,
    direct_illum: f64,
}

/// Inputs of one time step's Perez calculation (gendaymtx's globals).
struct PerezInput {
    altitude: f64,
    julian_day: i32,
    dew_point: f64,
    /// Direct-normal and diffuse-horizontal values as read (after the
    /// direct-horizontal conversion): W/m² or, with `photometric`, lux.
    direct: f64,
    diffuse: f64,
    photometric: bool,
    output: Output,
}

impl PerezInput {
    fn air_mass(sun_zenith: f64) -> f64 {
        1.0 / (sun_zenith.cos() + 0.15 * (93.885 - sun_zenith.to_degrees()).powf(-1.253))
    }

    fn eccentricity(&self) -> f64 {
        let g = (f64::from(self.julian_day) - 1.0) * (2.0 * PI / 365.0);
        1.00011 + 0.034221 * g.cos() + 0.00128 * g.sin() + 0.000719 * (2.0 * g).cos() + 0.000077 * (2.0 * g).sin()
    }

    /// ComputeSky's scalar part: clearness, brightness and the illuminances.
    fn solve(&self) -> PerezSky {
        let apwc = (0.07 * self.dew_point - 0.075).exp();
        let sun_zenith = if self.altitude <= 0.0 {
            90f64.to_radians()
        } else if self.altitude >= 87f64.to_radians() {
            3f64.to_radians()
        } else {
            90f64.to_radians() - self.altitude
        };
        let z3 = sun_zenith * sun_zenith * sun_zenith;
        let am = Self::air_mass(sun_zenith);
        let e0 = self.eccentricity();
        let brightness = |dif_irr: f64| dif_irr * am / (SOLAR_CONSTANT_E * e0);
        let clearness = |dif_irr: f64, dir_irr: f64| ((dif_irr + dir_irr) / dif_irr + 1.041 * z3) / (1.0 + 1.041 * z3);
        let diffuse_ratio = |bin: usize, delta: f64| {
            let c = DIFFUSE_EFFICACY[bin];
            c[0] + c[1] * apwc + c[2] * sun_zenith.cos() + c[3] * delta.ln()
        };
        let direct_ratio = |bin: usize, delta: f64| {
            let c = DIRECT_EFFICACY[bin];
            (c[0] + c[1] * apwc + c[2] * (5.73 * sun_zenith - 5.0).exp() + c[3] * delta).max(0.0)
        };
        let (mut dir_irr, mut dif_irr, mut dir_ill, mut dif_ill);
        let (epsilon, delta, bin);
        if !self.photometric {
            (dir_irr, dif_irr) = (self.direct, self.diffuse);
            delta = brightness(dif_irr).clamp(0.01, 0.6);
            epsilon = clearness(dif_irr, dir_irr).clamp(1.0, 11.9);
            bin = clearness_bin(epsilon);
            dif_ill = dif_irr * diffuse_ratio(bin, delta);
            dir_ill = dir_irr * direct_ratio(bin, delta);
        } else {
            // CalcSkyParamFromIllum: iterate irradiance from illuminance, at most
            // 5 times, until both change by no more than 10 W/m².
            (dir_ill, dif_ill) = (self.direct, self.diffuse);
            dif_irr = dif_ill * SOLAR_CONSTANT_E / (SOLAR_CONSTANT_L * 1000.0);
            dir_irr = dir_ill * SOLAR_CONSTANT_E / (SOLAR_CONSTANT_L * 1000.0);
            let clamp = |e: f64, d: f64| {
                let e = if e > 12.0 { 12.0 } else { e };
                let d = if d < 0.01 { 0.01 } else { d };
                let e = if e < 1.0 { 1.0 } else { e };
                let d = if d > 0.6 { 0.6 } else { d };
                (e, d)
            };
            let (mut e, mut d) = clamp(clearness(dif_irr, dir_irr), brightness(dif_irr));
            let (mut test1, mut test2) = (0.1, 0.1);
            let mut counter = 0;
            while ((dif_irr - test1).abs() > 10.0 || (dir_irr - test2).abs() > 10.0) && counter != 5 {
                (test1, test2) = (dif_irr, dir_irr);
                counter += 1;
                let b = clearness_bin(e);
                dif_irr = dif_ill / diffuse_ratio(b, d);
                dir_irr = direct_ratio(b, d);
                if dir_irr > 0.1 {
                    dir_irr = dir_ill / dir_irr;
                }
                (e, d) = clamp(clearness(dif_irr, dir_irr), brightness(dif_irr));
            }
            (epsilon, delta, bin) = (e, d, clearness_bin(e));
        }
        if self.output == Output::Solar {
            dif_ill = dif_irr * WHITE_EFFICACY;
            dir_ill = dir_irr * WHITE_EFFICACY;
        }
        PerezSky { sun_zenith, epsilon, delta, bin, diffuse_illum: dif_ill, direct_illum: dir_ill }
    }
}

impl PerezSky {
    /// Perez a..e (gendaymtx's `CalcPerezParam`).
    fn coefficients(&self) -> [f64; 5] {
        let sz = self.sun_zenith;
        let delta = if self.epsilon > 1.065 && self.epsilon < 2.8 && self.delta < 0.2 { 0.2 } else { self.delta };
        let x = |k: usize, j: usize| PEREZ[self.bin][4 * k + j];
        let lin = |k: usize| x(k, 0) + x(k, 1) * sz + delta * (x(k, 2) + x(k, 3) * sz);
        let mut c = [lin(0), lin(1), lin(2), lin(3), lin(4)];
        if self.bin == 0 {
            c[2] = (delta * (x(2, 0) + x(2, 1) * sz)).powf(x(2, 2)).exp() - x(2, 3);
            c[3] = -(delta * (x(3, 0) + x(3, 1) * sz)).exp() + x(3, 2) + delta * x(3, 3);
        }
        c
    }
}

/// Perez relative luminance at zenith angle ζ, angle γ from the sun.
fn relative_luminance(c: &[f64; 5], gamma: f64, cos_zeta: f64) -> f64 {
    (1.0 + c[0] * (c[1] / cos_zeta).exp()) * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * gamma.cos() * gamma.cos())
}

// ---------------------------------------------------------------------------
// Time steps
// ---------------------------------------------------------------------------

/// One column of a sky matrix: where the sun is and what the sky model made
/// of the record, as gendaymtx computes them.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeStep {
    /// Index of the record in [`WeatherData::records`].
    pub record: usize,
    pub month: u8,
    pub day: u8,
    /// Decimal local standard hour of the sun position (single precision, as
    /// gendaymtx reads it).
    pub hour: f64,
    /// Day number for the solar formulas (see [`WeatherData::gendaymtx_day_numbers`]).
    pub julian_day: i32,
    /// Solar time, hours.
    pub solar_time: f64,
    /// True solar altitude, radians (not clamped; may be negative).
    pub altitude: f64,
    /// Solar azimuth, radians east of north, **after** the `-r` rotation.
    pub azimuth: f64,
    /// Unit vector toward the sun (+X east, +Y north, +Z up), after rotation:
    /// the direction gendaymtx spreads the sun around.
    pub sun_direction: DVec3,
    /// The sun's centre is less than a solar radius (0.2665°) below the
    /// horizon (gendaymtx's `sun_in_sky`; `-u` keeps only these steps).
    pub sun_in_sky: bool,
    /// Direct + diffuse input ≤ 1e-4: gendaymtx writes an all-zero column.
    pub night: bool,
    /// Direct-normal illuminance, lux (179 × W/m² with [`Output::Solar`]); 0
    /// at night. The sun is in the matrix exactly when this exceeds 1e-4 (and
    /// the sun colour is not black); its radiance over a disc of solid angle
    /// Ω is `direct_normal / 179 / Ω`.
    pub direct_normal: f64,
    /// Diffuse-horizontal illuminance, lux (179 × W/m² with [`Output::Solar`]);
    /// 0 at night.
    pub diffuse_horizontal: f64,
    /// Perez clearness ε (after gendaymtx's clamps); 0 at night.
    pub clearness: f64,
    /// Perez brightness Δ (after gendaymtx's clamps); 0 at night.
    pub brightness: f64,
    /// Dew point used for the precipitable water, °C.
    pub dew_point: f64,
}

impl TimeStep {
    /// The sun contributes to this column (given a non-black sun colour).
    pub fn has_sun(&self) -> bool {
        !self.night && self.direct_normal > 1e-4
    }
}

/// A time step before the sky model: position and input values.
struct StepInput {
    step: TimeStep,
    perez: Option<PerezInput>,
}

/// Everything computed before the patches: one entry per output column, and
/// gendaymtx's warnings.
fn prepare_steps(weather: &WeatherData, opts: &SkyMatrixOptions) -> Result<(Vec<StepInput>, Vec<String>)> {
    opts.check()?;
    let site: Site = weather.location.radiance_site();
    let days = weather.gendaymtx_day_numbers();
    let (photometric, horizontal) = match weather.format {
        WeatherFormat::Epw | WeatherFormat::Wea(WeaUnits::DirectNormalIrradiance) => (false, false),
        WeatherFormat::Wea(WeaUnits::DirectHorizontalIrradiance) => (false, true),
        WeatherFormat::Wea(WeaUnits::DirectNormalIlluminance) => (true, false),
    };
    let below = -SUN_HALF_ANGLE.to_radians();
    let mut history = [-100f32; 2];
    let mut dew_point = DEFAULT_DEW_POINT;
    let mut steps = Vec::with_capacity(weather.records.len());
    let mut warnings = Vec::new();
    for (i, (rec, &jd)) in weather.records.iter().zip(&days).enumerate() {
        // 3-hour mean dew point; a missing value restarts the history and
        // keeps the last mean (gendaymtx's dpthist).
        match rec.dew_point {
            Some(d) => {
                let d = d as f32;
                if history[0] < -99.0 {
                    history = [d; 2];
                }
                dew_point = (1.0 / 3.0) * f64::from(history[0] + history[1] + d);
                history = [history[1], d];
            }
            None => history[0] = -100.0,
        }
        let hour = f64::from(rec.standard_time() as f32);
        let declination = sdec(jd);
        let solar_time = hour + stadj(&site, jd);
        let altitude = salt(&site, declination, solar_time);
        let sun_in_sky = altitude > below;
        if opts.sun_hours_only && !sun_in_sky {
            continue;
        }
        let azimuth = sazi(&site, declination, solar_time) + PI - opts.rotation.to_radians();
        let (mut direct, diffuse) = record_values(rec, horizontal, photometric).ok_or_else(|| {
            Error::parse(format!(
                "record {} ({}/{} hour ending {}): missing required {}",
                i + 1,
                rec.month,
                rec.day,
                rec.hour_ending,
                if photometric {
                    "direct-normal and diffuse-horizontal illuminances"
                } else if horizontal {
                    "direct-horizontal and diffuse-horizontal irradiances"
                } else {
                    "direct-normal and diffuse-horizontal irradiances"
                }
            ))
        })?;
        let night = direct + diffuse <= 1e-4;
        if !night && !sun_in_sky && direct > if photometric { 20.0 * WHITE_EFFICACY } else { 20.0 } {
            warnings.push(format!(
                "unusually bright at {hour:.1} on {}-{}: direct {direct} {} with the sun below the horizon",
                rec.month,
                rec.day,
                if photometric { "lux" } else { "W/m²" }
            ));
        }
        if horizontal && altitude > FTINY {
            direct /= altitude.sin();
        }
        let step = TimeStep {
            record: i,
            month: rec.month,
            day: rec.day,
            hour,
            julian_day: jd,
            solar_time,
            altitude,
            azimuth,
            sun_direction: direction(altitude, azimuth),
            sun_in_sky,
            night,
            direct_normal: 0.0,
            diffuse_horizontal: 0.0,
            clearness: 0.0,
            brightness: 0.0,
            dew_point,
        };
        let perez = (!night).then_some(PerezInput {
            altitude,
            julian_day: jd,
            dew_point,
            direct,
            diffuse,
            photometric,
            output: opts.output,
        });
        steps.push(StepInput { step, perez });
    }
    if steps.is_empty() {
        return Err(Error::invalid("no time steps to write (every record was dropped by -u: the sun never rises)"));
    }
    Ok((steps, warnings))
}

/// The record's (direct, diffuse) as gendaymtx reads them (single precision),
/// the direct still horizontal for units 2; None when one is missing.
fn record_values(rec: &HourRecord, horizontal: bool, photometric: bool) -> Option<(f64, f64)> {
    let single = |v: f64| f64::from(v as f32);
    if photometric {
        let dir = rec.direct_normal_illuminance?;
        let dif = rec.diffuse_horizontal_illuminance?;
        Some((single(dir), single(dif)))
    } else if horizontal {
        // loadEPW keeps global = direct-horizontal + diffuse, in floats.
        let dif = rec.diffuse_horizontal?;
        let beam = rec.global_horizontal? - dif;
        let global = beam as f32 + dif as f32;
        Some((f64::from(global) - single(dif), single(dif)))
    } else {
        Some((single(rec.direct_normal?), single(rec.diffuse_horizontal?)))
    }
}

/// Solve the sky model of a prepared step, filling its scalar results.
fn solve_step(input: &StepInput) -> (TimeStep, Option<PerezSky>) {
    let mut step = input.step.clone();
    let sky = input.perez.as_ref().map(PerezInput::solve);
    if let Some(s) = &sky {
        step.direct_normal = s.direct_illum;
        step.diffuse_horizontal = s.diffuse_illum;
        step.clearness = s.epsilon;
        step.brightness = s.delta;
    }
    (step, sky)
}

/// Per time step, the sun and the sky model's scalars exactly as gendaymtx
/// computes them (the columns [`sky_matrix`] would make with `opts`), without
/// computing any patch: what an exact direct-sun calculation needs.
pub fn time_steps(weather: &WeatherData, opts: &SkyMatrixOptions) -> Result<Vec<TimeStep>> {
    let (inputs, _) = prepare_steps(weather, opts)?;
    Ok(inputs.iter().map(|s| solve_step(s).0).collect())
}

// ---------------------------------------------------------------------------
// The matrix
// ---------------------------------------------------------------------------

/// A sky matrix: `patches` rows (ground first) × `hours` columns of RGB.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyMatrix {
    pub basis: PatchBasis,
    /// Rows: [`PatchBasis::count`], ground included.
    pub patches: usize,
    /// Columns: time steps (records, less those `-u` dropped).
    pub hours: usize,
    /// Patch-major RGB radiance: `data[patch * hours + step]`.
    pub data: Vec<[f32; 3]>,
    /// One entry per column.
    pub steps: Vec<TimeStep>,
    /// Site latitude (degrees north) and longitude (degrees **east**), for
    /// the `LATLONG=` header line.
    pub latitude: f64,
    pub longitude: f64,
    /// gendaymtx's warnings (bright direct light with the sun down).
    pub warnings: Vec<String>,
}

impl SkyMatrix {
    /// The RGB radiance of `patch` at column `step`.
    pub fn get(&self, patch: usize, step: usize) -> [f32; 3] {
        self.data[patch * self.hours + step]
    }

    /// Row `patch`: its values at every time step.
    pub fn row(&self, patch: usize) -> &[[f32; 3]] {
        &self.data[patch * self.hours..(patch + 1) * self.hours]
    }

    /// Column `step`: every patch's value at that time step (copied).
    pub fn column(&self, step: usize) -> Vec<[f32; 3]> {
        (0..self.patches).map(|p| self.get(p, step)).collect()
    }
}

/// Time steps computed together before their columns are scattered into the
/// patch-major matrix (bounds the scratch memory).
const BLOCK_STEPS: usize = 256;

/// The gendaymtx sky matrix of `weather` with `opts`.
pub fn sky_matrix(weather: &WeatherData, opts: &SkyMatrixOptions) -> Result<SkyMatrix> {
    let (inputs, warnings) = prepare_steps(weather, opts)?;
    let table = PatchTable::new(opts.basis);
    let n = table.len();
    let hours = inputs.len();
    let mut data = Vec::new();
    data.try_reserve_exact(n * hours).map_err(|_| {
        Error::invalid(format!(
            "a sky matrix of {n} patches × {hours} time steps ({:.1} GB) does not fit in memory",
            (n * hours * 12) as f64 * 1e-9
        ))
    })?;
    data.resize(n * hours, [0f32; 3]);
    let mut steps = Vec::with_capacity(hours);
    let mut block = vec![[0f32; 3]; n * BLOCK_STEPS.min(hours)];
    for (b, chunk) in inputs.chunks(BLOCK_STEPS).enumerate() {
        let t0 = b * BLOCK_STEPS;
        let solved: Vec<(TimeStep, Option<PerezSky>)> = chunk.par_iter().map(solve_step).collect();
        block[..n * chunk.len()]
            .par_chunks_mut(n)
            .zip(&solved)
            .for_each(|(column, (step, sky))| fill_column(column, &table, opts, step, sky.as_ref()));
        data.par_chunks_mut(hours).enumerate().for_each(|(p, row)| {
            for k in 0..chunk.len() {
                row[t0 + k] = block[k * n + p];
            }
        });
        steps.extend(solved.into_iter().map(|(s, _)| s));
    }
    Ok(SkyMatrix {
        basis: opts.basis,
        patches: n,
        hours,
        data,
        steps,
        latitude: weather.location.latitude,
        longitude: weather.location.longitude,
        warnings,
    })
}

/// [`sky_matrix`] without the sun (`-s`): sky patches and ground only, the
/// complement of an exact direct-sun calculation.
pub fn sky_only_matrix(weather: &WeatherData, opts: &SkyMatrixOptions) -> Result<SkyMatrix> {
    sky_matrix(weather, &opts.clone().sky_only())
}

/// One column: gendaymtx's ComputeSky then AddDirect.
fn fill_column(
    col: &mut [[f32; 3]],
    table: &PatchTable,
    opts: &SkyMatrixOptions,
    step: &TimeStep,
    sky: Option<&PerezSky>,
) {
    col.fill([0.0; 3]);
    let Some(sky) = sky else { return };
    // Ground: diffuse plus direct-horizontal over π, times the reflectance.
    let mut ground = sky.diffuse_illum as f32;
    if step.altitude > 0.0 {
        ground = (f64::from(ground) + sky.direct_illum * step.altitude.sin()) as f32;
    }
    let ground = (f64::from(ground) * (1.0 / PI / WHITE_EFFICACY)) as f32;
    col[0] = opts.ground_reflectance.map(|g| ground * g);

    if bright3(opts.sky_color) > 1e-4 {
        sky_patches(col, table, opts, step, sky);
    }
    if bright3(opts.sun_color) > 1e-4 && sky.direct_illum > 1e-4 {
        add_sun(col, table, opts, step, sky);
    }
}

/// Perez luminance of every sky patch, normalised to the diffuse illuminance.
fn sky_patches(col: &mut [[f32; 3]], table: &PatchTable, opts: &SkyMatrixOptions, step: &TimeStep, sky: &PerezSky) {
    let c = sky.coefficients();
    let (cos_sz, sin_sz) = (sky.sun_zenith.cos(), sky.sun_zenith.sin());
    let mut horizontal = 0.0;
    for (p, v) in col.iter_mut().enumerate().skip(1) {
        let cos_gamma =
            cos_sz * table.cos_zenith[p] + sin_sz * table.sin_zenith[p] * (table.azimuth[p] - step.azimuth).abs().cos();
        // (clamped: rounding may push it past 1, where acos has no value)
        let gamma = cos_gamma.clamp(-1.0, 1.0).acos();
        let l = relative_luminance(&c, gamma, table.cos_zenith[p]).max(0.0) as f32;
        *v = [l; 3];
        horizontal += f64::from(l) * table.sin_altitude[p] * table.solid_angle[p];
    }
    if horizontal <= FTINY {
        // a sky the model cannot shape is made uniform
        col[1..].fill([1.0; 3]);
        horizontal = PI;
    }
    let scale = sky.diffuse_illum / horizontal * (1.0 / WHITE_EFFICACY);
    for v in &mut col[1..] {
        let s = (f64::from(v[0]) * scale) as f32;
        *v = [0, 1, 2].map(|k| s * opts.sky_color[k]);
    }
}

/// gendaymtx's AddDirect: the sun into its nearest patches.
fn add_sun(col: &mut [[f32; 3]], table: &PatchTable, opts: &SkyMatrixOptions, step: &TimeStep, sky: &PerezSky) {
    let nsuns = if opts.sun_disc_diameter.is_some() { 1 } else { SUN_PATCHES };
    let mut near = [(-1.0f64, 0usize); SUN_PATCHES];
    let sun = step.sun_direction;
    for p in 1..table.len() {
        let d = table.direction[p].dot(sun);
        if let Some(i) = (0..nsuns).find(|&i| d > near[i].0) {
            near.copy_within(i..nsuns - 1, i + 1);
            near[i] = (d, p);
        }
    }
    let weights: Vec<f64> = near[..nsuns].iter().map(|&(d, _)| 1.0 / (1.002 - d)).collect();
    let total: f64 = weights.iter().rev().sum();
    let disc = opts.sun_disc_diameter.map(|d| {
        let r = PI / 360.0 * d;
        r * (r * PI)
    });
    for (&(_, p), w) in near[..nsuns].iter().zip(&weights) {
        let share = (w * sky.direct_illum / (WHITE_EFFICACY * total)) as f32;
        let value = (f64::from(share) / disc.unwrap_or(table.solid_angle[p])) as f32;
        for (c, s) in col[p].iter_mut().zip(opts.sun_color) {
            *c += value * s;
        }
    }
}

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

/// Patch rows formatted together before being written.
const WRITE_ROWS: usize = 32;

/// Write `m` as gendaymtx's ASCII matrix: with `header_command` (the command
/// line to record), the header `#?RADIANCE`, the command, `LATLONG= lat lon`
/// (degrees north, east), `NROWS=`, `NCOLS=`, `NCOMP=3`, `FORMAT=ascii` and a
/// blank line; then one `%.3g %.3g %.3g` line per entry, patch by patch (ground
/// first), each patch's columns in time order and followed by a blank line
/// when there is more than one column. `None` writes no header (`-h`).
pub fn write_gendaymtx_ascii(m: &SkyMatrix, header_command: Option<&str>, out: &mut impl Write) -> std::io::Result<()> {
    if let Some(command) = header_command {
        // gendaymtx prints the site after a degrees → radians → degrees round trip
        let lat = m.latitude.to_radians().to_degrees();
        let lon = m.longitude.to_radians().to_degrees();
        write!(
            out,
            "#?RADIANCE\n{command}\nLATLONG= {lat:.8} {lon:.8}\nNROWS={}\nNCOLS={}\nNCOMP=3\nFORMAT=ascii\n\n",
            m.patches, m.hours
        )?;
    }
    let rows: Vec<usize> = (0..m.patches).collect();
    for group in rows.chunks(WRITE_ROWS) {
        let texts: Vec<Vec<u8>> = group
            .par_iter()
            .map(|&p| {
                let mut buf = Vec::with_capacity(m.hours * 16 + 1);
                for v in m.row(p) {
                    push_g3(&mut buf, v[0]);
                    buf.push(b' ');
                    push_g3(&mut buf, v[1]);
                    buf.push(b' ');
                    push_g3(&mut buf, v[2]);
                    buf.push(b'\n');
                }
                if m.hours > 1 {
                    buf.push(b'\n');
                }
                buf
            })
            .collect();
        for t in &texts {
            out.write_all(t)?;
        }
    }
    Ok(())
}

/// Append C's `%.3g` of `v` (as a double, which is how printf receives a float).
fn push_g3(buf: &mut Vec<u8>, v: f32) {
    let x = f64::from(v);
    if x.is_sign_negative() && !x.is_nan() {
        buf.push(b'-');
    }
    if x == 0.0 {
        buf.push(b'0');
        return;
    }
    if !x.is_finite() {
        buf.extend_from_slice(if x.is_nan() { b"nan" } else { b"inf" });
        return;
    }
    let (digits, exp) = three_digits(x.abs());
    let d = [digits / 100, digits / 10 % 10, digits % 10].map(|d| b'0' + d as u8);
    // significant digits left after stripping trailing zeros
    let sig = if d[2] != b'0' {
        3
    } else if d[1] != b'0' {
        2
    } else {
        1
    };
    if !(-4..3).contains(&exp) {
        buf.push(d[0]);
        if sig > 1 {
            buf.push(b'.');
            buf.extend_from_slice(&d[1..sig]);
        }
        buf.push(b'e');
        buf.push(if exp < 0 { b'-' } else { b'+' });
        let e = exp.unsigned_abs();
        if e >= 100 {
            buf.push(b'0' + (e / 100) as u8);
        }
        buf.push(b'0' + (e / 10 % 10) as u8);
        buf.push(b'0' + (e % 10) as u8);
    } else if exp >= 0 {
        let int = exp as usize + 1;
        buf.extend_from_slice(&d[..int]);
        if sig > int {
            buf.push(b'.');
            buf.extend_from_slice(&d[int..sig]);
        }
    } else {
        buf.extend_from_slice(b"0.");
        for _ in 0..(-exp - 1) {
            buf.push(b'0');
        }
        buf.extend_from_slice(&d[..sig]);
    }
}

/// `a` (> 0, finite) rounded to three significant digits `ddd` × 10^(exp − 2),
/// rounding the exact binary value half to even, as glibc does.
fn three_digits(a: f64) -> (u32, i32) {
    let mut exp = a.log10().floor() as i32;
    let mut s = a * 10f64.powi(2 - exp);
    if s < 100.0 {
        exp -= 1;
        s = a * 10f64.powi(2 - exp);
    } else if s >= 1000.0 {
        exp += 1;
        s = a * 10f64.powi(2 - exp);
    }
    // The scaling is good to ~1e-13; only near a rounding tie does it matter.
    if (s - s.floor() - 0.5).abs() < 1e-6 {
        return exact_three_digits(a);
    }
    let mut digits = s.round() as u32;
    if digits >= 1000 {
        digits /= 10;
        exp += 1;
    } else if digits < 100 {
        digits *= 10;
        exp -= 1;
    }
    (digits, exp)
}

/// [`three_digits`] through the standard library's exact formatting.
fn exact_three_digits(a: f64) -> (u32, i32) {
    let text = format!("{a:.2e}");
    let (mantissa, exp) = text.split_once('e').expect("exponent format");
    let digits = mantissa.replace('.', "").parse().expect("mantissa digits");
    (digits, exp.parse().expect("exponent"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g3(v: f32) -> String {
        let mut b = Vec::new();
        push_g3(&mut b, v);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn formats_like_printf_g3() {
        // expected strings from C printf("%.3g", (double)(float)v)
        let cases: [(f32, &str); 22] = [
            (0.0, "0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (1.125, "1.12"),
            (10.25, "10.2"),
            (0.125, "0.125"),
            (1234.5, "1.23e+03"),
            (999.5, "1e+03"),
            (999.4, "999"),
            (100.0, "100"),
            (12.0, "12"),
            (0.1, "0.1"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (0.000123456, "0.000123"),
            (1.5e-5, "1.5e-05"),
            (3.3333e-7, "3.33e-07"),
            (6.02e23, "6.02e+23"),
            (1e-40, "1e-40"),
            (2.0e-3, "0.002"),
            (99.95, "99.9"),
            (-2.5, "-2.5"),
        ];
        for (v, want) in cases {
            assert_eq!(g3(v), want, "%.3g of {v}");
        }
        // every value against the exact path on a sweep of magnitudes
        let mut v = 1.0e-30f32;
        while v < 1.0e30 {
            for x in [v, v * 1.0005, v * 0.99951] {
                let (d, e) = three_digits(f64::from(x));
                assert_eq!((d, e), exact_three_digits(f64::from(x)), "{x}");
            }
            v *= 1.0137;
        }
    }

    #[test]
    fn tregenza_geometry() {
        let b = PatchBasis::tregenza();
        assert_eq!(b.count(), 146);
        assert_eq!(PatchBasis::new(4).unwrap().count(), 2306);
        assert_eq!(PatchBasis::new(2).unwrap().count(), 578);
        assert_eq!(PatchBasis::new(6).unwrap().count(), 5186);
        assert!(PatchBasis::new(0).is_err());
        // first patch of each band (reference.md §5.2)
        for (first, alt) in [(1, 6.0), (31, 18.0), (61, 30.0), (85, 42.0), (109, 54.0), (127, 66.0), (139, 78.0)] {
            assert!((b.altitude(first).to_degrees() - alt).abs() < 1e-5, "{first}");
            assert_eq!(b.azimuth(first), 0.0);
        }
        assert_eq!(b.altitude(145), f64::from((PI / 2.0) as f32));
        // solid angles: per band and the zenith cap (reference.md §5.2), total 2π
        for (p, omega) in [
            (1, 0.043545),
            (31, 0.041642),
            (61, 0.047398),
            (85, 0.040673),
            (109, 0.042893),
            (127, 0.044522),
            (139, 0.045517),
            (145, 0.034420),
        ] {
            assert!((b.solid_angle(p) - omega).abs() < 2e-6, "{p}: {}", b.solid_angle(p));
        }
        for mf in [1, 2, 4, 6] {
            let b = PatchBasis::new(mf).unwrap();
            let total: f64 = (1..b.count()).map(|p| b.solid_angle(p)).sum();
            assert!((total - 2.0 * PI).abs() < 1e-4, "MF {mf}: {total}");
        }
        // the second patch is east of the first (x > 0), as in the code, not the man page
        let d = b.direction(2);
        assert!(d.x > 0.0 && d.y > 0.0);
    }

    #[test]
    fn binning_matches_reinhart_cal() {
        for mf in [1, 2, 4, 6] {
            let b = PatchBasis::new(mf).unwrap();
            for p in 1..b.count() {
                assert_eq!(b.patch_of_direction(b.direction(p)), p, "MF {mf} patch {p}");
                assert_eq!(b.patch_of_direction(b.direction(p) * 7.0), p);
            }
            assert_eq!(b.patch_of_direction(DVec3::new(0.3, 0.2, -0.01)), 0);
            assert_eq!(b.patch_of_direction(DVec3::ZERO), 0);
            // horizontal counts as sky, straight up is the cap
            assert_eq!(b.patch_of_direction(DVec3::Y), 1);
            assert_eq!(b.patch_of_direction(DVec3::Z), b.count() - 1);
        }
        let b = PatchBasis::tregenza();
        // edges: a hair west of north wraps to patch 1; 6° east of north is patch 1's edge
        assert_eq!(b.patch_of_direction(DVec3::new(-1e-3, 1.0, 0.1)), 1);
        let edge = |deg: f64| DVec3::new(deg.to_radians().sin(), deg.to_radians().cos(), 0.05);
        assert_eq!(b.patch_of_direction(edge(5.99)), 1);
        assert_eq!(b.patch_of_direction(edge(6.01)), 2);
        assert_eq!(b.patch_of_direction(edge(84.0)), 8); // 7 steps east, horizon band
        // 12.01° up is the second band
        let up = 12.01f64.to_radians();
        assert_eq!(b.patch_of_direction(DVec3::new(0.0, up.cos(), up.sin())), 31);
    }

    fn one_hour(dni: f64, dhi: f64, month: u8, day: u8, hour_ending: u8) -> WeatherData {
        let mut r = HourRecord::new(month, day, hour_ending);
        r.direct_normal = Some(dni);
        r.diffuse_horizontal = Some(dhi);
        r.dew_point = Some(10.0);
        WeatherData {
            location: crate::weather::Location {
                latitude: 36.1,
                longitude: -79.95,
                time_zone: -5.0,
                ..Default::default()
            },
            records: vec![r],
            format: WeatherFormat::Epw,
        }
    }

    /// Horizontal illuminance from the sky patches, lux (visible watts × 179).
    fn sky_horizontal_lux(m: &SkyMatrix, b: PatchBasis, colour: [f32; 3]) -> f64 {
        (1..m.patches)
            .map(|p| {
                let v = m.get(p, 0);
                f64::from(v[1] / colour[1]) * b.altitude(p).sin() * b.solid_angle(p) * WHITE_EFFICACY
            })
            .sum()
    }

    #[test]
    fn sky_integrates_to_the_diffuse_illuminance() {
        for mf in [1, 4] {
            let opts = SkyMatrixOptions { basis: PatchBasis::new(mf).unwrap(), ..Default::default() }.sky_only();
            let w = one_hour(600.0, 120.0, 6, 21, 13);
            let m = sky_matrix(&w, &opts).unwrap();
            let s = &m.steps[0];
            assert!(!s.night && s.sun_in_sky && s.altitude > 1.2);
            let e = sky_horizontal_lux(&m, opts.basis, opts.sky_color);
            assert!((e / s.diffuse_horizontal - 1.0).abs() < 1e-5, "{e} vs {}", s.diffuse_horizontal);
            // ground: (diffuse + direct-horizontal) / π / 179 × 0.2, even with -s
            let g = (s.diffuse_horizontal + s.direct_normal * s.altitude.sin()) / PI / WHITE_EFFICACY * 0.2;
            assert!((f64::from(m.get(0, 0)[0]) / g - 1.0).abs() < 1e-6);
            // efficacies of a clear summer sky are near 100-120 lm/W
            assert!((80.0..140.0).contains(&(s.diffuse_horizontal / 120.0)));
            assert!((90.0..110.0).contains(&(s.direct_normal / 600.0)));
        }
    }

    #[test]
    fn sun_goes_into_the_four_nearest_patches() {
        let w = one_hour(600.0, 120.0, 3, 21, 10);
        for mf in [1, 4] {
            let basis = PatchBasis::new(mf).unwrap();
            let opts = SkyMatrixOptions { basis, ..Default::default() }.sun_only();
            let m = sky_matrix(&w, &opts).unwrap();
            let s = &m.steps[0];
            let lit: Vec<usize> = (0..m.patches).filter(|&p| m.get(p, 0) != [0.0; 3]).collect();
            assert_eq!(lit.len(), 4, "{lit:?}");
            let nearest = (1..m.patches)
                .max_by(|&a, &b| {
                    basis.direction(a).dot(s.sun_direction).total_cmp(&basis.direction(b).dot(s.sun_direction))
                })
                .unwrap();
            assert!(lit.contains(&nearest));
            // the radiances times solid angles add up to the direct-normal illuminance
            let e: f64 = lit.iter().map(|&p| f64::from(m.get(p, 0)[0]) * basis.solid_angle(p)).sum();
            assert!((e * WHITE_EFFICACY / s.direct_normal - 1.0).abs() < 1e-6);
            // -5: one patch, radiance over the disc's solid angle
            let five = sky_matrix(&w, &SkyMatrixOptions { sun_disc_diameter: Some(0.533), ..opts.clone() }).unwrap();
            let lit: Vec<usize> = (0..m.patches).filter(|&p| five.get(p, 0) != [0.0; 3]).collect();
            assert_eq!(lit, vec![nearest]);
            let omega = PI * (0.533f64.to_radians() / 2.0).powi(2);
            let l = f64::from(five.get(lit[0], 0)[0]);
            assert!((l * omega * WHITE_EFFICACY / s.direct_normal - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn night_rotation_and_sun_hours() {
        let mut w = one_hour(0.0, 0.0, 3, 21, 1);
        w.records.extend(one_hour(500.0, 100.0, 3, 21, 12).records);
        let m = sky_matrix(&w, &SkyMatrixOptions::default()).unwrap();
        assert_eq!((m.patches, m.hours), (146, 2));
        assert!(m.steps[0].night && !m.steps[0].sun_in_sky);
        assert!(m.row(0)[0] == [0.0; 3] && m.column(0).iter().all(|v| *v == [0.0; 3]));
        assert!(m.column(1).iter().all(|v| v[0] > 0.0));
        let u = sky_matrix(&w, &SkyMatrixOptions { sun_hours_only: true, ..Default::default() }).unwrap();
        assert_eq!((u.hours, u.steps[0].record), (1, 1));
        assert_eq!(u.column(0), m.column(1));
        // rotating by 90° turns the sun's azimuth back by 90°
        let r = time_steps(&w, &SkyMatrixOptions { rotation: 90.0, ..Default::default() }).unwrap();
        assert!((m.steps[1].azimuth - r[1].azimuth - PI / 2.0).abs() < 1e-12);
        // near solar noon the sun is south: azimuth ≈ π east of north
        assert!((m.steps[1].azimuth - PI).abs() < 0.5, "{}", m.steps[1].azimuth);
        assert!(m.steps[1].sun_direction.y < 0.0);
    }

    #[test]
    fn missing_irradiance_names_the_record() {
        let mut w = one_hour(500.0, 100.0, 5, 3, 14);
        w.records[0].direct_normal = None;
        let e = sky_matrix(&w, &SkyMatrixOptions::default()).unwrap_err();
        assert!(e.message.contains("record 1 (5/3 hour ending 14)"), "{e}");
    }

    #[test]
    fn writes_the_gendaymtx_layout() {
        let mut w = one_hour(0.0, 0.0, 3, 21, 1);
        w.records.extend(one_hour(500.0, 100.0, 3, 21, 12).records);
        let m = sky_matrix(&w, &SkyMatrixOptions::default()).unwrap();
        let mut out = Vec::new();
        write_gendaymtx_ascii(&m, Some("solstice skymtx x.epw"), &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with(
            "#?RADIANCE\nsolstice skymtx x.epw\nLATLONG= 36.10000000 -79.95000000\nNROWS=146\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n0 0 0\n"
        ));
        let body = text.split_once("\n\n").unwrap().1;
        assert_eq!(body.lines().count(), 146 * 3);
        let mut out = Vec::new();
        write_gendaymtx_ascii(&m, None, &mut out).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), body);
    }
}
