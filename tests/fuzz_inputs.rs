//! Mutation fuzzing of every reader, deterministic and brief (the same seeded mutations every run):
//! pictures (RGBE, EXR), view files, `.rad` scene text, OBJ/MTL, EPW and `.wea` weather, RADIANCE
//! matrices, sensor points, and `.rad` text through the C ABI. Readers must return an error or a
//! value, never panic, never allocate beyond their stated limits, never yield non-finite values,
//! and never take more than 1 s for 10 kB of input (`fuzz`, below, times every input and keeps a
//! watchdog for hangs). Seeds are the sample office's files and small hand-made ones.
//! Longer runs: `SOLSTICE_FUZZ_ITERS=1000000 cargo test --release --test integration fuzz_inputs::`.
//! A failing input is written to `target/fuzz-failures/` and named in the panic message.

use solstice::annual::matrix::{Matrix, MatrixFormat, ReadOptions, WriteOptions};
use solstice::image::{Picture, View, openexr, rgbe};
use solstice::scene::Scene;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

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
    b"\n",
    b"\n\n",
    b"-Y ",
    b"+X ",
    b"-X ",
    b"+Y ",
    b"FORMAT=32-bit_rle_xyze\n",
    b"EXPOSURE=0\n",
    b"EXPOSURE=-1\n",
    b"EXPOSURE=nan\n",
    b"VIEW= -vta -vh 400\n",
    b"99999999",
    b"-0",
    b"1e308",
    b"\x02\x02",
    b"\x02\x02\x7f\xff",
    b"\x80",
    b"\xff",
    b"\x00",
    b"-vf",
    b"-vt",
    b"-vtq",
    b"nan",
    b"inf",
    // scene text, OBJ/MTL, weather, matrices
    b" 0 ",
    b" 1e-300 ",
    b" -1 ",
    b" 4294967296 ",
    b"18446744073709551616",
    b"!gensky 3 21 12 +s\n",
    b"!xform -t 1 0 0 ",
    b"!xform -a 1000000 -t 1 0 0 ",
    b"!genbox m b 1 1 1\n",
    b"!genbox m b 1 1 1 | xform -rz 90 ",
    b" | xform -t 1 0 0 ",
    b"!genbox m b 1 1 1 -r .1\n",
    b"!genprism m p 3 0 0 1 0 0 1 -l 0 0 1\n",
    b"-rx 90 ",
    b"-s 0 ",
    b"-i 3 ",
    b"-e ",
    b"-n n ",
    b"void ",
    b"alias ",
    b"inherit ",
    b"sphere ",
    b"polygon ",
    b"cone ",
    b"ring ",
    b"cylinder ",
    b"source ",
    b"mirror ",
    b"glass ",
    b"antimatter ",
    b"illum ",
    b"brightfunc ",
    b"mixfunc ",
    b"trans ",
    b"plastic ",
    b"light ",
    b"glow ",
    b"v 0 0 0\n",
    b"f 1 2 3\n",
    b"f -1 -2 -3\n",
    b"f 1/1/1 2/2/2 3/3/3\n",
    b"f 0 0 0\n",
    b"vt 0 0\n",
    b"vn 0 0 1\n",
    b"usemtl a\n",
    b"mtllib office.mtl\n",
    b"newmtl a\n",
    b"Kd 1 1 1\n",
    b"d 0.5\n",
    b"Tr x\n",
    b"o x\n",
    b"g x\n",
    b",",
    b",,",
    b"9999",
    b"-9999",
    b"NROWS=",
    b"NCOLS=",
    b"NCOMP=",
    b"FORMAT=float\n",
    b"FORMAT=double\n",
    b"FORMAT=ascii\n",
    b"BigEndian=1\n",
    b"\t",
    b"\r\n",
    b"#",
    b"\xef\xbb\xbf",
    b"2/29",
    b"12/31",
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

thread_local! {
    /// Panics seen on this thread, counted by the hook that [`count_panics`] installs.
    static PANICS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Installs (once) a panic hook that counts each thread's panics before the usual report, so that
/// a panic caught inside a reader (the OBJ reader's guard around tobj, the C ABI's boundary) is
/// still a fuzz failure.
fn count_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICS.with(|c| c.set(c.get() + 1));
            previous(info)
        }));
    });
}

