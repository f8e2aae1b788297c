//! The speed checks that end the patch and content methods: the finished result is measured
//! and, when it plays off the source's speed, the alternatives are finished too and the
//! nearest kept (see [`crate::speed_check`] for the measures and the choice).

use std::ops::ControlFlow;

use super::plans::{
    PLANNED_MAX_SPEED_ERROR, SPEED_PLAN_MAX_CELLS, balanced_plan, nearest_speed_plan,
    one_seam_plans, polished, synthesize_patch,
};
use super::post::{Finished, Post};
use super::{Progress, RetimeConfig, RetimeError, Stopwatch, Synthesized};
use crate::cleanup::{CleanupConfig, TranslationMode};
use crate::content::{ContentConfig, ContentReport, OtherPlan, PolishConfig, rendered_plan};
use crate::in_order::{pool_width, take_in_order};
use crate::patch::{self, PatchConfig};
use crate::speed_check::{self, Alternative, SpeedCheck, SpeedMeter};

/// The result of a speed check's `candidates` (measures of `results`, in the same order) that
/// [`speed_check::choose`] picks, with the check recorded on it.
fn keep_chosen(
    candidates: Vec<speed_check::Candidate>,
    mut results: Vec<(Synthesized, Finished)>,
) -> (Synthesized, Finished) {
    let chosen = speed_check::choose(&candidates);
    let (mut kept, finished) = results.swap_remove(chosen);
    kept.speed_check = Some(SpeedCheck { candidates, chosen });
    (kept, finished)
}

/// A candidate of a speed check: its measures, what was synthesized and its finished output.
type Made = (speed_check::Candidate, Synthesized, Finished);

/// The content speed check's candidates so far, their results and the stage of the last.
type Taken = (Vec<speed_check::Candidate>, Vec<(Synthesized, Finished)>, Option<usize>);

/// The content method's check of the finished result's speed: the plan's estimate counts
/// the source frames it plays, not what the seam polish and the clean-up take out (seconds
/// 11-22 of formats/A_test at 2x: planned 1.02, polished and cleaned up 0.83). When `first`
/// plays more than [`ContentConfig::speed_goal`] off the input's speed, its plan rendered in
/// pose space instead of polished (the same source frames, every distinctive window as
/// whole) is finished too, and so is each of `others` (plans drawn for speed whose seams move
/// the played speed too much for their estimate to be trusted), polished as `first` was; the
/// nearest candidate is kept as the patch check keeps one. Not for clips whose plan table
/// exceeds [`SPEED_PLAN_MAX_CELLS`].
pub(super) fn content_checked(
    first: Synthesized,
    others: Vec<OtherPlan>,
    post: &Post<'_>,
    content_config: &ContentConfig,
    watch: &mut Stopwatch,
) -> Result<(Synthesized, Finished), RetimeError> {
    let finished = post.finish(&first, Some(&mut *watch))?;
    let tolerance = content_config.speed_goal;
    let body = &post.features.meta().body;
    // Not for clips whose plan table exceeds SPEED_PLAN_MAX_CELLS: a second finished output
    // of 50,000 frames took the 100,000-frame summary at 30 fps from 753 to 885 MiB.
    let long =
        post.internal.num_frames().saturating_mul(post.internal_target) > SPEED_PLAN_MAX_CELLS;
    let meter = (tolerance > 0.0 && content_config.polish.enabled && !long)
        .then(|| SpeedMeter::new(post.motion, body, &post.features.meta().feet, post.stats))
        .flatten();
    let (Some(meter), Some(report)) = (meter, first.content.clone()) else {
        return Ok((first, finished));
    };
    let mut candidates = vec![meter.measure("as configured", &finished.output, &finished.cleanup)];
    let mut results = vec![(first, finished)];
    if !speed_check::within(&candidates[0], tolerance) {
        // The plan rendered in pose space, then the others stage by stage, the least given up
        // first, until one plays within the goal; each is finished on its own, a few at a time
        // (`take_in_order`).
        let mut others = others;
        others.sort_by_key(|o| o.stage);
        let jobs: Vec<Option<&OtherPlan>> =
            std::iter::once(None).chain(others.iter().map(Some)).collect();
        let make = |job: &Option<&OtherPlan>| -> Result<Made, RetimeError> {
            let Some(other) = job else {
                let (motion, contacts) = rendered_plan(post.internal, post.features, &report.plan)?;
                let mut rendered = Synthesized::of_plan(motion, contacts, &report.plan, None);
                rendered.content = Some(ContentReport { polish: None, ..report.clone() });
                let finished = post.finish(&rendered, None)?;
                let name = speed_check::CONTENT_RENDERED_NAME;
                return Ok((
                    meter.measure(name, &finished.output, &finished.cleanup),
                    rendered,
                    finished,
                ));
            };
            let mut polished =
                polished(post.features, &other.plan, &other.protected, &content_config.polish)?;
            let mut relaxed = report.relaxed.clone();
            relaxed.push(other.relaxed.clone());
            let name = format!("{} ({})", speed_check::CONTENT_OVERLAP_NAME, other.relaxed);
            let polish = polished.patch_stats.clone();
            polished.content = Some(report.for_plan(other.plan.clone(), relaxed, polish));
            let finished = post.finish(&polished, None)?;
            let measured = meter.measure(&name, &finished.output, &finished.cleanup);
            let candidate = speed_check::Candidate { into_window_edges: true, ..measured };
            Ok((candidate, polished, finished))
        };
        // Another stage only while no candidate plays within the goal.
        let wanted = |(candidates, _, stage): &Taken, job: &Option<&OtherPlan>| {
            job.is_none_or(|other| {
                *stage == Some(other.stage)
                    || !candidates.iter().any(|c| speed_check::within(c, tolerance))
            })
        };
        let mut taken: Taken = (candidates, results, None);
        take_in_order(&jobs, pool_width(), &mut taken, wanted, make, |taken, job, made| {
            let (candidate, synthesized, finished) = made?;
            taken.0.push(candidate);
            taken.1.push((synthesized, finished));
            if let Some(other) = job {
                taken.2 = Some(other.stage);
            }
            Ok::<_, RetimeError>(ControlFlow::Continue(()))
        })?;
        (candidates, results, _) = taken;
        watch.lap("speed check");
    }
    Ok(keep_chosen(candidates, results))
}

