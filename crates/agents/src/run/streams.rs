//! The run's random streams: every stream derives from the run seed by SplitMix64 with its own stream number, so
//! adding a consumer of randomness to one stream never shifts the numbers another stream draws.

/// Network initialisation (actor first, then critic).
pub(super) const INIT: u64 = 1;
/// Training action noise and minibatch shuffles (checkpointed).
pub(super) const TRAIN: u64 = 2;
/// The training environment's reset stream (checkpointed).
pub(super) const ENV: u64 = 3;
/// The evaluation environment's resets.
pub(super) const EVAL_ENV: u64 = 4;
/// The stochastic evaluation mode's action noise.
pub(super) const EVAL_ACTIONS: u64 = 5;

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed of stream `stream` of a run seeded with `seed`.
pub fn stream_seed(seed: u64, stream: u64) -> u64 {
    splitmix64(seed ^ splitmix64(stream.wrapping_mul(0xD1B5_4A32_D192_ED03)))
}

#[cfg(test)]
mod tests {
    use super::{EVAL_ACTIONS, INIT, splitmix64, stream_seed};

    /// Every stream of a seed, and every seed of a stream, gets its own seed.
    #[test]
    fn streams_and_seeds_get_seeds_of_their_own() {
        let mut seeds: Vec<u64> = (0..3)
            .flat_map(|seed| (INIT..=EVAL_ACTIONS).map(move |s| stream_seed(seed, s)))
            .collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 15);
    }

    /// The first three outputs of Vigna's reference SplitMix64 (splitmix64.c) seeded with 0: the generator adds the
    /// increment 0x9E3779B97F4A7C15 before mixing, so output k is `splitmix64(k · increment)`. Exact.
    #[test]
    fn splitmix64_gives_the_reference_outputs() {
        const INCREMENT: u64 = 0x9E37_79B9_7F4A_7C15;
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(INCREMENT), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(INCREMENT.wrapping_mul(2)), 0x06C4_5D18_8009_454F);
    }
}