/// Runs `check` on `iters` mutations of the seeds. A panic or an input that takes more than 1 s per
/// 10 kB (at least 1 s) fails the test and names the input, saved under `target/fuzz-failures/`; a
/// watchdog aborts the process with the same report if one input runs for over 20 s (a hang).
/// Returns how many inputs `check` accepted.
fn fuzz(name: &str, seeds: &[Vec<u8>], rng_seed: u64, iters: usize, mut check: impl FnMut(&[u8]) -> bool) -> usize {
    struct Current {
        input: Vec<u8>,
        since: Option<Instant>,
        done: bool,
    }
    let current = Arc::new(Mutex::new(Current { input: Vec::new(), since: None, done: false }));
    let watchdog = {
        let current = Arc::clone(&current);
        let name = name.to_string();
        std::thread::spawn(move || {
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let c = current.lock().unwrap();
                if c.done {
                    return;
                }
                if c.since.is_some_and(|t| t.elapsed() > Duration::from_secs(20)) {
                    let path = save_failure(&name, "hang", &c.input);
                    eprintln!("fuzz {name}: an input ran for over 20 s (hang), saved as {}", path.display());
                    std::process::abort();
                }
            }
        })
    };
    count_panics();
    let mut rng = Rng(rng_seed);
    let mut ok = 0;
    for _ in 0..iters {
        let seed = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, seed);
        {
            let mut c = current.lock().unwrap();
            c.input.clear();
            c.input.extend_from_slice(&input);
            c.since = Some(Instant::now());
        }
        let panics = PANICS.with(|c| c.get());
        let start = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| check(&input)));
        let took = start.elapsed();
        if result.is_ok() && PANICS.with(|c| c.get()) != panics {
            current.lock().unwrap().done = true;
            let path = save_failure(name, "caught-panic", &input);
            panic!(
                "fuzz {name}: a panic inside the reader was caught, input saved as {}: {:?}",
                path.display(),
                escaped(&input)
            );
        }
        current.lock().unwrap().since = None;
        match result {
            Ok(accepted) => ok += accepted as usize,
            Err(payload) => {
                current.lock().unwrap().done = true;
                let msg = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                let path = save_failure(name, "panic", &input);
                panic!("fuzz {name}: panic '{msg}' on input saved as {}: {:?}", path.display(), escaped(&input));
            }
        }
        let allowed = Duration::from_secs_f64((input.len() as f64 / 10_000.0).max(1.0));
        if took > allowed {
            current.lock().unwrap().done = true;
            let path = save_failure(name, "slow", &input);
            panic!(
                "fuzz {name}: {took:?} for {} bytes, saved as {}: {:?}",
                input.len(),
                path.display(),
                escaped(&input)
            );
        }
    }
    current.lock().unwrap().done = true;
    watchdog.join().unwrap();
    ok
}

fn escaped(input: &[u8]) -> String {
    let s: String = input.iter().take(2000).flat_map(|&b| std::ascii::escape_default(b)).map(char::from).collect();
    if input.len() > 2000 { format!("{s}…") } else { s }
}

fn save_failure(name: &str, what: &str, input: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let hash = input.iter().fold(0xcbf29ce484222325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3));
    let path = dir.join(format!("{name}-{what}-{hash:016x}"));
    let _ = std::fs::write(&path, input);
    path
}

fn sample(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("samples/office").join(name)).unwrap()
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
        rgbe::write(&sample_picture(40, 6)), // new-style RLE
        rgbe::write(&sample_picture(8, 3)),  // flat scanlines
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

