//! Translation control of the root's planar path: kept inside the source's range for motions
//! that stay in place, matched to the source's travel per second for locomotion; every
//! correction is smooth (spread over the path), never a jump.
//!
//! In place: the slow trend of the path (moving average over [`TREND_SECS`]) is projected onto
//! the disk of the source's trend range around the source's mean root position; the offset
//! (smoothed once more) is added to the whole path, which removes a slow drift and leaves the
//! faster motion alone. Then a soft radial clamp (identity up to the source's furthest distance
//! `R`, then `R + m tanh((r - R) / m)` with `m = 0.1 R`, C1) keeps every frame within 1.1 `R`.
//!
//! Locomotion: the path is split into its low-pass part (moving average over
//! [`TRAVEL_SMOOTH_SECS`]) and the sway of the steps. The low-pass part is scaled about its
//! start so that its length per second matches the source's path speed, then a linear ramp
//! along the net direction (the loop-closure style correction: the end error spread evenly over
//! the frames) makes the net speed match; a few rounds of both converge. The sway is added back.
//!
//! A locomotion result shorter than its source (a summary) is then held inside the source's
//! range by the same soft clamp: a summary shows part of the way the source went, and one that
//! cut a turn away would otherwise walk on out of it.
//!
//! The feet are pinned afterwards, so the sliding that moving the root introduces is removed by
//! the IK.

use mosum_features::BodyFrame;
use mosum_motion::Motion;

use super::measure::{
    TRAVEL_SMOOTH_SECS, distance, half_window, moving_average, path_length, root_path,
};
use super::stats::{SourceStats, TREND_SECS};
use crate::runs::runs_where;

/// Share of the source's furthest root distance used as the soft margin of the in-place clamp.
const SOFT_MARGIN: f64 = 0.1;
/// Rounds of scale-then-ramp in the locomotion correction.
const LOCOMOTION_ROUNDS: usize = 8;
/// Kept runs closer than this (seconds) move as one block.
const MIN_GAP_SECS: f64 = 0.5;
/// Bounds of the locomotion path scale (a result 5 times too slow or fast is not rescued).
const SCALE_RANGE: (f64, f64) = (0.2, 5.0);

/// Keeps `motion`'s root inside the source's range; returns the number of frames changed.
/// Frames marked in `keep` (one per frame, or empty) move only rigidly, see [`rigid_in_kept`].
pub(crate) fn in_place(
    motion: &mut Motion,
    body: &BodyFrame,
    source: &SourceStats,
    keep: &[bool],
) -> usize {
    let path = root_path(motion, body);
    if path.is_empty() {
        return 0;
    }
    let range = &source.root_range;
    let center = range.mean;
    let half = half_window(TREND_SECS, motion.frame_time_secs());
    let trend = moving_average(&path, half);
    let offsets: Vec<[f64; 2]> = trend
        .iter()
        .map(|&t| {
            let p = project_to_disk(t, center, range.trend_max_distance);
            [p[0] - t[0], p[1] - t[1]]
        })
        .collect();
    let offsets = moving_average(&offsets, half);
    let radius = range.max_distance.max(1e-6 * body.body_height);
    let shifted: Vec<[f64; 2]> =
        path.iter().zip(&offsets).map(|(p, o)| [p[0] + o[0], p[1] + o[1]]).collect();
    write_clamped(motion, body, &path, &shifted, keep, center, radius)
}

/// Writes `shifted` (a corrected root `path` of `motion`) soft-clamped into the disk of
/// `radius` about `center`, the runs of `keep` frames moved rigidly ([`rigid_in_kept`]) and
/// into the disk where they fit; returns the number of frames changed.
fn write_clamped(
    motion: &mut Motion,
    body: &BodyFrame,
    path: &[[f64; 2]],
    shifted: &[[f64; 2]],
    keep: &[bool],
    center: [f64; 2],
    radius: f64,
) -> usize {
    let margin = SOFT_MARGIN * radius;
    let clamped: Vec<[f64; 2]> =
        shifted.iter().map(|&p| soft_clamp(p, center, radius, margin)).collect();
    let min_gap = min_gap_frames(motion.frame_time_secs());
    let mut corrected = rigid_in_kept(path, &clamped, keep, min_gap);
    if keep.len() == corrected.len() {
        // Kept runs were moved as a whole, into the disk where they fit; the frames between
        // them are clamped again.
        pull_runs_inside(&mut corrected, keep, min_gap, center, radius);
        for (point, _) in corrected.iter_mut().zip(keep).filter(|(_, k)| !**k) {
            *point = soft_clamp(*point, center, radius, margin);
        }
    }
    write_path(motion, body, path, &corrected)
}

