//! Seed derivation: how every evaluation gets its own reproducible seed.
//!
//! An evaluation's seed is a pure function of (run seed, generation,
//! individual index, repeat), never of which thread ran it or in what order,
//! which is what makes a run bit-identical for any thread count:
//!
//! ```text
//! eval_seed = sm(sm(sm(sm(run_seed) ^ generation) ^ index) ^ repeat)
//! ```
//!
//! where `sm` is SplitMix64 (Steele, Lea & Flood 2014), a bijective mixer
//! with full avalanche, so neighbouring inputs give unrelated seeds.

/// SplitMix64's output function applied to `x + golden gamma`.
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed for evaluating individual `index` of `generation`, repeat `repeat`.
pub fn eval_seed(run_seed: u64, generation: u64, index: u64, repeat: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(splitmix64(run_seed) ^ generation) ^ index) ^ repeat)
}

/// A seed for independent run number `run` of a batch started from `seed`
/// (used by the benchmarks so each run differs but the batch is reproducible).
pub fn run_seed(seed: u64, run: u64) -> u64 {
    splitmix64(splitmix64(seed ^ 0x005E_ED0F_5EED) ^ run)
}
