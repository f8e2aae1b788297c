//! Planner tests on the demo dance, with its ground-truth labels as the protected segments:
//! spin 270..390, jump 570..660 and kneel 870..990 are unique, the rest common.
#![allow(clippy::single_range_in_vec_init)]

use std::ops::Range;
use std::sync::OnceLock;

use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::Motion;
use mosum_motion::demo::{DemoConfig, SegmentKind, demo};

use super::*;

pub(super) struct Fixture {
    pub(super) motion: Motion,
    pub(super) body: BodyFrame,
    pub(super) protected: Vec<ScoredRange>,
    pub(super) uniqueness: Vec<f32>,
}

/// The demo with scores spin 0.9, jump 0.8, kneel 1.0; uniqueness 1 in unique segments, 0
/// elsewhere, plus up to 0.05 of deterministic noise.
pub(super) fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let demo = demo(&DemoConfig::default());
        let body = BodyFrame::detect(&demo.motion, &BodyConfig::default()).unwrap();
        let scores = [0.9, 0.8, 1.0];
        let protected: Vec<ScoredRange> = demo
            .labels
            .segments
            .iter()
            .filter(|s| s.kind == SegmentKind::Unique)
            .zip(scores)
            .map(|(s, score)| ScoredRange { range: s.start_frame..s.end_frame, score })
            .collect();
        let mut uniqueness: Vec<f32> = (0..demo.motion.num_frames())
            .map(|f| 0.05 * (0.5 + 0.5 * ((f as f32) * 12.9898).sin()))
            .collect();
        for p in &protected {
            uniqueness[p.range.clone()].iter_mut().for_each(|u| *u += 1.0);
        }
        Fixture { motion: demo.motion, body, protected, uniqueness }
    })
}

fn input<'a>(f: &'a Fixture, keep: &'a [Range<usize>], drop: &'a [Range<usize>]) -> PlanInput<'a> {
    PlanInput {
        motion: &f.motion,
        uniqueness: &f.uniqueness,
        protected: &f.protected,
        keep,
        drop,
        body: &f.body,
        costs: None,
    }
}

fn plan_to(target: usize) -> Plan {
    plan(&input(fixture(), &[], &[]), target, &PlanConfig::default()).unwrap()
}

/// How often each source frame is shown: the number of pieces that pass over it (a frame
/// sampled twice in a row by a slowed piece counts once).
fn times_shown(plan: &Plan, frames: usize) -> Vec<usize> {
    let map = plan.time_map();
    let mut counts = vec![0; frames];
    for piece in &plan.pieces {
        let times = &map.times()[piece.output_start..piece.output_start + piece.frames];
        let mut last = None;
        for &t in times {
            let frame = (t.floor() as usize).min(frames - 1);
            if last != Some(frame) {
                counts[frame] += 1;
                last = Some(frame);
            }
        }
    }
    counts
}

fn unique_frames(f: &Fixture) -> Vec<usize> {
    f.protected.iter().flat_map(|p| p.range.clone()).collect()
}

fn is_unique(f: &Fixture, frame: usize) -> bool {
    f.protected.iter().any(|p| p.range.contains(&frame))
}

/// Every unique frame appears exactly once, as an exact time.
fn assert_unique_frames_once(f: &Fixture, p: &Plan) {
    let map = p.time_map();
    let counts = times_shown(p, f.motion.num_frames());
    for frame in unique_frames(f) {
        assert_eq!(counts[frame], 1, "unique frame {frame} shown {} times", counts[frame]);
        assert!(map.times().contains(&(frame as f64)), "unique frame {frame} not exact");
    }
}

#[test]
fn summary_to_40_percent_keeps_every_unique_figure_whole_in_order() {
    let f = fixture();
    let p = plan_to(456);
    assert_eq!(p.kind, PlanKind::Summary);
    assert_eq!(p.message, None);
    assert!(p.segments.iter().all(|s| s.fate == SegmentFate::Kept));
    assert_unique_frames_once(f, &p);
    // In order: the unique frames appear in increasing output position.
    let times = p.time_map();
    let positions: Vec<usize> = unique_frames(f)
        .iter()
        .map(|&u| times.times().iter().position(|&t| t == u as f64).unwrap())
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]));
    // Padded with common material, not unique frames only.
    assert!(p.pieces.iter().filter(|x| !x.protected).map(|x| x.frames).sum::<usize>() >= 100);
}

#[test]
fn expansion_to_250_percent_plays_unique_figures_once_and_repeats_only_common() {
    let f = fixture();
    let p = plan_to(2850);
    assert_eq!(p.kind, PlanKind::Expansion);
    assert_unique_frames_once(f, &p);
    let counts = times_shown(&p, f.motion.num_frames());
    // The whole source plays at least once.
    assert!(counts.iter().all(|&c| c >= 1));
    let repeated = (0..counts.len()).filter(|&i| counts[i] > 1);
    assert!(repeated.clone().count() > 300);
    assert!(repeated.into_iter().all(|i| !is_unique(f, i)));
}

#[test]
fn plans_sharing_cost_tables_equal_plans_computing_their_own() {
    let f = fixture();
    let tables = CostTables::default();
    let shared = PlanInput { costs: Some(&tables), ..input(f, &[], &[]) };
    let loose = PlanConfig { cost_percentile: 30.0, min_run_secs: 0.3, ..PlanConfig::default() };
    for config in [PlanConfig::default(), loose] {
        for target in [456, 2850] {
            let alone = plan(&input(f, &[], &[]), target, &config).unwrap();
            let first = plan(&shared, target, &config).unwrap();
            let again = plan(&shared, target, &config).unwrap();
            assert_eq!(alone, first, "target {target}");
            assert_eq!(alone, again, "target {target}");
        }
    }
    // One table: the two settings differ in their percentile and runs, not their window; each
    // found its own cut points on it once.
    assert_eq!(format!("{tables:?}"), "CostTables { tables: 1, found: 2 }");
}