/// Holds `motion`'s root inside the source's range by the soft radial clamp of [`in_place`] alone
/// (no trend correction), for a locomotion summary; returns the number of frames changed.
/// Frames marked in `keep` (one per frame, or empty) move only rigidly.
pub(crate) fn clamp_to_range(
    motion: &mut Motion,
    body: &BodyFrame,
    source: &SourceStats,
    keep: &[bool],
) -> usize {
    let path = root_path(motion, body);
    let range = &source.root_range;
    let (center, radius) = (range.mean, range.max_distance.max(1e-6 * body.body_height));
    if path.iter().all(|&p| distance(p, center) <= radius) {
        return 0;
    }
    write_clamped(motion, body, &path, &path, keep, center, radius)
}

/// Moves each run of `keep` frames of `path` as a whole towards `center` until no frame of the
/// run lies further than `radius` from it (or as near as a few steps get, for a run wider than
/// the disk), spreading each shift linearly over the frames between runs.
fn pull_runs_inside(
    path: &mut [[f64; 2]],
    keep: &[bool],
    min_gap: usize,
    center: [f64; 2],
    radius: f64,
) {
    let n = path.len();
    let mut shifts = vec![[0.0f64; 2]; n];
    let runs = blocks(keep, min_gap);
    for &(s, e) in &runs {
        let mut shift = [0.0f64; 2];
        for _ in 0..16 {
            let (far, d) = (s..e)
                .map(|f| {
                    let p = [path[f][0] + shift[0], path[f][1] + shift[1]];
                    (p, distance(p, center))
                })
                .fold(([0.0, 0.0], 0.0f64), |best, x| if x.1 > best.1 { x } else { best });
            if d <= radius || d == 0.0 {
                break;
            }
            let excess = d - radius;
            shift[0] -= excess * (far[0] - center[0]) / d;
            shift[1] -= excess * (far[1] - center[1]) / d;
        }
        shifts[s..e].fill(shift);
    }
    // Linear between runs; before the first and after the last, the run's own shift.
    let mut previous: Option<(usize, [f64; 2])> = None;
    let mut frame = 0;
    for &(s, e) in runs.iter().chain(std::iter::once(&(n, n))) {
        let next = (s < n).then(|| shifts[s]);
        for (f, shift) in shifts.iter_mut().enumerate().take(s).skip(frame) {
            *shift = match (previous, next) {
                (Some((end, a)), Some(b)) => {
                    let u = (f + 1 - end) as f64 / (s + 1 - end) as f64;
                    [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
                }
                (Some((_, a)), None) => a,
                (None, Some(b)) => b,
                (None, None) => [0.0, 0.0],
            };
        }
        if s < n {
            previous = Some((e, shifts[s]));
        }
        frame = e;
    }
    for (p, d) in path.iter_mut().zip(&shifts) {
        *p = [p[0] + d[0], p[1] + d[1]];
    }
}

/// Matches `motion`'s root travel per second to the source's; returns the frames changed.
/// Frames marked in `keep` (one per frame, or empty) move only rigidly, see [`rigid_in_kept`].
pub(crate) fn locomotion(
    motion: &mut Motion,
    body: &BodyFrame,
    source: &SourceStats,
    keep: &[bool],
) -> usize {
    let path = root_path(motion, body);
    let n = path.len();
    if n < 2 {
        return 0;
    }
    let duration = (n - 1) as f64 * motion.frame_time_secs();
    let scale = duration * body.body_height;
    let want_length = source.travel.path_speed * scale;
    let want_net = source.travel.net_speed * scale;
    let tiny = 1e-9 * body.body_height;
    let mut smooth =
        moving_average(&path, half_window(TRAVEL_SMOOTH_SECS, motion.frame_time_secs()));
    let sway: Vec<[f64; 2]> =
        path.iter().zip(&smooth).map(|(p, s)| [p[0] - s[0], p[1] - s[1]]).collect();
    for _ in 0..LOCOMOTION_ROUNDS {
        let length = path_length(&smooth);
        if length < tiny {
            break;
        }
        let factor = (want_length / length).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        let start = smooth[0];
        for p in &mut smooth {
            *p = [start[0] + factor * (p[0] - start[0]), start[1] + factor * (p[1] - start[1])];
        }
        let end = smooth[n - 1];
        let net = distance(start, end);
        if net < tiny {
            break;
        }
        let direction = [(end[0] - start[0]) / net, (end[1] - start[1]) / net];
        let missing = want_net - net;
        for (i, p) in smooth.iter_mut().enumerate() {
            let share = missing * i as f64 / (n - 1) as f64;
            *p = [p[0] + share * direction[0], p[1] + share * direction[1]];
        }
    }
    let corrected: Vec<[f64; 2]> =
        smooth.iter().zip(&sway).map(|(s, w)| [s[0] + w[0], s[1] + w[1]]).collect();
    let min_gap = min_gap_frames(motion.frame_time_secs());
    let corrected = rigid_in_kept(&path, &corrected, keep, min_gap);
    write_path(motion, body, &path, &corrected)
}

/// Runs `[start, end)` of `keep` frames, with runs less than `min_gap` frames apart merged into
/// one block (the frames between them are moved with it), so that two neighbouring copies never
/// get different corrections across a gap too short to take up the difference smoothly.
pub(crate) fn blocks(keep: &[bool], min_gap: usize) -> Vec<(usize, usize)> {
    let mut blocks: Vec<(usize, usize)> = Vec::new();
    for run in runs_where(keep.len(), |f| keep[f]) {
        match blocks.last_mut() {
            Some(last) if run.start - last.1 < min_gap => last.1 = run.end,
            _ => blocks.push((run.start, run.end)),
        }
    }
    blocks
}

/// Frames below which a gap between two kept runs is moved with them ([`blocks`]).
pub(crate) fn min_gap_frames(frame_time_secs: f64) -> usize {
    half_window(MIN_GAP_SECS, frame_time_secs).saturating_mul(2).saturating_add(1)
}

/// The corrected path with every run of `keep` frames moved rigidly: inside a run the
/// correction (`corrected - path`) is replaced by its value at the run's middle, so a frame
/// copied from the source keeps its steps exactly; between runs the correction takes up the
/// difference linearly, so the path stays continuous. `keep` empty: `corrected` as it is.
pub(crate) fn rigid_in_kept(
    path: &[[f64; 2]],
    corrected: &[[f64; 2]],
    keep: &[bool],
    min_gap: usize,
) -> Vec<[f64; 2]> {
    let n = path.len();
    if keep.len() != n || !keep.iter().any(|&k| k) {
        return corrected.to_vec();
    }
    let offset: Vec<[f64; 2]> =
        path.iter().zip(corrected).map(|(p, c)| [c[0] - p[0], c[1] - p[1]]).collect();
    let mut rigid = offset.clone();
    // Constant offsets inside runs.
    let runs = blocks(keep, min_gap);
    for &(s, e) in &runs {
        let middle = offset[(s + e) / 2];
        rigid[s..e].fill(middle);
    }
    // Between runs (and before the first, after the last): the original offset plus a linear
    // ramp between the steps that fixing the runs made at the gap's two ends.
    let mut gap_start = 0;
    for index in 0..=runs.len() {
        let gap_end = runs.get(index).map_or(n, |r| r.0);
        if gap_start < gap_end {
            let step = |frame: Option<usize>| -> [f64; 2] {
                frame.map_or([0.0, 0.0], |f| {
                    [rigid[f][0] - offset[f][0], rigid[f][1] - offset[f][1]]
                })
            };
            let left = step(gap_start.checked_sub(1));
            let right = step((gap_end < n).then_some(gap_end));
            let (left, right) = match (gap_start == 0, gap_end == n) {
                (true, false) => (right, right),
                (false, true) => (left, left),
                _ => (left, right),
            };
            let span = (gap_end - gap_start + 1) as f64;
            for frame in gap_start..gap_end {
                let u = (frame + 1 - gap_start) as f64 / span;
                rigid[frame] = [
                    offset[frame][0] + left[0] + u * (right[0] - left[0]),
                    offset[frame][1] + left[1] + u * (right[1] - left[1]),
                ];
            }
        }
        gap_start = runs.get(index).map_or(n, |r| r.1);
    }
    path.iter().zip(&rigid).map(|(p, o)| [p[0] + o[0], p[1] + o[1]]).collect()
}

/// The nearest point to `p` in the disk of `radius` about `center`.
fn project_to_disk(p: [f64; 2], center: [f64; 2], radius: f64) -> [f64; 2] {
    let r = distance(p, center);
    if r <= radius || r == 0.0 {
        return p;
    }
    let k = radius / r;
    [center[0] + k * (p[0] - center[0]), center[1] + k * (p[1] - center[1])]
}

/// `p` with its distance `r` from `center` mapped to `radius + margin tanh((r - radius) /
/// margin)` beyond `radius` (unchanged inside).
fn soft_clamp(p: [f64; 2], center: [f64; 2], radius: f64, margin: f64) -> [f64; 2] {
    let r = distance(p, center);
    if r <= radius || margin <= 0.0 {
        return p;
    }
    let k = (radius + margin * ((r - radius) / margin).tanh()) / r;
    [center[0] + k * (p[0] - center[0]), center[1] + k * (p[1] - center[1])]
}

/// Writes a corrected planar path into the root translation (height along up kept); returns the
/// number of frames that moved by more than 1e-9 body heights.
fn write_path(motion: &mut Motion, body: &BodyFrame, old: &[[f64; 2]], new: &[[f64; 2]]) -> usize {
    let mut changed = 0;
    for (frame, (o, p)) in old.iter().zip(new).enumerate() {
        if distance(*o, *p) <= 1e-9 * body.body_height || !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        let root = motion.root_position(frame);
        motion.set_root_position(frame, body.point(*p, body.height(root)));
        changed += 1;
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_runs_move_rigidly_and_the_path_stays_continuous() {
        let path: Vec<[f64; 2]> = (0..40).map(|i| [i as f64, 0.0]).collect();
        // A correction that grows along the path.
        let corrected: Vec<[f64; 2]> = path.iter().map(|p| [p[0] * 1.5, p[0] * 0.1]).collect();
        let mut keep = vec![false; 40];
        keep[10..20].fill(true);
        keep[30..36].fill(true);
        let rigid = rigid_in_kept(&path, &corrected, &keep, 3);
        for run in [10..20, 30..36] {
            let first = [rigid[run.start][0] - path[run.start][0], rigid[run.start][1]];
            for f in run {
                assert!((rigid[f][0] - path[f][0] - first[0]).abs() < 1e-12);
                assert!((rigid[f][1] - first[1]).abs() < 1e-12);
            }
        }
        // No step larger than the correction's own between neighbours plus the ramp.
        for w in rigid.windows(2) {
            assert!(distance(w[0], w[1]) < 3.0, "{w:?}");
        }
        assert_eq!(rigid_in_kept(&path, &corrected, &[], 3), corrected);
    }

    #[test]
    fn soft_clamp_is_identity_inside_and_bounded_outside() {
        let c = [1.0, 2.0];
        assert_eq!(soft_clamp([1.5, 2.0], c, 1.0, 0.1), [1.5, 2.0]);
        let far = soft_clamp([101.0, 2.0], c, 1.0, 0.1);
        assert!(far[0] < 2.1 + 1e-12 && far[0] > 2.09 && far[1] == 2.0);
        assert_eq!(project_to_disk([4.0, 2.0], c, 1.0), [2.0, 2.0]);
    }
}
