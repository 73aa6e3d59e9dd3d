//! Seeds for every random stream of a trial, derived from the trial's one seed so
//! that each stream is independent of how many others there are or of the order
//! (or thread) in which they are drawn.

/// One SplitMix64 scramble: a bijection on u64 that spreads nearby inputs far apart.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of stream `stream` (for example a robot's index) under `base`.
pub fn derive(base: u64, stream: u64) -> u64 {
    mix(mix(base) ^ mix(stream.wrapping_add(0x5EED)))
}

/// Named streams, so that adding one never shifts another.
pub mod stream {
    /// Start positions and headings.
    pub const START: u64 = 1 << 40;
    /// The brain of robot `i` uses `BRAIN + i`.
    pub const BRAIN: u64 = 2 << 40;
    /// Message loss.
    pub const RADIO: u64 = 3 << 40;
    /// The flat engine's noise (`physics.flat_noise`).
    pub const FLAT_NOISE: u64 = 4 << 40;
}
