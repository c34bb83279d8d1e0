//! Seeded, named random-number streams.
//!
//! Every random component (each sensor, each disturbance, each Monte Carlo draw) owns one stream, derived from
//! `(scenario seed, run index, stream name)` only. Adding or removing a sensor therefore never shifts another
//! sensor's numbers, and a Monte Carlo run's numbers do not depend on which thread or shard ran it.
//! OS entropy is never used.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// The generator used for every stream: ChaCha with 8 rounds (fast, portable, reproducible across platforms).
pub type StreamRng = ChaCha8Rng;

/// 64-bit FNV-1a hash of a stream name (stable across platforms and Rust versions, unlike `std`'s hasher).
fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// SplitMix64 finaliser: a bijective mixer that spreads nearby inputs over the whole 64-bit range.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Seed of run `run_index` of a study whose master seed is `master_seed` (run 0 of a single run uses the
/// scenario seed itself mixed the same way, so a single run and run 0 of a study agree).
pub fn run_seed(master_seed: u64, run_index: u64) -> u64 {
    splitmix64(master_seed ^ splitmix64(run_index.wrapping_add(0x5851_f42d_4c95_7f2d)))
}

/// The random stream called `name` of the run whose seed is `run_seed` (see [`run_seed`]).
///
/// Names are free text but should say what the stream drives, e.g. `"imu/gyro/noise"`, `"mocap/dropout"`.
pub fn stream(run_seed: u64, name: &str) -> StreamRng {
    let name_hash = fnv1a_64(name.as_bytes());
    let mut seed = [0_u8; 32];
    for (i, chunk) in seed.chunks_exact_mut(8).enumerate() {
        let word = splitmix64(run_seed ^ splitmix64(name_hash.wrapping_add(i as u64)));
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    StreamRng::from_seed(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::Rng;

    #[test]
    fn same_inputs_give_the_same_stream() {
        let mut a = stream(42, "imu/gyro");
        let mut b = stream(42, "imu/gyro");
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn names_seeds_and_runs_separate_streams() {
        let first = |mut r: StreamRng| r.next_u64();
        let base = first(stream(42, "imu/gyro"));
        assert_ne!(base, first(stream(42, "imu/accel")));
        assert_ne!(base, first(stream(43, "imu/gyro")));
        assert_ne!(run_seed(7, 0), run_seed(7, 1));
        assert_ne!(run_seed(7, 0), run_seed(8, 0));
    }
}
