//! gendaylit (RADIANCE src/gen/gendaylit.c): the Perez all-weather sky,
//! described for perezlum.cal.
//!
//! Usage: `gendaylit month day hour [options]` or `gendaylit -ang altitude azimuth [options]`
//! with one of `-P epsilon delta`, `-W dni dhi`, `-L dni_lux dhi_lux`,
//! `-G dhn dhi` or `-E ghi` (default `-P` with 0 0, i.e. the clamped 1 and 0.01).
//!
//! The port keeps gendaylit's quirks because results must match it:
//! * the hour is read like C's `atof`, so `10:30EDT` is hour 10 (no time zones);
//! * the Perez coefficient table and the 145 sampled luminances are single
//!   precision, as in the C source;
//! * the night test uses the simple declination even when `-y` is given;
//! * skies it cannot model (night, zero or excessive input, Perez b > 0) are
//!   written as an all-zero "error sky", not reported as errors.

use std::f64::consts::PI;

use super::cli::{Args, parse_int};
use super::format::c_fixed;
use super::gensky::{ToDegreesC, normalisation};
use super::solar::{Site, jdate, salt, sazi, sdec, solar_position, sun_direction};
use super::{SkyFunction, SkyOutput, SunOutput};

/// color.h WHTEFFICACY: the efficacy gendaylit's visible watts refer to.
const WHT_EFFICACY: f64 = 179.0;
const SOLAR_CONSTANT_E: f64 = 1367.0; // W/m²
const SOLAR_CONSTANT_L: f64 = 127500.0; // lux
const HALF_SUN_ANGLE: f64 = 0.2665; // degrees
const SKY_CLEAR_INF: f64 = 1.0;
const SKY_CLEAR_SUP: f64 = 12.01;
const SKY_BRIG_INF: f64 = 0.01;
const SKY_BRIG_SUP: f64 = 0.6;
/// Dew point giving 2 cm of precipitable water.
const DEFAULT_DEW_POINT: f64 = 10.97353115;

/// Perez 1993 luminance coefficients, index 20·bin + 4·k + j (k = a..e),
/// stored as `float` in gendaylit.c; the f32 rounding is kept on purpose.
#[rustfmt::skip]
static COEFF_PEREZ: [f32; 160] = [
    1.3525,-0.2576,-0.2690,-1.4366,-0.7670,0.0007,1.2734,-0.1233,2.8000,0.6004,1.2375,1.000,1.8734,0.6297,
    0.9738,0.2809,0.0356,-0.1246,-0.5718,0.9938,-1.2219,-0.7730,1.4148,1.1016,-0.2054,0.0367,-3.9128,0.9156,
    6.9750,0.1774,6.4477,-0.1239,-1.5798,-0.5081,-1.7812,0.1080,0.2624,0.0672,-0.2190,-0.4285,-1.1000,-0.2515,
    0.8952,0.0156,0.2782,-0.1812,-4.5000,1.1766,24.7219,-13.0812,-37.7000,34.8438,-5.0000,1.5218,3.9229,
    -2.6204,-0.0156,0.1597,0.4199,-0.5562,-0.5484,-0.6654,-0.2672,0.7117,0.7234,-0.6219,-5.6812,2.6297,
    33.3389,-18.3000,-62.2500,52.0781,-3.5000,0.0016,1.1477,0.1062,0.4659,-0.3296,-0.0876,-0.0329,-0.6000,
    -0.3566,-2.5000,2.3250,0.2937,0.0496,-5.6812,1.8415,21.0000,-4.7656,-21.5906,7.2492,-3.5000,-0.1554,
    1.4062,0.3988,0.0032,0.0766,-0.0656,-0.1294,-1.0156,-0.3670,1.0078,1.4051,0.2875,-0.5328,-3.8500,3.3750,
    14.0000,-0.9999,-7.1406,7.5469,-3.4000,-0.1078,-1.0750,1.5702,-0.0672,0.4016,0.3017,-0.4844,-1.0000,
    0.0211,0.5025,-0.5119,-0.3000,0.1922,0.7023,-1.6317,19.0000,-5.0000,1.2438,-1.9094,-4.0000,0.0250,0.3844,
    0.2656,1.0468,-0.3788,-2.4517,1.4656,-1.0500,0.0289,0.4260,0.3590,-0.3250,0.1156,0.7781,0.0025,31.0625,
    -14.5000,-46.1148,55.3750,-7.2312,0.4050,13.3500,0.6234,1.5000,-0.6426,1.8564,0.5636,
];

