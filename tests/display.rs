//! The viewport image of a progressive session (issue 16, "Display"): free of salt-and-pepper
//! noise within 1 s at 512² through the display filter (src/image/denoise.rs), with edges kept,
//! while the radiance, picture and glare figures stay the unfiltered mean.
//!
//! "Within 1 s" is counted in frames (no timing in tests): frame 0 (the 2×2-block preview) and
//! 2 full frames, what one second buys at 512² on the benchmark machine (BENCHMARKS.md §9).
//! The converged references are Solstice's own 256-frame images of the same views, tone-mapped
//! (tests/data/display/README.md has the commands).

use crate::session::{office, view};
use solstice::image::display::tonemap_rgba8;
use solstice::session::{Session, SessionOptions};
use std::time::Duration;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/display/");

/// Displayed luminance of RGBA8 pixels, in 8-bit levels (Rec. 709-like weights on the bytes).
fn display_luminance(rgba: &[u8]) -> Vec<f32> {
    rgba.chunks_exact(4).map(|p| 0.265 * p[0] as f32 + 0.670 * p[1] as f32 + 0.065 * p[2] as f32).collect()
}

/// A reference display image (RGBA PNG) as displayed luminance.
fn reference(name: &str) -> (usize, usize, Vec<f32>) {
    let path = format!("{DATA}{name}.png");
    let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let mut reader = png::Decoder::new(file).read_info().unwrap();
    let mut buf = vec![0u8; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba, "{path}");
    (info.width as usize, info.height as usize, display_luminance(&buf[..info.buffer_size()]))
}

/// How far each interior pixel lies from the median of its 8 neighbours (8-bit levels).
fn off_neighbours(w: usize, h: usize, img: &[f32]) -> Vec<f32> {
    let mut out = vec![0f32; w * h];
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let mut nb = [0f32; 8];
            let mut k = 0;
            for j in y - 1..=y + 1 {
                for i in x - 1..=x + 1 {
                    if (i, j) != (x, y) {
                        nb[k] = img[j * w + i];
                        k += 1;
                    }
                }
            }
            nb.sort_by(f32::total_cmp);
            out[y * w + x] = (img[y * w + x] - 0.5 * (nb[3] + nb[4])).abs();
        }
    }
    out
}

/// Salt-and-pepper: the fraction of interior pixels whose displayed luminance lies more than
/// `x` levels from the median of their 8 neighbours' where the reference's does not: an
/// isolated speck that the converged image does not have (a real detail, which the reference
/// shows too, does not count; nor does a region that is off as a whole).
fn salt_and_pepper(w: usize, h: usize, shown: &[f32], reference: &[f32], x: f32) -> f64 {
    let (a, b) = (off_neighbours(w, h, shown), off_neighbours(w, h, reference));
    let specks = a.iter().zip(&b).filter(|&(&a, &b)| a > x && b <= x).count();
    specks as f64 / ((w - 2) * (h - 2)) as f64
}

fn mean_abs(a: &[f32], b: &[f32]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs() as f64).sum::<f64>() / a.len() as f64
}

/// Pixels of a `w`×`h` mask, and the mask grown by one pixel (4-neighbours).
fn grow(w: usize, h: usize, mask: &[bool]) -> Vec<bool> {
    let mut out = mask.to_vec();
    for y in 0..h {
        for x in 0..w {
            if mask[y * w + x] {
                if x > 0 {
                    out[y * w + x - 1] = true;
                }
                if x + 1 < w {
                    out[y * w + x + 1] = true;
                }
                if y > 0 {
                    out[(y - 1) * w + x] = true;
                }
                if y + 1 < h {
                    out[(y + 1) * w + x] = true;
                }
            }
        }
    }
    out
}