/// Coordinates finite in f64 but beyond single precision (1e308) are refused, not stored as
/// infinite vertices (found by the fuzzer).
#[test]
fn coordinates_beyond_f32_are_an_error() {
    for text in [
        "void plastic w 0 0 5 .5 .5 .5 0 0\nw polygon f 0 0 9 0 0 0 1e308 0 0 0 1 0\n",
        "void plastic w 0 0 5 .5 .5 .5 0 0\nw cone c 0 0 8 1e308 0 0 0 0 1 1 .5\n",
    ] {
        let mut scene = Scene::new();
        let e = solstice::scene::rad::load_rad_text(&mut scene, text, "big.rad").unwrap_err();
        assert!(e.message.contains("big.rad:2") && e.message.contains("1e7"), "{}", e.message);
    }
}

/// Arrays of rounded boxes whose spheres and cylinders the reader cannot tessellate are refused
/// while they are generated (found by the 10⁶-iteration fuzz: they were refused only after 16 s,
/// xform's `-i` products for copy i taking i matrix products, and every copy's text generated).
/// The message is the expander's, given while the copies are generated (the reader's own
/// refusal, after all of them, names the total: "would make 21120000 triangles").
#[test]
fn arrays_of_curved_surfaces_are_refused_while_generated() {
    for n in [29_999, 99_992] {
        let text = format!(
            "void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -r .1 | xform -n p -rz 30 | xform -a {n} -t 2 0 0\n\
             !genprism w p 3 0 0 1 0 0 1 -l 0 0 2 | xform -mx\n"
        );
        let mut scene = Scene::new();
        let e = solstice::scene::rad::load_rad_text(&mut scene, &text, "array.rad").unwrap_err();
        assert!(
            e.message.contains("array.rad:2")
                && e.message.contains(
                    "commands generate spheres, cones, cylinders and rings that would make more than 4000000 triangles"
                ),
            "{}",
            e.message
        );
    }
}

/// 920 rounded boxes, 230 of them at each place (found slow by the fuzz: PLOC paired coincident
/// boxes one per pass): they load, with their curved surfaces within the triangle budget.
#[test]
fn coincident_array_copies_load() {
    let text = "void plastic w 0 0 5 .5 .5 .5 0 0\n\
        !genbox w b 1 2 3 -r .1 | xform -n p -rz 30 | xform -a 2 -t 2 0 0| xform -n p -rz 30 | xform -a 230 | xform -a 2 -t 2 0 0\n\
        !genprism w p 3 0 0 1 0 0 1 -l 0 0 2 | xform -mx\n";
    let mut scene = Scene::new();
    solstice::scene::rad::load_rad_text(&mut scene, text, "copies.rad").unwrap();
    let triangles: usize = scene.meshes.iter().map(|m| m.triangles.len()).sum();
    assert!((700_000..=1_100_000).contains(&triangles), "{triangles} triangles");
}

/// A huge declared argument count ends in a parse error, not in an allocation that aborts the
/// process (found by the fuzzer through sol_material_define).
#[test]
fn huge_argument_count_is_an_error() {
    for text in [
        "void plastic p 0 0 103079215104 .5",
        "void plastic p 103079215104 a b",
        "void plastic p 0 0 18446744073709551615",
    ] {
        let mut scene = Scene::new();
        assert!(solstice::scene::rad::load_rad_text(&mut scene, text, "huge.rad").is_err(), "{text}");
    }
}

#[test]
fn rad_reader_survives_mutations() {
    let seeds = rad_seeds();
    let ok = fuzz("rad", &seeds, 0x13198a2e03707344, iterations(), |input| {
        let text = String::from_utf8_lossy(input);
        let mut scene = Scene::new();
        let accepted = solstice::scene::rad::load_rad_text(&mut scene, &text, "fuzz.rad").is_ok();
        if accepted {
            check_scene(&scene);
        }
        accepted
    });
    assert!(ok > 0, "no mutated scene loaded");
}

