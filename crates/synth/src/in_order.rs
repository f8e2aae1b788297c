//! Independent jobs made a few at a time in parallel and taken one by one in their order.
//!
//! The content method draws up to 25 plans of one clip and finishes up to eight candidates,
//! each on its own, and takes them in a fixed order until one is good enough: which one is
//! taken, and everything it leads to, depends only on the order. [`take_in_order`] makes the
//! first job alone (the likeliest to be the last: the first plan, which usually keeps every
//! protected frame; the rendered plan, which often plays at the source's speed), then as many
//! at once as the thread pool has threads ([`pool_width`]; one at a time where the jobs' memory
//! would add up, the plans of a long clip), each batch only when its first job is still
//! wanted, and hands their results over in order: the outcome is that of a one-at-a-time run
//! on any number of threads, and only the rest of a batch past the stop is made for nothing.

use std::ops::ControlFlow;

use rayon::prelude::*;

/// How many jobs [`take_in_order`] makes at once by default: the thread pool's threads.
pub(crate) fn pool_width() -> usize {
    rayon::current_num_threads().max(1)
}

/// Takes `jobs` in order into `state`: each job that `wanted(state, job)` still allows is made
/// (`make(job)`) and handed to `take(state, job, made)`, until a job is not wanted, `take`
/// breaks or fails (its error is returned), or the jobs run out. Jobs are made the first
/// alone, then a batch of `at_once` at a time in parallel, a batch only when its first job is
/// wanted; a made job past the stop is dropped.
pub(crate) fn take_in_order<J, R, S, E>(
    jobs: &[J],
    at_once: usize,
    state: &mut S,
    wanted: impl Fn(&S, &J) -> bool,
    make: impl Fn(&J) -> R + Sync,
    mut take: impl FnMut(&mut S, &J, R) -> Result<ControlFlow<()>, E>,
) -> Result<(), E>
where
    J: Sync,
    R: Send,
{
    let batch = at_once.max(1);
    let (first, rest) = jobs.split_at(jobs.len().min(1));
    for chunk in std::iter::once(first).chain(rest.chunks(batch)).filter(|c| !c.is_empty()) {
        if !wanted(state, &chunk[0]) {
            return Ok(());
        }
        let made: Vec<R> = match chunk {
            [job] => vec![make(job)],
            _ => chunk.par_iter().map(&make).collect(),
        };
        for (job, made) in chunk.iter().zip(made) {
            if !wanted(state, job) || take(state, job, made)?.is_break() {
                return Ok(());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    /// Jobs 0..10 squared and summed until the sum passes `limit` (a job is wanted while the
    /// sum is at most `limit`), on `threads` threads: the squares taken and how many were made.
    fn run(threads: usize, limit: usize) -> (Vec<usize>, usize) {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let made = AtomicUsize::new(0);
        let jobs: Vec<usize> = (0..10).collect();
        let mut taken: Vec<usize> = Vec::new();
        pool.install(|| {
            take_in_order(
                &jobs,
                pool_width(),
                &mut taken,
                |taken, _| taken.iter().sum::<usize>() <= limit,
                |&j| {
                    made.fetch_add(1, Ordering::Relaxed);
                    j * j
                },
                |taken, _, square| -> Result<ControlFlow<()>, ()> {
                    taken.push(square);
                    Ok(ControlFlow::Continue(()))
                },
            )
        })
        .unwrap();
        (taken, made.into_inner())
    }

    #[test]
    fn the_same_jobs_are_taken_on_any_number_of_threads() {
        // 0 + 1 + 4 + 9 + 16 + 25 = 55 > 50: six taken, the seventh not wanted.
        for threads in [1, 2, 3, 4] {
            let (taken, made) = run(threads, 50);
            assert_eq!(taken, vec![0, 1, 4, 9, 16, 25], "{threads} threads");
            // The first alone, then whole batches up to the end of the one that held the stop;
            // a batch whose first job is not wanted is not made.
            let batches = 5usize.div_ceil(threads);
            let expected = if 5 % threads == 0 { 1 + 5 } else { 1 + batches * threads };
            assert_eq!(made, expected.min(10), "{threads} threads");
        }
        assert_eq!(run(2, 1000), ((0..10).map(|j| j * j).collect(), 10));
    }

    #[test]
    fn an_error_stops_the_taking_in_order() {
        let jobs = [1, 2, 3, 4];
        let mut taken = Vec::new();
        let result = take_in_order(
            &jobs,
            2,
            &mut taken,
            |_, _| true,
            |&j| if j == 2 || j == 4 { Err(j) } else { Ok(j) },
            |taken, _, made: Result<i32, i32>| {
                taken.push(made?);
                Ok(ControlFlow::Continue(()))
            },
        );
        assert_eq!(result, Err(2));
        assert_eq!(taken, vec![1]);
    }
}
