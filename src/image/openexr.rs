//! OpenEXR pictures through the `exr` crate: float RGB in, float RGB out.
//!
//! Solstice writes absolute radiance (W/sr/m², the value RADIANCE's pixels hold after
//! dividing by `EXPOSURE`) as 32-bit float R, G, B with lossless ZIP compression, and
//! keeps the RADIANCE view in a string attribute `radianceView` so that glare can be
//! evaluated from the file alone. Reading accepts half or float R, G, B channels (or a
//! lone Y channel) of the first layer; a `radianceView` attribute becomes the
//! picture's view.

use super::rgbe::{MAX_DIM, MAX_PIXELS, Picture};
use crate::error::{Error, Result};
use exr::prelude::*;
use std::io::Cursor;

/// Name of the layer attribute that carries the RADIANCE view options.
pub const VIEW_ATTRIBUTE: &str = "radianceView";

/// Encode a picture (values divided by its exposure) as OpenEXR bytes.
pub fn write(pic: &Picture) -> Result<Vec<u8>> {
    check_size(pic.width, pic.height)?;
    let scale = (1.0 / pic.exposure) as f32;
    let width = pic.width;
    let mut attributes = LayerAttributes::named("rgb");
    attributes.software_name = Some(Text::from("solstice"));
    if let Some(v) = &pic.view {
        let text = Text::new_or_none(v.trim())
            .ok_or_else(|| Error::invalid("view options contain characters OpenEXR text cannot hold"))?;
        attributes.other.insert(Text::from(VIEW_ATTRIBUTE), AttributeValue::Text(text));
    }
    let layer = Layer::new(
        (pic.width, pic.height),
        attributes,
        Encoding::FAST_LOSSLESS,
        SpecificChannels::rgb(|p: Vec2<usize>| {
            let c = pic.pixels[p.y() * width + p.x()];
            (c[0] * scale, c[1] * scale, c[2] * scale)
        }),
    );
    let mut out = Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| Error::io(format!("cannot encode OpenEXR: {e}")))?;
    Ok(out.into_inner())
}

/// Write a picture as an OpenEXR file.
pub fn write_file(path: &str, pic: &Picture) -> Result<()> {
    let bytes = write(pic).map_err(|e| e.at(path))?;
    crate::atomic::write(path, &bytes)
}

fn check_size(w: usize, h: usize) -> Result<()> {
    if w == 0 || h == 0 || w > MAX_DIM || h > MAX_DIM || w * h > MAX_PIXELS {
        return Err(Error::invalid(format!(
            "picture size {w}×{h} is outside 1…{MAX_DIM} per side and {MAX_PIXELS} pixels"
        )));
    }
    Ok(())
}

/// Pixels collected while reading: size and row-major RGB from the top.
struct Collected {
    width: usize,
    pixels: Vec<[f32; 3]>,
}

fn create<T>(res: Vec2<usize>, _: &T) -> Collected {
    Collected { width: res.width(), pixels: vec![[0.0; 3]; res.area()] }
}

/// Decode OpenEXR bytes into a picture (exposure 1; the view from `radianceView`).
pub fn read(bytes: &[u8]) -> Result<Picture> {
    // The decoder is a third-party crate reading untrusted bytes: a panic in it must become
    // an error, never cross into a host application.
    std::panic::catch_unwind(|| read_unguarded(bytes))
        .unwrap_or_else(|_| Err(Error::parse("corrupt OpenEXR file (the decoder failed)")))
}

fn read_unguarded(bytes: &[u8]) -> Result<Picture> {
    // Check the declared size before the crate allocates the pixels.
    let meta = MetaData::read_from_buffered(Cursor::new(bytes), false)
        .map_err(|e| Error::parse(format!("not a readable OpenEXR file: {e}")))?;
    let header = meta.headers.first().ok_or_else(|| Error::parse("OpenEXR file has no layers"))?;
    let size = header.layer_size;
    check_size(size.width(), size.height()).map_err(|e| Error::parse(e.message))?;
    let has = |name: &str| header.channels.list.iter().any(|c| c.name.eq(name));
    let luminance_only = !has("R") && has("Y");

    let decode_error =
        |e: exr::error::Error| Error::parse(format!("cannot decode OpenEXR (R, G, B or Y channels expected): {e}"));
    let view_of = |attrs: &LayerAttributes| match attrs.other.get(&Text::from(VIEW_ATTRIBUTE)) {
        Some(AttributeValue::Text(t)) => Some(t.to_string()),
        _ => None,
    };
    let (size, pixels, view) = if luminance_only {
        let image = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .specific_channels()
            .required("Y")
            .collect_pixels(create, |c: &mut Collected, p: Vec2<usize>, (y,): (f32,)| {
                c.pixels[p.y() * c.width + p.x()] = [y; 3];
            })
            .first_valid_layer()
            .all_attributes()
            .non_parallel()
            .from_buffered(Cursor::new(bytes))
            .map_err(decode_error)?;
        let layer = image.layer_data;
        (layer.size, layer.channel_data.pixels.pixels, view_of(&layer.attributes))
    } else {
        let image = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .rgb_channels(create, |c: &mut Collected, p: Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                c.pixels[p.y() * c.width + p.x()] = [r, g, b];
            })
            .first_valid_layer()
            .all_attributes()
            .non_parallel()
            .from_buffered(Cursor::new(bytes))
            .map_err(decode_error)?;
        let layer = image.layer_data;
        (layer.size, layer.channel_data.pixels.pixels, view_of(&layer.attributes))
    };
    Ok(Picture {
        width: size.width(),
        height: size.height(),
        pixels,
        exposure: 1.0,
        view,
        header: Vec::new(),
        format: super::rgbe::Format::Rgbe,
    })
}

/// Read an OpenEXR file.
pub fn read_file(path: &str) -> Result<Picture> {
    let b = std::fs::read(path).map_err(|e| Error::io(format!("cannot read picture '{path}': {e}")))?;
    read(&b).map_err(|e| e.at(path))
}

/// Whether bytes start with the OpenEXR magic number.
pub fn is_exr(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let mut pic = Picture::new(37, 5);
        for (k, p) in pic.pixels.iter_mut().enumerate() {
            *p = [k as f32 * 0.37, 1e-7 * k as f32, 3.0e9 / (1.0 + k as f32)];
        }
        pic.view = Some("-vta -vp 1 2 3 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180".into());
        let back = read(&write(&pic).unwrap()).unwrap();
        assert_eq!(back.width, 37);
        assert_eq!(back.height, 5);
        assert_eq!(back.pixels, pic.pixels);
        assert_eq!(back.view, pic.view);
    }

    #[test]
    fn exposure_is_divided_out() {
        let mut pic = Picture::new(2, 2);
        pic.pixels = vec![[2.0; 3]; 4];
        pic.exposure = 2.0;
        let back = read(&write(&pic).unwrap()).unwrap();
        assert_eq!(back.pixels, vec![[1.0; 3]; 4]);
    }

    #[test]
    fn truncated_file_is_an_error() {
        let pic = Picture::new(20, 20);
        let bytes = write(&pic).unwrap();
        for cut in [0, 3, 10, bytes.len() / 2, bytes.len() - 1] {
            assert!(read(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }
}
