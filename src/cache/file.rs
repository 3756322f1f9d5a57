//! The cache file: a little-endian binary file.
//!
//! ```text
//! offset size  field
//!  0      8    magic "SOLCACHE"
//!  8      4    format version (u32, currently 2; version 1 files are read too)
//! 12      8    scene fingerprint (u64, see cache::fingerprint)
//! 20      4    accuracy (f32)
//! 24      4    bounces (u32)
//! 28      8    build time, nanoseconds (u64)
//! 36      8    record count N (u64)
//! 44   60·N    records: position xyz, normal xyz, axis xyz, radii (2), irradiance rgb (f32
//!              each), level (u32); version 1: 44·N, one radius and no axis (a disc)
//! end     4    CRC-32 of every byte before it
//! ```
//! A file that is shorter than its header says, has another magic or version, a wrong checksum,
//! or was built for another scene is refused with a message that says which.

use super::{IrradianceCache, Record};
use crate::error::{Error, ErrorKind, Result};
use glam::Vec3;
use std::path::Path;
use std::time::Duration;

pub const MAGIC: &[u8; 8] = b"SOLCACHE";
pub const FORMAT_VERSION: u32 = 2;
const HEADER: usize = 44;
const RECORD: usize = 60;
/// Version 1's record: no axis, one radius (before the Hessian radii).
const RECORD_V1: usize = 44;