/// The patch method's speed check (see [`speed_check`]): `first` (synthesized with
/// `patch_config`, from the source times `first_planned` when given) is finished and kept when
/// its mean joint speed is within the tolerance of the input's; otherwise the alternatives are
/// synthesized and finished too, and the candidate nearest the input's speed is kept. `watch`
/// gets the first candidate's stages and one "speed check" lap for the alternatives.
pub(super) fn speed_checked(
    first: Synthesized,
    post: &Post<'_>,
    patch_config: &PatchConfig,
    first_planned: Option<&[f64]>,
    watch: &mut Stopwatch,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Synthesized, Finished), RetimeError> {
    let finished = post.finish(&first, Some(&mut *watch))?;
    let tolerance = patch_config.speed_check;
    let noisy = matches!(patch_config.init, patch::PatchInit::Noisy { .. });
    let body = &post.features.meta().body;
    // Expansions try the plan alone: the other syntheses on hands/leapmotion at 2x traded the
    // share of the clip shown (0.96 -> 0.46) for speed (0.56 -> 0.67), and a plan of an
    // expansion plays every source frame.
    let summary = post.internal_target < post.internal.num_frames();
    let meter = (tolerance > 0.0 && !noisy)
        .then(|| SpeedMeter::new(post.motion, body, &post.features.meta().feet, post.stats))
        .flatten();
    let Some(meter) = meter else { return Ok((first, finished)) };
    let name = if first_planned.is_some() { "as configured, from a plan" } else { "as configured" };
    let mut candidates = vec![meter.measure(name, &finished.output, &finished.cleanup)];
    let mut results = vec![(first, finished)];
    if !speed_check::within(&candidates[0], tolerance) {
        let frames = post.internal.num_frames();
        let large = summary && frames.saturating_mul(post.internal_target) > SPEED_PLAN_MAX_CELLS;
        let balanced =
            (!large).then(|| balanced_plan(post.internal, body, post.internal_target, post.costs));
        let balanced = balanced.flatten();
        let balanced_times = balanced
            .as_ref()
            .filter(|(plan, _)| (plan.played_speed - 1.0).abs() <= PLANNED_MAX_SPEED_ERROR)
            .map(|(plan, _)| plan.time_map().times().to_vec());
        let alternatives = speed_check::ALTERNATIVES
            .iter()
            .filter(|&&a| summary || matches!(a, Alternative::Plan | Alternative::Chunks));
        for &alternative in alternatives {
            let (name, config, planned) = match alternative {
                Alternative::Alpha1 if patch_config.alpha < 1.0 => {
                    let config = PatchConfig { alpha: 1.0, ..patch_config.clone() };
                    ("alpha 1", config, first_planned.map(<[f64]>::to_vec))
                }
                Alternative::Alpha1 => continue,
                Alternative::OtherInit if first_planned.is_some() => {
                    let config = PatchConfig {
                        init: patch::PatchInit::OrderKeeping,
                        ..patch_config.clone()
                    };
                    ("plain resample", config, None)
                }
                Alternative::OtherInit => {
                    let Some(planned) = balanced_times.clone() else { continue };
                    let config =
                        PatchConfig { init: patch::PatchInit::Planned, ..patch_config.clone() };
                    ("from a speed-balanced plan", config, Some(planned))
                }
                Alternative::Chunks => {
                    let init =
                        patch::PatchInit::SpeedKeeping { chunk_frames: speed_check::CHUNK_FRAMES };
                    if patch_config.init == init {
                        continue;
                    }
                    ("from 1 s chunks", PatchConfig { init, ..patch_config.clone() }, None)
                }
                Alternative::Plan if large => continue,
                Alternative::Plan => {
                    let (internal, target) = (post.internal, post.internal_target);
                    let first = balanced.as_ref().map(|p| &p.0);
                    let nearest = nearest_speed_plan(internal, body, target, first, post.costs);
                    let others =
                        one_seam_plans(internal, body, target, nearest.as_ref(), post.costs);
                    let names = [speed_check::PLAN_NAME, speed_check::RENDERED_PLAN_NAME];
                    let plans = nearest.map(|p| (p, names)).into_iter();
                    for (plan, [polished_name, rendered_name]) in plans.chain(others) {
                        let polished =
                            polished(post.features, &plan, &[], &PolishConfig::default())?;
                        let (motion, contacts) = rendered_plan(internal, post.features, &plan)?;
                        let rendered = Synthesized::of_plan(motion, contacts, &plan, None);
                        for (name, result) in [(polished_name, polished), (rendered_name, rendered)]
                        {
                            let finished = post.finish(&result, None)?;
                            candidates.push(meter.measure(
                                name,
                                &finished.output,
                                &finished.cleanup,
                            ));
                            results.push((result, finished));
                        }
                    }
                    continue;
                }
            };
            let mut report = |p: Progress| {
                progress(Progress { stage: "patch synthesis (speed check)", fraction: p.fraction })
            };
            let result = synthesize_patch(
                post.features,
                post.internal_target,
                &config,
                post.config.seed,
                planned.as_deref(),
                &mut report,
            )?;
            let finished = post.finish(&result, None)?;
            candidates.push(meter.measure(name, &finished.output, &finished.cleanup));
            results.push((result, finished));
        }
        if !summary {
            turned_round(post, &meter, tolerance, &mut candidates, &mut results)?;
        }
        watch.lap("speed check");
    }
    Ok(keep_chosen(candidates, results))
}

