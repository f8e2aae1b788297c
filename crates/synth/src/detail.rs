//! Input-rate detail for synthesized frames that copy the source.
//!
//! The synthesizing methods work at about 30 fps ([`crate::pipeline`]); a 120 fps input is
//! resampled down, synthesized, and the result resampled back up. Where the result simply plays
//! the source (the content method's kept stretches, or an order-keeping patch summary), that
//! round trip smooths away what the input had between the 30 fps samples, so a "kept" figure is
//! no longer an exact copy. This module puts the lost detail back: for every output frame that
//! faithfully plays the source at a continuous source time `s` (input frames), it adds the
//! residual between the input at `s` and the down-and-up-sampled input at `s`
//! (`M(s) * U(s)^-1` for rotations, `M(s) - U(s)` for translations, the root's turned by the
//! output's heading), faded in and out over a few frames so that nothing steps. The idea is the
//! detail layer of a Laplacian pyramid (Burt and Adelson, 1983), applied in time.
//!
//! Frames at full weight are exact copies of the input (up to the root's planar placement), and
//! [`Restored::faithful`] marks them so that the clean-up can leave them as the source had them.
//! Every other frame (a blended seam, a polished or re-synthesized stretch) gets the same
//! residual at its own source time, read forward from the nearer synthesized frame: not a copy,
//! but the capture's texture between the 30 fps samples, without which a 120 fps result plays
//! slower than its source at 120 fps (*measured here*, joint speed over the source's at the
//! input's rate, without -> with: cmu_salsa_10 patch 0.5x 0.82 -> 0.91, cmu_05_20_daz patch
//! 0.5x 0.92 -> 0.96, cmu/01_03 content 2x 0.77 -> 0.82).

use mosum_motion::resample::sample;
use mosum_motion::{DQuat, DVec3, Motion};

use crate::runs::{distance_to_marked, runs_where};
use crate::timemap::TimeMap;

/// Largest local rotation difference (radians) at which a synthesized frame still counts as
/// playing the source at its source time.
const FAITHFUL_ANGLE: f64 = 2e-3;
/// Largest deviation of two consecutive synthesized frames' source-time step from 1 (a common
/// stretch may play at up to +-5%) for the frames in between to be a continuous playback.
const CONTINUITY: f64 = 0.1;
/// Synthesis-rate frames over which the detail fades in after, and out before, a frame that
/// does not play the source.
const RAMP_FRAMES: f64 = 2.0;

/// Share of the input's detail that frames which do not copy the source get (see [`restore`]).
const TEXTURE_WEIGHT: f64 = 1.0;

/// Largest residual turn of any joint, radians, that frames which do not copy the source take
/// as texture. A larger one is no texture but a jump in the source between two 30 fps samples
/// (*measured here*, largest residual read as texture at content 0.5x and 2x before the leading
/// reference pose was set aside, [`crate::reference`]: at most 0.34 on nine shared clips,
/// cmu/002_05 2x; 0.63 at a jump inside cmu_salsa_10, and 1.58 at pirouette's T-pose frame,
/// which turned its root by 90 degrees over three output frames after its first seam at 2x).
const MAX_TEXTURE_TURN: f64 = 0.5;

/// Shortest run of faithful output frames, seconds, that [`restore`] reports as kept: shorter
/// runs are incidental copies (a patch that happens to match), not stretches worth leaving
/// alone in the clean-up; a 1 s window cannot lie inside one.
const MIN_KEPT_SECS: f64 = 1.0;

/// What [`restore`] made of the output's time map.
#[derive(Clone, Debug)]
pub(crate) struct Restored {
    /// Source time of every output frame, in input frames: interpolated along continuous
    /// playback, else the nearest synthesized frame's.
    pub(crate) times: TimeMap,
    /// (output frames,): whether the frame is an exact copy of the input at its source time
    /// (full detail weight) inside a run of such frames at least [`MIN_KEPT_SECS`] long, so the
    /// clean-up should leave it as it is.
    pub(crate) faithful: Vec<bool>,
}