fn rad_seeds() -> Vec<Vec<u8>> {
    vec![
        b"void brightfunc r 2 if(Dz-.75,1,.5+.5*cos(40*(acos(Dz)-acos(.75)))) . 0 0\nr light l 0 0 3 1 1 1\n\
          l sphere s 0 0 4 0 0 0 1\nvoid colorfunc c 6 Dx*A1 Dy+Px sq(Dz) . -rz 30 -s 2 0 2 1 2\n\
          c plastic p 0 0 5 .5 .5 .5 0 0\np polygon f 0 0 12 0 0 0 1 0 0 1 1 0 0 1 0\n"
            .to_vec(),
        sample("office.rad"),
        sample("materials.rad"),
        sample("blinds.rad"),
        sample("sky_clear.rad"),
        sample("sky_overcast.rad"),
        sample("sky_uniform.rad"),
        [sample("materials.rad"), sample("office.rad")].concat(),
        b"void plastic w 0 0 5 .5 .5 .5 0 0\nw polygon f 0 0 12 0 0 0 1 0 0 1 1 0 0 1 0\nw sphere s 0 0 4 0 0 0 1\n\
          w cone c 0 0 8 0 0 0 0 0 1 1 .5\nw ring r 0 0 8 0 0 0 0 0 1 0 1\nw cylinder y 0 0 7 0 0 0 0 0 1 .2\n\
          void glass g 0 0 3 .9 .9 .9\nvoid mirror m 0 0 3 .9 .9 .9\nvoid alias a w\na polygon p 0 0 9 0 0 0 1 0 0 0 1 0\n"
            .to_vec(),
        b"void glass g 0 0 3 .9 .9 .9\nvoid illum i 1 g 0 3 20 20 20\ni polygon w 0 0 12 1 0 2 3 0 2 3 0 1 1 0 1\n\
          void illum v 0 0 3 5 5 5\nv sphere s 0 0 4 0 2 1 .2\nv ring r 0 0 8 0 2 2 0 0 -1 0 .3\n"
            .to_vec(),
        b"void brightfunc b 2 skybright skybright.cal 0 0\nb glow g 0 0 4 1 1 1 0\ng source s 0 0 4 0 0 1 180\n\
          void light sun 0 0 3 1e6 1e6 1e6\nsun source sol 0 0 4 .3 .3 .9 .53\n"
            .to_vec(),
        b"!gensky 3 21 12 +s -a 36.1 -o 79.95 -m 75\nskyfunc glow sky 0 0 4 1 1 1 0\nsky source s 0 0 4 0 0 1 180\n"
            .to_vec(),
        b"void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w box 1 2 3\n!genbox w box2 1 1 1 -r .2\n\
          !xform -n a -t 1 0 0 -rz 30 -s 2 -a 3 -t 0 2 0 -e -c void plastic q 0 0 5 .1 .1 .1 0 0\n"
            .to_vec(),
        b"void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -r .1 | xform -n p -rz 30 | xform -a 2 -t 2 0 0\n\
          !genprism w p 3 0 0 1 0 0 1 -l 0 0 2 | xform -mx\n"
            .to_vec(),
    ]
}

/// `.cal` text: whatever parses, links and evaluates gives a finite value or a fault, and every
/// definition is tried (variables as themselves, functions with arguments 0.5).
#[test]
fn cal_reader_survives_mutations() {
    use solstice::cal::{CalFile, Frame, Program, Root};
    let seeds = vec![
        solstice::cal::library::STANDARD_CAL.as_bytes().to_vec(),
        solstice::cal::library::ILLUM_CAL.as_bytes().to_vec(),
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cal/lamp.cal")).unwrap(),
        b"{ a {nested} comment }\nf(x, y) : x^2 - -y/3e-2;\ng = select(A1, Dx, Dy, Dz) + if(Dz - .5, f(Dx, 2), arg(0));\n\
          fact(n) = if(n - 1.5, n*fact(n - 1), 1);\nh = fact(A2) + max(1, 2, 3) + Atan2(Py, Px) * PI;\n"
            .to_vec(),
    ];
    let channels = Frame::IDENTITY.channels([0.0, 0.6, 0.8], [0.0, 0.0, 1.0], [1.0, 2.0, 3.0], 5.0);
    let ok = fuzz("cal", &seeds, 0x5be0cd19137e2179, iterations(), |input| {
        let text = String::from_utf8_lossy(input);
        let Ok(file) = CalFile::parse(&text, "fuzz.cal") else { return false };
        let names: Vec<(String, usize)> = file.names().map(|n| (n.to_string(), file.params(n).unwrap_or(0))).collect();
        for (name, n) in names.iter().take(20) {
            let root = Root::call(name, *n, "fuzz root");
            if let Ok(prog) = Program::link(Some(&file), &[root], &[1.0, 2.0, 3.0], Frame::IDENTITY)
                && let Ok(v) = prog.eval(0, &channels, &vec![0.5; *n])
            {
                assert!(v.is_finite(), "{name} evaluated to {v}");
            }
        }
        true
    });
    assert!(ok > 0, "no mutated .cal text parsed");
}

