//! Seeded Gaussian white noise for the track shaping filters.
//!
//! One `u64` scenario seed feeds a `Xoshiro256PlusPlus` (rand_xoshiro, pinned); each
//! irregularity channel gets its own stream by `jump()` (2^128 draws apart), so the
//! channels are independent and adding a channel never shifts another.
//!
//! The Gaussian transform is Box–Muller on explicit `libm` calls (through [`Real`]): it
//! has no data-dependent rejection, and each uniform consumes exactly one `u64`
//! ([`Real::uniform_open0`]), so the f32 and f64 streams consume the same integer draws and
//! see the same realisation (house-style.md, "keep the noise streams in lock-step").
//!
//! [`counter_gaussian`] is a stateless (counter-based) draw for quantities that must be
//! readable at any position without history, e.g. the random amplitude of the k-th rail
//! joint.

use crate::scalar::Real;
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A stream of standard normal variates N(0, 1).
#[derive(Clone, Debug)]
pub struct GaussianStream<T: Real> {
    rng: Xoshiro256PlusPlus,
    /// Second variate of the last Box–Muller pair, if not yet used.
    spare: Option<T>,
}

impl<T: Real> GaussianStream<T> {
    /// Stream number `index` (0, 1, 2, …) of the scenario `seed`: the seed expanded by
    /// SplitMix64 (`seed_from_u64`), then `index` jumps of 2^128 draws.
    pub fn new(seed: u64, index: u32) -> Self {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        for _ in 0..index {
            rng.jump();
        }
        Self { rng, spare: None }
    }

    /// Next N(0, 1) variate. Two draws of `u64` per pair of variates.
    #[inline]
    pub fn gaussian(&mut self) -> T {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = T::uniform_open0(self.rng.next_u64());
        let u2 = T::uniform_open0(self.rng.next_u64());
        let (z0, z1) = box_muller(u1, u2);
        self.spare = Some(z1);
        z0
    }
}

/// Box–Muller: `u1` in (0, 1], `u2` in (0, 1] → two independent N(0, 1).
#[inline]
pub fn box_muller<T: Real>(u1: T, u2: T) -> (T, T) {
    let r = (-T::TWO * u1.ln()).sqrt();
    let a = T::TWO * T::PI * u2;
    (r * a.cos(), r * a.sin())
}

/// SplitMix64 finaliser: a bijective 64-bit mixer (Steele, Lea & Flood 2014).
#[inline]
pub const fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A stateless N(0, 1) draw indexed by (`seed`, `stream`, `counter`): the same arguments
/// always give the same value, in both precisions from the same integer bits.
pub fn counter_gaussian<T: Real>(seed: u64, stream: u64, counter: i64) -> T {
    let base = splitmix64(seed ^ splitmix64(stream.wrapping_mul(0xd1b5_4a32_d192_ed03)));
    let k = counter as u64;
    let b1 = splitmix64(base ^ k.wrapping_mul(2));
    let b2 = splitmix64(base ^ k.wrapping_mul(2).wrapping_add(1));
    box_muller(T::uniform_open0(b1), T::uniform_open0(b2)).0
}