/// Per synthesized frame, whether it plays `internal` (the source at the synthesis rate) at its
/// source time `times[k]` (synthesis-rate frames): every local rotation within
/// [`FAITHFUL_ANGLE`].
fn plays_source(synthesized: &Motion, internal: &Motion, times: &[f64], up: DVec3) -> Vec<bool> {
    let joints = internal.num_joints();
    let mut rotations = vec![DQuat::IDENTITY; joints];
    let mut translations = vec![DVec3::ZERO; internal.translated_joints().len()];
    (0..synthesized.num_frames())
        .map(|k| {
            let Some(&time) = times.get(k) else { return false };
            sample(internal, time, &mut rotations, &mut translations);
            // The root's heading may differ (a placed piece); its other joints may not.
            (1..joints)
                .all(|j| synthesized.rotation(k, j).angle_between(rotations[j]) <= FAITHFUL_ANGLE)
                && tilt_matches(synthesized.rotation(k, 0), rotations[0], up)
        })
        .collect()
}

/// Whether two root rotations differ by at most [`FAITHFUL_ANGLE`] apart from a turn about
/// `up` (a piece placed with another heading): the swing part of `a * b^-1` about `up`.
fn tilt_matches(a: DQuat, b: DQuat, up: DVec3) -> bool {
    let h = a * b.inverse();
    let along = up * h.xyz().dot(up);
    let twist = DQuat::from_xyzw(along.x, along.y, along.z, h.w);
    let length = twist.length();
    let swing = if length > 1e-12 { h * (twist / length).inverse() } else { h };
    swing.angle_between(DQuat::IDENTITY) <= FAITHFUL_ANGLE
}

/// Weight ramps: 1 inside runs of `ok` frames, falling linearly to 0 over [`RAMP_FRAMES`]
/// towards a frame that is not ok (and at the clip's ends only if not ok there).
fn ramp(ok: &[bool]) -> Vec<f64> {
    let not_ok: Vec<bool> = ok.iter().map(|o| !o).collect();
    distance_to_marked(&not_ok).iter().map(|&d| (d / RAMP_FRAMES).min(1.0)).collect()
}

/// Clears the runs of `flags` shorter than `min_len`.
fn drop_short_runs(flags: &mut [bool], min_len: usize) {
    for run in runs_where(flags.len(), |f| flags[f]) {
        if run.len() < min_len {
            flags[run].fill(false);
        }
    }
}

/// What [`restore`] reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sources<'a> {
    /// The source at its own rate.
    pub(crate) input: &'a Motion,
    /// The source at the synthesis rate, each frame `k` at input frame `k * stride`.
    pub(crate) internal: &'a Motion,
    /// Input frames per synthesis-rate frame.
    pub(crate) stride: f64,
    /// The method's result at the synthesis rate.
    pub(crate) synthesized: &'a Motion,
    /// Source time (synthesis-rate frames) of every synthesized frame.
    pub(crate) synthesized_times: &'a [f64],
    /// The world up axis (unit).
    pub(crate) up: DVec3,
}

