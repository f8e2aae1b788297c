//! Smooth scalar building blocks of the demo motion: smootherstep ramps, trapezoid windows and
//! their integrals, cubic Hermite keys, and a small seeded generator for per-repetition variation.

/// Quintic smootherstep of `x` clamped to [0, 1]: `6x^5 - 15x^4 + 10x^3`, with zero first and
/// second derivatives at both ends (so ramps built from it are C2).
pub(super) fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (6.0 * x - 15.0) + 10.0)
}

/// `integral_0^x smootherstep`, continued linearly (slope 1) beyond 1: `x^6 - 3x^5 + 2.5x^4`.
fn smootherstep_integral(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        x - 0.5
    } else {
        x * x * x * x * (x * (x - 3.0) + 2.5)
    }
}

/// A smooth trapezoid: 0 before `a`, rising to 1 over `[a, b]`, 1 until `c`, falling to 0 over
/// `[c, d]`. Requires `a < b <= c < d`.
pub(super) fn window(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    smootherstep((x - a) / (b - a)) * (1.0 - smootherstep((x - c) / (d - c)))
}

/// `integral_-inf^x window(., a, b, c, d)` divided by the whole integral: a C3 ramp from 0 to 1
/// whose slope is constant on `[b, c]` (used for a turn at a steady rate).
pub(super) fn window_ramp(x: f64, a: f64, b: f64, c: f64, d: f64) -> f64 {
    let integral = |x: f64| {
        (b - a) * smootherstep_integral((x - a) / (b - a))
            - (d - c) * smootherstep_integral((x - c) / (d - c))
    };
    integral(x) / integral(d)
}

/// One key of a cubic Hermite curve: time (s), value, slope (value per second).
#[derive(Clone, Copy, Debug)]
pub(super) struct Key {
    pub(super) time: f64,
    pub(super) value: f64,
    pub(super) slope: f64,
}

/// Evaluates a C1 cubic Hermite curve through `keys` (sorted by time) at `time`; constant before
/// the first and after the last key (give those keys zero slope for a smooth hold).
pub(super) fn hermite(keys: &[Key], time: f64) -> f64 {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
        return 0.0;
    };
    if time <= first.time {
        return first.value;
    }
    if time >= last.time {
        return last.value;
    }
    let index = keys.partition_point(|key| key.time <= time).clamp(1, keys.len() - 1);
    let (k0, k1) = (keys[index - 1], keys[index]);
    let span = k1.time - k0.time;
    let s = (time - k0.time) / span;
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * k0.value
        + (s3 - 2.0 * s2 + s) * span * k0.slope
        + (-2.0 * s3 + 3.0 * s2) * k1.value
        + (s3 - s2) * span * k1.slope
}

/// SplitMix64: a tiny, fast, seeded generator; the same seed always gives the same stream.
#[derive(Clone, Debug)]
pub(super) struct SplitMix64(u64);

impl SplitMix64 {
    pub(super) fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    pub(super) fn symmetric(&mut self) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * unit - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_are_smooth_and_normalized() {
        assert_eq!(smootherstep(-1.0), 0.0);
        assert_eq!(smootherstep(2.0), 1.0);
        assert!((window(0.5, 0.0, 1.0, 2.0, 3.0) - 0.5).abs() < 1e-12);
        assert_eq!(window(1.5, 0.0, 1.0, 2.0, 3.0), 1.0);
        assert!((window_ramp(10.0, 0.0, 1.0, 3.0, 4.0) - 1.0).abs() < 1e-12);
        assert_eq!(window_ramp(-1.0, 0.0, 1.0, 3.0, 4.0), 0.0);
        // Constant slope in the middle: equal steps give equal increments.
        let step =
            |x: f64| window_ramp(x + 0.1, 0.0, 1.0, 3.0, 4.0) - window_ramp(x, 0.0, 1.0, 3.0, 4.0);
        assert!((step(1.5) - step(2.5)).abs() < 1e-12);
    }

    #[test]
    fn hermite_meets_its_keys() {
        let keys = [
            Key { time: 0.0, value: 0.0, slope: 0.0 },
            Key { time: 1.0, value: 2.0, slope: 3.0 },
            Key { time: 2.0, value: 0.0, slope: 0.0 },
        ];
        assert_eq!(hermite(&keys, 1.0), 2.0);
        assert_eq!(hermite(&keys, 5.0), 0.0);
        let h = 1e-6;
        let slope = (hermite(&keys, 1.0 + h) - hermite(&keys, 1.0 - h)) / (2.0 * h);
        assert!((slope - 3.0).abs() < 1e-5);
    }

    #[test]
    fn generator_is_seeded() {
        let a: Vec<f64> = {
            let mut g = SplitMix64::new(7);
            (0..4).map(|_| g.symmetric()).collect()
        };
        let mut g = SplitMix64::new(7);
        assert!(a.iter().all(|&x| x == g.symmetric() && (-1.0..1.0).contains(&x)));
    }
}
