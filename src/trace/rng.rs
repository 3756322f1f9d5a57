//! Seedable sample sequences shared by the CPU and (later) GPU engines: Owen-scrambled, shuffled
//! Sobol points per 2D dimension pair (Burley 2020, "Practical Hash-based Owen Scrambling"), keyed
//! by (seed, sensor or pixel, sample index), with a PCG stream for dimensions past the table.

/// A 32-bit integer hash (lowbias32 by Chris Wellons).
#[inline]
pub fn hash_u32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846ca68b);
    x ^= x >> 16;
    x
}

#[inline]
pub fn hash_combine(a: u32, b: u32) -> u32 {
    hash_u32(a ^ b.wrapping_add(0x9e3779b9).wrapping_add(a << 6).wrapping_add(a >> 2))
}

/// Laine–Karras style permutation: an Owen scramble when applied to bit-reversed values.
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50b47c);
    x ^= x.wrapping_mul(0xb82f1e52);
    x ^= x.wrapping_mul(0xc7afe638);
    x ^= x.wrapping_mul(0x8d22f6e6);
    x
}

#[inline]
#[cfg(test)]
fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// Sobol dimension 1's generator: the XOR of the direction numbers v_k of index bit k (v_0 =
/// 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1)).
const fn sobol_d1_direct(mut i: u32) -> u32 {
    let mut d1 = 0u32;
    let mut v = 1u32 << 31;
    while i != 0 {
        if i & 1 != 0 {
            d1 ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    d1
}

/// Dimension 1 is linear over GF(2) in the index bits, so it is the XOR of four byte tables
/// (one lookup per index byte instead of a loop over 32 bits); bit-reversed or not, as
/// reversal is linear over XOR too.
const fn d1_byte_tables(reversed: bool) -> [[u32; 256]; 4] {
    let mut t = [[0u32; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut x = 0;
        while x < 256 {
            let d = sobol_d1_direct((x as u32) << (8 * b));
            t[b][x] = if reversed { d.reverse_bits() } else { d };
            x += 1;
        }
        b += 1;
    }
    t
}

#[cfg(test)]
static SOBOL_D1_BYTES: [[u32; 256]; 4] = d1_byte_tables(false);
/// Dimension 1 of an index, bit-reversed, by bytes (what the samplers use).
static SOBOL_D1_BYTES_REVERSED: [[u32; 256]; 4] = d1_byte_tables(true);

/// Sobol dimension 0 (van der Corput) and dimension 1, as 32-bit fractions.
#[cfg(test)]
#[inline]
fn sobol_2d(index: u32) -> (u32, u32) {
    (index.reverse_bits(), by_bytes(&SOBOL_D1_BYTES, index))
}

/// The XOR of a byte table's entries for the four bytes of `x`.
#[inline]
fn by_bytes(t: &[[u32; 256]; 4], x: u32) -> u32 {
    t[0][(x & 0xff) as usize]
        ^ t[1][((x >> 8) & 0xff) as usize]
        ^ t[2][((x >> 16) & 0xff) as usize]
        ^ t[3][(x >> 24) as usize]
}

#[inline]
fn to_unit(x: u32) -> f32 {
    // 24 bits so the result is strictly below 1.
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// PCG32 (O'Neill) for dimensions past the Sobol pairs.
#[derive(Clone, Debug)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    pub fn new(seed: u64, stream: u64) -> Pcg32 {
        let mut r = Pcg32 { state: 0, inc: (stream << 1) | 1 };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6364136223846793005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        to_unit(self.next_u32())
    }
}

/// Number of 2D pairs drawn from scrambled Sobol before falling back to PCG.
const SOBOL_PAIRS: u32 = 12;

/// Samples for one estimate (one path from one sensor or pixel).
pub struct Sampler {
    key: u32,
    /// The sample index, bit-reversed (the scrambles work on reversed values).
    index_reversed: u32,
    pair: u32,
    pcg: Pcg32,
}

impl Sampler {
    /// `key` identifies the sensor/pixel and run seed; `index` is the sample number for that key.
    pub fn new(seed: u32, key: u32, index: u32) -> Sampler {
        let k = hash_combine(hash_u32(seed), key);
        Sampler {
            key: k,
            index_reversed: index.reverse_bits(),
            pair: 0,
            pcg: Pcg32::new(((k as u64) << 32) | index as u64, k as u64),
        }
    }

    /// The next 2D point in [0,1)².
    #[inline]
    pub fn next_2d(&mut self) -> (f32, f32) {
        if self.pair < SOBOL_PAIRS {
            let pair_seed = hash_combine(self.key, self.pair);
            self.pair += 1;
            // nested_uniform_scramble(index) shuffles the index; Sobol dimension 0 of the
            // shuffled index is its reversal, i.e. the Laine–Karras value itself, and the final
            // scrambles start by reversing their input: written out, the same values with three
            // bit reversals fewer (`next_2d_reference` in the tests).
            let d0 = laine_karras(self.index_reversed, pair_seed);
            let shuffled = d0.reverse_bits();
            let d1_reversed = by_bytes(&SOBOL_D1_BYTES_REVERSED, shuffled);
            (
                to_unit(laine_karras(shuffled, hash_combine(pair_seed, 1)).reverse_bits()),
                to_unit(laine_karras(d1_reversed, hash_combine(pair_seed, 2)).reverse_bits()),
            )
        } else {
            (self.pcg.next_f32(), self.pcg.next_f32())
        }
    }

    /// The next 1D value in [0,1) (uses its own stream, keeping the 2D pairs aligned).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        self.pcg.next_f32()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_pairs_are_stratified() {
        // 256 points of one pair: each of the 16×16 cells gets exactly one (a (0,2)-net property
        // that Owen scrambling preserves).
        let mut cells = [0u32; 256];
        for i in 0..256 {
            let mut s = Sampler::new(7, 3, i);
            let (u, v) = s.next_2d();
            cells[(u * 16.0) as usize * 16 + (v * 16.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1));
    }

    #[test]
    fn table_sobol_equals_direct() {
        let mut x = 12345u32;
        for _ in 0..10_000 {
            x = hash_u32(x);
            assert_eq!(sobol_2d(x).1, sobol_d1_direct(x));
        }
        assert_eq!(sobol_2d(u32::MAX).1, sobol_d1_direct(u32::MAX));
    }

    /// The pair as first written: shuffle, Sobol, scramble each dimension.
    fn next_2d_reference(key: u32, index: u32, pair: u32) -> (f32, f32) {
        let pair_seed = hash_combine(key, pair);
        let shuffled = nested_uniform_scramble(index, pair_seed);
        let (a, b) = sobol_2d(shuffled);
        (
            to_unit(nested_uniform_scramble(a, hash_combine(pair_seed, 1))),
            to_unit(nested_uniform_scramble(b, hash_combine(pair_seed, 2))),
        )
    }

    #[test]
    fn pairs_equal_the_reference_construction() {
        let mut x = 99u32;
        for _ in 0..2000 {
            x = hash_u32(x);
            let (seed, key, index) = (x, hash_u32(x ^ 1), hash_u32(x ^ 2));
            let mut s = Sampler::new(seed, key, index);
            for pair in 0..SOBOL_PAIRS {
                assert_eq!(s.next_2d(), next_2d_reference(s.key, index, pair));
            }
        }
    }

    #[test]
    fn different_keys_give_different_points() {
        let a = Sampler::new(1, 1, 0).next_2d();
        let b = Sampler::new(1, 2, 0).next_2d();
        assert_ne!(a, b);
    }
}