/// Restores the input's detail in `output` (the synthesized motion resampled to the input's
/// frame time, output frame `j` at synthesized time `out_times[j]`) where it plays the source.
/// With `stride <= 1` there is nothing to restore and only the time map is built.
pub(crate) fn restore(output: &mut Motion, sources: Sources<'_>, out_times: &[f64]) -> Restored {
    let Sources { input, internal, stride, synthesized, synthesized_times, up } = sources;
    let n = synthesized.num_frames().min(synthesized_times.len());
    let ok = plays_source(synthesized, internal, synthesized_times, up);
    let weight = ramp(&ok);
    let continuous = |k: usize| {
        k + 1 < n
            && ok[k]
            && ok[k + 1]
            && (synthesized_times[k + 1] - synthesized_times[k] - 1.0).abs() <= CONTINUITY
    };
    let detail = stride > 1.0 + 1e-9 && input.num_frames() > 1;
    let joints = input.num_joints();
    let slots = input.translated_joints().len();
    let (mut m_rot, mut u_rot) = (vec![DQuat::IDENTITY; joints], vec![DQuat::IDENTITY; joints]);
    let (mut m_tr, mut u_tr) = (vec![DVec3::ZERO; slots], vec![DVec3::ZERO; slots]);
    let mut times = Vec::with_capacity(out_times.len());
    let mut faithful = Vec::with_capacity(out_times.len());
    for (frame, &t) in out_times.iter().enumerate() {
        if n == 0 {
            times.push(0.0);
            faithful.push(false);
            continue;
        }
        // Past the last synthesized frame (see `crate::ends::Ends`): on along a copy that ends
        // there, else the last frame.
        let past = t - (n - 1) as f64;
        let t = t.clamp(0.0, (n - 1) as f64);
        let k = (t.floor() as usize).min(n - 1);
        let f = t - k as f64;
        let (source, w) = if past > 1e-9 {
            if n >= 2 && continuous(n - 2) {
                let step = synthesized_times[n - 1] - synthesized_times[n - 2];
                (synthesized_times[n - 1] + past * step, weight[n - 1])
            } else {
                (synthesized_times[n - 1], 0.0)
            }
        } else if f <= 1e-9 {
            (synthesized_times[k], if ok[k] { weight[k] } else { 0.0 })
        } else if continuous(k) {
            let s = synthesized_times[k] + f * (synthesized_times[k + 1] - synthesized_times[k]);
            (s, weight[k] + f * (weight[k + 1] - weight[k]))
        } else {
            let nearest = if f < 0.5 { k } else { (k + 1).min(n - 1) };
            (synthesized_times[nearest], 0.0)
        };
        let source_input = (source * stride).min(input.num_frames().saturating_sub(1) as f64);
        times.push(source_input);
        faithful.push(w >= 1.0 - 1e-9);
        if !detail || frame >= output.num_frames() {
            continue;
        }
        // Frames that do not copy the source get its texture at their own source time: the
        // input's motion between the 30 fps samples (TEXTURE_WEIGHT of it), read along the
        // synthesized frame's own playback (forward from the nearer synthesized frame).
        let texture = w <= 0.0;
        let (texture_time, w) = if w > 0.0 {
            (source, w)
        } else {
            let nearest = if f < 0.5 { k } else { (k + 1).min(n - 1) };
            let along = if f < 0.5 { f } else { f - 1.0 };
            let last = (internal.num_frames().saturating_sub(1)) as f64;
            ((synthesized_times[nearest] + along).clamp(0.0, last), TEXTURE_WEIGHT)
        };
        if w <= 0.0 {
            continue;
        }
        let source = texture_time;
        let source_input = source * stride;
        sample(input, source_input, &mut m_rot, &mut m_tr);
        sample(internal, source, &mut u_rot, &mut u_tr);
        if texture && (0..joints).any(|j| m_rot[j].angle_between(u_rot[j]) > MAX_TEXTURE_TURN) {
            continue;
        }
        let heading = output.rotation(frame, 0) * u_rot[0].inverse();
        for joint in 0..joints {
            let mut residual = m_rot[joint] * u_rot[joint].inverse();
            if joint == 0 {
                // The root's residual is a world-frame rotation of the source; the output shows
                // the source turned by `heading`, so the residual turns with it: the output root
                // `heading * u` becomes `heading * m`. Unturned, the residual of a jittery root
                // (a 120 fps capture's) composed with the turn into a jitter up to twice the
                // source's (*measured here*: cmu/01_03 at 0.5x played at 1.37x the source's joint
                // speed at 120 fps).
                residual = heading * residual * heading.inverse();
            }
            let residual = DQuat::IDENTITY.slerp(residual, w);
            let current = output.rotation(frame, joint);
            output.set_rotation(frame, joint, residual * current);
        }
        for (slot, &joint) in input.translated_joints().iter().enumerate() {
            let mut residual = m_tr[slot] - u_tr[slot];
            if slot == 0 {
                residual = heading * residual;
            }
            let current = output.translation(frame, joint);
            output.set_translation(frame, joint, current + w * residual);
        }
    }
    drop_short_runs(&mut faithful, (MIN_KEPT_SECS / output.frame_time_secs()).ceil() as usize);
    Restored { times: TimeMap::new(times), faithful }
}

#[cfg(test)]
mod tests {
    use mosum_motion::demo::{DemoConfig, demo};
    use mosum_motion::resample::resample_to_frame_time;

    use super::*;
    use crate::timemap::apply_to_motion;

    /// The demo at 120 fps, with some high-frequency wobble so that 30 fps loses detail.
    fn wobbly_120() -> Motion {
        let base = demo(&DemoConfig::default()).motion;
        let fine = resample_to_frame_time(&base, 1.0 / 120.0).unwrap();
        let mut out = fine.clone();
        for frame in 0..fine.num_frames() {
            let wobble = DQuat::from_rotation_x(0.05 * (frame as f64 * 1.9).sin());
            for joint in 1..fine.num_joints() {
                out.set_rotation(frame, joint, wobble * fine.rotation(frame, joint));
            }
        }
        out
    }

    /// The 120 fps round trip of the tests: `input` down to 30 fps, a "method" that plays the
    /// internal frames `times` (then edited by `edit`), back up to 120 fps (4 output frames per
    /// synthesized one), restored. Returns (output before restoring, output, what restore said).
    fn round_trip(
        input: &Motion,
        times: Vec<f64>,
        edit: impl FnOnce(&mut Motion),
    ) -> (Motion, Motion, Restored) {
        let out_len = 4 * times.len() - 3;
        round_trip_to(input, times, out_len, edit)
    }

