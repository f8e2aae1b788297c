//! Speed balance: a plan keeps the mean joint speed of what it plays near the source's.
//!
//! A content-aware plan keeps the unique figures once and cuts or repeats only common material.
//! When the unique part is the lively one (a dance's figures between calm steps), repeating the
//! calm rest makes an expansion calmer on average, although no frame plays slower; and a still
//! pose loops at almost no transition cost, so the cheapest loops are the calmest. The planner
//! therefore prices each replayed loop by `lambda` times its energy (per frame: joint speed over
//! the clip's mean, minus 1): a positive `lambda` favours calm loops, a negative one lively
//! loops. This is the Lagrangian relaxation of the constraint "the played frames' energies sum
//! to zero" (Everett, Generalized Lagrange Multiplier Method, Operations Research 11(3), 1963):
//! for each `lambda` the planner's optimum is exact and the played energy falls as `lambda`
//! grows, so a bracket and a bisection find the smallest `|lambda|` that lands within the
//! tolerance.
//!
//! Cost: at most `2 + GROWTH_STEPS + BISECTIONS` plans per call (15), each as costly as one.

/// Largest number of times `lambda` is multiplied by [`GROWTH`] while looking for a bracket.
const GROWTH_STEPS: usize = 4;
/// Factor of each bracketing step.
const GROWTH: f64 = 4.0;
/// First `|lambda|` tried on the side that corrects the speed.
const FIRST: f64 = 0.25;
/// Bisection steps inside the bracket.
const BISECTIONS: usize = 8;

/// A plan tried at one `lambda`, with the mean energy of the frames it plays.
struct Tried<T> {
    plan: T,
    energy: f64,
    lambda: f64,
}

/// The plan of the smallest `|lambda|` whose mean played energy lies within `tolerance` of 0,
/// else the one closest to 0; `None` when `solve` finds no plan at `base` (the planner's own
/// weight). `solve(lambda)` returns the plan and its mean played energy. A `tolerance` of 0
/// keeps the plan at `base`.
pub(crate) fn balanced<T, E>(
    base: f64,
    tolerance: f64,
    mut solve: impl FnMut(f64) -> Result<Option<(T, f64)>, E>,
) -> Result<Option<T>, E> {
    let Some((plan, energy)) = solve(base)? else { return Ok(None) };
    if tolerance <= 0.0 || energy.abs() <= tolerance {
        return Ok(Some(plan));
    }
    // Too lively (energy > 0): calm frames must be favoured, lambda above base; else below.
    let side = energy.signum();
    let mut tried = vec![Tried { plan, energy, lambda: base }];
    let mut try_at = |lambda: f64, tried: &mut Vec<Tried<T>>| -> Result<Option<f64>, E> {
        Ok(solve(lambda)?.map(|(plan, energy)| {
            tried.push(Tried { plan, energy, lambda });
            energy
        }))
    };
    let mut inner = base;
    let mut outer = None;
    let mut step = FIRST;
    for _ in 0..=GROWTH_STEPS {
        let lambda = if side > 0.0 { base.max(0.0) + step } else { base.min(0.0) - step };
        match try_at(lambda, &mut tried)? {
            Some(energy) if side * energy <= tolerance => {
                outer = Some(lambda);
                break;
            }
            Some(_) => inner = lambda,
            None => {}
        }
        step *= GROWTH;
    }
    if let Some(mut outer) = outer {
        for _ in 0..BISECTIONS {
            let middle = 0.5 * (inner + outer);
            match try_at(middle, &mut tried)? {
                Some(energy) if side * energy <= tolerance => outer = middle,
                Some(_) => inner = middle,
                None => break,
            }
        }
    }
    let within = (0..tried.len())
        .filter(|&i| tried[i].energy.abs() <= tolerance)
        .min_by(|&a, &b| tried[a].lambda.abs().total_cmp(&tried[b].lambda.abs()));
    let pick = within.unwrap_or_else(|| {
        (0..tried.len())
            .min_by(|&a, &b| tried[a].energy.abs().total_cmp(&tried[b].energy.abs()))
            .unwrap_or(0)
    });
    Ok(Some(tried.swap_remove(pick).plan))
}

/// Mean energy of the frames of `runs` (each frame counted once per time it plays).
pub(crate) fn played_energy(energy: &[f64], runs: &[std::ops::Range<usize>]) -> f64 {
    let (sum, count) = runs.iter().fold((0.0, 0usize), |(sum, count), r| {
        (sum + energy[r.clone()].iter().sum::<f64>(), count + r.len())
    });
    if count == 0 { 0.0 } else { sum / count as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy planner: plays the `n` frames of energies `e` cheapest by `lambda * e + (e -
    /// liked)^2` (it likes frames of energy `liked`), so its played energy moves smoothly with
    /// lambda.
    fn toy(energies: &[f64], n: usize, liked: f64, lambda: f64) -> (Vec<usize>, f64) {
        let cost = |e: f64| lambda * e + (e - liked).powi(2);
        let mut order: Vec<usize> = (0..energies.len()).collect();
        order.sort_by(|&a, &b| cost(energies[a]).total_cmp(&cost(energies[b])));
        order.truncate(n);
        let mean = order.iter().map(|&i| energies[i]).sum::<f64>() / n as f64;
        (order, mean)
    }

    #[test]
    fn finds_a_lambda_within_the_tolerance_on_either_side() {
        let energies: Vec<f64> = (0..200).map(|i| f64::from(i) / 100.0 - 1.0).collect();
        for (liked, base) in [(-0.7, 0.0), (-0.7, 0.05), (0.6, 0.05), (0.02, 0.0)] {
            let mut calls = 0;
            let chosen = balanced(base, 0.05, |lambda| {
                calls += 1;
                Ok::<_, ()>(Some(toy(&energies, 30, liked, lambda)))
            })
            .unwrap()
            .unwrap();
            let mean = chosen.iter().map(|&i| energies[i]).sum::<f64>() / 30.0;
            assert!(mean.abs() <= 0.05, "liked {liked}, base {base}: mean {mean}");
            assert!(calls <= 2 + GROWTH_STEPS + BISECTIONS, "{calls} calls");
            if liked.abs() < 0.05 {
                assert_eq!(calls, 1, "a plan within the tolerance is kept as it is");
            }
        }
    }

    #[test]
    fn zero_tolerance_keeps_the_base_plan_and_none_stays_none() {
        let energies = [1.0, -1.0, 0.5];
        let calls = std::cell::Cell::new(0);
        let kept = balanced(2.0, 0.0, |lambda| {
            calls.set(calls.get() + 1);
            Ok::<_, ()>(Some(toy(&energies, 1, 0.0, lambda)))
        });
        assert_eq!(kept.unwrap().unwrap(), vec![1]);
        assert_eq!(calls.get(), 1);
        let none: Result<Option<()>, ()> = balanced(0.0, 0.1, |_| Ok(None));
        assert!(none.unwrap().is_none());
    }
}
