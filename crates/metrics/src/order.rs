//! Order of a result against its source (algorithms.md section 7): Spearman's rank correlation
//! between output time and matched source time; 1 for an order-keeping summary, -1 for a clip
//! played backwards.

/// Spearman's rank correlation of two equally long samples: the Pearson correlation of their
/// ranks, tied values sharing their mean rank. `None` for fewer than 2 pairs, unequal lengths,
/// or a constant sample.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    pearson(&ranks(x), &ranks(y))
}

/// Ranks 0..n of `values`, ties averaged; (n,).
pub fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let mean = 0.5 * (start + end - 1) as f64;
        for &index in &order[start..end] {
            ranks[index] = mean;
        }
        start = end;
    }
    ranks
}

/// Pearson correlation; `None` when either sample has no spread.
fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mean_x, mean_y) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut xy, mut xx, mut yy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mean_x, b - mean_y);
        xy += dx * dy;
        xx += dx * dx;
        yy += dy * dy;
    }
    (xx > 0.0 && yy > 0.0).then(|| (xy / (xx * yy).sqrt()).clamp(-1.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_samples_correlate_perfectly() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(spearman(&x, &[1.0, 5.0, 9.0, 20.0, 100.0]), Some(1.0));
        assert_eq!(spearman(&x, &[9.0, 7.0, 3.0, 2.0, -1.0]), Some(-1.0));
        assert_eq!(spearman(&x, &[2.0; 5]), None);
        assert_eq!(spearman(&x[..1], &x[..1]), None);
    }

    #[test]
    fn ties_share_their_mean_rank() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 0.0]), vec![2.5, 1.0, 2.5, 0.0]);
        // Known value: x = 1..5, y = [2, 1, 4, 3, 5] gives 1 - 6 * 4 / (5 * 24) = 0.8.
        let rho = spearman(&[1.0, 2.0, 3.0, 4.0, 5.0], &[2.0, 1.0, 4.0, 3.0, 5.0]).unwrap();
        assert!((rho - 0.8).abs() < 1e-12);
    }
}