/// Clearness bin lower bounds (bins 1..8); the last bin ends at 12.01
/// (12.1 in the direct-efficacy model).
const BIN_BOUNDS: [f64; 9] = [1.0, 1.065, 1.230, 1.500, 1.950, 2.800, 4.500, 6.200, 12.01];

/// Perez 1990 diffuse-horizontal luminous efficacy (a, b, c, d) per bin.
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

/// Perez 1990 direct-normal luminous efficacy (a, b, c, d) per bin.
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

/// Zenith angles (degrees) and their counts in gendaylit's 145-direction
/// normalisation grid; azimuths step by 360/count.
const NORM_RINGS: [(f32, u32); 8] =
    [(84.0, 30), (72.0, 30), (60.0, 24), (48.0, 24), (36.0, 18), (24.0, 12), (12.0, 6), (0.0, 1)];

/// Which pair of values the sky is computed from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Input {
    /// `-P epsilon delta`
    Perez,
    /// `-W` direct normal and diffuse horizontal irradiance
    Irradiance,
    /// `-L` direct normal and diffuse horizontal illuminance
    Illuminance,
    /// `-G` direct horizontal and diffuse horizontal irradiance
    HorizontalIrradiance,
    /// `-E` global horizontal irradiance, split with the Erbs model
    Global,
}

/// Control flow: gendaylit abandons the sky and prints its error sky.
struct ErrorSky;

/// gendaylit's working state (the globals of gendaylit.c).
struct State {
    site: Site,
    month: i32,
    day: i32,
    hour: f64,
    solar_time_given: bool,
    year: i32,
    altitude: f64,
    azimuth: f64,
    st: f64,
    input: Input,
    output: i32,
    dosun: bool,
    cloudy: bool,
    colour: bool,
    ground_refl: f64,
    dew_point: f64,
    interval: f32,
    atm_preci_water: f64,
    epsilon: f64,
    delta: f64,
    sunzenith: f64,
    daynumber: f64,
    direct_irr: f64,
    diffuse_irr: f64,
    global_irr: f64,
    direct_ill: f64,
    diffuse_ill: f64,
    comments: Vec<String>,
}