#[test]
fn loops_last_at_least_the_shortest_loop() {
    let f = fixture();
    let fps = f.motion.fps();
    let loop_frames = |p: &Plan| -> Vec<usize> {
        p.cuts.iter().filter(|c| c.to <= c.from).map(|c| c.from + 1 - c.to).collect()
    };
    let plain = plan(&input(f, &[], &[]), 2850, &PlanConfig::default()).unwrap();
    let shortest = (PlanConfig::default().min_run_secs * fps).round() as usize;
    assert!(loop_frames(&plain).iter().all(|&l| l >= shortest));
    // The demo at 2.5x replays loops shorter than 2 s; with 2 s loops at least, none is.
    let two_secs = (2.0 * fps).round() as usize;
    assert!(loop_frames(&plain).iter().any(|&l| l < two_secs), "{:?}", loop_frames(&plain));
    let config = PlanConfig { min_loop_secs: 2.0, ..PlanConfig::default() };
    let long = plan(&input(f, &[], &[]), 2850, &config).unwrap();
    assert_eq!(long.time_map().len(), 2850);
    let loops = loop_frames(&long);
    assert!(!loops.is_empty() && loops.iter().all(|&l| l >= two_secs), "{loops:?}");
    let bad = PlanConfig { min_loop_secs: -1.0, ..PlanConfig::default() };
    assert!(plan(&input(f, &[], &[]), 2850, &bad).is_err());
}

#[test]
fn loops_into_protected_edges_replay_only_the_edges() {
    let f = fixture();
    let overlap_secs = 0.5;
    let config = PlanConfig { loop_overlap_secs: overlap_secs, ..PlanConfig::default() };
    let edge = (overlap_secs * f.motion.fps()).round() as usize;
    let p = plan(&input(f, &[], &[]), 2850, &config).unwrap();
    assert_eq!(p.time_map().len(), 2850);
    let counts = times_shown(&p, f.motion.num_frames());
    assert!(counts.iter().all(|&c| c >= 1));
    let mut edges_replayed = 0;
    for segment in &f.protected {
        let range = segment.range.clone();
        let middle = range.start + range.len() / 2;
        assert_eq!(counts[middle], 1, "{range:?}: its middle frame replays");
        for frame in range.clone().filter(|&i| counts[i] > 1) {
            let near_edge = frame < range.start + edge || frame >= range.end - edge;
            assert!(near_edge, "{range:?}: frame {frame} replays {} times", counts[frame]);
            edges_replayed += 1;
        }
    }
    // Without the overlap no protected frame replays; with it, the demo's loops use the edges.
    let strict = plan_to(2850);
    let strict_counts = times_shown(&strict, f.motion.num_frames());
    assert!(f.protected.iter().all(|s| s.range.clone().all(|i| strict_counts[i] == 1)));
    assert!(edges_replayed > 0, "no loop ran into a protected edge");
}

#[test]
fn lands_exactly_on_many_targets_within_the_speed_slack() {
    let f = fixture();
    let s = f.motion.num_frames();
    let factors = [0.2, 0.3, 0.45, 0.6, 0.75, 0.9, 0.97, 1.0, 1.03, 1.2, 1.7, 2.0, 3.3, 5.0, 10.0];
    for factor in factors {
        let target = (s as f64 * factor).round() as usize;
        let p = plan_to(target);
        assert_eq!(p.time_map().len(), target, "factor {factor}");
        assert_eq!(p.pieces.iter().map(|x| x.frames).sum::<usize>(), target);
        for piece in &p.pieces {
            assert!((piece.speed - 1.0).abs() <= 0.05 + 1e-9, "factor {factor}: {piece:?}");
            if piece.protected {
                assert_eq!(piece.speed, 1.0);
            }
        }
        for (t, piece) in p
            .time_map()
            .times()
            .iter()
            .zip(p.pieces.iter().flat_map(|x| std::iter::repeat_n(x, x.frames)))
        {
            assert!(*t >= piece.source.start as f64 && *t <= (piece.source.end - 1) as f64);
        }
    }
}

#[test]
fn summaries_are_monotone_in_source_time() {
    for target in [228, 400, 570, 800, 1100] {
        let p = plan_to(target);
        assert_eq!(p.kind, PlanKind::Summary);
        assert_eq!(p.time_map().backward_steps(), 0, "target {target}");
    }
}

#[test]
fn too_short_target_drops_the_least_unique_segment_first_and_says_so() {
    let f = fixture();
    // 300 frames hold spin (120) and kneel (120) but not also the jump (90, least unique).
    let p = plan_to(300);
    let fates: Vec<SegmentFate> = p.segments.iter().map(|s| s.fate).collect();
    assert_eq!(fates, [SegmentFate::Kept, SegmentFate::DroppedForLength, SegmentFate::Kept]);
    let message = p.message.as_deref().unwrap();
    // The demo runs at 30 fps: the jump is 19.00-22.00 s.
    assert!(
        message.contains("dropped 1 of them") && message.contains("19.00-22.00 s"),
        "{message}"
    );
    let counts = times_shown(&p, f.motion.num_frames());
    assert!((570..660).all(|i| counts[i] == 0));
    assert!((270..390).chain(870..990).all(|i| counts[i] == 1));
}

#[test]
fn keep_and_drop_override_the_analysis() {
    let f = fixture();
    let keep = [100..160];
    let drop = [600..630, 1000..1050];
    let p = plan(&input(f, &keep, &drop), 570, &PlanConfig::default()).unwrap();
    let counts = times_shown(&p, f.motion.num_frames());
    assert!((100..160).all(|i| counts[i] == 1), "kept range played once");
    assert!((600..630).chain(1000..1050).all(|i| counts[i] == 0), "dropped ranges never play");
    assert!((570..600).chain(630..660).all(|i| counts[i] == 1), "the rest of the jump stays");
    // In an expansion too: dropped frames never play, kept ones once.
    let p = plan(&input(f, &keep, &drop), 2000, &PlanConfig::default()).unwrap();
    let shown = times_shown(&p, f.motion.num_frames());
    assert!((100..160).all(|i| shown[i] == 1));
    assert!((600..630).chain(1000..1050).all(|i| shown[i] == 0));
    // Keep and drop may not overlap; --keep more than fits is an error, not a silent drop.
    assert!(plan(&input(f, &[590..640], &drop), 570, &PlanConfig::default()).is_err());
    assert!(plan(&input(f, &[0..700], &[]), 570, &PlanConfig::default()).is_err());
}

