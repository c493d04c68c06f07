//! Seeded random streams. Every stream whose seed matters (traffic, searches, synthetic
//! feeds, property tests) uses `SeededRng`, a named algorithm: ChaCha with 12 rounds from
//! `rand_chacha`. `rand`'s `SeededRng` makes no promise to keep its algorithm across releases,
//! which would silently change every decision re-decided after an upgrade. In rand 0.9
//! `SeededRng` is this same generator, so the streams, and the decisions recorded before the
//! change, are bit for bit what they were (a golden test pins them).

use rand::SeedableRng;

pub type SeededRng = rand_chacha::ChaCha12Rng;

/// The stream of `seed` (expanded to the generator's key as `SeedableRng::seed_from_u64`
/// does).
pub fn seeded(seed: u64) -> SeededRng {
    SeededRng::seed_from_u64(seed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    /// The first words of stream 1. If this changes, so does every seeded result rosa has
    /// published or recorded: a dependency upgrade changed the generator or its seeding.
    #[test]
    fn the_stream_of_a_seed_is_pinned() {
        let mut rng = seeded(1);
        let words: Vec<u64> = (0..4).map(|_| rng.next_u64()).collect();
        assert_eq!(words, GOLDEN);
    }

    const GOLDEN: [u64; 4] = [
        17971643333364160609,
        12751046405260142922,
        7894741264938617306,
        3238990930839348691,
    ];
}
