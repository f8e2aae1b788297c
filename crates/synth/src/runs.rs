//! Maximal runs of consecutive frames that have a property: contact runs, kept stretches,
//! protected segments, stretches free of them.

use std::ops::Range;

/// The maximal runs of consecutive indices in `0..len` for which `on(i)` holds, in order.
pub(crate) fn runs_where(len: usize, mut on: impl FnMut(usize) -> bool) -> Vec<Range<usize>> {
    let mut out: Vec<Range<usize>> = Vec::new();
    for i in 0..len {
        if on(i) {
            match out.last_mut() {
                Some(run) if run.end == i => run.end = i + 1,
                _ => out.push(i..i + 1),
            }
        }
    }
    out
}

/// For each index of `marked`, how many indices away the nearest marked one lies (0 on one);
/// infinite when none is marked.
pub(crate) fn distance_to_marked(marked: &[bool]) -> Vec<f64> {
    let n = marked.len();
    let mut distance = vec![f64::INFINITY; n];
    let mut last = None;
    for i in 0..n {
        if marked[i] {
            last = Some(i);
        }
        if let Some(m) = last {
            distance[i] = (i - m) as f64;
        }
    }
    last = None;
    for i in (0..n).rev() {
        if marked[i] {
            last = Some(i);
        }
        if let Some(m) = last {
            distance[i] = distance[i].min((m - i) as f64);
        }
    }
    distance
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_to_the_nearest_marked_index() {
        let marked = [false, true, false, false, false, true, false];
        assert_eq!(distance_to_marked(&marked), vec![1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0]);
        assert!(distance_to_marked(&[false, false]).iter().all(|d| d.is_infinite()));
        assert!(distance_to_marked(&[]).is_empty());
    }

    #[test]
    fn finds_every_maximal_run() {
        let flags = [true, true, false, true, false, false, true];
        assert_eq!(runs_where(flags.len(), |i| flags[i]), vec![0..2, 3..4, 6..7]);
        assert_eq!(runs_where(0, |_| true), Vec::<Range<usize>>::new());
        assert_eq!(runs_where(3, |_| false), Vec::<Range<usize>>::new());
        assert_eq!(runs_where(3, |_| true), vec![0..3]);
    }
}
