//! [`evaluate`]: every metric of algorithms.md section 7 between a result R and its source S,
//! from one scan of their frame-distance grid (GANimator, Li et al., SIGGRAPH 2022), one of the
//! source against itself (how often its distinctive windows recur there) and the physical
//! measures of both motions.
//!
//! Both motions are compared at one rate: the source's, or `analysis_fps` when the source runs
//! above `max_fps`; the result is resampled to that frame time when its own differs (keeping
//! its duration and speed). Window lengths are rounded to frames at that rate.

use mosum_analysis::distinctive_windows;
use mosum_features::{BodyConfig, BodyFrame, FootJoints, FootSelection};
use mosum_motion::Motion;
use mosum_motion::resample::resample_to_frame_time;
use mosum_synth::cleanup::JointPositions;

use crate::config::MetricsConfig;
use crate::diversity::{GlobalDiversity, LocalDiversity};
use crate::error::{Clip, MetricsError};
use crate::grid::DiagonalScan;
use crate::matching::WindowMatches;
use crate::order::spearman;
use crate::physical::{Comparison, Measured, OwnRate, PhysicalMeasures};
use crate::pose::PoseFeatures;
use crate::replays::quick_replays;
use crate::report::{ClipInfo, Distinctive, DistinctiveWindow, Evaluation, Span, Tiling};
use crate::warp::TimeWarp;

/// Evaluates `result` against its `source`; both must have the same skeleton topology (joint
/// names and parents; offsets may differ) and at least `max(window_secs, local_window_secs,
/// min_segment_secs)` of frames at the comparison rate.
///
/// Cost: O((R + S) x S x joints) for the grids plus O((R + S) x joints) for the rest (about
/// 0.2-0.3 s for 1140 x 2280 frames on one core, a fifth of it the source against itself).
/// Memory: O(S x window) for the scans, and one byte per grid cell (R x S bytes at the
/// comparison rate: 2.6 MB for 2280 x 1140, 100 MB for 10k x 10k) for the trace-back of the
/// order path; no f32 R x S matrix or 3-D tensor is stored.
pub fn evaluate(
    source: &Motion,
    result: &Motion,
    config: &MetricsConfig,
) -> Result<Evaluation, MetricsError> {
    config.validate()?;
    check_topology(source, result)?;
    let fps = config.rate_for(source.fps());
    let frame_time =
        if (fps - source.fps()).abs() > 1e-9 * fps { 1.0 / fps } else { source.frame_time_secs() };
    let source_c = at_frame_time(source, frame_time)?;
    let result_c = at_frame_time(result, frame_time)?;
    let fps = source_c.fps();
    let window = MetricsConfig::frames(config.window_secs, fps);
    let local = MetricsConfig::frames(config.local_window_secs, fps);
    let piece = MetricsConfig::frames(config.min_segment_secs, fps);
    let needed = window.max(local).max(piece);
    for (clip, motion) in [(Clip::Source, &source_c), (Clip::Result, &result_c)] {
        if motion.num_frames() < needed {
            return Err(MetricsError::TooShort {
                clip,
                frames: motion.num_frames(),
                fps,
                needed,
                needed_secs: needed as f64 / fps,
            });
        }
    }

    let body = BodyFrame::detect(&source_c, &BodyConfig::default())?;
    let feet = FootJoints::detect(&source_c, &FootSelection::Auto)?;
    let source_positions = JointPositions::compute(&source_c);
    let result_positions = JointPositions::compute(&result_c);
    let source_poses = PoseFeatures::new(&source_c, &source_positions, &body);
    let result_poses = PoseFeatures::new(&result_c, &result_positions, &body);
    // At the comparison rate already, so the analysis does not resample again.
    let distinctive = distinctive_windows(&source_c, &config.distinctive())?;
    let starts: Vec<usize> = distinctive.iter().map(|w| w.start_frame).collect();

    let mut matches =
        WindowMatches::new(window, source_c.num_frames(), &starts, config.intact_threshold);
    let mut local_diversity = LocalDiversity::new(local);
    let mut global = GlobalDiversity::new(piece, source_c.num_frames());
    let mut scan = DiagonalScan::new(&result_poses, &source_poses, &[window, local, piece]);
    let mut warp = TimeWarp::new(source_c.num_frames());
    while let Some(t) = scan.advance() {
        warp.row(t, &scan);
        matches.row(&scan);
        local_diversity.row(&scan);
        global.row(t, &scan);
    }

    // The same count in the source itself: the appearances a faithful copy would show.
    let mut own =
        WindowMatches::new(window, source_c.num_frames(), &starts, config.intact_threshold);
    let mut own_scan = DiagonalScan::new(&source_poses, &source_poses, &[window]);
    while own_scan.advance().is_some() {
        own.row(&own_scan);
    }

    let matched = warp.path();
    let mut physical = PhysicalMeasures::measure(
        &Measured { motion: &source_c, positions: &source_positions },
        &Measured { motion: &result_c, positions: &result_positions },
        &body,
        &feet,
        &matched,
        &config.contacts,
    )?;
    if source_c.frame_time_secs() != source.frame_time_secs()
        && source.frame_time_secs() == result.frame_time_secs()
    {
        physical.own_rate = Some(OwnRate::measure(source, result, &body));
    }
    let output_times: Vec<f64> = (0..matched.len()).map(|t| t as f64).collect();
    let matched_times: Vec<f64> = matched.iter().map(|&k| k as f64).collect();
    let order = spearman(&output_times, &matched_times);
    let (global_cost, pieces) = global.result().unwrap_or((f64::NAN, 0));
    // The analysis measures whole-body pose distances; per joint (RMS), as every cost here.
    let per_joint = 1.0 / (source_c.num_joints().max(1) as f64).sqrt();
    let windows: Vec<DistinctiveWindow> = distinctive
        .iter()
        .zip(matches.appearances().zip(own.appearances()))
        .map(|(w, ((start, appearances), (_, source_appearances)))| DistinctiveWindow {
            start_secs: w.start_frame as f64 / fps,
            end_secs: w.end_frame as f64 / fps,
            nearest_repeat: f64::from(w.nearest_repeat) * per_joint,
            best_cost: matches.source_best()[start],
            appearances,
            source_appearances,
        })
        .collect();
    Ok(Evaluation {
        version: env!("CARGO_PKG_VERSION").to_string(),
        source: ClipInfo::of(source),
        result: ClipInfo::of(result),
        same_frame_time: source.frame_time_secs() == result.frame_time_secs(),
        length_ratio: result.duration_secs() / source.duration_secs(),
        comparison_fps: fps,
        body_height: body.body_height,
        coverage: matches.coverage(None, config.coverage_threshold).unwrap_or(0.0),
        unique_coverage: matches.coverage(Some(&starts), config.coverage_threshold),
        uncovered: matches
            .uncovered(config.coverage_threshold)
            .into_iter()
            .map(|r| Span { start_secs: r.start as f64 / fps, end_secs: r.end as f64 / fps })
            .collect(),
        distinctive: Distinctive::new(windows),
        local_diversity: local_diversity.mean().unwrap_or(f64::NAN),
        global_diversity: Tiling {
            cost: global_cost,
            pieces,
            mean_piece_secs: result_c.num_frames() as f64 / fps / pieces.max(1) as f64,
        },
        physical,
        order,
        quick_replays: Comparison::new(
            Some(quick_replays(&source_poses, fps, window, config.intact_threshold)),
            Some(quick_replays(&result_poses, fps, window, config.intact_threshold)),
        ),
        config: config.clone(),
    })
}

