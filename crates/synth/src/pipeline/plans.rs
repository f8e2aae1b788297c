//! The plans and patch syntheses that the patch method starts from, or tries in its speed
//! check: exact-length plans with nothing protected, their played speed balanced towards the
//! source's, and plans polished at their seams.

use mosum_features::{BodyFrame, FeatureMatrix, decode, decode_contacts};
use mosum_motion::Motion;

use super::{Progress, RetimeError, Synthesized, view};
use crate::content::{PolishConfig, polished_plan};
use crate::patch::{self, PatchConfig};
use crate::plan::{self, CostTables, PlanConfig, PlanInput};
use crate::speed_check;

/// Largest distance from 1 of the played speed of a plan that [`patch::PatchInit::Planned`]
/// starts from; a plan that the speed balance could not bring closer (its cut points allow
/// only calm loops, say) is not used.
pub(super) const PLANNED_MAX_SPEED_ERROR: f64 = 0.06;

/// An exact-length plan of `target` frames of `motion` with nothing protected, its played speed
/// balanced towards the source's (`PlanConfig::speed_tolerance`), or a loop chain
/// ([`plan::loop_chain`], and then `true`) when the clip's cut points allow no plan; `None`
/// when neither exists.
/// `costs` are `motion`'s (see [`CostTables`]).
pub(super) fn balanced_plan(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    costs: &CostTables,
) -> Option<(plan::Plan, bool)> {
    balanced_plan_with(motion, body, target, &PlanConfig::default(), costs)
}

/// [`balanced_plan`] with `config`.
fn balanced_plan_with(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    config: &PlanConfig,
    costs: &CostTables,
) -> Option<(plan::Plan, bool)> {
    let input = PlanInput { costs: Some(costs), ..PlanInput::bare(motion, body) };
    let (plan, chain) = match plan::plan(&input, target, config) {
        Ok(plan) => (plan, false),
        // No loop plan at all (a clip of a few seconds, no good cut points): the clip once and
        // one loop replayed at speed 1. *Measured here* at 2x, joint speed over the source's,
        // from the plain resample: formats/Brekel (4 s) 0.81 -> 0.98 and its coverage 0.40 ->
        // 0.98, formats/bvh_example (2.5 s) coverage 0.70 -> 1.00; on hand clips the synthesis
        // still drifts to calm poses (hands/leapmotion 0.65 -> 0.56).
        Err(_) => (plan::loop_chain(&input, target, config).ok()?, true),
    };
    (plan.time_map().len() == target).then_some((plan, chain))
}

/// Summaries whose plan table (synthesis-rate frames x target frames) exceeds this many cells
/// are checked without the speed-balanced plan ([`speed_check::Alternative::OtherInit`] and
/// [`speed_check::Alternative::Plan`]), as the content method relaxes them less: *measured here*, 20,000
/// frames of daz at 120 fps to 0.5x (5,000 x 2,500 cells) spent 7.8 s in the check with them,
/// the run 12 s.
pub(crate) const SPEED_PLAN_MAX_CELLS: usize = 4_000_000;

/// Looser cut points for [`speed_check::Alternative::Plan`] (more and costlier cut points, shorter runs,
/// more replays): where the good cut points lie only in calm material, an expansion can loop
/// only that, and a plan of looser ones can loop the lively parts too.
fn loose_plan_configs() -> [PlanConfig; 2] {
    let default = PlanConfig::default();
    [
        PlanConfig { cost_percentile: 30.0, min_run_secs: 0.3, ..default.clone() },
        PlanConfig { cost_percentile: 60.0, min_run_secs: 0.3, max_replays: 4, ..default },
    ]
}

/// Of `first` (the default [`balanced_plan`]), the plans at [`loose_plan_configs`] and, for an
/// expansion, the loop chain, the one whose played speed lies nearest the source's (least
/// `|ln played_speed|`); the others are planned only when `first` is off by more than
/// [`speed_check::TOLERANCE`].
pub(super) fn nearest_speed_plan(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    first: Option<&plan::Plan>,
    costs: &CostTables,
) -> Option<plan::Plan> {
    let error = |p: &plan::Plan| {
        if p.played_speed > 0.0 { p.played_speed.ln().abs() } else { f64::INFINITY }
    };
    let mut best = first.cloned();
    if best.as_ref().is_some_and(|p| (p.played_speed - 1.0).abs() <= speed_check::TOLERANCE) {
        return best;
    }
    for config in loose_plan_configs() {
        if let Some((plan, _)) = balanced_plan_with(motion, body, target, &config, costs) {
            if best.as_ref().is_none_or(|b| error(&plan) < error(b)) {
                best = Some(plan);
            }
        }
    }
    best
}