#[test]
fn replays_are_spread_and_capped_at_2x() {
    let f = fixture();
    let config = PlanConfig::default();
    let p = plan_to(2 * f.motion.num_frames());
    assert_eq!(p.replay_cap, config.max_replays);
    let counts = times_shown(&p, f.motion.num_frames());
    let most = *counts.iter().max().unwrap();
    assert!(most <= 1 + config.max_replays, "a frame shown {most} times");
    // Different loops in different places: replayed frames in at least 5 of the 8 common stretches.
    let stretches = [0..270, 390..570, 660..870, 990..1140];
    for stretch in stretches {
        let replayed = stretch.clone().filter(|&i| counts[i] > 1).count();
        assert!(replayed * 4 > stretch.len(), "{stretch:?}: {replayed} replayed frames");
    }
}

/// Largest frame-to-frame root step, and largest root distance from the source's mean floor
/// position, in file units.
fn root_stats(motion: &Motion, body: &BodyFrame, centre: [f64; 2]) -> (f64, f64) {
    let roots: Vec<_> = (0..motion.num_frames()).map(|i| motion.root_position(i)).collect();
    let step = roots.windows(2).map(|w| (w[1] - w[0]).length()).fold(0.0, f64::max);
    let reach = roots
        .iter()
        .map(|&r| {
            let p = body.plane(r);
            (p[0] - centre[0]).hypot(p[1] - centre[1])
        })
        .fold(0.0, f64::max);
    (step, reach)
}

#[test]
fn rendering_keeps_root_steps_and_range_near_the_source() {
    let f = fixture();
    let s = f.motion.num_frames();
    let planes: Vec<[f64; 2]> = (0..s).map(|i| f.body.plane(f.motion.root_position(i))).collect();
    let centre = [0, 1].map(|k| planes.iter().map(|p| p[k]).sum::<f64>() / s as f64);
    let (source_step, source_reach) = root_stats(&f.motion, &f.body, centre);
    for target in [456, 570, 2280, 2850] {
        let p = plan_to(target);
        let out = render(&p, &f.motion, &f.body).unwrap();
        assert_eq!(out.num_frames(), target);
        let (step, reach) = root_stats(&out, &f.body, centre);
        // The largest step may be a source step itself, bent slightly by a seam blend next to it
        // (measured: 5.98478 against 5.98473 cm at 456 frames): 0.1% is no jump.
        assert!(
            step <= source_step * (1.0 + 1e-3),
            "{target}: root step {step:.6} > source {source_step:.6}"
        );
        assert!(reach <= 1.2 * source_reach, "{target}: reach {reach:.1} vs {source_reach:.1}");
    }
}

/// The frames of a protected piece (after its blend in) are the source's moved rigidly: every
/// joint steps exactly as in the source, so the render's drift correction cannot make a
/// replayed capture step larger than the source's largest.
#[test]
fn rendering_moves_protected_pieces_rigidly() {
    let f = fixture();
    let joints = f.motion.num_joints();
    let world = mosum_motion::world_positions_all(&f.motion);
    let tolerance = 1e-9 * f.body.body_height;
    for target in [570, 2280, 2850] {
        let p = plan_to(target);
        let out = render(&p, &f.motion, &f.body).unwrap();
        let rendered = mosum_motion::world_positions_all(&out);
        let times = p.time_map();
        let mut checked = 0;
        for piece in p.pieces.iter().filter(|piece| piece.protected) {
            let start = piece.output_start + piece.blend_in_frames + 1;
            for o in start..piece.output_start + piece.frames {
                let (t, u) = (times.times()[o - 1], times.times()[o]);
                assert_eq!((t.fract(), u - t), (0.0, 1.0), "{target}: frame {o} is a copy");
                let s = t as usize;
                for j in 0..joints {
                    let source = (world[(s + 1) * joints + j] - world[s * joints + j]).length();
                    let step = (rendered[o * joints + j] - rendered[(o - 1) * joints + j]).length();
                    assert!((step - source).abs() <= tolerance, "{target}: frame {o} joint {j}");
                }
                checked += 1;
            }
        }
        assert!(checked > 100, "{target}: {checked} protected steps");
    }
}

#[test]
fn all_pairs_costs_match_the_direct_distance_and_are_symmetric() {
    let f = fixture();
    let config = PlanConfig::default();
    let costs = transition_costs(&f.motion, &f.body, &config);
    let world = mosum_motion::world_positions_all(&f.motion);
    let joints = f.motion.num_joints();
    let s = f.motion.num_frames();
    let window = |frame: usize| -> Vec<[f64; 3]> {
        (0..10)
            .map(|o| (frame + o).saturating_sub(5).min(s - 1))
            .flat_map(|g| world[g * joints..(g + 1) * joints].to_vec())
            .map(|p| {
                let [u, v] = f.body.plane(p);
                [u, v, f.body.height(p)].map(|x| x / f.body.body_height)
            })
            .collect()
    };
    for (a, b) in [(0, 1), (3, 500), (100, 160), (700, 1139), (1139, 2), (300, 300)] {
        let direct = aligned_distance(&window(a), &window(b));
        let matrix = f64::from(costs.cost(a, b));
        assert!((direct - matrix).abs() < 1e-5 + 1e-3 * direct, "{a},{b}: {direct} vs {matrix}");
        assert_eq!(costs.cost(a, b), costs.cost(b, a));
    }
    assert_eq!(costs.cost(42, 42), 0.0);
    assert!(!costs.candidates().is_empty());
    assert!(costs.candidates().iter().all(|c| c.cost <= costs.threshold() && c.from < c.to));
}

