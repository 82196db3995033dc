//! The reference tracer's random numbers: a counter-based generator seeded from where a sample is
//! (pixel, sample index, estimator half), so an image is the same on any number of threads and
//! every run.

/// SplitMix64 (Steele, Lea and Flood 2014): a 64-bit state stepped by a Weyl constant and mixed;
/// its outputs pass BigCrush, and seeding it from a hash of the sample's coordinates makes
/// neighbouring samples independent.
#[derive(Clone, Debug)]
pub(crate) struct Rng(u64);

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator for one sample: `keys` are its coordinates (each hashed in turn).
    pub fn new(keys: &[u64]) -> Rng {
        Rng(keys
            .iter()
            .fold(GOLDEN, |h, &k| mix(h ^ k.wrapping_mul(GOLDEN))))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GOLDEN);
        mix(self.0)
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn uniform_and_independent_of_neighbouring_seeds() {
        // Means and lag-one correlation of the first draw across consecutive seeds (the case a
        // per-pixel seed meets): 1/2 and 0 within a few standard errors.
        let n = 100_000;
        let draws: Vec<f64> = (0..n).map(|i| Rng::new(&[i, 7]).next_f64()).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        let lag: f64 = draws
            .windows(2)
            .map(|w| (w[0] - 0.5) * (w[1] - 0.5))
            .sum::<f64>()
            / (n - 1) as f64
            * 12.0;
        assert!(lag.abs() < 0.015, "{lag}");
        assert!(draws.iter().all(|&u| (0.0..1.0).contains(&u)));
        // The same keys give the same stream.
        assert_eq!(Rng::new(&[3, 4]).next_u64(), Rng::new(&[3, 4]).next_u64());
        assert_ne!(Rng::new(&[3, 4]).next_u64(), Rng::new(&[4, 3]).next_u64());
    }
}
