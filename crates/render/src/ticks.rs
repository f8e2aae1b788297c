//! Axis ticks: "nice" steps (1, 2 or 5 times a power of ten) and their labels.

/// The nice step giving about `target` intervals over `span` (positive, finite).
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let power = 10f64.powf(raw.log10().floor());
    let mantissa = raw / power;
    let nice = if mantissa < 1.5 {
        1.0
    } else if mantissa < 3.5 {
        2.0
    } else if mantissa < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// Multiples of the nice step for about `target` intervals that lie in `[low, high]`, and the
/// step.
pub(crate) fn ticks(low: f64, high: f64, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step(high - low, target);
    let first = (low / step - 1e-9).ceil() as i64;
    let last = (high / step + 1e-9).floor() as i64;
    let values = (first..=last.min(first + 1000)).map(|i| i as f64 * step).collect();
    (values, step)
}

/// `value` with as many decimals as `step` needs (none for whole steps).
pub(crate) fn format_tick(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10()).ceil().clamp(0.0, 6.0) as usize };
    let text = format!("{value:.decimals$}");
    // "-0" and "-0.0" read as zero.
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_nice_and_ticks_cover_the_range() {
        assert_eq!(nice_step(38.0, 10), 5.0);
        assert_eq!(nice_step(3.0, 6), 0.5);
        assert_eq!(nice_step(1100.0, 5), 200.0);
        let (values, step) = ticks(-0.3, 2.6, 5);
        assert_eq!(step, 0.5);
        assert_eq!(values, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5]);
        assert_eq!(format_tick(2.5, 0.5), "2.5");
        assert_eq!(format_tick(-0.0, 0.5), "0.0");
        assert_eq!(format_tick(35.0, 5.0), "35");
        assert_eq!(format_tick(0.25, 0.05), "0.25");
    }
}