/// (largest joint step, mean joint speed, foot sliding: mean floor speed of the Foot/Toe
/// joints when low and slow), file units per frame.
fn naturalness(motion: &Motion, body: &BodyFrame) -> (f64, f64, f64) {
    let world = mosum_motion::world_positions_all(motion);
    let joints = motion.num_joints();
    let feet: Vec<usize> = (0..joints)
        .filter(|&j| {
            let name = &motion.skeleton().joint(j).name;
            name.ends_with("Foot") || name.ends_with("Toe")
        })
        .collect();
    let (mut largest, mut total, mut slide, mut contacts) = (0.0f64, 0.0, 0.0, 0usize);
    for f in 1..motion.num_frames() {
        for j in 0..joints {
            let (a, b) = (world[(f - 1) * joints + j], world[f * joints + j]);
            let step = (b - a).length();
            largest = largest.max(step);
            total += step;
            if feet.contains(&j) && body.height(b) - body.floor_height < 0.06 * body.body_height {
                let (p, q) = (body.plane(a), body.plane(b));
                let floor_step = (p[0] - q[0]).hypot(p[1] - q[1]);
                if floor_step < 0.01 * body.body_height {
                    slide += floor_step;
                    contacts += 1;
                }
            }
        }
    }
    let steps = ((motion.num_frames() - 1) * joints) as f64;
    (largest, total / steps, slide / contacts.max(1) as f64)
}

#[test]
fn rendering_stays_natural_on_the_demo() {
    // Measured on the demo (largest joint step / mean joint speed / sliding, as ratios to the
    // source): 0.5x 1.00 / 0.96 / 1.27; 2x 1.00 / 0.97 / 1.16; 2.5x 1.00 / 0.95 / 1.18. The
    // foot clean-up (crate::cleanup) pins the feet afterwards.
    let f = fixture();
    let (step, speed, slide) = naturalness(&f.motion, &f.body);
    for target in [570, 2280, 2850] {
        let out = render(&plan_to(target), &f.motion, &f.body).unwrap();
        let (s2, v2, l2) = naturalness(&out, &f.body);
        assert!(s2 <= step * 1.001, "{target}: largest step {s2} > {step}");
        assert!((0.9..=1.1).contains(&(v2 / speed)), "{target}: speed ratio {}", v2 / speed);
        assert!(l2 <= 1.4 * slide, "{target}: sliding ratio {}", l2 / slide);
    }
}

#[test]
fn long_clips_are_summarized_span_by_span_with_the_same_guarantees() {
    // A table limit of 400 000 cells makes the demo (1140 frames, 570 or 800 output frames:
    // 0.68 M or 0.96 M cells) too large for one table, and no span may grow to the whole clip:
    // it is planned in spans of about 420 frames, joined without cuts.
    let f = fixture();
    let config = PlanConfig { max_dp_cells: 400_000, ..PlanConfig::default() };
    for target in [570, 800] {
        let p = plan(&input(f, &[], &[]), target, &config).unwrap();
        assert_eq!(p.kind, PlanKind::Summary);
        assert_eq!(p.time_map().len(), target);
        assert_eq!(p.time_map().backward_steps(), 0, "target {target}: order is kept");
        assert_eq!(p.message, None, "target {target}: every unique figure fits");
        assert_unique_frames_once(f, &p);
        assert!(!p.cuts.is_empty(), "target {target}: common material was cut");
        for piece in &p.pieces {
            assert!((piece.speed - 1.0).abs() <= 0.05 + 1e-9, "{piece:?}");
        }
        for cut in &p.cuts {
            assert!(cut.normalized_cost.is_finite() && cut.blend_frames >= 10, "{cut:?}");
        }
        let exact = plan(&input(f, &[], &[]), target, &PlanConfig::default()).unwrap();
        assert_eq!(exact.time_map().len(), target);
    }
    // Without room for spans of a few runs, the table is refused as before.
    let tiny = PlanConfig { max_dp_cells: 10_000, ..PlanConfig::default() };
    assert!(matches!(
        plan(&input(f, &[], &[]), 570, &tiny),
        Err(PlanError::TooLarge { limit: 10_000, .. })
    ));
}

#[test]
fn span_boundaries_avoid_protected_frames_and_shares_sum_to_the_target() {
    let s = 1000;
    let mut protected = vec![false; s];
    protected[180..260].iter_mut().for_each(|p| *p = true);
    let forbidden = vec![false; s];
    let spans = summarize::span_bounds(&protected, &forbidden, 15, 200);
    assert_eq!(spans.first().map(|r| r.start), Some(0));
    assert_eq!(spans.last().map(|r| r.end), Some(s));
    for pair in spans.windows(2) {
        assert_eq!(pair[0].end, pair[1].start);
        let b = pair[0].end;
        assert!((b - 15..b + 15).all(|f| !protected[f]), "boundary {b} is clear");
        assert!(pair[0].len() >= 100);
    }
    let shares = summarize::span_shares(&protected, &forbidden, &spans, 500);
    assert_eq!(shares.iter().sum::<usize>(), 500);
    for (span, share) in spans.iter().zip(&shares) {
        let kept = span.clone().filter(|&f| protected[f]).count();
        assert!(*share >= kept, "{span:?} holds its protected frames");
    }
}

/// Mean energy (joint speed over the clip's mean, minus 1) of the source frames the pieces play.
fn played_energy(plan: &Plan, energy: &[f64]) -> f64 {
    let (sum, count) = plan.pieces.iter().fold((0.0, 0usize), |(sum, count), p| {
        (sum + energy[p.source.clone()].iter().sum::<f64>(), count + p.source.len())
    });
    sum / count.max(1) as f64
}

/// The mean played energy of the demo's plan of `target` frames with nothing protected, at the
/// speed balance's `tolerance`; checks the plan's length and its reported speed.
fn balanced_energy(f: &Fixture, tolerance: f64, target: usize) -> f64 {
    // Loops of any length (the balance's choice among more of them).
    let base = PlanConfig { min_loop_secs: 0.0, ..PlanConfig::default() };
    let context = Context::new(&input(f, &[], &[]), &base).unwrap();
    let config = PlanConfig { speed_tolerance: tolerance, ..base };
    let plan = plan(&input(f, &[], &[]), target, &config).unwrap();
    assert_eq!(plan.pieces.iter().map(|p| p.frames).sum::<usize>(), target);
    let energy = played_energy(&plan, &context.energy);
    assert!((plan.played_speed - 1.0 - energy).abs() < 1e-9);
    energy
}