    /// [`round_trip`] to `out_len` output frames (more than `4 * times.len() - 3` read past
    /// the synthesized end).
    fn round_trip_to(
        input: &Motion,
        times: Vec<f64>,
        out_len: usize,
        edit: impl FnOnce(&mut Motion),
    ) -> (Motion, Motion, Restored) {
        let internal = resample_to_frame_time(input, 1.0 / 30.0).unwrap();
        let mut synthesized = apply_to_motion(&TimeMap::new(times.clone()), &internal).unwrap();
        edit(&mut synthesized);
        let out_times: Vec<f64> = (0..out_len).map(|j| j as f64 / 4.0).collect();
        let mut output = apply_to_motion(&TimeMap::new(out_times.clone()), &synthesized)
            .unwrap()
            .with_frame_time(input.frame_time_secs())
            .unwrap();
        let before = output.clone();
        let sources = Sources {
            input,
            internal: &internal,
            stride: 4.0,
            synthesized: &synthesized,
            synthesized_times: &times,
            up: DVec3::Y,
        };
        let restored = restore(&mut output, sources, &out_times);
        (before, output, restored)
    }

    #[test]
    fn a_copied_stretch_comes_back_exactly_at_the_input_rate() {
        let input = wobbly_120();
        // The "method" plays internal frames 100..200, then jumps to 400..450.
        let times: Vec<f64> = (100..200).chain(400..450).map(f64::from).collect();
        let (before, output, restored) = round_trip(&input, times, |_| {});
        // Well inside the first stretch: exact copies of input frames 400 + j.
        for j in [40usize, 100, 200, 300] {
            let source = 400 + j;
            assert!((restored.times.times()[j] - source as f64).abs() < 1e-9);
            assert!(restored.faithful[j], "frame {j}");
            for joint in 0..input.num_joints() {
                let angle = output.rotation(j, joint).angle_between(input.rotation(source, joint));
                assert!(angle < 1e-6, "frame {j} joint {joint}: {angle}");
            }
            let moved = (before.rotation(j + 1, 3).angle_between(input.rotation(source + 1, 3)))
                + before.rotation(j + 2, 3).angle_between(input.rotation(source + 2, 3));
            assert!(moved > 1e-4, "the round trip lost detail at {j}: {moved}");
        }
        // At the jump (output frame 396 = synthesized 99 -> 100): no detail, not faithful.
        assert!(!restored.faithful[397]);
        assert!(restored.faithful.iter().filter(|&&f| f).count() > 500);
    }

    #[test]
    fn a_copy_read_past_the_synthesized_end_plays_on_to_the_inputs_frames() {
        let input = wobbly_120();
        let internal_frames = resample_to_frame_time(&input, 1.0 / 30.0).unwrap().num_frames();
        // The "method" plays the last 100 internal frames (input frames up to 4 * last); the
        // output reads on to the input's last frame (the demo at 120 fps has 3 more).
        let last = internal_frames - 1;
        assert_eq!(input.num_frames() - 1, 4 * last + 3);
        let times: Vec<f64> = (last - 99..=last).map(|f| f as f64).collect();
        let out_len = 4 * times.len() - 3 + 3;
        let (_, output, restored) = round_trip_to(&input, times, out_len, |_| {});
        let first_source = 4 * (last - 99);
        for j in out_len - 10..out_len {
            let source = (first_source + j).min(input.num_frames() - 1);
            assert!((restored.times.times()[j] - source as f64).abs() < 1e-9, "frame {j}");
            assert!(restored.faithful[j], "frame {j}");
            for joint in 0..input.num_joints() {
                let angle = output.rotation(j, joint).angle_between(input.rotation(source, joint));
                assert!(angle < 1e-6, "frame {j} joint {joint}: {angle}");
            }
        }
        // Past the last synthesized frame (input frame 4 * last), and not that pose held.
        assert!(restored.times.times()[out_len - 1] > (4 * last) as f64 + 1.0);
        let (a, b) = (output.rotation(out_len - 2, 3), output.rotation(out_len - 1, 3));
        assert!(a.angle_between(b) > 1e-6);
    }

