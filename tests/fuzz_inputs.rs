//! Mutation fuzzing of the picture and view parsers, deterministic and brief (the same
//! seeded mutations every run): readers must return an error or a picture, never panic,
//! never allocate beyond their stated limits, and never yield non-finite view values.
//! Longer runs: `SOLSTICE_FUZZ_ITERS=1000000 cargo test --release --test integration fuzz_inputs::`.

use solstice::image::{Picture, View, openexr, rgbe};

/// A small xorshift generator: the mutations are reproducible from the seed.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn iterations() -> usize {
    std::env::var("SOLSTICE_FUZZ_ITERS").ok().and_then(|v| v.parse().ok()).unwrap_or(30000)
}

/// Tokens that parsers treat specially, spliced in by the mutator.
const DICTIONARY: &[&[u8]] = &[
    b"\n", b"\n\n", b"-Y ", b"+X ", b"-X ", b"+Y ", b"FORMAT=32-bit_rle_xyze\n", b"EXPOSURE=0\n",
    b"EXPOSURE=-1\n", b"EXPOSURE=nan\n", b"VIEW= -vta -vh 400\n", b"99999999", b"-0", b"1e308",
    b"\x02\x02", b"\x02\x02\x7f\xff", b"\x80", b"\xff", b"\x00", b"-vf", b"-vt", b"-vtq", b"nan", b"inf",
];

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        match rng.below(6) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] = rng.next() as u8;
            }
            2 => {
                let cut = rng.below(b.len() + 1);
                b.truncate(cut);
            }
            3 => {
                let i = rng.below(b.len() + 1);
                let t = DICTIONARY[rng.below(DICTIONARY.len())];
                b.splice(i..i, t.iter().copied());
            }
            4 if !b.is_empty() => {
                let i = rng.below(b.len());
                let n = rng.below(16).min(b.len() - i);
                b.drain(i..i + n);
            }
            _ if !b.is_empty() => {
                // duplicate a chunk (repeats RLE runs and header lines)
                let i = rng.below(b.len());
                let n = rng.below(64).min(b.len() - i);
                let chunk: Vec<u8> = b[i..i + n].to_vec();
                b.splice(i..i, chunk);
            }
            _ => {}
        }
    }
    b
}

fn sample_picture(w: usize, h: usize) -> Picture {
    let mut p = Picture::new(w, h);
    for (k, px) in p.pixels.iter_mut().enumerate() {
        let v = ((k * 7919) % 97) as f32 * 0.37 + if k % 13 == 0 { 1e5 } else { 0.0 };
        *px = [v, v * 0.5, v * 0.25];
    }
    p.view = Some("-vta -vp 1 2 3 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180".into());
    p
}

fn check_picture(p: &Picture) {
    assert!(p.width > 0 && p.height > 0);
    assert_eq!(p.pixels.len(), p.width * p.height);
    assert!(p.exposure.is_finite() && p.exposure > 0.0, "exposure {}", p.exposure);
}

#[test]
fn rgbe_reader_survives_mutations() {
    let seeds = [
        rgbe::write(&sample_picture(40, 6)),  // new-style RLE
        rgbe::write(&sample_picture(8, 3)),   // flat scanlines
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+Y 2 -X 3\n\x01\x01\x01\x80\x01\x01\x01\x05\x10\x20\x30\x81".to_vec(),
    ];
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut ok = 0;
    for _ in 0..iterations() {
        let seed = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed);
        if let Ok(p) = rgbe::read(&input) {
            check_picture(&p);
            ok += 1;
        }
    }
    // The mutator must leave some inputs valid, or it tests only the first line.
    assert!(ok > 0, "no mutated picture parsed");
}

#[test]
fn exr_reader_survives_mutations() {
    let seeds = [openexr::write(&sample_picture(20, 7)).unwrap(), openexr::write(&sample_picture(3, 1)).unwrap()];
    let mut rng = Rng(0x243f6a8885a308d3);
    for _ in 0..iterations() / 4 {
        let seed = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed);
        if let Ok(p) = openexr::read(&input) {
            check_picture(&p);
        }
    }
}

#[test]
fn view_parser_survives_mutations() {
    let seeds: [&[u8]; 4] = [
        b"-vta -vp 1.2 0.9 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180",
        b"rvu -vtv -vp 0.5 3.2 1.6 -vd 1.9 -1.8 -0.85 -vu 0 0 1 -vh 60 -vv 45 -vs 0.1 -vl -0.2",
        b"VIEW= -vth -vh 180 -vv 180 -vo 0.5 -va 10",
        b"-vtc -vh 360 -vv 90 -vtl -vh 10 -vv 5 -vts -vh 200",
    ];
    let mut rng = Rng(0x452821e638d01377);
    let mut ok = 0;
    for _ in 0..iterations() * 2 {
        let seed = seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed);
        let text = String::from_utf8_lossy(&input);
        if let Ok(v) = View::parse_header_line(&text) {
            let f = v.frame().expect("a view that parsed must validate");
            assert!(f.vdir.is_finite() && f.hvec.is_finite() && f.vvec.is_finite());
            // Corner and centre rays are finite or absent, never NaN.
            for (x, y) in [(0.0, 0.0), (0.5, 0.5), (1.0, 1.0), (0.0, 1.0)] {
                if let Some((o, d)) = f.ray(x, y) {
                    assert!(o.is_finite() && d.is_finite(), "{text}: ray at {x},{y}");
                }
            }
            ok += 1;
        }
        let args: Vec<String> = text.split_whitespace().map(String::from).collect();
        let _ = View::parse_args(&args);
    }
    assert!(ok > 0);
}