#[test]
fn expansion_speed_balance_brings_the_played_speed_toward_the_source() {
    let f = fixture();
    let energy = |tolerance: f64, target: usize| balanced_energy(f, tolerance, target);
    // The demo's loops are already within the default 3 % (the plan is then left alone); a
    // tight tolerance must move the replays' mix toward the source's mean speed (to under 0.6
    // of the unbalanced distance: the replays' preference for taking the whole slack leaves
    // the 4x plan at 0.51).
    for factor in [3, 4, 8] {
        let target = f.motion.num_frames() * factor;
        let (off, default, tight) =
            (energy(0.0, target), energy(0.03, target), energy(0.001, target));
        assert!(off.abs() <= 0.03, "{factor}x: unbalanced {off}");
        assert_eq!(default, off, "{factor}x: a plan within the tolerance is kept");
        assert!(tight.abs() < 0.6 * off.abs(), "{factor}x: balanced {tight}, unbalanced {off}");
    }
}

#[test]
fn summary_speed_balance_brings_the_played_speed_toward_the_source() {
    let f = fixture();
    let energy = |tolerance: f64, target: usize| balanced_energy(f, tolerance, target);
    // Nothing protected: the summary picks what it cuts by transition cost and its small calm
    // weight, which on the demo favours calm material; a tight balance must move the played mix
    // toward the source's mean speed, and a plan already within the tolerance is left alone.
    let frames = f.motion.num_frames();
    let mut moved = 0;
    for share in [0.3, 0.5, 0.7] {
        let target = (frames as f64 * share) as usize;
        let (off, default, tight) =
            (energy(0.0, target), energy(0.03, target), energy(0.002, target));
        if off.abs() <= 0.03 {
            assert_eq!(default, off, "{share}: a plan within the tolerance is kept");
        } else {
            assert!(default.abs() <= off.abs(), "{share}: balanced {default}, unbalanced {off}");
        }
        if off.abs() > 0.01 {
            assert!(tight.abs() < off.abs(), "{share}: balanced {tight}, unbalanced {off}");
            moved += 1;
        }
    }
    assert!(moved > 0, "the demo's unbalanced summaries are never already balanced");
}

/// A plan of `target` frames of the demo made of `built`'s pieces and cuts, without drift
/// correction, for rendering.
fn built_plan(
    f: &Fixture,
    context: &Context,
    built: slack::Built,
    kind: PlanKind,
    target: usize,
) -> Plan {
    Plan {
        kind,
        source_frames: f.motion.num_frames(),
        target_frames: target,
        pieces: built.pieces,
        cuts: built.cuts,
        message: None,
        segments: vec![],
        common_speed: built.common_speed,
        replay_cap: 0,
        played_speed: 1.0,
        cost_threshold: f64::from(context.costs.threshold()),
        render: RenderSettings { drift_sigma_frames: 0.0, in_place_range: 1.0 },
    }
}

#[test]
fn cuts_into_protected_pieces_blend_before_them_and_leave_them_exact() {
    let f = fixture();
    let config = PlanConfig::default();
    let context = Context::new(&input(f, &[], &[]), &config).unwrap();
    // A route that jumps from common material straight onto a protected run (frames 600..760
    // of the demo are protected here), and from it onto common material again.
    let mut protected = vec![false; f.motion.num_frames()];
    protected[600..760].fill(true);
    let route = vec![0..200, 600..760, 900..1000];
    let target = 460;
    let built = slack::build(&context, &route, &protected, target, &config).unwrap();
    let into = built.cuts.iter().find(|c| c.to == 600).unwrap().clone();
    assert_eq!(into.blend_frames, 0, "{into:?}");
    assert!(into.blend_before_frames > 0, "{into:?}");
    let out_of = built.cuts.iter().find(|c| c.to == 900).unwrap();
    assert!(out_of.blend_frames > 0 && out_of.blend_before_frames == 0, "{out_of:?}");
    let plan = built_plan(f, &context, built, PlanKind::Summary, target);
    let seam = into.output_frame - into.blend_before_frames..into.output_frame;
    assert!(plan.seams().contains(&seam));
    let out = render(&plan, &f.motion, &f.body).unwrap();
    // Every joint below the root turns exactly as in the source over the protected piece, from
    // its first frame; the frames before it are blended towards its lead-in.
    let piece = plan.pieces.iter().find(|p| p.protected).unwrap();
    assert_eq!(piece.output_start, into.output_frame);
    for j in 0..piece.frames {
        let (o, s) = (piece.output_start + j, piece.source.start + j);
        for joint in 1..f.motion.num_joints() {
            let (a, b) = (out.rotation(o, joint), f.motion.rotation(s, joint));
            assert!(a.dot(b).abs() > 1.0 - 1e-9, "frame {o}, joint {joint}");
        }
    }
    let last_before = into.output_frame - 1;
    let lead_in = f.motion.rotation(599, 1);
    let unblended = f.motion.rotation(into.from, 1);
    let got = out.rotation(last_before, 1);
    assert!(
        got.dot(lead_in).abs() > got.dot(unblended).abs() - 1e-12,
        "not blended toward the lead-in"
    );
}