/// RADIANCE data files: whatever parses interpolates without panicking, inside and outside.
#[test]
fn data_reader_survives_mutations() {
    use solstice::cal::DataArray;
    let seeds = vec![
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cal/lamp.dat")).unwrap(),
        b"1\n0 2 3\n1 3 7\n".to_vec(),
        b"3\n1 0 2\n0 0 3 0 1 4\n-1 1 2\n1 2 3 4 5 6 7 8 9 10 11 12\n".to_vec(),
    ];
    let ok = fuzz("data", &seeds, 0x1f83d9abfb41bd6b, iterations(), |input| {
        let text = String::from_utf8_lossy(input);
        let Ok(d) = DataArray::parse(&text, "fuzz.dat") else { return false };
        for x in [-1e300, -3.0, 0.0, 0.37, 1.0, 2.5, 1e300] {
            let pt = vec![x; d.dimensions()];
            let _ = d.value(&pt);
        }
        true
    });
    assert!(ok > 0, "no mutated data file parsed");
}

/// What an accepted scene must satisfy: finite geometry, triangles indexing their own vertices.
fn check_scene(scene: &Scene) {
    for mesh in &scene.meshes {
        for i in 0..mesh.positions.len() {
            assert!(mesh.world_vertex(i).is_finite(), "non-finite vertex in {}", mesh.name);
        }
        assert!(mesh.triangles.iter().flatten().all(|&v| (v as usize) < mesh.positions.len()), "{}", mesh.name);
    }
}

#[test]
fn obj_and_mtl_readers_survive_mutations() {
    let obj_seeds = [
        sample("office.obj"),
        b"mtllib m.mtl\no tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvt 0 0\nusemtl a\nf 1 2 3\nf 2/1/1 4/1/1 3/1/1\n\
          usemtl glass\nf -1 -2 -3\no quad\nusemtl b\nf 1 2 4 3\n"
            .to_vec(),
    ];
    let mtl_seeds = vec![
        sample("office.mtl"),
        b"newmtl a\nKd 0.5 0.5 0.5\nnewmtl glass\nKd 1 1 1\nd 0.2\nnewmtl b\nKd .1 .2 .3\nTr 0.5\nillum 2\n".to_vec(),
    ];
    // Half the inputs mutate the OBJ with a fixed .mtl, half the .mtl with a fixed OBJ.
    let materials = sample("materials.rad");
    let mut which = Rng(0x3f84d5b5b5470917);
    let mut pick = 0usize;
    let both: Vec<Vec<u8>> = obj_seeds.iter().chain(&mtl_seeds).cloned().collect();
    let ok = fuzz("obj", &both, 0xa4093822299f31d0, iterations(), |input| {
        pick += 1;
        let mutate_mtl = which.below(2) == 1;
        let (obj, mtl): (Vec<u8>, Vec<u8>) = if mutate_mtl {
            (obj_seeds[pick % 2].clone(), input.to_vec())
        } else {
            (input.to_vec(), mtl_seeds[pick % 2].clone())
        };
        let mut scene = Scene::new();
        if pick.is_multiple_of(3) {
            // usemtl names resolved against RADIANCE materials loaded first (the obj2rad convention)
            solstice::scene::rad::load_rad_text(&mut scene, &String::from_utf8_lossy(&materials), "m.rad").unwrap();
        }
        let text = String::from_utf8_lossy(&obj);
        let mtl = String::from_utf8_lossy(&mtl).into_owned();
        let accepted = solstice::scene::obj::load_obj_text(&mut scene, &text, "fuzz.obj", &|_| Ok(mtl.clone())).is_ok();
        if accepted {
            check_scene(&scene);
        }
        accepted
    });
    assert!(ok > 0, "no mutated OBJ loaded");
}

