//! Turning a locomotion result back into the source's floor range.
//!
//! A 2x expansion of a walk that keeps the source's travel per second goes twice as far: its
//! root ends up about three times further from the source's mean position than the source
//! ever was (section 7's drift). Instead of stopping the walk or squashing its path, the result
//! turns round where it would leave the range, as a person walking up and down a stage does,
//! so travel per second, poses and steps stay the source's while the root stays on its floor.
//!
//! The path is followed frame by frame. Where its smoothed course, carried on as it goes (the
//! source's own bends included), would leave the disk of the source's furthest root distance
//! `R` about its mean within the look-ahead, a turn starts: from then on the rest of the motion
//! (root path and root heading) is rotated about up by an angle that grows smoothly
//! (`3u^2 - 2u^3`) to the one that points the course at the centre. The turn's mean rate keeps
//! its radius at [`REACH_TURNS`] times the body's horizontal reach, within [`RADIUS_SHARES`]
//! of `R` (and the rate within [`RATE_RANGE`]), and the look-ahead covers the
//! turn's reach, so the result stays within about `R`. A frame that turns progressively is no
//! longer an exact copy of the source: it loses its kept mark, so that the feet are pinned
//! there afterwards and the turn does not slide them (a kept run turned by a constant angle
//! stays kept).

use mosum_features::BodyFrame;
use mosum_features::body::{rotate_plane, wrap_angle};
use mosum_motion::{Motion, world_positions};

use super::measure::{TRAVEL_SMOOTH_SECS, distance, half_window, moving_average, root_path};
use super::stats::SourceStats;

/// A result whose root stays within this multiple of the source's furthest distance is left
/// alone (the drift check allows 1.2).
const TURN_LIMIT: f64 = 1.05;
/// Bounds of the turn's radius, as shares of the source's furthest root distance: within them,
/// the radius is [`REACH_TURNS`] times the body's horizontal reach.
const RADIUS_SHARES: (f64, f64) = (0.3, 0.5);
/// The turn's radius over the body's horizontal reach (the furthest joint from the root on the
/// floor plane): a joint that far out then moves at most half as fast again as the root from
/// the turn, so a wide body (a crab) turns on a wider arc and does not play faster.
const REACH_TURNS: f64 = 2.0;
/// Bounds of the turn's mean rate, radians per second: never slower than a slow arc, never
/// faster than half a turn in 1.6 s (its peak is 1.5 times the mean).
const RATE_RANGE: (f64, f64) = (0.3, 2.0);
/// Frames sampled for the body's horizontal reach.
const REACH_SAMPLES: usize = 32;
/// Half the span over which the course (direction of travel) is measured, seconds.
const COURSE_SECS: f64 = 0.5;
/// A course already within this angle of the centre is not turned, radians.
const MIN_TURN: f64 = 0.25;
/// Rounds of aiming the turn from where it ends.
const AIM_ROUNDS: usize = 4;
/// Look-ahead beyond the turn's own reach, seconds.
const MARGIN_SECS: f64 = 0.5;

/// One turn in progress: from `from` radians by `by`, over `frames` turning frames, `done` of
/// them played.
#[derive(Clone, Copy, Debug)]
struct Turn {
    from: f64,
    by: f64,
    frames: usize,
    done: usize,
}

impl Turn {
    /// The angle after one more turning frame.
    fn advance(&mut self) -> f64 {
        self.done += 1;
        let u = (self.done as f64 / self.frames as f64).min(1.0);
        self.from + self.by * u * u * (3.0 - 2.0 * u)
    }

    fn finished(&self) -> bool {
        self.done >= self.frames
    }
}