/// The motion at `frame_time_secs`, resampled (same duration and speed) when its own differs.
fn at_frame_time(motion: &Motion, frame_time_secs: f64) -> Result<Motion, MetricsError> {
    let own = motion.frame_time_secs();
    if (own - frame_time_secs).abs() <= 1e-9 * frame_time_secs || motion.num_frames() < 2 {
        Ok(motion.clone())
    } else {
        Ok(resample_to_frame_time(motion, frame_time_secs)?)
    }
}

/// Same joint names and parents, or an error naming the first difference.
fn check_topology(source: &Motion, result: &Motion) -> Result<(), MetricsError> {
    let (a, b) = (source.skeleton(), result.skeleton());
    if a.same_topology(b) {
        return Ok(());
    }
    if a.num_joints() != b.num_joints() {
        return Err(MetricsError::Topology(format!(
            "{} joints in the source, {} in the result",
            a.num_joints(),
            b.num_joints()
        )));
    }
    let index = (0..a.num_joints())
        .find(|&j| a.joint(j).name != b.joint(j).name || a.parent(j) != b.parent(j))
        .unwrap_or(0);
    let describe = |s: &mosum_motion::Skeleton| {
        let parent = s.parent(index).map_or("none".to_string(), |p| s.joint(p).name.clone());
        format!("'{}' (parent {parent})", s.joint(index).name)
    };
    Err(MetricsError::Topology(format!(
        "joint {index} is {} in the source but {} in the result",
        describe(a),
        describe(b)
    )))
}