/// The sample EPW cut to two days (a seed the size of a real file would make each input take ms).
fn epw_seed() -> Vec<u8> {
    let text = String::from_utf8(sample("weather/USA_NC_Greensboro.723170_TMY3.epw")).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().take(8 + 48).enumerate() {
        let line = if i == 7 { "DATA PERIODS,1,1,Data,Sunday,1/1,1/2" } else { line };
        out.push_str(line);
        out.push('\n');
    }
    out.into_bytes()
}

fn wea_seed() -> Vec<u8> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/weather/greensboro.wea"))
        .unwrap();
    text.lines().take(6 + 60).flat_map(|l| [l, "\n"]).collect::<String>().into_bytes()
}

#[test]
fn weather_readers_survive_mutations() {
    let epw = epw_seed();
    let wea = wea_seed();
    assert!(solstice::weather::WeatherData::parse(std::str::from_utf8(&epw).unwrap(), "seed.epw").is_ok());
    assert!(solstice::weather::WeatherData::parse(std::str::from_utf8(&wea).unwrap(), "seed.wea").is_ok());
    let seeds = vec![
        epw,
        wea,
        b"place x\nlatitude 40\nlongitude -10\ntime_zone -15\nsite_elevation 0\nweather_data_file_units 1\n\
          2 29 12.5 800 100\n12 31 23.5 0 0\n"
            .to_vec(),
    ];
    let ok = fuzz("weather", &seeds, 0x082efa98ec4e6c89, iterations(), |input| {
        let text = String::from_utf8_lossy(input);
        match solstice::weather::WeatherData::parse(&text, "fuzz") {
            Ok(w) => {
                assert!(w.location.latitude.is_finite() && w.location.longitude.is_finite());
                let _ = w.gendaymtx_day_numbers();
                for r in &w.records {
                    let _ = r.julian_day_utc(&w.location, 2025);
                }
                true
            }
            Err(_) => false,
        }
    });
    assert!(ok > 0, "no mutated weather file parsed");
}

