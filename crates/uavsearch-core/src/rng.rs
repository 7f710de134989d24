//! Seeded random streams. Every random draw of a run comes from one of these.
//!
//! A run's seed is split into independent streams, one per purpose, so that the
//! targets' noise does not depend on how many numbers a planner drew: two
//! planners run on the same seed face the same target noise and sensor noise.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// The purposes that own a stream of their own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    Placement = 1,
    TargetMotion = 2,
    Sensing = 3,
    Planner = 4,
    /// The links between UAVs (`[comms]`).
    Comms = 5,
}

/// A PCG-64 generator for `(seed, stream)`.
pub fn stream(seed: u64, which: Stream) -> Pcg64 {
    sub_stream(seed, which as u64)
}

/// A PCG-64 generator for `(seed, id)`; distinct ids give independent sequences.
pub fn sub_stream(seed: u64, id: u64) -> Pcg64 {
    let state = ((seed as u128) << 64) | (splitmix(seed ^ id.rotate_left(32)) as u128);
    let inc = ((id as u128) << 1) | 1;
    let mut rng = Pcg64::new(state, inc);
    // Warm up so that nearby seeds decorrelate.
    let _: u64 = rng.random();
    rng
}

/// SplitMix64 finaliser.
pub fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A pair of independent standard normals (Box-Muller).
pub fn normal_pair<R: RngExt + ?Sized>(rng: &mut R) -> (f64, f64) {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (r * c, r * s)
}

/// Re-create a generator from a seed (for optimizers that own one).
pub fn from_seed(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}
