//! The result of an evaluation (algorithms.md section 7) as data (serde) and as a table a
//! person can read: metric, value, unit and a one-line meaning.

use std::fmt::Write;

use mosum_motion::Motion;
use serde::Serialize;

use crate::config::MetricsConfig;
use crate::physical::{Comparison, FastestTurn, PhysicalMeasures};

/// Length and rate of one motion, as given (before resampling to the comparison rate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClipInfo {
    /// Frames.
    pub num_frames: usize,
    /// Seconds per frame.
    pub frame_time_secs: f64,
    /// Frames per second.
    pub fps: f64,
    /// Seconds.
    pub duration_secs: f64,
}

impl ClipInfo {
    /// The info of `motion`.
    pub fn of(motion: &Motion) -> ClipInfo {
        ClipInfo {
            num_frames: motion.num_frames(),
            frame_time_secs: motion.frame_time_secs(),
            fps: motion.fps(),
            duration_secs: motion.duration_secs(),
        }
    }
}

/// One distinctive source window and its near-copies in the result.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DistinctiveWindow {
    /// Start in the source, seconds.
    pub start_secs: f64,
    /// End in the source, seconds.
    pub end_secs: f64,
    /// Cost to its nearest repeat inside the source (why it is distinctive), body heights (RMS
    /// joint distance, as `best_cost`: a near-copy counts below the intact threshold).
    pub nearest_repeat: f64,
    /// Cost of its best window in the result, body heights.
    pub best_cost: f64,
    /// Non-overlapping near-copies in the result (cost below the intact threshold).
    pub appearances: usize,
    /// The same count in the source itself (1, or more where the source repeats the window
    /// within the intact threshold: the appearances a faithful copy of the source shows).
    pub source_appearances: usize,
}

/// A stretch of the source, seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Span {
    /// Start, seconds.
    pub start_secs: f64,
    /// End, seconds.
    pub end_secs: f64,
}

/// The distinctive windows of the source and how they fared.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Distinctive {
    /// Every distinctive window, in source order.
    pub windows: Vec<DistinctiveWindow>,
    /// Share of the windows that appear at least once as a near-copy; `None` without windows.
    pub intact: Option<f64>,
    /// Mean appearances per window (about 1 for a summary or an expansion that keeps the unique
    /// material once); `None` without windows.
    pub mean_appearances: Option<f64>,
    /// Most appearances of any window; 0 without windows.
    pub max_appearances: usize,
    /// Mean appearances per window in the source itself (1 where no distinctive window has a
    /// near-copy elsewhere in the source); `None` without windows.
    pub source_mean_appearances: Option<f64>,
}

impl Distinctive {
    /// Summarizes `windows`.
    pub fn new(windows: Vec<DistinctiveWindow>) -> Distinctive {
        let count = windows.len() as f64;
        let some = !windows.is_empty();
        let intact = windows.iter().filter(|w| w.appearances > 0).count() as f64 / count;
        let mean = windows.iter().map(|w| w.appearances).sum::<usize>() as f64 / count;
        let max_appearances = windows.iter().map(|w| w.appearances).max().unwrap_or(0);
        let own = windows.iter().map(|w| w.source_appearances).sum::<usize>() as f64 / count;
        Distinctive {
            windows,
            intact: some.then_some(intact),
            mean_appearances: some.then_some(mean),
            max_appearances,
            source_mean_appearances: some.then_some(own),
        }
    }
}

/// The cheapest tiling of the result by source segments (global diversity).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tiling {
    /// Cost per result frame, body heights (RMS joint distance).
    pub cost: f64,
    /// Pieces in the tiling.
    pub pieces: usize,
    /// Mean piece length, seconds.
    pub mean_piece_secs: f64,
}

