//! Seeded, counter-based random numbers: a draw is a pure function of (seed, stream, counter),
//! so results never depend on the order in which robots or sensors are evaluated, nor on the
//! thread count. Streams are derived from the scenario seed and the robot and device indices.

/// A stream of random numbers for one device of one robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stream(u64);

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Stream {
    /// The stream of device `device` of robot `robot` under `seed`.
    pub fn new(seed: u64, robot: u64, device: u64) -> Self {
        Stream(mix(
            mix(mix(seed ^ 0x9e37_79b9_7f4a_7c15) ^ robot) ^ device.wrapping_mul(0xd1b5_4a32_d192_ed03)
        ))
    }

    /// The `k`-th uniform number in [0, 1) of the draw `counter`.
    pub fn uniform(&self, counter: u64, k: u64) -> f64 {
        let bits =
            mix(self.0 ^ mix(counter.wrapping_add(0x632b_e59b_d9b4_e019)) ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number (Box–Muller) of the draw `counter`, using uniforms `k`, `k + 1`.
    pub fn gaussian(&self, counter: u64, k: u64) -> f64 {
        let u1 = 1.0 - self.uniform(counter, k); // in (0, 1]
        let u2 = self.uniform(counter, k + 1);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_reproducible_and_streams_differ() {
        let a = Stream::new(7, 0, 3);
        assert_eq!(a.uniform(10, 0), Stream::new(7, 0, 3).uniform(10, 0));
        assert_ne!(a.uniform(10, 0), Stream::new(7, 1, 3).uniform(10, 0));
        assert_ne!(a.uniform(10, 0), Stream::new(8, 0, 3).uniform(10, 0));
    }

    #[test]
    fn gaussian_has_unit_variance() {
        let s = Stream::new(1, 2, 3);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|i| s.gaussian(i, 0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "mean {mean}, var {var}");
        let u: Vec<f64> = (0..n).map(|i| s.uniform(i, 5)).collect();
        assert!(u.iter().all(|v| (0.0..1.0).contains(v)));
        assert!((u.iter().sum::<f64>() / n as f64 - 0.5).abs() < 0.005);
    }
}
