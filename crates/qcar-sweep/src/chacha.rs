//! Each sampled case's random numbers: the ChaCha8 stream that
//! `rand_chacha::ChaCha8Rng::seed_from_u64(seed)` gives after `set_stream(case)`, word
//! for word, made one block at a time.
//!
//! Written here rather than taken from `rand_chacha` because a case needs one or two
//! numbers per parameter and the crate makes four blocks (256 bytes) at its first draw,
//! after setting up its state: that was about 3 % of a one-core linear sweep's time
//! (profile), where one block takes a quarter of it. The crate stays the reference: the
//! tests below check this stream against it, so designs are the same as before.

/// The words `"expand 32-byte k"` that start every ChaCha block.
const SIGMA: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

/// The 64-bit numbers of one case's stream, in the order `next_u64` returns them.
#[derive(Debug, Clone)]
pub(crate) struct CaseStream {
    /// Words 4 to 15 of the next block's input: key, block counter, stream.
    input: [u32; 12],
    /// The current block's output.
    block: [u32; 16],
    /// Next unread pair of words in `block` (8: none left).
    next: usize,
}

impl CaseStream {
    /// The stream `case` of the generator seeded by `seed`.
    pub fn new(seed: u64, case: u64) -> Self {
        let mut input = [0; 12];
        // The key as `SeedableRng::seed_from_u64` fills it: PCG32 outputs, little-endian.
        let mut state = seed;
        for word in &mut input[..8] {
            *word = pcg32(&mut state);
        }
        // Block counter 0 (words 12 and 13), then the stream (14 and 15).
        input[10] = case as u32;
        input[11] = (case >> 32) as u32;
        Self {
            input,
            block: [0; 16],
            next: 8,
        }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        if self.next == 8 {
            self.refill();
        }
        let (lo, hi) = (self.block[2 * self.next], self.block[2 * self.next + 1]);
        self.next += 1;
        (u64::from(hi) << 32) | u64::from(lo)
    }

    fn refill(&mut self) {
        let mut x = [0u32; 16];
        x[..4].copy_from_slice(&SIGMA);
        x[4..].copy_from_slice(&self.input);
        let start = x;
        for _ in 0..4 {
            // A double round: columns, then diagonals.
            quarter(&mut x, 0, 4, 8, 12);
            quarter(&mut x, 1, 5, 9, 13);
            quarter(&mut x, 2, 6, 10, 14);
            quarter(&mut x, 3, 7, 11, 15);
            quarter(&mut x, 0, 5, 10, 15);
            quarter(&mut x, 1, 6, 11, 12);
            quarter(&mut x, 2, 7, 8, 13);
            quarter(&mut x, 3, 4, 9, 14);
        }
        for (out, (a, b)) in self.block.iter_mut().zip(x.iter().zip(&start)) {
            *out = a.wrapping_add(*b);
        }
        // The 64-bit block counter.
        let counter = (u64::from(self.input[9]) << 32 | u64::from(self.input[8])).wrapping_add(1);
        self.input[8] = counter as u32;
        self.input[9] = (counter >> 32) as u32;
        self.next = 0;
    }
}

#[inline(always)]
fn quarter(x: &mut [u32; 16], a: usize, b: usize, c: usize, d: usize) {
    x[a] = x[a].wrapping_add(x[b]);
    x[d] = (x[d] ^ x[a]).rotate_left(16);
    x[c] = x[c].wrapping_add(x[d]);
    x[b] = (x[b] ^ x[c]).rotate_left(12);
    x[a] = x[a].wrapping_add(x[b]);
    x[d] = (x[d] ^ x[a]).rotate_left(8);
    x[c] = x[c].wrapping_add(x[d]);
    x[b] = (x[b] ^ x[c]).rotate_left(7);
}

/// One PCG32 output (XSH RR), the state advanced first: `rand_core`'s expansion of a
/// 64-bit seed.
fn pcg32(state: &mut u64) -> u32 {
    *state = state
        .wrapping_mul(0x5851_F42D_4C95_7F2D)
        .wrapping_add(0xA176_54E4_6FBE_17F3);
    let s = *state;
    ((((s >> 18) ^ s) >> 27) as u32).rotate_right((s >> 59) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn equals_rand_chacha_across_blocks_and_refills() {
        for seed in [0, 1, 42, 0x9E37_79B9_7F4A_7C15, u64::MAX] {
            for case in [0, 1, 7, 511, 1 << 32, (1 << 32) + 3, u64::MAX - 1, u64::MAX] {
                let mut reference = ChaCha8Rng::seed_from_u64(seed);
                reference.set_stream(case);
                let mut ours = CaseStream::new(seed, case);
                // 70 numbers: past the first block (8) and the crate's first refill (32).
                for k in 0..70 {
                    assert_eq!(
                        ours.next_u64(),
                        reference.next_u64(),
                        "seed {seed}, case {case}, number {k}"
                    );
                }
            }
        }
    }
}