/// C's `atof`: the longest numeric prefix, 0 when there is none.
fn atof_prefix(s: &str) -> f64 {
    let b = s.trim_start().as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits = |mut i: usize| {
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let int_end = digits(i);
    let mut end = int_end;
    if end < b.len() && b[end] == b'.' {
        end = digits(end + 1);
    }
    if end == i || (end == i + 1 && int_end == i) {
        return 0.0;
    }
    if end < b.len() && (b[end] == b'e' || b[end] == b'E') {
        let mut j = end + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        let k = digits(j);
        if k > j {
            end = k;
        }
    }
    std::str::from_utf8(&b[..end]).ok().and_then(|t| t.parse().ok()).unwrap_or(0.0)
}

fn parse(args: &[String]) -> Result<State, String> {
    const USAGE: &str = "usage: gendaylit month day hour [options] | gendaylit -ang altitude azimuth [options], \
                         with -P epsilon delta | -W|-L|-G direct diffuse | -E global";
    if args.len() == 1 && args[0] == "-defaults" {
        return Err("gendaylit: -defaults only lists option defaults and produces no sky".into());
    }
    if args.len() < 3 {
        return Err(format!("gendaylit: arg count: expected at least 3 arguments, got {} ({USAGE})", args.len()));
    }
    let mut s = State {
        site: Site::default(),
        month: 0,
        day: 0,
        hour: 0.0,
        solar_time_given: false,
        year: 0,
        altitude: 0.0,
        azimuth: 0.0,
        st: 0.0,
        input: Input::Perez,
        output: 0,
        dosun: true,
        cloudy: false,
        colour: false,
        ground_refl: 0.2,
        dew_point: DEFAULT_DEW_POINT,
        interval: 0.0,
        atm_preci_water: 0.0,
        epsilon: 0.0,
        delta: 0.0,
        sunzenith: 0.0,
        daynumber: 0.0,
        direct_irr: 0.0,
        diffuse_irr: 0.0,
        global_irr: 0.0,
        direct_ill: 0.0,
        diffuse_ill: 0.0,
        comments: Vec::new(),
    };
    let mut a = Args::new("gendaylit", args);
    if args[0] == "-ang" {
        a.pos = 1;
        s.altitude = a.real("-ang", "a solar altitude in degrees")? * (PI / 180.0);
        s.azimuth = a.real("-ang", "a solar azimuth in degrees west of south")? * (PI / 180.0);
    } else {
        s.month = parse_int(&args[0])
            .filter(|m| (1..=12).contains(m))
            .ok_or_else(|| format!("gendaylit: bad month '{}' (expected 1 to 12)", args[0]))?;
        s.day = parse_int(&args[1])
            .filter(|d| (1..=31).contains(d))
            .ok_or_else(|| format!("gendaylit: bad day '{}' (expected 1 to 31)", args[1]))?;
        // Read with atof like gendaylit: "10:30" is hour 10, zones are ignored.
        s.hour = atof_prefix(&args[2]);
        if !(0.0..24.0).contains(&s.hour) {
            return Err(format!("gendaylit: bad hour '{}' (expected 0 <= hour < 24)", args[2]));
        }
        s.solar_time_given = args[2].starts_with('+');
        a.pos = 3;
    }
    while let Some(opt) = a.next() {
        let mut chars = opt.chars();
        let sign = chars.next();
        if !matches!(sign, Some('-' | '+')) {
            return Err(format!("gendaylit: bad option '{opt}' (options start with - or +)"));
        }
        let plus = sign == Some('+');
        // Like gendaylit, only the letter after the sign selects the option.
        match chars.next() {
            Some('d') => {
                let td = a.real(opt, "a dew point temperature in degrees C")?;
                // gendaylit silently falls back to the default outside [-40, 40].
                s.dew_point = if (-40.0..=40.0).contains(&td) { td } else { DEFAULT_DEW_POINT };
            }
            Some('s') => {
                s.cloudy = false;
                s.dosun = plus;
            }
            Some('y') => s.year = a.int(opt, "a year")?,
            Some('R') => {
                // accepted and ignored by gendaylit
                a.real(opt, "a solar irradiance")?;
            }
            Some('c') => {
                s.cloudy = true;
                s.dosun = false;
            }
            Some('C') => {
                // -CIE only changes the colour locus; -C asks for colour output.
                if !opt[1..].starts_with("CIE") {
                    s.colour = true;
                }
            }
            Some('l') => {
                for _ in 0..7 {
                    a.real(opt, "seven colour-locus coefficients")?;
                }
            }
            Some('t') => {
                a.real(opt, "a turbidity")?;
            }
            Some('w') => {}
            Some('b') => {
                a.real(opt, "a zenith brightness")?;
            }
            Some('g') => s.ground_refl = a.real(opt, "a ground reflectance")?,
            Some('a') => s.site.latitude = a.real(opt, "a latitude in degrees")? * (PI / 180.0),
            Some('o') => s.site.longitude = a.real(opt, "a longitude in degrees (west positive)")? * (PI / 180.0),
            Some('m') => {
                s.site.meridian = a.real(opt, "a standard meridian in degrees (west positive)")? * (PI / 180.0)
            }
            Some('O') => {
                // atof then truncation to int, as gendaylit does
                s.output = a.real(opt, "an output unit 0, 1 or 2")?.trunc() as i32;
            }
            Some('P') => {
                s.input = Input::Perez;
                s.epsilon = a.real(opt, "the Perez sky clearness epsilon")?;
                s.delta = a.real(opt, "the Perez sky clearness epsilon and brightness delta")?;
            }
            Some('W') => {
                s.input = Input::Irradiance;
                s.direct_irr = a.real(opt, "a direct normal irradiance in W/m2")?;
                s.diffuse_irr = a.real(opt, "a direct normal and a diffuse horizontal irradiance in W/m2")?;
            }
            Some('L') => {
                s.input = Input::Illuminance;
                s.direct_ill = a.real(opt, "a direct normal illuminance in lux")?;
                s.diffuse_ill = a.real(opt, "a direct normal and a diffuse horizontal illuminance in lux")?;
            }
            Some('G') => {
                s.input = Input::HorizontalIrradiance;
                s.direct_irr = a.real(opt, "a direct horizontal irradiance in W/m2")?;
                s.diffuse_irr = a.real(opt, "a direct horizontal and a diffuse horizontal irradiance in W/m2")?;
            }
            Some('E') => {
                s.input = Input::Global;
                s.global_irr = a.real(opt, "a global horizontal irradiance in W/m2")?;
            }
            Some('i') => s.interval = a.real(opt, "a time interval in minutes")? as f32,
            _ => return Err(format!("gendaylit: unknown option: {opt}")),
        }
    }
    s.atm_preci_water = (0.07 * s.dew_point - 0.075).exp();
    Ok(s)
}

/// Clearness bin (0..7) as gendaylit's `get_numlin`, which takes a `float`.
fn numlin(epsilon: f64) -> usize {
    let e = f64::from(epsilon as f32);
    BIN_BOUNDS[1..8].iter().take_while(|&&b| e >= b).count()
}

/// Bin (0..7) for the efficacy models: `[bound_i, bound_i+1)`, last bound `top`.
fn efficacy_bin(epsilon: f64, top: f64) -> Option<usize> {
    (0..8).rev().find(|&i| {
        let hi = if i == 7 { top } else { BIN_BOUNDS[i + 1] };
        epsilon >= BIN_BOUNDS[i] && epsilon < hi
    })
}

/// Perez a..e for solar zenith `z` (radians), clearness and brightness.
fn perez_coefficients(z: f64, epsilon: f64, delta: f64) -> Result<[f64; 5], String> {
    if !(SKY_CLEAR_INF..SKY_CLEAR_SUP).contains(&epsilon) && !epsilon.is_nan() {
        return Err(format!("gendaylit: epsilon {epsilon} out of range [1, 12.01) in the Perez model"));
    }
    // Perez's correction: a floor on delta for intermediate clearness.
    let delta = if epsilon > 1.065 && epsilon < 2.8 && delta < 0.2 { 0.2 } else { delta };
    let bin = numlin(epsilon);
    let x = |k: usize, j: usize| f64::from(COEFF_PEREZ[20 * bin + 4 * k + j]);
    let lin = |k: usize| x(k, 0) + x(k, 1) * z + delta * (x(k, 2) + x(k, 3) * z);
    let mut c = [lin(0), lin(1), lin(2), lin(3), lin(4)];
    if bin == 0 {
        c[2] = (delta * (x(2, 0) + x(2, 1) * z)).powf(x(2, 2)).exp() - x(2, 3);
        c[3] = -(delta * (x(3, 0) + x(3, 1) * z)).exp() + x(3, 2) + delta * x(3, 3);
    }
    Ok(c)
}

/// Relative Perez luminance at zenith angle `dzeta`, angle `gamma` from the sun.
fn relative_luminance(c: &[f64; 5], dzeta: f64, gamma: f64) -> f64 {
    (1.0 + c[0] * (c[1] / dzeta.cos()).exp()) * (1.0 + c[2] * (c[3] * gamma).exp() + c[4] * gamma.cos() * gamma.cos())
}

impl State {
    fn warn_comment(&mut self, line: String) {
        self.comments.push(line);
    }

    /// `check_parametrization`: clamp epsilon and delta into the model's range.
    fn clamp_parameters(&mut self) {
        if self.epsilon < SKY_CLEAR_INF {
            self.epsilon = SKY_CLEAR_INF;
        }
        if self.epsilon > SKY_CLEAR_SUP {
            self.epsilon = SKY_CLEAR_SUP - 0.001;
        }
        // (NaN stays NaN, as with gendaylit's comparisons)
        self.delta = self.delta.clamp(SKY_BRIG_INF, SKY_BRIG_SUP);
    }

    fn eccentricity(&self) -> f64 {
        let g = 2.0 * PI * (self.daynumber - 1.0) / 365.0;
        1.00011 + 0.034221 * g.cos() + 0.00128 * g.sin() + 0.000719 * (2.0 * g).cos() + 0.000077 * (2.0 * g).sin()
    }

    /// Kasten air mass; like gendaylit it clamps the stored zenith to 90°.
    fn air_mass(&mut self) -> f64 {
        if self.sunzenith > 90.0 {
            self.sunzenith = 90.0;
        }
        let z = self.sunzenith;
        1.0 / ((z * PI / 180.0).cos() + 0.15 * ((93.885 - z).ln() * -1.253).exp())
    }

    fn zenith_cubed_term(&self) -> f64 {
        let z = self.sunzenith * PI / 180.0;
        1.041 * z * z * z
    }

    fn sky_brightness(&mut self) -> f64 {
        self.diffuse_irr * self.air_mass() / (SOLAR_CONSTANT_E * self.eccentricity())
    }

    fn sky_clearness(&self) -> f64 {
        let k = self.zenith_cubed_term();
        ((self.diffuse_irr + self.direct_irr) / self.diffuse_irr + k) / (1.0 + k)
    }

    fn diffuse_from_brightness(&mut self) -> f64 {
        self.delta / self.air_mass() * (SOLAR_CONSTANT_E * self.eccentricity())
    }

    fn direct_from_clearness(&mut self) -> f64 {
        self.diffuse_from_brightness() * ((self.epsilon - 1.0) * (1.0 + self.zenith_cubed_term()))
    }

    fn diffuse_efficacy(&mut self) -> Result<f64, ErrorSky> {
        self.clamp_parameters();
        let Some(bin) = efficacy_bin(self.epsilon, SKY_CLEAR_SUP) else {
            return Err(ErrorSky); // "sky clearness too high"
        };
        let [a, b, c, d] = DIFFUSE_EFFICACY[bin];
        Ok(a + b * self.atm_preci_water + c * (self.sunzenith * PI / 180.0).cos() + d * self.delta.ln())
    }

    fn direct_efficacy(&self) -> Result<f64, ErrorSky> {
        let bin = efficacy_bin(self.epsilon, 12.1).ok_or(ErrorSky)?;
        let [a, b, c, d] = DIRECT_EFFICACY[bin];
        let v = a + b * self.atm_preci_water + c * (5.73 * self.sunzenith * PI / 180.0 - 5.0).exp() + d * self.delta;
        Ok(v.max(0.0))
    }

    fn check_illuminances(&mut self) -> Result<(), ErrorSky> {
        // comparisons rather than max() so that NaN passes through as in C
        if self.direct_ill < 0.0 {
            self.direct_ill = 0.0;
        }
        if self.diffuse_ill < 0.0 {
            self.diffuse_ill = 0.0;
        }
        if self.direct_ill + self.diffuse_ill == 0.0 && self.altitude > 0.0 {
            return Err(ErrorSky);
        }
        if self.direct_ill > SOLAR_CONSTANT_L {
            return Err(ErrorSky);
        }
        Ok(())
    }

    fn check_irradiances(&mut self) -> Result<(), ErrorSky> {
        if self.direct_irr < 0.0 {
            self.direct_irr = 0.0;
        }
        if self.diffuse_irr < 0.0 {
            self.diffuse_irr = 0.0;
        }
        if self.direct_irr + self.diffuse_irr == 0.0 && self.altitude > 0.0 {
            return Err(ErrorSky);
        }
        if self.direct_irr > SOLAR_CONSTANT_E {
            return Err(ErrorSky);
        }
        Ok(())
    }

    /// Illuminances from irradiances with the Perez efficacies (`-O 0|2`).
    fn illuminances_from_irradiances(&mut self) -> Result<(), ErrorSky> {
        if self.output == 0 || self.output == 2 {
            self.diffuse_ill = self.diffuse_irr * self.diffuse_efficacy()?;
            self.direct_ill = self.direct_irr * self.direct_efficacy()?;
            self.check_illuminances()?;
        }
        Ok(())
    }

    /// epsilon and delta from the current irradiances.
    fn parameters_from_irradiances(&mut self) {
        self.delta = self.sky_brightness();
        self.epsilon = self.sky_clearness();
        self.clamp_parameters();
    }

    /// `illu_to_irra_index`: invert the efficacy models (always 9 rounds,
    /// because gendaylit's loop condition is always true after clamping).
    fn irradiances_from_illuminances(&mut self) -> Result<(), ErrorSky> {
        self.diffuse_irr = self.diffuse_ill * SOLAR_CONSTANT_E / SOLAR_CONSTANT_L;
        self.direct_irr = self.direct_ill * SOLAR_CONSTANT_E / SOLAR_CONSTANT_L;
        self.epsilon = self.sky_clearness();
        self.delta = self.sky_brightness();
        self.clamp_parameters();
        let (mut test1, mut test2) = (0.1, 0.1);
        let mut counter = 0;
        let out_of_range = |s: &State| {
            (s.epsilon < SKY_CLEAR_INF || s.epsilon > SKY_CLEAR_SUP, s.delta < SKY_BRIG_INF || s.delta > SKY_BRIG_SUP)
        };
        loop {
            let (eps_out, delta_out) = out_of_range(self);
            let keep_going = (f64::abs(self.diffuse_irr - test1) > 10.0
                || f64::abs(self.direct_irr - test2) > 10.0
                || !eps_out
                || !delta_out)
                && counter != 9;
            if !keep_going {
                break;
            }
            test1 = self.diffuse_irr;
            test2 = self.direct_irr;
            counter += 1;
            self.diffuse_irr = self.diffuse_ill / self.diffuse_efficacy()?;
            let d_eff = self.direct_efficacy()?;
            self.direct_irr = if d_eff < 0.1 { 0.0 } else { self.direct_ill / d_eff };
            self.delta = self.sky_brightness();
            self.epsilon = self.sky_clearness();
            self.clamp_parameters();
        }
        Ok(())
    }

    /// Sunrise and sunset in solar hours, from the simple declination;
    /// gendaylit keeps the intermediate `W` in single precision.
    fn sunrise_sunset(&self) -> (f64, f64) {
        let w = (-(self.site.latitude.tan() * sdec(jdate(self.month, self.day)).tan())) as f32;
        let root = f64::from(1.0f32 - w * w).sqrt();
        let half = (PI / 2.0 - f64::from(w).atan2(root)) * 180.0 / (PI * 15.0);
        (12.0 - half, 12.0 + half)
    }

    /// Solar position from the date, with gendaylit's night test and the
    /// `-i` interval correction near sunrise and sunset.
    fn position_from_date(&mut self) -> Result<Result<(), ErrorSky>, String> {
        let p = solar_position(&self.site, self.year, self.month, self.day, self.hour, self.solar_time_given);
        let sd = p.declination;
        self.st = p.solar_time;
        let (sunrise, sunset) = self.sunrise_sunset();
        let night = if self.interval != 0.0 {
            if self.interval < 0.0 {
                return Err("gendaylit: time interval negative (-i expects minutes >= 0)".into());
            }
            let half = f64::from(self.interval / 120.0);
            if (sunrise - self.st).abs() <= half {
                self.st = (self.st + half + sunrise) / 2.0;
            }
            if (sunset - self.st).abs() < half {
                self.st = (self.st - half + sunset) / 2.0;
            }
            self.st < sunrise - half || self.st > sunset + half
        } else {
            self.st < sunrise || self.st > sunset
        };
        self.altitude = salt(&self.site, sd, self.st);
        self.azimuth = sazi(&self.site, sd, self.st);
        if night {
            return Ok(Err(ErrorSky));
        }
        self.daynumber = f64::from(jdate(self.month, self.day));
        Ok(Ok(()))
    }

    /// Direct and diffuse components, epsilon and delta, from the chosen input.
    fn components(&mut self) -> Result<(), ErrorSky> {
        match self.input {
            Input::Perez => {
                self.clamp_parameters();
                self.diffuse_irr = self.diffuse_from_brightness();
                self.direct_irr = self.direct_from_clearness();
                self.check_irradiances()?;
                self.illuminances_from_irradiances()?;
            }
            Input::Irradiance => {
                self.check_irradiances()?;
                self.parameters_from_irradiances();
                self.illuminances_from_irradiances()?;
            }
            Input::Illuminance => {
                self.check_illuminances()?;
                self.irradiances_from_illuminances()?;
                self.clamp_parameters();
            }
            Input::HorizontalIrradiance => {
                if self.altitude <= 0.0 {
                    self.direct_irr = 0.0;
                    self.diffuse_irr = 0.0;
                } else {
                    self.direct_irr /= self.altitude.sin();
                }
                self.check_irradiances()?;
                self.parameters_from_irradiances();
                self.illuminances_from_irradiances()?;
            }
            Input::Global => {
                if self.altitude <= 0.0 {
                    self.global_irr = 0.0;
                    self.diffuse_irr = 0.0;
                    self.direct_irr = 0.0;
                } else {
                    self.erbs_split();
                }
                self.check_irradiances()?;
                self.parameters_from_irradiances();
                self.illuminances_from_irradiances()?;
            }
        }
        Ok(())
    }

    /// Erbs model: diffuse fraction from the clearness index k_t.
    fn erbs_split(&mut self) {
        let s0 = SOLAR_CONSTANT_E * self.eccentricity() * self.altitude.sin();
        if self.global_irr > s0 {
            self.global_irr = s0 * 0.999;
        }
        let kt = self.global_irr / s0;
        if kt <= 0.22 {
            self.diffuse_irr = self.global_irr * (1.0 - 0.09 * kt);
        } else if kt <= 0.8 {
            self.diffuse_irr = self.global_irr
                * (0.9511 - 0.1604 * kt + 4.388 * kt.powf(2.0) - 16.638 * kt.powf(3.0) + 12.336 * kt.powf(4.0));
        } else if kt < 1.0 {
            self.diffuse_irr = self.global_irr * 0.165;
        }
        self.direct_irr = self.global_irr - self.diffuse_irr;
        self.warn_comment(format!(
            "erbs_s0, erbs_kt, irr_dir_h, irr_diff: {} {} {} {}",
            c_fixed(s0, 3),
            c_fixed(kt, 3),
            c_fixed(self.direct_irr, 3),
            c_fixed(self.diffuse_irr, 3)
        ));
        self.warn_comment("WARNING: the -E option is only recommended for a rough estimation!".into());
        self.direct_irr /= self.altitude.sin();
    }

    /// gendaylit's 145-direction quadrature of the relative luminance
    /// (values kept in single precision, as gendaylit stores them).
    fn integrate_luminance(&self, c: &[f64; 5], z: f64) -> Result<f64, String> {
        let mut sum = 0.0;
        for (theta_deg, count) in NORM_RINGS {
            let step = 360 / count;
            for k in 0..count {
                let theta = f64::from(theta_deg) * (PI / 180.0);
                let phi = f64::from(k * step) * (PI / 180.0);
                let cg = z.cos() * theta.cos() + z.sin() * theta.sin() * phi.cos();
                let gamma = if cg > 1.0 && cg < 1.1 {
                    0.0
                } else if cg > 1.1 {
                    return Err("gendaylit: error in calculation of gamma (angle between point and sun)".into());
                } else {
                    cg.acos()
                };
                let lv = relative_luminance(c, theta, gamma) as f32;
                sum += f64::from(lv) * theta.cos();
            }
        }
        Ok(sum * (2.0 * PI / 145.0))
    }

    fn solar_position_comments(&mut self) {
        self.comments.push(format!("Local solar time: {}", c_fixed(self.st, 2)));
        self.comments.push(format!(
            "Solar altitude and azimuth: {} {}",
            c_fixed(self.altitude.to_degrees_c(), 1),
            c_fixed(self.azimuth.to_degrees_c(), 1)
        ));
    }

    /// The all-zero sky gendaylit prints when it cannot model the sky.
    fn error_sky(mut self, command: String) -> SkyOutput {
        let d = sun_direction(self.altitude, self.azimuth);
        self.solar_position_comments();
        let mut args = vec![0.0; 7];
        args.extend([d.x, d.y, d.z]);
        SkyOutput { command, comments: self.comments, sun: None, sky: SkyFunction::PerezLum { args } }
    }
}

/// Run gendaylit with its arguments (without the program name).
pub fn gendaylit(args: &[String]) -> Result<SkyOutput, String> {
    let mut s = parse(args)?;
    let command = std::iter::once("gendaylit").chain(args.iter().map(String::as_str)).collect::<Vec<_>>().join(" ");

    if s.month != 0 && s.position_from_date()?.is_err() {
        return Ok(s.error_sky(command));
    }
    if !s.cloudy && s.altitude > 87.0 * PI / 180.0 {
        s.altitude = 87.0 * PI / 180.0;
    }
    let sundir = sun_direction(s.altitude, s.azimuth);
    s.sunzenith = 90.0 - s.altitude * 180.0 / PI;

    if s.components().is_err() {
        return Ok(s.error_sky(command));
    }

    let z = s.sunzenith * (PI / 180.0);
    let c = perez_coefficients(z, s.epsilon, s.delta)?;
    let integral = s.integrate_luminance(&c, z)?;
    let diffnorm = match s.output {
        0 => s.diffuse_ill / integral / WHT_EFFICACY,
        1 => s.diffuse_irr / integral,
        2 => s.diffuse_ill / integral,
        o => {
            return Err(format!("gendaylit: wrong output specification -O {o} (expected 0, 1 or 2)"));
        }
    };
    // Sun disc solid angle, from the half angle.
    let sun_solid_angle = 2.0 * PI * (1.0 - (HALF_SUN_ANGLE * PI / 180.0).cos());
    let solar_radiance = match s.output {
        0 => s.direct_ill / sun_solid_angle / WHT_EFFICACY,
        1 => s.direct_irr / sun_solid_angle,
        _ => s.direct_ill / sun_solid_angle,
    };

    // Ground: zenith radiance times gensky's horizontal/zenith ratio for the
    // CIE sky nearest in clearness, plus the sun's share.
    let zenith = relative_luminance(&c, 0.0, z) * diffnorm;
    let normfactor = if s.epsilon >= 6.0 {
        normalisation(s.altitude, true, false).0
    } else if s.epsilon > 1.0 {
        normalisation(s.altitude, false, true).0
    } else {
        0.777778
    };
    let mut ground = zenith * normfactor;
    let has_direct = s.epsilon > 1.0;
    if s.dosun && has_direct {
        ground += 6.8e-5 / PI * solar_radiance * sundir.z;
    }
    ground *= s.ground_refl;

    if c[1] > 0.0 {
        return Ok(s.error_sky(command));
    }

    if s.colour && !(s.epsilon < 4.5 && s.epsilon > 1.065) {
        return Err("gendaylit: -C colour output (colorfunc with perezlum_c.cal) is not supported".into());
    }

    s.solar_position_comments();
    s.comments.push(format!(
        "epsilon, delta, atmospheric precipitable water content : {} {} {} ",
        c_fixed(s.epsilon, 4),
        c_fixed(s.delta, 4),
        c_fixed(s.atm_preci_water, 4)
    ));
    let sun = s.dosun.then_some(SunOutput {
        radiance: if has_direct { [solar_radiance; 3] } else { [0.0; 3] },
        direction: sundir,
        angle_deg: 2.0 * HALF_SUN_ANGLE,
    });
    let mut sky_args = vec![diffnorm, ground];
    sky_args.extend(c);
    sky_args.extend([sundir.x, sundir.y, sundir.z]);
    Ok(SkyOutput { command, comments: s.comments, sun, sky: SkyFunction::PerezLum { args: sky_args } })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn atof_like_hour() {
        assert_eq!(atof_prefix("10:30EDT"), 10.0);
        assert_eq!(atof_prefix("+9.5"), 9.5);
        assert_eq!(atof_prefix("abc"), 0.0);
        assert_eq!(atof_prefix("1e1x"), 10.0);
    }

    #[test]
    fn bins() {
        assert_eq!(numlin(1.0), 0);
        assert_eq!(numlin(1.1), 1);
        assert_eq!(numlin(6.5), 7);
        assert_eq!(efficacy_bin(12.009, SKY_CLEAR_SUP), Some(7));
        assert_eq!(efficacy_bin(12.05, SKY_CLEAR_SUP), None);
    }

    #[test]
    fn night_gives_error_sky() {
        let out =
            gendaylit(&s(&["3", "21", "2", "-a", "42.36", "-o", "71.06", "-m", "75", "-W", "800", "100"])).unwrap();
        assert!(out.sun.is_none());
        assert!(out.to_rad().contains("10 0.00 0.00  0.000 0.000 0.000 0.000 0.000  0.531229 0.565625 -0.630764 \n"));
    }

    #[test]
    fn bad_arguments() {
        let e = gendaylit(&s(&["3", "21", "10", "-W", "800"])).unwrap_err();
        assert!(e.contains("-W"), "{e}");
        assert!(gendaylit(&s(&["3", "21", "25"])).unwrap_err().contains("bad hour"));
        assert!(gendaylit(&s(&["3", "21", "10", "-W", "800", "100", "-O", "3"])).is_err());
    }

    #[test]
    fn boston_text() {
        let out =
            gendaylit(&s(&["3", "21", "10", "-a", "42.36", "-o", "71.06", "-m", "75", "-W", "800", "100"])).unwrap();
        let t = out.to_rad();
        assert!(t.contains("3 6.722e+06 6.722e+06 6.722e+06\n"), "{t}");
        assert!(
            t.contains(
                "10 3.540e+01 2.209e+01 -0.975097 -0.212982 14.626482 -3.909716 0.586715 0.468082 -0.600602 0.648210 \n"
            ),
            "{t}"
        );
    }
}