/// Turns `motion` (a result of the source that `source` describes) back wherever its root
/// would leave the source's floor range, see the module docs; returns the number of frames
/// changed (0 when the root stays within [`TURN_LIMIT`] of the range). `keep`: one entry per
/// frame (or empty); the frames that turn progressively are unmarked.
pub(crate) fn turn_back(
    motion: &mut Motion,
    body: &BodyFrame,
    source: &SourceStats,
    keep: &mut [bool],
) -> usize {
    let path = root_path(motion, body);
    let n = path.len();
    let (center, radius) = (source.root_range.mean, source.root_range.max_distance);
    if n < 3
        || radius.is_nan()
        || radius <= 1e-6 * body.body_height
        || path.iter().all(|&p| distance(p, center) <= TURN_LIMIT * radius)
    {
        return 0;
    }
    let dt = motion.frame_time_secs();
    let smooth = moving_average(&path, half_window(TRAVEL_SMOOTH_SECS, dt));
    let shares = RADIUS_SHARES;
    let turn_radius =
        (REACH_TURNS * reach(motion, body)).clamp(shares.0 * radius, shares.1 * radius);
    let angles = turn_angles(&smooth, center, radius, turn_radius, dt);
    if keep.len() == n {
        for frame in 0..n {
            let before = angles[frame.saturating_sub(1)];
            let after = angles[(frame + 1).min(n - 1)];
            if before != angles[frame] || after != angles[frame] {
                keep[frame] = false;
            }
        }
    }
    let turned = turned_path(&path, &angles);
    let mut changed = 0;
    for (frame, (&angle, point)) in angles.iter().zip(&turned).enumerate() {
        if angle == 0.0 || !(point[0].is_finite() && point[1].is_finite()) {
            continue;
        }
        let root = motion.root_position(frame);
        motion.set_root_position(frame, body.point(*point, body.height(root)));
        let rotation = body.yaw_rotation(angle) * motion.rotation(frame, 0);
        motion.set_rotation(frame, 0, rotation);
        changed += 1;
    }
    changed
}

/// The furthest horizontal distance of a joint from the root over [`REACH_SAMPLES`] frames of
/// `motion`, file units.
fn reach(motion: &Motion, body: &BodyFrame) -> f64 {
    let n = motion.num_frames();
    let step = n.div_ceil(REACH_SAMPLES).max(1);
    (0..n)
        .step_by(step)
        .flat_map(|frame| {
            let joints = world_positions(motion, frame);
            let root = body.plane(joints[0]);
            joints.into_iter().map(move |p| distance(body.plane(p), root))
        })
        .fold(0.0, f64::max)
}

/// The path with each step (frame to frame) turned by the mean of its two frames' `angles`,
/// starting where it starts.
fn turned_path(path: &[[f64; 2]], angles: &[f64]) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(path.len());
    let Some(&first) = path.first() else { return out };
    out.push(first);
    let mut at = first;
    for frame in 1..path.len() {
        let step = [path[frame][0] - path[frame - 1][0], path[frame][1] - path[frame - 1][1]];
        let [u, v] = rotate_plane(step, 0.5 * (angles[frame - 1] + angles[frame]));
        at = [at[0] + u, at[1] + v];
        out.push(at);
    }
    out
}

/// Per frame, the angle (radians about up) by which the motion is turned: planned on the
/// smoothed path `smooth` (floor coordinates), see the module docs.
fn turn_angles(
    smooth: &[[f64; 2]],
    center: [f64; 2],
    radius: f64,
    turn_radius: f64,
    dt: f64,
) -> Vec<f64> {
    let n = smooth.len();
    let lead = half_window(COURSE_SECS, dt).max(1);
    let mut angles = vec![0.0; n];
    let mut turned = smooth[0];
    let mut turn: Option<Turn> = None;
    let mut angle = 0.0;
    for frame in 0..n {
        if frame > 0 {
            if let Some(active) = turn.as_mut() {
                angle = active.advance();
                if active.finished() {
                    turn = None;
                }
            }
            let step =
                [smooth[frame][0] - smooth[frame - 1][0], smooth[frame][1] - smooth[frame - 1][1]];
            let [u, v] = rotate_plane(step, 0.5 * (angles[frame - 1] + angle));
            turned = [turned[0] + u, turned[1] + v];
        }
        angles[frame] = angle;
        if turn.is_none() {
            let disk = (center, radius, turn_radius);
            turn = start_turn(smooth, frame, turned, angle, lead, disk, dt);
        }
    }
    angles
}