#[test]
fn a_loops_last_pass_blends_before_its_cut_so_first_and_last_pass_play_exactly() {
    let f = fixture();
    let config = PlanConfig::default();
    let context = Context::new(&input(f, &[], &[]), &config).unwrap();
    // A loop 100..250 over common material played three times, the last pass playing on to
    // 265; at the clip's speed.
    let protected = vec![false; f.motion.num_frames()];
    let route = vec![0..250, 100..250, 100..250, 100..265];
    let target = route.iter().map(|r| r.len()).sum();
    let built = slack::build(&context, &route, &protected, target, &config).unwrap();
    assert_eq!(built.common_speed, 1.0);
    let jumps: Vec<&Cut> = built.cuts.iter().filter(|c| c.to == 100).collect();
    assert_eq!(jumps.len(), 3, "{:?}", built.cuts);
    for cut in &jumps[..2] {
        assert!(cut.blend_frames > 0 && cut.blend_before_frames == 0, "{cut:?}");
    }
    let last = jumps[2];
    assert!(last.blend_frames == 0 && last.blend_before_frames > 0, "{last:?}");
    let last = last.clone();
    let plan = built_plan(f, &context, built, PlanKind::Expansion, target);
    let out = render(&plan, &f.motion, &f.body).unwrap();
    // The first pass plays 0..250 and the last 100..265 as in the source (every joint below
    // the root), so each window of the source plays whole in one of them.
    let exact = |output: Range<usize>, source: usize| {
        output.clone().all(|o| {
            (1..f.motion.num_joints()).all(|j| {
                let s = source + o - output.start;
                out.rotation(o, j).dot(f.motion.rotation(s, j)).abs() > 1.0 - 1e-9
            })
        })
    };
    assert!(exact(0..250, 0), "first pass");
    assert!(exact(last.output_frame..target, 100), "last pass");
    // Before that cut the third pass is blended towards the lead-in of frame 100.
    let before = last.output_frame - 1;
    let (got, lead_in, unblended) =
        (out.rotation(before, 1), f.motion.rotation(99, 1), f.motion.rotation(249, 1));
    assert!(got.dot(lead_in).abs() > got.dot(unblended).abs() - 1e-12, "not blended");
}

/// (output range, source start, speed) of each piece of `built`.
fn piece_spans(built: &slack::Built) -> Vec<(Range<usize>, usize, f64)> {
    let span = |p: &Piece| (p.output_start..p.output_start + p.frames, p.source.start, p.speed);
    built.pieces.iter().map(span).collect()
}

#[test]
fn a_loops_last_pass_takes_no_slack_when_the_earlier_replays_can() {
    let f = fixture();
    let config = PlanConfig::default();
    let context = Context::new(&input(f, &[], &[]), &config).unwrap();
    // A loop 100..250 over common material, its last pass playing on to 260, five frames short:
    // the middle pass (150 frames) takes them; the first and the last pass play at speed 1.
    let protected = vec![false; f.motion.num_frames()];
    let route = vec![0..250, 100..250, 100..260];
    let target = route.iter().map(|r| r.len()).sum::<usize>() - 5;
    let built = slack::build(&context, &route, &protected, target, &config).unwrap();
    let spans = piece_spans(&built);
    let last_pass = target - 160;
    for (output, _, speed) in &spans {
        if output.end <= 250 || output.start >= last_pass {
            assert_eq!(*speed, 1.0, "{spans:?}");
        } else {
            assert!(*speed > 1.0, "{spans:?}");
        }
    }
    assert_eq!(spans.last().unwrap().0.end, target);
}

#[test]
fn replays_of_protected_frames_take_the_slack_the_common_replays_cannot() {
    let f = fixture();
    let config = PlanConfig::default();
    let context = Context::new(&input(f, &[], &[]), &config).unwrap();
    // A loop 150..250 into protected frames 150..240, played three times more, the last pass
    // playing on to 300; eight frames short. Its common replays (20 frames) cannot take that
    // within the slack, so the protected replays before the last pass share it: the first pass
    // and the last play at speed 1 (windows across the loop's ends play whole there), and no
    // first-pass common frame is sped up.
    let mut protected = vec![false; f.motion.num_frames()];
    protected[150..240].fill(true);
    let route = vec![0..250, 150..250, 150..250, 150..300];
    let target = route.iter().map(|r| r.len()).sum::<usize>() - 8;
    let built = slack::build(&context, &route, &protected, target, &config).unwrap();
    let spans = piece_spans(&built);
    let last_pass = target - 150;
    let mut sped_up = 0;
    for (output, source, speed) in &spans {
        if output.end <= 250 || output.start >= last_pass {
            assert_eq!(*speed, 1.0, "{spans:?}");
        } else {
            assert!((speed - 1.0).abs() <= config.max_speed_slack + 1e-9, "{spans:?}");
            sped_up += usize::from(*speed > 1.0 && (150..240).contains(source));
        }
    }
    assert!(sped_up > 0, "no protected replay took the slack: {spans:?}");
    assert_eq!(spans.last().unwrap().0.end, target);
}

#[test]
fn expansions_put_the_speed_slack_on_the_replays() {
    let f = fixture();
    let mut replay_mode = 0;
    for target in [2280, 2500, 2850, 3100] {
        let p = plan_to(target);
        let mut reach = 0;
        let (mut first, mut replays) = (Vec::new(), Vec::new());
        for piece in p.pieces.iter().filter(|p| !p.protected) {
            if piece.source.start >= reach {
                first.push((piece.speed, piece.frames))
            } else {
                replays.push((piece.speed, piece.frames))
            }
            reach = reach.max(piece.source.end);
        }
        assert_eq!(p.source_frames, f.motion.num_frames());
        // A piece plays at the common speed up to the rounding of its own frame count.
        let shares =
            |&(s, frames): &(f64, usize)| (s - p.common_speed).abs() <= 1.0 / frames as f64 + 1e-9;
        if first.iter().all(|&(s, _)| s == 1.0) {
            // Replays take the slack: at the plan's common speed, but for those of a loop's
            // last pass, which play on into fresh frames at speed 1.
            assert!(replays.iter().all(|r| shares(r) || r.0 == 1.0), "{target}: {replays:?}");
            let sped = replays.iter().any(|&(s, _)| s != 1.0);
            replay_mode += usize::from(p.common_speed != 1.0 && sped);
        } else {
            // They could not (the slack would exceed its bound): every common piece shares it.
            assert!(first.iter().chain(&replays).all(shares), "{target}");
        }
    }
    // The loops' counts are chosen so that the replays can take the slack where some can:
    // on the demo every one of these targets.
    assert_eq!(replay_mode, 4, "plans that put their slack on the replays");
}