/// How many of the speed check's candidates, nearest the source's speed first, [`turned_round`]
/// finishes again.
const TURNED_CANDIDATES: usize = 3;

/// For an expansion of an in-place clip whose candidates all play too slowly: the
/// [`TURNED_CANDIDATES`] nearest the source's speed finished again, turning round where their
/// root would leave the source's range, and added to `candidates` and `results` (those that
/// turned). A clip that steps forward as it moves (a kata) but comes back too little to count
/// as locomotion replays its travel in an expansion, and the in-place control squeezes that
/// travel out of every frame, which slows the whole body down. *Measured here* (`mosum eval`,
/// 2x by the patch method, joint speed over the source's): seconds 15-20 of cmu/01_01 0.93 ->
/// 0.95, every candidate before it between 0.81 and 0.93 (seconds 5-10 of cmu/cmu_martial_04
/// 0.85 -> 0.96 with the plans of session 12); as the default for every in-place expansion it
/// also turned dances that kept their speed without it (cmu/002_05 at 2x faced away for most
/// of the result).
fn turned_round(
    post: &Post<'_>,
    meter: &SpeedMeter<'_>,
    tolerance: f64,
    candidates: &mut Vec<speed_check::Candidate>,
    results: &mut Vec<(Synthesized, Finished)>,
) -> Result<(), RetimeError> {
    let cleanup = &post.config.cleanup;
    let in_place = cleanup.translation.resolved(post.stats.kind) == TranslationMode::InPlace;
    let chosen = &candidates[speed_check::choose(candidates)];
    if !in_place
        || cleanup.turn_in_place
        || chosen.speed_ratio >= 1.0
        || speed_check::within(chosen, tolerance)
    {
        return Ok(());
    }
    let config = RetimeConfig {
        cleanup: CleanupConfig { turn_in_place: true, ..cleanup.clone() },
        ..post.config.clone()
    };
    let turning = Post { config: &config, ..*post };
    // The nearest few only: each is a second finished output (and a copy of its synthesis),
    // which a long clip's memory would feel.
    let mut nearest: Vec<usize> = (0..results.len()).collect();
    nearest.sort_by(|&a, &b| candidates[a].error().total_cmp(&candidates[b].error()));
    nearest.truncate(TURNED_CANDIDATES);
    for index in nearest {
        let finished = turning.finish(&results[index].0, None)?;
        if finished.cleanup.frames_turned == 0 {
            continue;
        }
        let name = format!("{}{}", candidates[index].name, speed_check::TURNED_SUFFIX);
        candidates.push(meter.measure(&name, &finished.output, &finished.cleanup));
        results.push((results[index].0.clone(), finished));
    }
    Ok(())
}