/// The turn to start at `frame` (where the turned smoothed path is at `at`, turned by `angle`),
/// if its course, carried on as the source's path goes, leaves the disk of `radius` about
/// `center` within the turn's reach; `disk` is `(center, radius, turn radius)`.
fn start_turn(
    smooth: &[[f64; 2]],
    frame: usize,
    at: [f64; 2],
    angle: f64,
    lead: usize,
    disk: ([f64; 2], f64, f64),
    dt: f64,
) -> Option<Turn> {
    let (center, radius, turn_radius) = disk;
    let n = smooth.len();
    let (back, ahead) = (frame.saturating_sub(lead), (frame + lead).min(n - 1));
    if ahead <= back {
        return None;
    }
    let chord = [smooth[ahead][0] - smooth[back][0], smooth[ahead][1] - smooth[back][1]];
    let speed = chord[0].hypot(chord[1]) / ((ahead - back) as f64 * dt);
    if speed.is_nan() || speed <= 1e-9 * radius {
        return None;
    }
    let rate = (speed / turn_radius).clamp(RATE_RANGE.0, RATE_RANGE.1);
    let reach = ((1.0 / rate + MARGIN_SECS) / dt).ceil() as usize;
    let origin = smooth[frame];
    let leaves = (frame..(frame + reach).min(n)).any(|f| {
        let [u, v] = rotate_plane([smooth[f][0] - origin[0], smooth[f][1] - origin[1]], angle);
        distance([at[0] + u, at[1] + v], center) > radius
    });
    if !leaves {
        return None;
    }
    // Aimed at the centre from where the turn ends: a turn by `by` at `rate` moves the root
    // by the chord `2 (speed / rate) sin(by / 2)` along the course turned by `by / 2` (the
    // smooth ramp is symmetric, so the direction holds); a few rounds settle `by`.
    let course = rotate_plane(chord, angle);
    let heading = course[1].atan2(course[0]);
    let mut by = 0.0f64;
    for _ in 0..AIM_ROUNDS {
        let length = 2.0 * speed / rate * (0.5 * by).sin().abs();
        let [u, v] = rotate_plane([length, 0.0], heading + 0.5 * by);
        let end = [at[0] + u, at[1] + v];
        by = wrap_angle((center[1] - end[1]).atan2(center[0] - end[0]) - heading);
    }
    if by.abs() < MIN_TURN {
        return None;
    }
    let frames = ((by.abs() / rate) / dt).ceil().max(1.0) as usize;
    Some(Turn { from: angle, by, frames, done: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight walk twice as long as its source's: turned back, it stays near the source's
    /// range, every step keeps its length (travel per second), and the turn is gradual.
    #[test]
    fn a_straight_walk_turns_round_at_the_edge_and_keeps_its_pace() {
        let dt = 1.0 / 30.0;
        // Source: 10 s at 1 unit per second along x, from -5 to 5: mean 0, furthest 5.
        let (center, radius) = ([0.0, 0.0], 5.0);
        let walk: Vec<[f64; 2]> = (0..600).map(|f| [-5.0 + f as f64 * dt, 0.0]).collect();
        let angles = turn_angles(&walk, center, radius, 0.3 * radius, dt);
        let turned = turned_path(&walk, &angles);
        let furthest = turned.iter().map(|&p| distance(p, center)).fold(0.0, f64::max);
        assert!(furthest <= 1.1 * radius, "furthest {furthest}");
        assert!(furthest >= 0.9 * radius, "turned too early: {furthest}");
        for (a, b) in walk.windows(2).zip(turned.windows(2)) {
            let (want, got) = (distance(a[0], a[1]), distance(b[0], b[1]));
            assert!((got - want).abs() < 1e-9, "step {want} -> {got}");
        }
        // Gradual: at most 1.5 times the fastest mean rate per frame.
        let fastest = angles.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
        assert!(fastest <= 1.5 * RATE_RANGE.1 * dt + 1e-9, "{fastest} rad per frame");
        // It turned round (at least once) and came back through the middle.
        assert!(angles.iter().any(|a| a.abs() > 2.5));
        let back = turned[300..].iter().map(|&p| distance(p, center)).fold(f64::MAX, f64::min);
        assert!(back < 0.2 * radius, "never came back: {back}");
    }

    /// A path that stays inside the disk is not turned.
    #[test]
    fn a_path_inside_the_range_is_not_turned() {
        let dt = 1.0 / 30.0;
        let circle: Vec<[f64; 2]> = (0..300)
            .map(|f| [2.0 * (f as f64 * 0.02).cos(), 2.0 * (f as f64 * 0.02).sin()])
            .collect();
        assert!(turn_angles(&circle, [0.0, 0.0], 2.5, 0.75, dt).iter().all(|&a| a == 0.0));
    }
}