#[test]
fn many_short_kept_runs_fit_a_summary_with_little_spare() {
    // Nine 1 s runs, 3 s apart, protected; the target leaves about two shortest blends of
    // common material per gap between them. With one fixed bridge per gap the gaps' lengths
    // could not be made to sum to the target and runs were dropped.
    let f = fixture();
    let config = PlanConfig::default();
    let fps = f.motion.fps();
    let run = fps.round() as usize;
    let protected: Vec<ScoredRange> = (0..9)
        .map(|i| ScoredRange { range: 60 + 3 * run * i..60 + 3 * run * i + run, score: 1.0 })
        .collect();
    let kept: usize = protected.iter().map(|r| r.range.len()).sum();
    let blend_min = config.frames(fps).blend_min;
    let target = kept + 8 * 2 * blend_min + run;
    let input = PlanInput { protected: &protected, ..input(f, &[], &[]) };
    let p = plan(&input, target, &config).unwrap();
    assert_eq!(p.time_map().len(), target);
    assert!(p.segments.iter().all(|s| s.fate == SegmentFate::Kept), "{:?}", p.segments);
    let counts = times_shown(&p, f.motion.num_frames());
    for r in &protected {
        assert!(r.range.clone().all(|i| counts[i] == 1), "{:?}", r.range);
    }
    // A cut that lands on common material just before a kept run leaves at least the
    // shortest blend of source frames there.
    for pair in p.pieces.windows(2) {
        if !pair[0].protected && pair[1].protected && pair[0].blend_in_frames > 0 {
            assert!(pair[0].source.len() >= blend_min, "{:?}", pair[0]);
        }
    }
}

#[test]
fn loop_chain_plays_the_clip_once_then_one_long_loop_at_speed_1() {
    let f = fixture();
    let n = f.motion.num_frames();
    let config = PlanConfig::default();
    for target in [n, n + 7, 2 * n, 3 * n + 11] {
        let p = loop_chain(&input(f, &[], &[]), target, &config).unwrap();
        assert_eq!(p.kind, PlanKind::Expansion);
        let times = p.time_map();
        assert_eq!(times.len(), target);
        assert!(p.pieces.iter().all(|piece| (piece.speed - 1.0).abs() < 1e-12), "{:?}", p.pieces);
        assert_eq!(p.pieces[0].source.start, 0);
        // Every replay is the same loop, at least a third of the clip long (the last one cut
        // short), then maybe the rest of the clip from where the loop ends.
        let first_end = p.pieces[0].source.end;
        let tail = p.pieces.last().filter(|t| p.pieces.len() > 2 && t.source.start == first_end);
        let replays = &p.pieces[1..p.pieces.len() - usize::from(tail.is_some())];
        for piece in replays {
            assert_eq!(piece.source.start, p.pieces[1].source.start);
            if piece.source.end == first_end {
                assert!(3 * piece.source.len() >= n, "{:?}", piece.source);
            }
        }
        assert!((p.played_speed - 1.0).abs() < 0.05, "{target}: {}", p.played_speed);
        let shown = times_shown(&p, n);
        let missing = shown.iter().filter(|&&c| c == 0).count();
        assert!(missing <= n / 20, "{target}: {missing} frames never shown");
    }
    assert!(loop_chain(&input(f, &[], &[]), n - 1, &config).is_err());
}

#[test]
fn a_turned_replay_of_a_walk_out_and_back_leaves_the_floor_range() {
    // A walk of 1 body height out along x (frames 0..50, heading 0) and back (50..100,
    // heading pi), in place overall: centre 0.5, radius 0.5.
    let f = fixture();
    let mut context = Context::new(&input(f, &[], &[]), &PlanConfig::default()).unwrap();
    let n = 100;
    context.num_frames = n;
    context.stage = (0..n)
        .map(|i| {
            let x = if i < 50 { i as f64 / 50.0 } else { (100 - i) as f64 / 50.0 };
            [x, 0.0]
        })
        .collect();
    context.heading = (0..n).map(|i| if i < 50 { 0.0 } else { std::f64::consts::PI }).collect();
    context.floor = Some(([0.5, 0.0], 0.5));
    // Looping from the way back (frame 90, x = 0.2) into the way out (frame 10, x = 0.2):
    // the replay of 10..50 walks out turned round, to x = 0.2 - (0.98 - 0.2) = -0.58 at
    // frame 49, 0.58 beyond the range.
    let turned = context.excursion(10, 90, 10..50);
    assert!((turned - 0.58f64.powi(2)).abs() < 1e-9, "{turned}");
    // The same stretch looped from where it starts, in the same heading, stays inside.
    assert_eq!(context.excursion(10, 10, 10..50), 0.0);
    // Locomotion (no floor range) is never charged.
    context.floor = None;
    assert_eq!(context.excursion(10, 90, 10..50), 0.0);
}

#[test]
fn uncut_boundaries_step_no_further_than_the_slack() {
    // Where one piece runs on from the one before (no cut between them), the source time
    // advances by at most the slack's speed across the boundary, as within a piece.
    let f = fixture();
    let s = f.motion.num_frames();
    let mut boundaries = 0;
    for factor in [0.3, 0.45, 0.6, 0.75, 0.9, 1.2, 1.7, 2.5] {
        let p = plan_to((s as f64 * factor).round() as usize);
        let times = p.time_map().times().to_vec();
        for pair in p.pieces.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let cut = p.cuts.iter().any(|c| c.output_frame == b.output_start);
            if cut || a.source.end != b.source.start {
                continue;
            }
            boundaries += 1;
            let step = times[b.output_start] - times[b.output_start - 1];
            assert!(step <= 1.05 + 1e-9, "factor {factor}: step {step} into {b:?}");
        }
    }
    assert!(boundaries > 0, "no uncut boundary was tested");
}

/// A clip that holds still for its first half and dances for the second: a loop in the still
/// half costs nothing but plays at a fraction of the clip's speed. The loop chain takes one
/// over the dance instead (its seam priced against the median cut, not the tiny threshold of
/// a clip whose still frames all match), plays at the clip's speed and shows every frame.
#[test]
fn a_loop_chain_loops_where_the_clip_moves_when_its_still_half_loops_for_free() {
    let f = fixture();
    let n = 600;
    let frames: Vec<usize> = (0..n).map(|i| if i < n / 2 { 0 } else { i }).collect();
    let motion = f.motion.select_frames(&frames);
    let input = PlanInput::bare(&motion, &f.body);
    for target in [2 * n, 3 * n + 7] {
        let p = loop_chain(&input, target, &PlanConfig::default()).unwrap();
        assert_eq!(p.time_map().len(), target);
        assert!((p.played_speed - 1.0).abs() < 0.1, "{target}: played {}", p.played_speed);
        let shown = times_shown(&p, n);
        let missing = shown.iter().filter(|&&c| c == 0).count();
        assert!(missing <= n / 20, "{target}: {missing} frames never shown: {:?}", p.pieces);
    }
}