/// The plans of one loop or one cut for `motion` at `target` frames, chosen for speed, but
/// for one that `tried` (the plan already tried) is: for an expansion the loop chain
/// ([`plan::loop_chain`]: where every loop of the planner lies in calm, or lively, material,
/// the chain's one long loop can take in both) and the phrase repeats
/// ([`plan::phrase_repeats`]: every part of the clip played alike), for a summary two excerpts
/// ([`plan::two_excerpts`]: the summary planner's speed balance cannot keep half of a short
/// clip's one burst). Their blends over a costlier seam take more motion out than the plans'
/// estimate counts, so they are measured as more candidates, not ranked by that estimate.
pub(super) fn one_seam_plans(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    tried: Option<&plan::Plan>,
    costs: &CostTables,
) -> Vec<(plan::Plan, [&'static str; 2])> {
    let input = PlanInput { costs: Some(costs), ..PlanInput::bare(motion, body) };
    let config = PlanConfig::default();
    let frames = motion.num_frames();
    let made = match target.cmp(&frames) {
        std::cmp::Ordering::Greater => vec![
            (plan::loop_chain(&input, target, &config), speed_check::CHAIN_NAMES),
            (plan::phrase_repeats(&input, target, &config), speed_check::PHRASE_NAMES),
        ],
        std::cmp::Ordering::Less => {
            vec![(plan::two_excerpts(&input, target, &config), speed_check::EXCERPT_NAMES)]
        }
        std::cmp::Ordering::Equal => return Vec::new(),
    };
    let times = |p: &plan::Plan| p.time_map().times().to_vec();
    made.into_iter()
        .filter_map(|(plan, names)| plan.ok().map(|plan| (plan, names)))
        .filter(|(plan, _)| {
            plan.time_map().len() == target && tried.is_none_or(|t| times(t) != times(plan))
        })
        .collect()
}

/// Source times (frames of `motion`) of [`balanced_plan`], for [`patch::PatchInit::Planned`];
/// `None` for a summary (unless `summaries`), or when the plan cannot play at the source's mean
/// joint speed (within [`PLANNED_MAX_SPEED_ERROR`]), and the synthesis then starts from the plain
/// resample.
pub(super) fn planned_times(
    motion: &Motion,
    body: &BodyFrame,
    target: usize,
    summaries: bool,
    costs: &CostTables,
) -> Option<Vec<f64>> {
    // Summaries start from the plain resample unless `summaries` (the speed check's other
    // initialization): from a balanced plan, 01_01 and cmu_salsa_10 at 0.5x came out at 0.89x
    // and 0.88x of the source's joint speed (1.03x and 0.90x from the resample), pirouette and
    // dancing41-1 at 0.95x and 1.01x (1.09x and 0.93x).
    if target < motion.num_frames() && !summaries {
        return None;
    }
    let (plan, chain) = balanced_plan(motion, body, target, costs)?;
    ((plan.played_speed - 1.0).abs() <= PLANNED_MAX_SPEED_ERROR || chain)
        .then(|| plan.time_map().times().to_vec())
}

pub(super) fn synthesize_patch(
    features: &FeatureMatrix,
    target: usize,
    patch_config: &PatchConfig,
    seed: u64,
    planned: Option<&[f64]>,
    progress: &mut dyn FnMut(Progress),
) -> Result<Synthesized, RetimeError> {
    let seed = match patch_config.init {
        patch::PatchInit::Noisy { .. } => Some(seed),
        _ => None,
    };
    let mut report = |p: &patch::Progress| {
        let done = p.level as f64 * p.iterations as f64 + p.iteration as f64;
        let total = (p.levels * p.iterations).max(1) as f64;
        progress(Progress { stage: "patch synthesis", fraction: done / total })
    };
    let result =
        patch::synthesize_from(view(features)?, target, patch_config, seed, planned, &mut report)?;
    let synthesized = features.with_data(target, result.data)?;
    Synthesized::patched(&synthesized, result.source_times, result.stats)
}

/// `plan` of `features`: its source frames, seams crossfaded and polished with `polish`,
/// leaving `protected` alone ([`speed_check::Alternative::Plan`] plays one with the default polish and
/// nothing protected; the content check its other plans with its own).
pub(super) fn polished(
    features: &FeatureMatrix,
    plan: &plan::Plan,
    protected: &[plan::ScoredRange],
    polish: &PolishConfig,
) -> Result<Synthesized, RetimeError> {
    let (matrix, stats) = polished_plan(features, plan, protected, polish)?;
    let (motion, contacts) = (decode(&matrix)?, decode_contacts(&matrix));
    Ok(Synthesized::of_plan(motion, contacts, plan, Some(stats)))
}
