//! rtrace-style input: one ray per line, `x y z dx dy dz`, whitespace separated.

use crate::error::{Error, Result};
use crate::trace::sensors::Sensor;
use glam::DVec3;

/// Parse sensor lines; `source` names the input in messages (a path or "standard input").
/// Blank lines and `#` comments are skipped.
pub fn parse_points(text: &str, source: &str) -> Result<Vec<Sensor>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let values: Vec<&str> = line.split_whitespace().collect();
        if values.len() != 6 {
            return Err(Error::parse(format!(
                "{source}:{}: expected 6 numbers 'x y z dx dy dz', got {}",
                i + 1,
                values.len()
            )));
        }
        let mut v = [0.0f64; 6];
        for (k, s) in values.iter().enumerate() {
            v[k] = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| Error::parse(format!("{source}:{}: '{s}' is not a finite number", i + 1)))?;
        }
        let direction = DVec3::new(v[3], v[4], v[5]);
        if direction.length() == 0.0 {
            return Err(Error::parse(format!("{source}:{}: the direction is zero", i + 1)));
        }
        out.push(Sensor { position: DVec3::new(v[0], v[1], v[2]), direction });
    }
    Ok(out)
}