/// A clip still but for one burst in its middle third: half of it at the clip's speed keeps
/// about half of the burst. Two excerpts joined by one cut do, in order, at exact length.
#[test]
fn two_excerpts_keep_a_short_clips_one_burst_in_proportion() {
    let f = fixture();
    let frames: Vec<usize> = (0..600).map(|i| i.clamp(200, 399)).collect();
    let motion = f.motion.select_frames(&frames);
    let input = PlanInput::bare(&motion, &f.body);
    let config = PlanConfig::default();
    for target in [300, 211] {
        let p = two_excerpts(&input, target, &config).unwrap();
        assert_eq!(p.kind, PlanKind::Summary);
        assert_eq!(p.time_map().len(), target);
        assert!((p.played_speed - 1.0).abs() < 0.1, "{target}: played {}", p.played_speed);
        assert!((1..=2).contains(&p.pieces.len()), "{:?}", p.pieces);
        let min_run = config.frames(motion.fps()).min_run;
        for w in p.pieces.windows(2) {
            assert!(w[0].source.end + min_run <= w[1].source.start, "{:?}", p.pieces);
        }
        assert!(p.pieces.iter().all(|q| q.source.len() >= min_run && q.speed == 1.0));
    }
    assert!(two_excerpts(&input, 600, &config).is_err());
}

/// Two excerpts with protected ranges hold every protected frame (the demo's unique figures),
/// each played once at speed 1, at exact length; a target too short for them, or a `--drop`,
/// is an error.
#[test]
fn two_excerpts_hold_the_protected_frames() {
    let f = fixture();
    let n = f.motion.num_frames();
    let config = PlanConfig::default();
    let unique = unique_frames(f);
    let holding = PlanInput::bare(&f.motion, &f.body);
    let holding = PlanInput { protected: &f.protected, ..holding };
    let span = f.protected.last().unwrap().range.end - f.protected[0].range.start;
    for target in [span + 60, (span + n) / 2] {
        let p = two_excerpts(&holding, target, &config).unwrap();
        assert_eq!(p.time_map().len(), target);
        assert!(p.cuts.len() <= 1, "{:?}", p.cuts);
        let shown = times_shown(&p, n);
        assert!(unique.iter().all(|&u| shown[u] == 1), "{target}: {:?}", p.pieces);
    }
    assert!(two_excerpts(&holding, unique.len() / 2, &config).is_err());
    let dropping = PlanInput { drop: &[0..10], ..holding };
    assert!(two_excerpts(&dropping, span + 60, &config).is_err());
}

/// Phrase repeats play every frame of the clip the whole number of times the target holds it,
/// or once more, each phrase (1-3 s) in a row, at the clip's speed and exact length; on the
/// still-half clip too, whose free loops in the still half a plan by cut cost would take.
#[test]
fn phrase_repeats_play_every_frame_alike_at_the_clips_speed() {
    let f = fixture();
    let frames: Vec<usize> = (0..600).map(|i| if i < 300 { 0 } else { i }).collect();
    let still_half = f.motion.select_frames(&frames);
    let config = PlanConfig::default();
    for (motion, name) in [(&f.motion, "demo"), (&still_half, "still half")] {
        let n = motion.num_frames();
        let input = PlanInput::bare(motion, &f.body);
        let (min_len, max_len) = (motion.fps().round() as usize, (3.0 * motion.fps()) as usize);
        for (target, shown_range) in [(2 * n, 2..=2), (5 * n / 2, 2..=3), (3 * n / 2, 1..=2)] {
            let p = phrase_repeats(&input, target, &config).unwrap();
            assert_eq!(p.kind, PlanKind::Expansion);
            assert_eq!(p.time_map().len(), target, "{name} {target}");
            assert!((p.played_speed - 1.0).abs() < 0.05, "{name} {target}: {}", p.played_speed);
            let shown = times_shown(&p, n);
            let off = shown.iter().filter(|&&c| !shown_range.contains(&c)).count();
            assert!(off <= n / 50, "{name} {target}: {off} frames shown off {shown_range:?}");
            // Every jump back lands on the start of a phrase played before (its own replays
            // in a row, or the first of a cycle of phrases that follow each other), and no
            // phrase is longer than 3 s.
            for (i, w) in p.pieces.windows(2).enumerate() {
                if w[1].source.start < w[0].source.end {
                    let start = w[1].source.start;
                    let earlier = p.pieces[..=i].iter().any(|e| e.source.start == start);
                    assert!(earlier, "{name} {target}: a jump back to {start}");
                    let len = w[0].source.len();
                    assert!(len <= max_len + 1 && len + 2 >= min_len, "{name}: {len}");
                }
            }
        }
        assert!(phrase_repeats(&input, n, &config).is_err());
    }
}

/// With protection, phrase repeats play every protected frame exactly once, as an exact time,
/// and the common phrases fill the rest, each at least twice at 2.5x; exact length.
#[test]
fn phrase_repeats_play_protected_frames_once() {
    let f = fixture();
    let n = f.motion.num_frames();
    let config = PlanConfig::default();
    let input = input(f, &[], &[]);
    for target in [5 * n / 2, 3 * n] {
        let p = phrase_repeats(&input, target, &config).unwrap();
        assert_eq!(p.time_map().len(), target);
        assert_unique_frames_once(f, &p);
        let shown = times_shown(&p, n);
        let common = (0..n).filter(|&frame| !is_unique(f, frame));
        let once = common.filter(|&frame| shown[frame] < 2).count();
        assert!(once <= n / 50, "{target}: {once} common frames shown less than twice");
    }
    let drop = [0..30];
    assert!(phrase_repeats(&super::tests::input(f, &[], &drop), 2 * n, &config).is_err());
}
