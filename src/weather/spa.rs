//! NREL Solar Position Algorithm (SPA): Reda & Andreas, "Solar position
//! algorithm for solar radiation applications", Solar Energy 76 (2004)
//! 577–589, corrigendum 81 (2007) 838; NREL/TP-560-34302 (rev. 2008).
//! Stated uncertainty ±0.0003° for the years −2000 to 6000.
//!
//! Conventions: latitude north positive, longitude **east** positive (the
//! opposite of RADIANCE), degrees throughout. Azimuth is measured from north,
//! positive toward east (navigators' azimuth); zenith includes refraction.
//!
//! This is *not* what RADIANCE uses: gensky/gendaylit/gendaymtx use the IES
//! formulas in [`crate::sky::solar`] (or Michalsky's with `gensky -y`), which
//! ignore the year, nutation, parallax and refraction. Over the sample
//! Greensboro year (mid-hour stamps, sun above 5°) they differ from SPA by up
//! to 1.0° in altitude and 0.9° in azimuth (tests/weather.rs). Use this module for
//! accurate sun positions (validation, annual metrics with a real calendar);
//! use `sky::solar` to reproduce RADIANCE's numbers.

use crate::error::{Error, Result};

/// ΔT = TT − UT1 in seconds used when none is given: about 69 s for the
/// 2020s (IERS: 69.2 s in 2020, 69.2 s in 2024). pvlib's default is 67 s.
/// One second of ΔT moves the sun by about 0.004° along its path.
pub const DEFAULT_DELTA_T: f64 = 69.0;

/// Apparent solar radius (degrees) used in SPA's refraction cut-off.
const SUN_RADIUS: f64 = 0.26667;

/// Observer and atmosphere for [`sun_position`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observer {
    /// Degrees north (−90..=90).
    pub latitude: f64,
    /// Degrees **east** of Greenwich (−180..=180).
    pub longitude: f64,
    /// Metres above sea level.
    pub elevation: f64,
    /// Annual mean local pressure in millibars (hPa), for refraction.
    pub pressure: f64,
    /// Annual mean local temperature in °C, for refraction.
    pub temperature: f64,
    /// Refraction at sunrise/sunset in degrees (SPA and pvlib use 0.5667).
    pub atmos_refract: f64,
    /// ΔT = TT − UT1 in seconds.
    pub delta_t: f64,
    /// UT1 − UTC in seconds (|value| < 1; 0 when unknown).
    pub delta_ut1: f64,
}

impl Observer {
    /// A site with SPA's usual atmosphere: 1013.25 mbar, 12 °C, 0.5667°
    /// refraction at the horizon, ΔT = [`DEFAULT_DELTA_T`], UT1 = UTC.
    pub fn new(latitude: f64, longitude: f64, elevation: f64) -> Self {
        Observer {
            latitude,
            longitude,
            elevation,
            pressure: 1013.25,
            temperature: 12.0,
            atmos_refract: 0.5667,
            delta_t: DEFAULT_DELTA_T,
            delta_ut1: 0.0,
        }
    }

    /// The input ranges SPA's reference code accepts.
    fn validate(&self) -> Result<()> {
        let checks = [
            ("latitude", self.latitude, -90.0, 90.0),
            ("longitude", self.longitude, -180.0, 180.0),
            ("elevation", self.elevation, -6_500_000.0, f64::MAX),
            ("pressure", self.pressure, 0.0, 5000.0),
            ("temperature", self.temperature, -273.0, 6000.0),
            ("atmos_refract", self.atmos_refract, -5.0, 5.0),
            ("delta_t", self.delta_t, -8000.0, 8000.0),
            ("delta_ut1", self.delta_ut1, -1.0, 1.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::invalid(format!("spa: {name} {v} is outside {lo}..={hi}")));
            }
        }
        Ok(())
    }
}

/// Result of [`sun_position`]; angles in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunPosition {
    /// Topocentric zenith angle with refraction (0 = overhead, > 90 below the horizon).
    pub zenith: f64,
    /// Topocentric azimuth from north, positive toward east, in [0, 360).
    pub azimuth: f64,
    /// Topocentric elevation without refraction (90 − geometric zenith).
    pub elevation_geometric: f64,
    /// Topocentric declination.
    pub declination: f64,
    /// Topocentric local hour angle, measured westward from south.
    pub hour_angle: f64,
    /// Equation of time in minutes (apparent − mean solar time).
    pub equation_of_time: f64,
    /// Earth–sun distance in astronomical units.
    pub earth_sun_distance: f64,
}