    #[test]
    fn a_turned_copy_comes_back_turned_with_its_detail() {
        let input = wobbly_120();
        // A root that wobbles about a horizontal axis at 120 fps, as a jittery capture's does.
        let mut input = input;
        for frame in 0..input.num_frames() {
            let wobble = DQuat::from_rotation_z(0.04 * (frame as f64 * 2.3).sin());
            input.set_rotation(frame, 0, wobble * input.rotation(frame, 0));
        }
        let times: Vec<f64> = (100..200).map(f64::from).collect();
        // The piece is placed turned by 90 degrees about up.
        let turn = DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
        let (_, output, restored) = round_trip(&input, times, |synthesized| {
            for k in 0..synthesized.num_frames() {
                synthesized.set_rotation(k, 0, turn * synthesized.rotation(k, 0));
            }
        });
        for j in [40usize, 101, 202, 303] {
            let source = 400 + j;
            assert!(restored.faithful[j], "frame {j}");
            let want = turn * input.rotation(source, 0);
            let angle = output.rotation(j, 0).angle_between(want);
            assert!(angle < 1e-6, "frame {j}: root {angle} rad from the turned source");
        }
    }

    /// Sum over frames of joint `joint`'s rotation step, radians.
    fn travel(motion: &Motion, joint: usize, frames: std::ops::Range<usize>) -> f64 {
        frames.map(|j| motion.rotation(j + 1, joint).angle_between(motion.rotation(j, joint))).sum()
    }

    #[test]
    fn frames_that_do_not_copy_the_source_get_its_texture() {
        let input = wobbly_120();
        let times: Vec<f64> = (100..200).map(f64::from).collect();
        let out_len = 4 * times.len() - 3;
        // Not a copy: every frame's joint 3 is bent a little further (a polished stretch).
        let bend = DQuat::from_rotation_z(0.1);
        let (before, output, restored) = round_trip(&input, times, |synthesized| {
            for k in 0..synthesized.num_frames() {
                synthesized.set_rotation(k, 3, bend * synthesized.rotation(k, 3));
            }
        });
        assert!(restored.faithful.iter().all(|f| !f), "nothing is a copy");
        let frames = 8..out_len - 8;
        let source = 400 + frames.start..400 + frames.end;
        let (want, was, now) = (
            travel(&input, 5, source),
            travel(&before, 5, frames.clone()),
            travel(&output, 5, frames),
        );
        assert!(was < 0.7 * want, "the round trip smoothed the wobble: {was} of {want}");
        assert!((now / want - 1.0).abs() < 0.05, "texture back: {now} of {want}");
    }

    #[test]
    fn a_jump_in_the_source_is_no_texture() {
        // A reference pose before the motion: the input's first frame turned by 1.5 rad at the
        // root, as a T-pose frame differs from the capture after it.
        let mut input = wobbly_120();
        input.set_rotation(0, 0, DQuat::from_rotation_y(1.5) * input.rotation(1, 0));
        let times: Vec<f64> = (0..20).map(f64::from).collect();
        let out_len = 4 * times.len() - 3;
        // Not a copy (a blend into the clip's start): joint 3 bent a little further.
        let bend = DQuat::from_rotation_z(0.1);
        let (before, output, _) = round_trip(&input, times, |synthesized| {
            for k in 0..synthesized.num_frames() {
                synthesized.set_rotation(k, 3, bend * synthesized.rotation(k, 3));
            }
        });
        // No output frame's root turns from the resampled one by more than the texture's bound:
        // the jump between the first two 30 fps samples is not read as texture.
        for frame in 0..out_len {
            let turn = output.rotation(frame, 0).angle_between(before.rotation(frame, 0));
            assert!(turn <= MAX_TEXTURE_TURN, "frame {frame}: root turned by {turn}");
        }
    }

    #[test]
    fn same_rate_only_builds_the_time_map() {
        let internal = resample_to_frame_time(&wobbly_120(), 1.0 / 30.0).unwrap();
        let times: Vec<f64> = (10..40).map(f64::from).collect();
        let synthesized = apply_to_motion(&TimeMap::new(times.clone()), &internal).unwrap();
        let out_times: Vec<f64> = (0..30).map(f64::from).collect();
        let mut output = synthesized.clone();
        let sources = Sources {
            input: &internal,
            internal: &internal,
            stride: 1.0,
            synthesized: &synthesized,
            synthesized_times: &times,
            up: DVec3::Y,
        };
        let restored = restore(&mut output, sources, &out_times);
        assert_eq!(restored.times.times(), &times[..]);
        assert_eq!(output.rotations(), synthesized.rotations());
    }
}