/// Every metric of a result against its source. Costs are RMS joint distances in body heights
/// on the pose descriptor of [`crate::pose`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// Version of mosum-metrics that computed it.
    pub version: String,
    /// The source as given.
    pub source: ClipInfo,
    /// The result as given.
    pub result: ClipInfo,
    /// Whether both have exactly the same frame time.
    pub same_frame_time: bool,
    /// Result duration over source duration.
    pub length_ratio: f64,
    /// Frame rate both were compared at.
    pub comparison_fps: f64,
    /// The source's body height, file units (the unit of every length below).
    pub body_height: f64,
    /// Share of the source's windows whose best result window costs below the coverage
    /// threshold (GANimator's coverage).
    pub coverage: f64,
    /// The same over the source's distinctive windows; `None` when the source has none (shorter
    /// than two windows).
    pub unique_coverage: Option<f64>,
    /// The source stretches whose windows are not found in the result (merged, in source
    /// order): what the coverage misses.
    pub uncovered: Vec<Span>,
    /// The distinctive windows and their near-copies.
    pub distinctive: Distinctive,
    /// Mean over the result's short windows of the best window cost against the source, body
    /// heights (0 = copied).
    pub local_diversity: f64,
    /// The global-diversity tiling.
    pub global_diversity: Tiling,
    /// Foot sliding, smoothness, speed and drift.
    pub physical: PhysicalMeasures,
    /// Spearman correlation of output time and matched source time; `None` when undefined
    /// (every result window matched the same source window).
    pub order: Option<f64>,
    /// Share of the 1 s windows that nearly copy the window 0.5-2 s before them in the same
    /// motion, the source's and the result's ([`crate::replays::quick_replays`]): a short loop
    /// played over and over; the ratio is `None` when the source has none and the result some.
    pub quick_replays: Comparison,
    /// The settings used.
    pub config: MetricsConfig,
}

impl Evaluation {
    /// The uncovered stretches as "a-b, c-d" (seconds), the first few and a count of the rest;
    /// "none" when every window is found.
    fn uncovered_list(&self) -> String {
        const SHOWN: usize = 4;
        if self.uncovered.is_empty() {
            return "none".into();
        }
        let mut list: Vec<String> = self
            .uncovered
            .iter()
            .take(SHOWN)
            .map(|s| format!("{:.1}-{:.1}", s.start_secs, s.end_secs))
            .collect();
        if self.uncovered.len() > SHOWN {
            list.push(format!("{} more", self.uncovered.len() - SHOWN));
        }
        list.join(", ")
    }