impl SunPosition {
    /// Apparent elevation above the horizon (refraction included).
    pub fn elevation(&self) -> f64 {
        90.0 - self.zenith
    }
}

/// Julian day (UT) of a Gregorian (or, before 1582-10-15, Julian) calendar
/// date; `hour` is decimal hours of that day and may be negative or exceed
/// 24, which simply moves to the neighbouring days (handy for local → UTC).
pub fn julian_day(year: i32, month: u32, day: u32, hour: f64) -> f64 {
    // SPA's C code switches calendars at JD 2299160 after adding the hour; the
    // date itself decides here (Meeus), which differs only on 1582-10-04/05.
    let gregorian = (year, month, day) >= (1582, 10, 15);
    let (mut y, mut m) = (f64::from(year), f64::from(month));
    if m < 3.0 {
        y -= 1.0;
        m += 12.0;
    }
    let d = f64::from(day) + hour / 24.0;
    let mut jd = (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + d - 1524.5;
    if gregorian {
        let a = (y / 100.0).floor();
        jd += 2.0 - a + (a / 4.0).floor();
    }
    jd
}

/// The sun's position seen from `obs` at Julian day `jd_utc` (UTC; see
/// [`julian_day`]). Fails only for inputs outside SPA's documented ranges.
pub fn sun_position(jd_utc: f64, obs: &Observer) -> Result<SunPosition> {
    obs.validate()?;
    if !jd_utc.is_finite() {
        return Err(Error::invalid(format!("spa: Julian day {jd_utc} is not finite")));
    }
    let jd = jd_utc + obs.delta_ut1 / 86400.0;
    let jde = jd + obs.delta_t / 86400.0;
    let jc = (jd - 2_451_545.0) / 36525.0;
    let jce = (jde - 2_451_545.0) / 36525.0;
    let jme = jce / 10.0;

    // Earth heliocentric position (VSOP87 subset), then geocentric sun.
    let l = series(&[&L0, &L1, &L2, &L3, &L4, &L5], jme).to_degrees().rem_euclid(360.0);
    let b = series(&[&B0, &B1], jme).to_degrees();
    let r = series(&[&R0, &R1, &R2, &R3, &R4], jme);
    let theta = (l + 180.0).rem_euclid(360.0);
    let beta = -b;

    let (delta_psi, delta_eps) = nutation(jce);
    let u = jme / 10.0;
    let eps0 = poly(u, &[84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45]);
    let eps = eps0 / 3600.0 + delta_eps;
    let delta_tau = -20.4898 / (3600.0 * r);
    let lambda = theta + delta_psi + delta_tau;

    let nu0 = (280.46061837 + 360.98564736629 * (jd - 2_451_545.0) + 0.000387933 * jc * jc
        - jc * jc * jc / 38_710_000.0)
        .rem_euclid(360.0);
    let nu = nu0 + delta_psi * eps.to_radians().cos();

    let (lam_r, eps_r, beta_r) = (lambda.to_radians(), eps.to_radians(), beta.to_radians());
    let alpha =
        (lam_r.sin() * eps_r.cos() - beta_r.tan() * eps_r.sin()).atan2(lam_r.cos()).to_degrees().rem_euclid(360.0);
    let delta = (beta_r.sin() * eps_r.cos() + beta_r.cos() * eps_r.sin() * lam_r.sin()).asin();

    // Topocentric corrections (parallax of the observer on the geoid).
    let h = (nu + obs.longitude - alpha).rem_euclid(360.0);
    let xi = (8.794 / (3600.0 * r)).to_radians();
    let lat = obs.latitude.to_radians();
    let uu = (0.99664719 * lat.tan()).atan();
    let x = uu.cos() + obs.elevation / 6_378_140.0 * lat.cos();
    let y = 0.99664719 * uu.sin() + obs.elevation / 6_378_140.0 * lat.sin();
    let h_r = h.to_radians();
    let delta_alpha = (-x * xi.sin() * h_r.sin()).atan2(delta.cos() - x * xi.sin() * h_r.cos()).to_degrees();
    let delta_prime =
        ((delta.sin() - y * xi.sin()) * delta_alpha.to_radians().cos()).atan2(delta.cos() - x * xi.sin() * h_r.cos());
    let h_prime = h - delta_alpha;
    let hp_r = h_prime.to_radians();

    let e0 = (lat.sin() * delta_prime.sin() + lat.cos() * delta_prime.cos() * hp_r.cos()).asin().to_degrees();
    // Refraction only while the sun's upper limb can be above the horizon.
    let delta_e = if e0 >= -(SUN_RADIUS + obs.atmos_refract) {
        (obs.pressure / 1010.0) * (283.0 / (273.0 + obs.temperature)) * 1.02
            / (60.0 * (e0 + 10.3 / (e0 + 5.11)).to_radians().tan())
    } else {
        0.0
    };
    let zenith = 90.0 - (e0 + delta_e);
    let gamma = hp_r.sin().atan2(hp_r.cos() * lat.sin() - delta_prime.tan() * lat.cos());
    let azimuth = (gamma.to_degrees().rem_euclid(360.0) + 180.0).rem_euclid(360.0);

    let m = poly(jme, &[280.4664567, 360007.6982779, 0.03032028, 1.0 / 49931.0, -1.0 / 15300.0, -1.0 / 2_000_000.0]);
    let mut eot = 4.0 * (m - 0.0057183 - alpha + delta_psi * eps_r.cos()).rem_euclid(360.0);
    if eot > 20.0 {
        eot -= 1440.0;
    }

    Ok(SunPosition {
        zenith,
        azimuth,
        elevation_geometric: e0,
        declination: delta_prime.to_degrees(),
        hour_angle: h_prime,
        equation_of_time: eot,
        earth_sun_distance: r,
    })
}

/// Σ_k T_k(x)·x^k / 1e8 with T_k = Σ A cos(B + C x): the VSOP87 series.
fn series(tables: &[&[[f64; 3]]], x: f64) -> f64 {
    let mut sum = 0.0;
    for table in tables.iter().rev() {
        let term: f64 = table.iter().map(|[a, b, c]| a * (b + c * x).cos()).sum();
        sum = sum * x + term;
    }
    sum / 1e8
}

/// Polynomial c0 + c1 x + c2 x² + … (Horner).
fn poly(x: f64, c: &[f64]) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

/// Nutation in longitude and obliquity (degrees), IAU 1980 series as SPA uses it.
fn nutation(jce: f64) -> (f64, f64) {
    let t2 = jce * jce;
    let t3 = t2 * jce;
    let xs = [
        297.85036 + 445267.111480 * jce - 0.0019142 * t2 + t3 / 189474.0,
        357.52772 + 35999.050340 * jce - 0.0001603 * t2 - t3 / 300000.0,
        134.96298 + 477198.867398 * jce + 0.0086972 * t2 + t3 / 56250.0,
        93.27191 + 483202.017538 * jce - 0.0036825 * t2 + t3 / 327270.0,
        125.04452 - 1934.136261 * jce + 0.0020708 * t2 + t3 / 450000.0,
    ];
    let (mut psi, mut eps) = (0.0, 0.0);
    for (ys, [a, b, c, d]) in &NUTATION {
        let arg: f64 = ys.iter().zip(&xs).map(|(&k, x)| f64::from(k) * x).sum::<f64>().to_radians();
        psi += (a + b * jce) * arg.sin();
        eps += (c + d * jce) * arg.cos();
    }
    (psi / 36_000_000.0, eps / 36_000_000.0)
}

// Periodic terms from NREL/TP-560-34302, Tables A4.2 (Earth heliocentric
// longitude L, latitude B, radius R: A, B, C with term A·cos(B + C·JME)) and
// A4.3 (nutation), as also tabulated in pvlib's spa.py.
const L0: [[f64; 3]; 64] = [
    [175347046.0, 0.0, 0.0],
    [3341656.0, 4.6692568, 6283.07585],
    [34894.0, 4.6261, 12566.1517],
    [3497.0, 2.7441, 5753.3849],
    [3418.0, 2.8289, 3.5231],
    [3136.0, 3.6277, 77713.7715],
    [2676.0, 4.4181, 7860.4194],
    [2343.0, 6.1352, 3930.2097],
    [1324.0, 0.7425, 11506.7698],
    [1273.0, 2.0371, 529.691],
    [1199.0, 1.1096, 1577.3435],
    [990.0, 5.233, 5884.927],
    [902.0, 2.045, 26.298],
    [857.0, 3.508, 398.149],
    [780.0, 1.179, 5223.694],
    [753.0, 2.533, 5507.553],
    [505.0, 4.583, 18849.228],
    [492.0, 4.205, 775.523],
    [357.0, 2.92, 0.067],
    [317.0, 5.849, 11790.629],
    [284.0, 1.899, 796.298],
    [271.0, 0.315, 10977.079],
    [243.0, 0.345, 5486.778],
    [206.0, 4.806, 2544.314],
    [205.0, 1.869, 5573.143],
    [202.0, 2.458, 6069.777],
    [156.0, 0.833, 213.299],
    [132.0, 3.411, 2942.463],
    [126.0, 1.083, 20.775],
    [115.0, 0.645, 0.98],
    [103.0, 0.636, 4694.003],
    [102.0, 0.976, 15720.839],
    [102.0, 4.267, 7.114],
    [99.0, 6.21, 2146.17],
    [98.0, 0.68, 155.42],
    [86.0, 5.98, 161000.69],
    [85.0, 1.3, 6275.96],
    [85.0, 3.67, 71430.7],
    [80.0, 1.81, 17260.15],
    [79.0, 3.04, 12036.46],
    [75.0, 1.76, 5088.63],
    [74.0, 3.5, 3154.69],
    [74.0, 4.68, 801.82],
    [70.0, 0.83, 9437.76],
    [62.0, 3.98, 8827.39],
    [61.0, 1.82, 7084.9],
    [57.0, 2.78, 6286.6],
    [56.0, 4.39, 14143.5],
    [56.0, 3.47, 6279.55],
    [52.0, 0.19, 12139.55],
    [52.0, 1.33, 1748.02],
    [51.0, 0.28, 5856.48],
    [49.0, 0.49, 1194.45],
    [41.0, 5.37, 8429.24],
    [41.0, 2.4, 19651.05],
    [39.0, 6.17, 10447.39],
    [37.0, 6.04, 10213.29],
    [37.0, 2.57, 1059.38],
    [36.0, 1.71, 2352.87],
    [36.0, 1.78, 6812.77],
    [33.0, 0.59, 17789.85],
    [30.0, 0.44, 83996.85],
    [30.0, 2.74, 1349.87],
    [25.0, 3.16, 4690.48],
];
const L1: [[f64; 3]; 34] = [
    [628331966747.0, 0.0, 0.0],
    [206059.0, 2.678235, 6283.07585],
    [4303.0, 2.6351, 12566.1517],
    [425.0, 1.59, 3.523],
    [119.0, 5.796, 26.298],
    [109.0, 2.966, 1577.344],
    [93.0, 2.59, 18849.23],
    [72.0, 1.14, 529.69],
    [68.0, 1.87, 398.15],
    [67.0, 4.41, 5507.55],
    [59.0, 2.89, 5223.69],
    [56.0, 2.17, 155.42],
    [45.0, 0.4, 796.3],
    [36.0, 0.47, 775.52],
    [29.0, 2.65, 7.11],
    [21.0, 5.34, 0.98],
    [19.0, 1.85, 5486.78],
    [19.0, 4.97, 213.3],
    [17.0, 2.99, 6275.96],
    [16.0, 0.03, 2544.31],
    [16.0, 1.43, 2146.17],
    [15.0, 1.21, 10977.08],
    [12.0, 2.83, 1748.02],
    [12.0, 3.26, 5088.63],
    [12.0, 5.27, 1194.45],
    [12.0, 2.08, 4694.0],
    [11.0, 0.77, 553.57],
    [10.0, 1.3, 6286.6],
    [10.0, 4.24, 1349.87],
    [9.0, 2.7, 242.73],
    [9.0, 5.64, 951.72],
    [8.0, 5.3, 2352.87],
    [6.0, 2.65, 9437.76],
    [6.0, 4.67, 4690.48],
];
const L2: [[f64; 3]; 20] = [
    [52919.0, 0.0, 0.0],
    [8720.0, 1.0721, 6283.0758],
    [309.0, 0.867, 12566.152],
    [27.0, 0.05, 3.52],
    [16.0, 5.19, 26.3],
    [16.0, 3.68, 155.42],
    [10.0, 0.76, 18849.23],
    [9.0, 2.06, 77713.77],
    [7.0, 0.83, 775.52],
    [5.0, 4.66, 1577.34],
    [4.0, 1.03, 7.11],
    [4.0, 3.44, 5573.14],
    [3.0, 5.14, 796.3],
    [3.0, 6.05, 5507.55],
    [3.0, 1.19, 242.73],
    [3.0, 6.12, 529.69],
    [3.0, 0.31, 398.15],
    [3.0, 2.28, 553.57],
    [2.0, 4.38, 5223.69],
    [2.0, 3.75, 0.98],
];
const L3: [[f64; 3]; 7] = [
    [289.0, 5.844, 6283.076],
    [35.0, 0.0, 0.0],
    [17.0, 5.49, 12566.15],
    [3.0, 5.2, 155.42],
    [1.0, 4.72, 3.52],
    [1.0, 5.3, 18849.23],
    [1.0, 5.97, 242.73],
];
#[allow(clippy::approx_constant)] // the phase 3.14(2) rad is data, not π
const L4: [[f64; 3]; 3] = [[114.0, 3.142, 0.0], [8.0, 4.13, 6283.08], [1.0, 3.84, 12566.15]];
#[allow(clippy::approx_constant)] // the phase 3.14(2) rad is data, not π
const L5: [[f64; 3]; 1] = [[1.0, 3.14, 0.0]];
const B0: [[f64; 3]; 5] = [
    [280.0, 3.199, 84334.662],
    [102.0, 5.422, 5507.553],
    [80.0, 3.88, 5223.69],
    [44.0, 3.7, 2352.87],
    [32.0, 4.0, 1577.34],
];
const B1: [[f64; 3]; 2] = [[9.0, 3.9, 5507.55], [6.0, 1.73, 5223.69]];
const R0: [[f64; 3]; 40] = [
    [100013989.0, 0.0, 0.0],
    [1670700.0, 3.0984635, 6283.07585],
    [13956.0, 3.05525, 12566.1517],
    [3084.0, 5.1985, 77713.7715],
    [1628.0, 1.1739, 5753.3849],
    [1576.0, 2.8469, 7860.4194],
    [925.0, 5.453, 11506.77],
    [542.0, 4.564, 3930.21],
    [472.0, 3.661, 5884.927],
    [346.0, 0.964, 5507.553],
    [329.0, 5.9, 5223.694],
    [307.0, 0.299, 5573.143],
    [243.0, 4.273, 11790.629],
    [212.0, 5.847, 1577.344],
    [186.0, 5.022, 10977.079],
    [175.0, 3.012, 18849.228],
    [110.0, 5.055, 5486.778],
    [98.0, 0.89, 6069.78],
    [86.0, 5.69, 15720.84],
    [86.0, 1.27, 161000.69],
    [65.0, 0.27, 17260.15],
    [63.0, 0.92, 529.69],
    [57.0, 2.01, 83996.85],
    [56.0, 5.24, 71430.7],
    [49.0, 3.25, 2544.31],
    [47.0, 2.58, 775.52],
    [45.0, 5.54, 9437.76],
    [43.0, 6.01, 6275.96],
    [39.0, 5.36, 4694.0],
    [38.0, 2.39, 8827.39],
    [37.0, 0.83, 19651.05],
    [37.0, 4.9, 12139.55],
    [36.0, 1.67, 12036.46],
    [35.0, 1.84, 2942.46],
    [33.0, 0.24, 7084.9],
    [32.0, 0.18, 5088.63],
    [32.0, 1.78, 398.15],
    [28.0, 1.21, 6286.6],
    [28.0, 1.9, 6279.55],
    [26.0, 4.59, 10447.39],
];
#[allow(clippy::approx_constant)] // the phase 3.14(2) rad is data, not π
const R1: [[f64; 3]; 10] = [
    [103019.0, 1.10749, 6283.07585],
    [1721.0, 1.0644, 12566.1517],
    [702.0, 3.142, 0.0],
    [32.0, 1.02, 18849.23],
    [31.0, 2.84, 5507.55],
    [25.0, 1.32, 5223.69],
    [18.0, 1.42, 1577.34],
    [10.0, 5.91, 10977.08],
    [9.0, 1.42, 6275.96],
    [9.0, 0.27, 5486.78],
];
#[allow(clippy::approx_constant)] // the phase 3.14(2) rad is data, not π
const R2: [[f64; 3]; 6] = [
    [4359.0, 5.7846, 6283.0758],
    [124.0, 5.579, 12566.152],
    [12.0, 3.14, 0.0],
    [9.0, 3.63, 77713.77],
    [6.0, 1.87, 5573.14],
    [3.0, 5.47, 18849.23],
];
const R3: [[f64; 3]; 2] = [[145.0, 4.273, 6283.076], [7.0, 3.92, 12566.15]];
const R4: [[f64; 3]; 1] = [[4.0, 2.56, 6283.08]];
/// Nutation terms: multipliers of X0..X4, then a, b, c, d (units 0.0001″).
const NUTATION: [([i8; 5], [f64; 4]); 63] = [
    ([0, 0, 0, 0, 1], [-171996.0, -174.2, 92025.0, 8.9]),
    ([-2, 0, 0, 2, 2], [-13187.0, -1.6, 5736.0, -3.1]),
    ([0, 0, 0, 2, 2], [-2274.0, -0.2, 977.0, -0.5]),
    ([0, 0, 0, 0, 2], [2062.0, 0.2, -895.0, 0.5]),
    ([0, 1, 0, 0, 0], [1426.0, -3.4, 54.0, -0.1]),
    ([0, 0, 1, 0, 0], [712.0, 0.1, -7.0, 0.0]),
    ([-2, 1, 0, 2, 2], [-517.0, 1.2, 224.0, -0.6]),
    ([0, 0, 0, 2, 1], [-386.0, -0.4, 200.0, 0.0]),
    ([0, 0, 1, 2, 2], [-301.0, 0.0, 129.0, -0.1]),
    ([-2, -1, 0, 2, 2], [217.0, -0.5, -95.0, 0.3]),
    ([-2, 0, 1, 0, 0], [-158.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 0, 2, 1], [129.0, 0.1, -70.0, 0.0]),
    ([0, 0, -1, 2, 2], [123.0, 0.0, -53.0, 0.0]),
    ([2, 0, 0, 0, 0], [63.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, 0, 1], [63.0, 0.1, -33.0, 0.0]),
    ([2, 0, -1, 2, 2], [-59.0, 0.0, 26.0, 0.0]),
    ([0, 0, -1, 0, 1], [-58.0, -0.1, 32.0, 0.0]),
    ([0, 0, 1, 2, 1], [-51.0, 0.0, 27.0, 0.0]),
    ([-2, 0, 2, 0, 0], [48.0, 0.0, 0.0, 0.0]),
    ([0, 0, -2, 2, 1], [46.0, 0.0, -24.0, 0.0]),
    ([2, 0, 0, 2, 2], [-38.0, 0.0, 16.0, 0.0]),
    ([0, 0, 2, 2, 2], [-31.0, 0.0, 13.0, 0.0]),
    ([0, 0, 2, 0, 0], [29.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 1, 2, 2], [29.0, 0.0, -12.0, 0.0]),
    ([0, 0, 0, 2, 0], [26.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 0, 2, 0], [-22.0, 0.0, 0.0, 0.0]),
    ([0, 0, -1, 2, 1], [21.0, 0.0, -10.0, 0.0]),
    ([0, 2, 0, 0, 0], [17.0, -0.1, 0.0, 0.0]),
    ([2, 0, -1, 0, 1], [16.0, 0.0, -8.0, 0.0]),
    ([-2, 2, 0, 2, 2], [-16.0, 0.1, 7.0, 0.0]),
    ([0, 1, 0, 0, 1], [-15.0, 0.0, 9.0, 0.0]),
    ([-2, 0, 1, 0, 1], [-13.0, 0.0, 7.0, 0.0]),
    ([0, -1, 0, 0, 1], [-12.0, 0.0, 6.0, 0.0]),
    ([0, 0, 2, -2, 0], [11.0, 0.0, 0.0, 0.0]),
    ([2, 0, -1, 2, 1], [-10.0, 0.0, 5.0, 0.0]),
    ([2, 0, 1, 2, 2], [-8.0, 0.0, 3.0, 0.0]),
    ([0, 1, 0, 2, 2], [7.0, 0.0, -3.0, 0.0]),
    ([-2, 1, 1, 0, 0], [-7.0, 0.0, 0.0, 0.0]),
    ([0, -1, 0, 2, 2], [-7.0, 0.0, 3.0, 0.0]),
    ([2, 0, 0, 2, 1], [-7.0, 0.0, 3.0, 0.0]),
    ([2, 0, 1, 0, 0], [6.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 2, 2, 2], [6.0, 0.0, -3.0, 0.0]),
    ([-2, 0, 1, 2, 1], [6.0, 0.0, -3.0, 0.0]),
    ([2, 0, -2, 0, 1], [-6.0, 0.0, 3.0, 0.0]),
    ([2, 0, 0, 0, 1], [-6.0, 0.0, 3.0, 0.0]),
    ([0, -1, 1, 0, 0], [5.0, 0.0, 0.0, 0.0]),
    ([-2, -1, 0, 2, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([-2, 0, 0, 0, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([0, 0, 2, 2, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([-2, 0, 2, 0, 1], [4.0, 0.0, 0.0, 0.0]),
    ([-2, 1, 0, 2, 1], [4.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, -2, 0], [4.0, 0.0, 0.0, 0.0]),
    ([-1, 0, 1, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([-2, 1, 0, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([1, 0, 0, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, 2, 0], [3.0, 0.0, 0.0, 0.0]),
    ([0, 0, -2, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([-1, -1, 1, 0, 0], [-3.0, 0.0, 0.0, 0.0]),
    ([0, 1, 1, 0, 0], [-3.0, 0.0, 0.0, 0.0]),
    ([0, -1, 1, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([2, -1, -1, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([0, 0, 3, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([2, -1, 0, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn julian_day_epochs() {
        assert_eq!(julian_day(2000, 1, 1, 12.0), 2_451_545.0);
        assert_eq!(julian_day(1987, 1, 27, 0.0), 2_446_822.5);
        assert_eq!(julian_day(1582, 10, 4, 24.0), 2_299_160.5);
        assert_eq!(julian_day(1582, 10, 15, 0.0), 2_299_160.5);
        assert_eq!(julian_day(2024, 3, 1, -1.0), julian_day(2024, 2, 29, 23.0));
    }

    /// The worked example in NREL/TP-560-34302 (Table A5.1/A5.2): Golden, CO,
    /// 2003-10-17 12:30:30 local (UTC−7).
    #[test]
    fn nrel_report_example() {
        let obs = Observer {
            latitude: 39.742476,
            longitude: -105.1786,
            elevation: 1830.14,
            pressure: 820.0,
            temperature: 11.0,
            atmos_refract: 0.5667,
            delta_t: 67.0,
            delta_ut1: 0.0,
        };
        let jd = julian_day(2003, 10, 17, 12.0 + 30.0 / 60.0 + 30.0 / 3600.0 + 7.0);
        assert!((jd - 2_452_930.312847).abs() < 1e-6, "{jd}");
        let p = sun_position(jd, &obs).unwrap();
        // spa_tester.c prints zenith 50.111622, azimuth 194.340241.
        assert!((p.zenith - 50.111622).abs() < 1e-6, "{p:?}");
        assert!((p.azimuth - 194.340241).abs() < 1e-6, "{p:?}");
        // The report prints H' = 11.10629 from rounded intermediates; its C code gives 11.10627.
        assert!((p.hour_angle - 11.10629).abs() < 5e-5, "{p:?}");
        assert!((p.declination - (-9.316179)).abs() < 1e-6, "{p:?}");
        assert!((p.earth_sun_distance - 0.9965422974).abs() < 1e-9, "{p:?}");
        assert!((p.equation_of_time - 14.641503).abs() < 1e-4, "{p:?}");
    }

    #[test]
    fn rejects_out_of_range_inputs() {
        let obs = Observer { latitude: 91.0, ..Observer::new(0.0, 0.0, 0.0) };
        assert!(sun_position(2_451_545.0, &obs).is_err());
        assert!(sun_position(f64::NAN, &Observer::new(0.0, 0.0, 0.0)).is_err());
    }
}