/// A bright region's boundary in the display: the bright region is where the reference shows
/// 250 levels or more inside `rows`×`cols`; its inner ring is its pixels next to the rest, its
/// outer ring the pixels next to it that the reference shows under 235. Returns the rings.
fn boundary_rings(
    w: usize,
    h: usize,
    reference: &[f32],
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> (Vec<usize>, Vec<usize>) {
    let inside = |i: usize| rows.contains(&(i / w)) && cols.contains(&(i % w));
    let bright: Vec<bool> = (0..w * h).map(|i| inside(i) && reference[i] >= 250.0).collect();
    let dark: Vec<bool> = bright.iter().map(|b| !b).collect();
    let (grown, dark_grown) = (grow(w, h, &bright), grow(w, h, &dark));
    let inner = (0..w * h).filter(|&i| bright[i] && dark_grown[i]).collect();
    let outer = (0..w * h).filter(|&i| inside(i) && grown[i] && !bright[i] && reference[i] < 235.0).collect();
    (inner, outer)
}

fn mean_at(img: &[f32], at: &[usize]) -> f64 {
    at.iter().map(|&i| img[i] as f64).sum::<f64>() / at.len() as f64
}

/// The display criterion on the sample office's two glare views at 512²: after frame 0
/// and 2 full frames (1 s on the benchmark machine), the displayed image has almost no
/// salt-and-pepper pixels (the raw mean has them everywhere), is closer to the converged image
/// as a whole, and keeps its bright edges: the sunlit view's sun patch on the floor and the
/// fisheye view's window keep at least half of the reference's step across their boundary (an
/// edge-blind blur of the same reach keeps 5 %) and their outer ring is no further from the
/// reference than the raw image's.
#[test]
fn display_is_free_of_salt_and_pepper_within_one_second() {
    // (name, sky, view, the bright region's rows and columns)
    let cases = [
        ("sunlit", "sky_clear.rad", "sunlit.vf", 224..248, 195..300),
        ("fisheye", "sky_overcast.rad", "fisheye.vf", 0..512, 0..512),
    ];
    for (name, sky, vf, rows, cols) in cases {
        let (w, h, reference) = reference(name);
        let opts = SessionOptions { seed: 7, ..SessionOptions::default() };
        assert!(opts.display_filter, "the display filter is on by default");
        let s = Session::new(office(sky), view(vf), opts).unwrap();
        for _ in 0..3 {
            s.step(Duration::ZERO).unwrap();
        }
        assert_eq!(s.info().frames_total, 3);
        let (sw, sh, rgb) = s.radiance().unwrap();
        assert_eq!((sw, sh), (w, h));
        let raw = display_luminance(&tonemap_rgba8(&rgb));
        let t = std::time::Instant::now();
        let (_, _, rgba) = s.rgba8(false).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let shown = display_luminance(&rgba);

        let x = 24.0;
        let (sp_raw, sp_shown) =
            (salt_and_pepper(w, h, &raw, &reference, x), salt_and_pepper(w, h, &shown, &reference, x));
        let (mae_raw, mae_shown) = (mean_abs(&raw, &reference), mean_abs(&shown, &reference));
        let (inner, outer) = boundary_rings(w, h, &reference, rows, cols);
        let step = |img: &[f32]| mean_at(img, &inner) - mean_at(img, &outer);
        let ring_err =
            |img: &[f32]| outer.iter().map(|&i| (img[i] - reference[i]).abs() as f64).sum::<f64>() / outer.len() as f64;
        eprintln!(
            "{name}: salt-and-pepper (> {x} levels) raw {:.2} %, filtered {:.3} %; mean |error| raw {mae_raw:.1}, \
             filtered {mae_shown:.1} levels; boundary ({} + {} px) step reference {:.1}, raw {:.1}, filtered {:.1}, \
             outer-ring |error| raw {:.1}, filtered {:.1}; rgba8 {ms:.0} ms",
            100.0 * sp_raw,
            100.0 * sp_shown,
            inner.len(),
            outer.len(),
            step(&reference),
            step(&raw),
            step(&shown),
            ring_err(&raw),
            ring_err(&shown),
        );
        assert!(sp_raw > 0.25, "{name}: the raw display has {sp_raw} salt-and-pepper: the test would not see a change");
        // Under 1 %: 0.03 % (sunlit) and 0.58 % (fisheye) with the bound that keeps certain
        // regions unfiltered (denoise::CHANGE_SE); 0.26 % on fisheye before that bound.
        assert!(sp_shown < 0.01, "{name}: filtered display has {sp_shown} salt-and-pepper pixels");
        assert!(mae_shown < 0.5 * mae_raw, "{name}: mean |error| {mae_shown} filtered vs {mae_raw} raw");
        assert!(inner.len() > 100 && outer.len() > 100, "{name}: the bright region's boundary is missing");
        assert!(step(&shown) > 0.5 * step(&reference), "{name}: the boundary is smeared");
        assert!(ring_err(&shown) <= ring_err(&raw), "{name}: light bleeds across the boundary");
    }
}

fn small_session(display_filter: bool) -> Session {
    let opts = SessionOptions { width: 64, height: 64, seed: 3, display_filter, ..SessionOptions::default() };
    Session::new(office("sky_clear.rad"), view("sunlit.vf"), opts).unwrap()
}

/// The filter changes only what `rgba8` shows: the radiance, picture and glare figures of a
/// session with it are those of the same session without it, before and after a display
/// read; frame 0's preview (no variance) is shown as is; with the filter off `rgba8` maps the
/// radiance as it is.
#[test]
fn display_filter_leaves_radiance_picture_and_glare_alone() {
    let (on, off) = (small_session(true), small_session(false));
    for frame in 0..3 {
        on.step(Duration::ZERO).unwrap();
        off.step(Duration::ZERO).unwrap();
        let before = on.radiance().unwrap();
        let shown = on.rgba8(false).unwrap();
        let false_colour = on.rgba8(true).unwrap();
        assert_eq!(on.radiance().unwrap(), before, "frame {frame}: rgba8 changed the radiance");
        assert_eq!(before, off.radiance().unwrap(), "frame {frame}");
        assert_eq!(on.picture().unwrap().pixels, off.picture().unwrap().pixels, "frame {frame}");
        assert_eq!(on.glare().unwrap(), off.glare().unwrap(), "frame {frame}");
        let plain = off.rgba8(false).unwrap();
        assert_eq!(plain.2, tonemap_rgba8(&off.radiance().unwrap().2), "frame {frame}: filter off maps the radiance");
        if frame == 0 {
            assert_eq!(shown, plain, "frame 0's preview is shown as is");
            assert_eq!(false_colour, off.rgba8(true).unwrap());
        } else {
            assert_ne!(shown.2, plain.2, "frame {frame}: the filter did nothing");
            assert_ne!(false_colour.2, off.rgba8(true).unwrap().2, "frame {frame}: false colour is not filtered");
        }
    }
}

/// The filter fades out as the image converges: its change to the display (mean |filtered −
/// unfiltered| in 8-bit levels) shrinks frame after frame, several times from 2 to 256 full
/// frames (standard error down √128 ≈ 11×; edges of a contrast near σ_L standard errors are
/// smoothed until the error drops below them, so the change falls slower than the error).
#[test]
fn display_filter_fades_as_the_image_converges() {
    let s = small_session(true);
    let change = |s: &Session| {
        let raw = display_luminance(&tonemap_rgba8(&s.radiance().unwrap().2));
        mean_abs(&display_luminance(&s.rgba8(false).unwrap().2), &raw)
    };
    let mut changes = Vec::new();
    for frames in [2u32, 16, 64, 256] {
        while s.info().frames_total < frames + 1 {
            s.step(Duration::ZERO).unwrap();
        }
        changes.push(change(&s));
    }
    eprintln!("display change by the filter after 2, 16, 64, 256 frames: {changes:.2?} levels");
    assert!(changes[0] > 2.0, "the filter changes an early display by {} levels", changes[0]);
    assert!(changes.windows(2).all(|c| c[1] < c[0]), "the filter's change does not shrink: {changes:?}");
    assert!(changes[3] < changes[0] / 3.0, "the filter's change does not fade: {changes:?}");
}
