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

/// The C ABI's switches (1.8): `SolSessionOptions.display_filter` (on by default, and for a
/// caller of the 72- or 80-byte struct of ABI ≤ 1.7 whatever lies past its size; 0 shows the
/// unfiltered mean, byte for byte what the flag shows) and `SOL_DISPLAY_UNFILTERED` (that one
/// read unfiltered, the next filtered again); bad values are refused naming the field.
#[test]
fn display_filter_through_the_c_abi() {
    use solstice::ffi::*;
    use std::ffi::CString;
    let office = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/office");
    let last_error = || {
        let mut buf = [0 as std::ffi::c_char; 512];
        // SAFETY: a writable buffer of that length.
        unsafe { sol_last_error(buf.as_mut_ptr(), buf.len()) };
        // SAFETY: sol_last_error NUL-terminates within the buffer.
        unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
    };
    // SAFETY: handles from the library, structs initialised by its *_default/*_init functions,
    // buffers of the sizes passed.
    unsafe {
        let mut scene = std::ptr::null_mut();
        assert_eq!(sol_scene_new(&mut scene), SOL_OK);
        for f in ["materials.rad", "office.rad", "sky_clear.rad"] {
            let path = CString::new(office.join(f).display().to_string()).unwrap();
            assert_eq!(sol_scene_load(scene, path.as_ptr()), SOL_OK, "{f}");
        }
        let vf = CString::new(std::fs::read_to_string(office.join("views/sunlit.vf")).unwrap()).unwrap();
        let mut view: SolView = std::mem::zeroed();
        assert_eq!(sol_view_parse(vf.as_ptr(), &mut view), SOL_OK, "{}", last_error());
        let mut o: SolSessionOptions = std::mem::zeroed();
        sol_session_options_default(&mut o);
        assert_eq!((o.size, o.display_filter, o.reserved_tail2), (88, 1, 0));
        (o.width, o.height, o.seed) = (32, 32, 5);
        // sol_session_options_init for an ABI 1.7 caller writes its 80 bytes, no more.
        let mut init: SolSessionOptions = std::mem::zeroed();
        init.display_filter = 0x7f7f_7f7f;
        assert_eq!(sol_session_options_init(&mut init, 80), SOL_OK);
        assert_eq!((init.size, init.display_filter), (80, 0x7f7f_7f7f));

        let n = 32 * 32 * 4;
        // A session of options `o` after frame 0 and 2 full frames.
        let new_session = |o: &SolSessionOptions| -> Result<*mut SolSession, String> {
            let mut session = std::ptr::null_mut();
            if sol_session_new(scene, &view, o, &mut session) != SOL_OK {
                return Err(last_error());
            }
            for _ in 0..3 {
                assert_eq!(sol_session_step(session, 0.0, std::ptr::null_mut()), SOL_OK, "{}", last_error());
            }
            Ok(session)
        };
        let read = |session: *mut SolSession, mode: u32| -> Result<Vec<u8>, String> {
            let mut buf = vec![0u8; n];
            match sol_session_read_rgba8(session, mode, buf.as_mut_ptr(), n) {
                SOL_OK => Ok(buf),
                _ => Err(last_error()),
            }
        };
        let on = new_session(&o).unwrap();
        let filtered = read(on, SOL_DISPLAY_TONEMAP).unwrap();
        let unfiltered = read(on, SOL_DISPLAY_TONEMAP | SOL_DISPLAY_UNFILTERED).unwrap();
        assert_ne!(filtered, unfiltered, "after 2 full frames the filter changes the display");
        assert_eq!(read(on, SOL_DISPLAY_TONEMAP).unwrap(), filtered, "the flag holds for one call only");
        let fc_filtered = read(on, SOL_DISPLAY_FALSECOLOR).unwrap();
        let fc_unfiltered = read(on, SOL_DISPLAY_FALSECOLOR | SOL_DISPLAY_UNFILTERED).unwrap();
        assert_ne!(fc_filtered, fc_unfiltered, "false colour is filtered too, and the flag applies to it");

        let off = new_session(&SolSessionOptions { display_filter: 0, ..o }).unwrap();
        assert_eq!(read(off, SOL_DISPLAY_TONEMAP).unwrap(), unfiltered, "display_filter 0: the unfiltered display");
        assert_eq!(read(off, SOL_DISPLAY_TONEMAP | SOL_DISPLAY_UNFILTERED).unwrap(), unfiltered);
        assert_eq!(read(off, SOL_DISPLAY_FALSECOLOR).unwrap(), fc_unfiltered);
        // Callers of ABI 1.6 (72 bytes) and 1.7 (80 bytes): the bytes past their size are not
        // theirs (here 0x7f...: neither 0 nor 1), and the filter is on.
        for size in [72, 80] {
            let old = SolSessionOptions {
                size,
                engine: if size == 72 { 0x7f7f_7f7f } else { 0 },
                reserved_tail: if size == 72 { 0x7f7f_7f7f } else { 0 },
                display_filter: 0x7f7f_7f7f,
                reserved_tail2: 0x7f7f_7f7f,
                ..o
            };
            let s = new_session(&old).unwrap_or_else(|e| panic!("{size}-byte caller: {e}"));
            assert_eq!(read(s, SOL_DISPLAY_TONEMAP).unwrap(), filtered, "a {size}-byte caller gets the filter on");
            sol_session_free(s);
        }

        for (bad, field) in [
            (SolSessionOptions { display_filter: 2, ..o }, "options->display_filter is 2"),
            (SolSessionOptions { reserved_tail2: 1, ..o }, "options->reserved_tail2"),
        ] {
            let err = new_session(&bad).unwrap_err();
            assert!(err.contains(field), "{err}");
        }
        for mode in [2, 0x200, SOL_DISPLAY_UNFILTERED | 2, 0x8000_0000] {
            let err = read(on, mode).unwrap_err();
            assert!(err.contains("sol_session_read_rgba8") && err.contains(&format!("'mode' is {mode}")), "{err}");
        }
        sol_session_free(on);
        sol_session_free(off);
        sol_scene_free(scene);
    }
}