    /// A Markdown table with one row per metric: metric, value, unit, meaning.
    pub fn table(&self) -> String {
        let c = &self.config;
        let p = &self.physical;
        let opt =
            |v: Option<f64>, digits: usize| v.map_or("n/a".into(), |v| format!("{v:.digits$}"));
        let compare = |m: &Comparison, digits: usize| {
            format!(
                "{} (source {}, {}x)",
                opt(m.result, digits),
                opt(m.source, digits),
                opt(m.ratio, 2)
            )
        };
        let turned = |t: &FastestTurn| match (&t.joint, t.result, t.source, t.ratio) {
            (Some(joint), Some(result), Some(source), Some(ratio)) => {
                let at = t.at_secs.map_or_else(String::new, |at| format!(" at {at:.2} s"));
                format!("{result:.4} (source {source:.4}, {ratio:.2}x, {joint}{at})")
            }
            _ => "n/a".into(),
        };
        let window = fmt_secs(c.window_secs);
        let d = &self.distinctive;
        let mut rows: Vec<[String; 4]> = vec![
            [
                "frames".into(),
                format!("{} -> {}", self.source.num_frames, self.result.num_frames),
                "frames".into(),
                "source -> result, as given".into(),
            ],
            [
                "duration".into(),
                format!(
                    "{:.2} -> {:.2} ({:.3}x)",
                    self.source.duration_secs, self.result.duration_secs, self.length_ratio
                ),
                "s".into(),
                "source -> result, and result over source".into(),
            ],
            [
                "frame time".into(),
                format!(
                    "{} -> {} ({})",
                    self.source.frame_time_secs,
                    self.result.frame_time_secs,
                    if self.same_frame_time { "same" } else { "DIFFERENT" }
                ),
                "s".into(),
                format!("compared at {:.3} fps", self.comparison_fps),
            ],
            [
                "coverage".into(),
                format!("{:.3}", self.coverage),
                "share".into(),
                format!(
                    "source {window} windows found in the result (cost < {} bh)",
                    c.coverage_threshold
                ),
            ],
            [
                "not found".into(),
                self.uncovered_list(),
                "s".into(),
                "source stretches whose windows the result does not hold".into(),
            ],
            [
                "unique coverage".into(),
                opt(self.unique_coverage, 3),
                "share".into(),
                format!(
                    "the same over the {:.0}% most distinctive source windows ({})",
                    100.0 * c.distinctive_share,
                    d.windows.len()
                ),
            ],
            [
                "distinctive intact".into(),
                format!(
                    "{} (appearances mean {}, max {}; in the source itself {})",
                    opt(d.intact, 3),
                    opt(d.mean_appearances, 2),
                    d.max_appearances,
                    opt(d.source_mean_appearances, 2)
                ),
                "share".into(),
                format!(
                    "distinctive windows copied nearly exactly (cost < {} bh)",
                    c.intact_threshold
                ),
            ],
            [
                "local diversity".into(),
                format!("{:.4}", self.local_diversity),
                "bh".into(),
                format!(
                    "result {} windows to their nearest source window (0 = copied)",
                    fmt_secs(c.local_window_secs)
                ),
            ],
            [
                "global diversity".into(),
                format!(
                    "{:.4} ({} pieces, mean {:.2} s)",
                    self.global_diversity.cost,
                    self.global_diversity.pieces,
                    self.global_diversity.mean_piece_secs
                ),
                "bh/frame".into(),
                format!(
                    "cost of tiling the result with source segments >= {}",
                    fmt_secs(c.min_segment_secs)
                ),
            ],
            [
                "foot sliding".into(),
                compare(&p.foot_sliding, 4),
                "bh/s".into(),
                "horizontal foot speed while in contact".into(),
            ],
            [
                "jerk".into(),
                compare(&p.jerk, 2),
                "bh/s^3".into(),
                "mean third difference of joint positions (smoothness)".into(),
            ],
            [
                "largest jump".into(),
                compare(&p.largest_jump, 4),
                "bh".into(),
                "largest joint move between two frames (pops)".into(),
            ],
            [
                "largest jump after pose".into(),
                compare(&p.motion_jump, 4),
                "bh".into(),
                "the same without the steps out of a leading T-pose and its settle".into(),
            ],
            [
                "joint speed".into(),
                compare(&p.joint_speed, 3),
                "bh/s".into(),
                "mean joint speed; ratio 1 = not sped up or slowed".into(),
            ],
            [
                "joint speed after pose".into(),
                compare(&p.motion_speed, 3),
                "bh/s".into(),
                "the same without the steps out of a leading T-pose and its settle".into(),
            ],
            [
                "speed vs matched".into(),
                compare(&p.matched_speed, 3),
                "bh/s".into(),
                "result speed over that of the source frames it shows".into(),
            ],
            [
                "drift".into(),
                compare(&p.drift, 3),
                "bh".into(),
                "furthest root distance from the source's mean root position".into(),
            ],
            [
                "fastest joint turn".into(),
                turned(&p.fastest_turn),
                "rad/frame".into(),
                "the joint whose largest turn is the most times its source's (snaps, flips)".into(),
            ],
            [
                "order".into(),
                opt(self.order, 3),
                "rank corr.".into(),
                "output time vs matched source time (1 = order kept, -1 = reversed)".into(),
            ],
            [
                "quick replays".into(),
                compare(&self.quick_replays, 3),
                "share".into(),
                format!(
                    "{window} windows nearly copying the one 0.5-2 s before (short loops replayed)"
                ),
            ],
        ];
        if let Some(own) = &p.own_rate {
            let at = format!("at {:.0} fps", own.fps);
            rows.push([
                format!("largest jump, {at}"),
                compare(&own.largest_jump, 4),
                "bh".into(),
                "the same at the input's own frame rate".into(),
            ]);
            rows.push([
                format!("largest jump after pose, {at}"),
                compare(&own.motion_jump, 4),
                "bh".into(),
                "the same at the input's own frame rate".into(),
            ]);
            rows.push([
                format!("joint speed, {at}"),
                compare(&own.joint_speed, 3),
                "bh/s".into(),
                "the same at the input's own frame rate".into(),
            ]);
            rows.push([
                format!("joint speed after pose, {at}"),
                compare(&own.motion_speed, 3),
                "bh/s".into(),
                "the same at the input's own frame rate".into(),
            ]);
            rows.push([
                format!("fastest joint turn, {at}"),
                turned(&own.fastest_turn),
                "rad/frame".into(),
                "the same at the input's own frame rate".into(),
            ]);
        }
        render(&["metric", "value", "unit", "meaning"], &rows)
    }
}

/// `1 s`, `0.5 s`.
fn fmt_secs(secs: f64) -> String {
    format!("{secs} s")
}

/// A Markdown table with padded columns.
fn render(header: &[&str; 4], rows: &[[String; 4]]) -> String {
    let mut widths = header.map(str::len);
    for row in rows {
        for (width, cell) in widths.iter_mut().zip(row) {
            *width = (*width).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let line = |out: &mut String, cells: [&str; 4]| {
        out.push('|');
        for (cell, width) in cells.iter().zip(widths) {
            let _ = write!(out, " {cell:<width$} |");
        }
        out.push('\n');
    };
    line(&mut out, *header);
    out.push('|');
    for width in widths {
        let _ = write!(out, "{}|", "-".repeat(width + 2));
    }
    out.push('\n');
    for row in rows {
        line(&mut out, [&row[0], &row[1], &row[2], &row[3]]);
    }
    out
}
