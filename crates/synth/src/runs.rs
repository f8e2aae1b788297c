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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_maximal_run() {
        let flags = [true, true, false, true, false, false, true];
        assert_eq!(runs_where(flags.len(), |i| flags[i]), vec![0..2, 3..4, 6..7]);
        assert_eq!(runs_where(0, |_| true), Vec::<Range<usize>>::new());
        assert_eq!(runs_where(3, |_| false), Vec::<Range<usize>>::new());
        assert_eq!(runs_where(3, |_| true), vec![0..3]);
    }
}