#[test]
fn matrix_reader_survives_mutations() {
    let m = Matrix::from_vec(3, 4, 3, (0..36).map(|k| k as f32 * 0.25 - 2.0).collect()).unwrap();
    let grey = Matrix::from_vec(2, 3, 1, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    let mut seeds = Vec::new();
    for (mat, format) in [(&m, MatrixFormat::Ascii), (&m, MatrixFormat::Float), (&grey, MatrixFormat::Double)] {
        let mut out = Vec::new();
        mat.write(&mut out, &WriteOptions::new(format)).unwrap();
        seeds.push(out);
        let mut bare = Vec::new();
        mat.write(&mut bare, &WriteOptions { header: false, ..WriteOptions::new(format) }).unwrap();
        seeds.push(bare);
    }
    seeds.push(
        b"#?RADIANCE\ngendaymtx -m 1\nLATLONG= 36.1 79.95\nNROWS=2\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n\
                 1 2 3\t4 5 6\n\n7 8 9\t1e-3 2e3 -0\n"
            .to_vec(),
    );
    let mut k = 0usize;
    let ok = fuzz("matrix", &seeds, 0x452821e638d01377 ^ 0x77, iterations(), |input| {
        k += 1;
        let options = match k % 4 {
            0 => ReadOptions::default(),
            1 => ReadOptions { cols: Some(4), ..Default::default() },
            2 => {
                ReadOptions { cols: Some(3), ncomp: Some(1), format: Some(MatrixFormat::Double), ..Default::default() }
            }
            _ => ReadOptions { rows: Some(3), cols: Some(4), format: Some(MatrixFormat::Float), ..Default::default() },
        };
        match Matrix::parse(input, "fuzz", &options) {
            Ok(mat) => {
                let (r, c, n) = mat.shape();
                assert_eq!(mat.data().len(), r * c * n);
                assert!(r > 0 && c > 0 && (n == 1 || n == 3));
                true
            }
            Err(_) => false,
        }
    });
    assert!(ok > 0, "no mutated matrix parsed");
}

#[test]
fn points_reader_survives_mutations() {
    let seeds =
        vec![sample("grid.pts"), b"# sensors\n0 0 0 0 0 1\n\n1.5 -2 3e2\t0 0 -1  # desk\r\n1 1 1 1 1 1\n".to_vec()];
    let ok = fuzz("points", &seeds, 0xbe5466cf34e90c6c, iterations(), |input| {
        let text = String::from_utf8_lossy(input);
        match solstice::points::parse_points(&text, "fuzz.pts") {
            Ok(sensors) => {
                for s in &sensors {
                    assert!(s.position.is_finite() && s.direction.is_finite() && s.direction.length() > 0.0);
                }
                true
            }
            Err(_) => false,
        }
    });
    assert!(ok > 0, "no mutated sensor file parsed");
}

/// Scene text through the C ABI: `sol_material_define` on mutated text and `sol_scene_load` on
/// mutated files (fewer: each loads a file and builds the BVH). No call may return
/// `SOL_STATUS_PANIC`, which would mean a panic reached the boundary.
#[test]
fn c_abi_scene_text_survives_mutations() {
    use solstice::ffi::*;
    use std::ffi::CString;
    let mut scene: *mut SolScene = std::ptr::null_mut();
    // SAFETY: a valid out pointer; the scene is freed below.
    assert_eq!(unsafe { sol_scene_new(&mut scene) }, SOL_OK);
    let seeds = vec![
        b"void plastic grey 0 0 5 .5 .5 .5 0 0".to_vec(),
        b"void glass pane 0 0 3 .86 .86 .86".to_vec(),
        b"void trans t 0 0 7 .5 .5 .5 0 0 .3 .1".to_vec(),
        b"void light l 0 0 3 10 10 10".to_vec(),
        b"void metal m 0 0 5 .8 .8 .8 .9 .05".to_vec(),
        b"void mirror mi 0 0 3 .9 .9 .9".to_vec(),
    ];
    let mut id = 0u32;
    let ok = fuzz("abi-material", &seeds, 0xc0ac29b7c97c50dd, iterations(), |input| {
        let text: Vec<u8> = input.iter().copied().filter(|&b| b != 0).collect();
        let text = CString::new(text).unwrap();
        // SAFETY: a live scene, a NUL-terminated string and a writable id.
        let status = unsafe { sol_material_define(scene, text.as_ptr(), &mut id) };
        assert_ne!(status, SOL_STATUS_PANIC, "sol_material_define panicked: {:?}", text);
        status == SOL_OK
    });
    assert!(ok > 0, "no mutated material text was accepted");

    let dir = std::env::temp_dir().join(format!("solstice-fuzz-abi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("fuzz.rad");
    let path = CString::new(file.to_str().unwrap()).unwrap();
    let seeds = rad_seeds();
    fuzz("abi-scene", &seeds, 0x7ef84f78fd955cb1, iterations() / 30, |input| {
        std::fs::write(&file, input).unwrap();
        let mut s: *mut SolScene = std::ptr::null_mut();
        // SAFETY: valid pointers; the scene is freed before returning.
        unsafe {
            assert_eq!(sol_scene_new(&mut s), SOL_OK);
            let status = sol_scene_load(s, path.as_ptr());
            sol_scene_free(s);
            assert_ne!(status, SOL_STATUS_PANIC, "sol_scene_load panicked");
            status == SOL_OK
        }
    });
    let _ = std::fs::remove_dir_all(&dir);
    // SAFETY: created above, freed once.
    unsafe { sol_scene_free(scene) };
}

/// Irradiance cache files (`solstice cache build -o`, `sol_cache_load`). A mutated file almost
/// always fails the checksum, so half the inputs get their CRC re-stamped: the header and record
/// checks then see the mutation. An accepted cache must answer look-ups in a scene with finite
/// values (a huge radius or an odd normal must not break the record tree).
#[test]
fn cache_file_reader_survives_mutations() {
    use glam::Vec3;
    use solstice::cache::{IrradianceCache, file, record::Record};
    use solstice::trace::integrator::PreparedScene;
    let mut scene = Scene::new();
    solstice::scene::rad::load_rad_text(
        &mut scene,
        "void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w room 2 2 2\n!genbox w block .5 .5 .5 | xform -t .7 .7 0\n",
        "fuzz.rad",
    )
    .unwrap();
    let prep = PreparedScene::new(&scene);
    let record = |i: usize, level: u8| {
        let f = i as f32 * 0.37;
        let p = Vec3::new(0.2 + f % 1.6, 0.2 + (f * 1.7) % 1.6, 0.0);
        let r = 0.05 + 0.01 * i as f32;
        Record {
            axis: Vec3::new(f.cos(), f.sin(), 0.0),
            radii: [r, 1.5 * r],
            irradiance: Vec3::splat(1.0 + f),
            ..Record::isotropic(p, Vec3::Z, r, level)
        }
    };
    let seeds: Vec<Vec<u8>> = [(1usize, 1u32), (6, 2), (24, 4)]
        .iter()
        .map(|&(n, bounces)| {
            let records = (0..n).map(|i| record(i, 1 + (i as u32 % bounces) as u8)).collect();
            file::to_bytes(&IrradianceCache::new(records, 0.15, bounces, 0x5eed, Duration::from_millis(12)))
        })
        .collect();
    let mut restamp = false;
    let ok = fuzz("cache", &seeds, 0x3c6ef372fe94f82b, iterations(), |input| {
        restamp = !restamp;
        let mut bytes = input.to_vec();
        if restamp && bytes.len() >= 4 {
            let body = bytes.len() - 4;
            let crc = crc32fast::hash(&bytes[..body]);
            bytes[body..].copy_from_slice(&crc.to_le_bytes());
        }
        match file::from_bytes(&bytes, "fuzz.cache", None) {
            Ok(cache) => {
                for p in [[0.5, 0.5, 0.0], [1.5, 1.2, 0.0], [1.0, 1.0, 2.0]] {
                    let x = prep.accel.to_frame(glam::DVec3::from(p));
                    if let Some(e) = cache.lookup(&prep.accel, x, Vec3::Z, 0) {
                        assert!(e.is_finite(), "a look-up in an accepted cache gave {e}");
                    }
                }
                true
            }
            Err(_) => false,
        }
    });
    assert!(ok > 0, "no mutated cache file was accepted");
}

/// The fuzzer's find at 10⁶ iterations: 920 copies of a rounded box (thousands of triangles each)
/// from a 200-byte file took 4.5 s to tessellate. Curved surfaces now share a budget of 10⁶
/// triangles per file read, the chord tolerance growing beyond it, with a warning.
#[test]
fn arrays_of_curved_primitives_keep_to_the_triangle_budget() {
    let text = "void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -r .1 | xform -n p -rz 30 | xform -a 2 -t 2 0 0\
                | xform -n p -rz 30 | xform -a 230 | xform -a 2 -t 2 0 0\n";
    let mut scene = Scene::new();
    solstice::scene::rad::load_rad_text(&mut scene, text, "rounded.rad").unwrap();
    let triangles: usize = scene.meshes.iter().map(|m| m.triangles.len()).sum();
    // 920 boxes: 6 faces, 12 edge cylinders and 8 corner spheres each.
    assert!((920 * 12 * 16..=1_100_000).contains(&triangles), "{triangles} triangles");
    assert!(scene.warnings.iter().any(|w| w.contains("chord tolerance")), "{:?}", scene.warnings);
    // One box keeps the fine tessellation and no warning.
    let mut one = Scene::new();
    solstice::scene::rad::load_rad_text(
        &mut one,
        "void plastic w 0 0 5 .5 .5 .5 0 0\n!genbox w b 1 2 3 -r .1\n",
        "one.rad",
    )
    .unwrap();
    let fine: usize = one.meshes.iter().map(|m| m.triangles.len()).sum();
    assert!(fine > 2000 && one.warnings.iter().all(|w| !w.contains("chord tolerance")), "{fine} {:?}", one.warnings);
}