pub fn to_bytes(cache: &IrradianceCache) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER + RECORD * cache.records.len() + 4);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&cache.scene_fingerprint.to_le_bytes());
    b.extend_from_slice(&cache.accuracy.to_le_bytes());
    b.extend_from_slice(&cache.bounces.to_le_bytes());
    b.extend_from_slice(&(cache.build_time.as_nanos() as u64).to_le_bytes());
    b.extend_from_slice(&(cache.records.len() as u64).to_le_bytes());
    for r in &cache.records {
        for v in [r.position, r.normal, r.axis] {
            for c in v.to_array() {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        for c in r.radii {
            b.extend_from_slice(&c.to_le_bytes());
        }
        for c in r.irradiance.to_array() {
            b.extend_from_slice(&c.to_le_bytes());
        }
        b.extend_from_slice(&(r.level as u32).to_le_bytes());
    }
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// Parse a cache file's bytes; `name` is used in messages. `fingerprint`: the scene's, or None to
/// skip the scene check.
pub fn from_bytes(b: &[u8], name: &str, fingerprint: Option<u64>) -> Result<IrradianceCache> {
    let bad = |what: String| Error::parse(format!("{name}: {what}"));
    if b.len() < 8 || &b[..8] != MAGIC {
        return Err(bad("not a Solstice cache file (no SOLCACHE magic)".into()));
    }
    if b.len() < HEADER + 4 {
        return Err(bad(format!("truncated: {} bytes, the header alone needs {}", b.len(), HEADER + 4)));
    }
    let u32_at = |o: usize| u32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    let u64_at = |o: usize| u64::from_le_bytes(b[o..o + 8].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    let version = u32_at(8);
    let record_size = match version {
        1 => RECORD_V1,
        FORMAT_VERSION => RECORD,
        _ => {
            return Err(bad(format!(
                "cache format version {version}; this library reads versions 1 to {FORMAT_VERSION}"
            )));
        }
    };
    let n = u64_at(36);
    let expected = (n as u128) * record_size as u128 + HEADER as u128 + 4;
    if b.len() as u128 != expected {
        return Err(bad(format!("truncated or padded: {} bytes, a cache of {n} records has {expected}", b.len())));
    }
    let body = b.len() - 4;
    if crc32fast::hash(&b[..body]) != u32_at(body) {
        return Err(bad("checksum mismatch (the file is damaged)".into()));
    }
    let file_fp = u64_at(12);
    if let Some(fp) = fingerprint.filter(|&fp| fp != file_fp) {
        return Err(Error::new(
            ErrorKind::SceneMismatch,
            format!("{name}: built for another scene (fingerprint {file_fp:016x}, this scene's is {fp:016x})"),
        ));
    }
    let accuracy = f32_at(20);
    let bounces = u32_at(24);
    if !(accuracy > 0.0 && accuracy <= 1.0) || bounces == 0 || bounces > 32 {
        return Err(bad(format!("header values out of range (accuracy {accuracy}, bounces {bounces})")));
    }
    let build_time = Duration::from_nanos(u64_at(28));
    let mut records = Vec::with_capacity(n as usize);
    for i in 0..n as usize {
        let o = HEADER + i * record_size;
        let v = |k: usize| Vec3::new(f32_at(o + 4 * k), f32_at(o + 4 * k + 4), f32_at(o + 4 * k + 8));
        let r = if version == 1 {
            let disc = Record::isotropic(v(0), v(3), f32_at(o + 24), u32_at(o + 40).min(255) as u8);
            Record { irradiance: v(7), ..disc }
        } else {
            Record {
                position: v(0),
                normal: v(3),
                axis: v(6),
                radii: [f32_at(o + 36), f32_at(o + 40)],
                irradiance: v(11),
                level: u32_at(o + 56).min(255) as u8,
            }
        };
        if let Some(what) = implausible(&r, bounces) {
            return Err(bad(format!("record {}: {what}", i + 1)));
        }
        records.push(r);
    }
    Ok(IrradianceCache::new(records, accuracy, bounces, file_fp, build_time))
}

/// Bounds a written record always meets: finite and within the scene's extent, a unit normal, a
/// positive radius, irradiance that sums without overflow (a sun gives ~10³ W/m²; the fuzzer
/// found 3e38 W/m² records that made look-ups infinite), a level of the cache. What is wrong, or None.
fn implausible(r: &Record, bounces: u32) -> Option<&'static str> {
    let extent = crate::scene::MAX_COORDINATE as f32 * 4.0;
    if !(r.position.is_finite() && r.position.abs().max_element() <= extent) {
        Some("position not finite or beyond the scene's extent")
    } else if !(r.normal.is_finite() && (r.normal.length() - 1.0).abs() < 1e-3) {
        Some("normal not of unit length")
    } else if !(r.axis.is_finite() && (r.axis.length() - 1.0).abs() < 1e-3 && r.axis.dot(r.normal).abs() < 1e-3) {
        Some("axis not a unit vector in the record's tangent plane")
    } else if !(r.radii[0] > 0.0 && r.radii[0] <= r.radii[1] && r.radii[1] <= extent) {
        Some("radii not positive, not in order or beyond the scene's extent")
    } else if !(r.irradiance.is_finite() && r.irradiance.min_element() >= 0.0 && r.irradiance.max_element() <= 1e20) {
        Some("irradiance negative, not finite or over 1e20 W/m2")
    } else if r.level == 0 || r.level as u32 > bounces {
        Some("bounce level 0 or beyond the cache's bounces")
    } else {
        None
    }
}

pub fn save(cache: &IrradianceCache, path: &Path) -> Result<()> {
    // Temporary file, then rename: an interrupted save leaves the old cache or none (issue 18).
    crate::atomic::write(path, &to_bytes(cache))
}

pub fn load(path: &Path, fingerprint: Option<u64>) -> Result<IrradianceCache> {
    let b = std::fs::read(path).map_err(|e| Error::io(format!("{}: cannot read: {e}", path.display())))?;
    from_bytes(&b, &path.display().to_string(), fingerprint)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cache() -> IrradianceCache {
        let records = (0..5)
            .map(|i| Record {
                axis: Vec3::new(0.6, 0.8, 0.0),
                radii: [0.5, 0.5 + 0.1 * i as f32],
                irradiance: Vec3::new(1.0, 2.0, i as f32),
                ..Record::isotropic(Vec3::new(i as f32, 1.0, 2.0), Vec3::Z, 1.0, 1 + (i % 2) as u8)
            })
            .collect();
        IrradianceCache::new(records, 0.15, 2, 0xfeed, Duration::from_millis(12))
    }

    #[test]
    fn round_trip_keeps_every_field() {
        let c = cache();
        let back = from_bytes(&to_bytes(&c), "t", Some(0xfeed)).unwrap();
        assert_eq!(back.records, c.records);
        assert_eq!((back.accuracy, back.bounces, back.scene_fingerprint), (0.15, 2, 0xfeed));
        assert_eq!(back.build_time, Duration::from_millis(12));
    }

    /// A version 1 file (one radius, no axis; written before the Hessian radii) reads as discs.
    #[test]
    fn version_1_files_read_as_discs() {
        let c = cache();
        let mut b = to_bytes(&c)[..HEADER].to_vec();
        b[8..12].copy_from_slice(&1u32.to_le_bytes());
        for r in &c.records {
            for x in [r.position.to_array(), r.normal.to_array()].concat() {
                b.extend_from_slice(&x.to_le_bytes());
            }
            b.extend_from_slice(&0.25f32.to_le_bytes());
            for x in r.irradiance.to_array() {
                b.extend_from_slice(&x.to_le_bytes());
            }
            b.extend_from_slice(&(r.level as u32).to_le_bytes());
        }
        let crc = crc32fast::hash(&b);
        b.extend_from_slice(&crc.to_le_bytes());
        let back = from_bytes(&b, "v1", Some(0xfeed)).unwrap();
        for (x, r) in back.records.iter().zip(&c.records) {
            assert_eq!((x.position, x.normal, x.irradiance, x.level), (r.position, r.normal, r.irradiance, r.level));
            assert_eq!(x.radii, [0.25, 0.25]);
            assert!(x.axis.dot(x.normal).abs() < 1e-6 && (x.axis.length() - 1.0).abs() < 1e-6);
        }
        let mut v3 = b.clone();
        v3[8..12].copy_from_slice(&3u32.to_le_bytes());
        assert!(from_bytes(&v3, "v3", None).unwrap_err().message.contains("version 3"));
    }

    #[test]
    fn damaged_files_are_refused_with_a_reason() {
        let b = to_bytes(&cache());
        for cut in [0, 7, 20, HEADER + 3, b.len() - 1] {
            let e = from_bytes(&b[..cut], "t.cache", None).unwrap_err();
            assert_eq!(e.kind, ErrorKind::Parse, "cut {cut}: {}", e.message);
            assert!(e.message.starts_with("t.cache: "), "{}", e.message);
        }
        assert!(from_bytes(&b[..b.len() - 1], "t", None).unwrap_err().message.contains("truncated"));
        let mut flipped = b.clone();
        flipped[HEADER + 5] ^= 1;
        assert!(from_bytes(&flipped, "t", None).unwrap_err().message.contains("checksum"));
        let e = from_bytes(&b, "t", Some(1)).unwrap_err();
        assert_eq!(e.kind, ErrorKind::SceneMismatch);
        assert!(e.message.contains("another scene"), "{}", e.message);
    }
}
