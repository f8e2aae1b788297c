//! Resampling a motion in time: to another frame rate (same duration, same speed) by slerp of
//! rotations and linear interpolation of translations.

use glam::{DQuat, DVec3};

use crate::motion::{Motion, MotionError};

/// The pose at fractional frame `time` (0 = first frame), interpolated between the two
/// neighbouring frames: slerp for rotations, lerp for translations. Clamped to the clip.
pub fn sample(motion: &Motion, time: f64, rotations: &mut [DQuat], translations: &mut [DVec3]) {
    let last = motion.num_frames().saturating_sub(1);
    let time = time.clamp(0.0, last as f64);
    let lower = (time.floor() as usize).min(last);
    let upper = (lower + 1).min(last);
    let weight = time - lower as f64;
    for (joint, out) in rotations.iter_mut().enumerate() {
        let a = motion.rotation(lower, joint);
        let b = motion.rotation(upper, joint);
        *out = if weight == 0.0 { a } else { a.slerp(b, weight) };
    }
    for (slot, out) in translations.iter_mut().enumerate() {
        let joint = motion.translated_joints()[slot];
        let a = motion.translation(lower, joint);
        let b = motion.translation(upper, joint);
        *out = if weight == 0.0 { a } else { a.lerp(b, weight) };
    }
}

/// Number of frames a clip of `num_frames` at `frame_time_secs` has at `new_frame_time_secs`,
/// keeping its duration (num_frames * frame time), rounded to the nearest frame, at least 1.
pub fn frames_at(num_frames: usize, frame_time_secs: f64, new_frame_time_secs: f64) -> usize {
    if num_frames == 0 {
        return 0;
    }
    let duration = num_frames as f64 * frame_time_secs;
    ((duration / new_frame_time_secs).round() as usize).max(1)
}

/// The motion resampled to `num_frames` frames spread evenly over its duration; the frame time
/// becomes `duration / num_frames`, so the motion keeps its speed.
pub fn resample_to_frames(motion: &Motion, num_frames: usize) -> Result<Motion, MotionError> {
    let duration = motion.duration_secs();
    let frame_time =
        if num_frames == 0 { motion.frame_time_secs() } else { duration / num_frames as f64 };
    resample_with(motion, num_frames, frame_time)
}

/// The motion resampled to the frame time `frame_time_secs`, keeping its duration and speed.
pub fn resample_to_frame_time(
    motion: &Motion,
    frame_time_secs: f64,
) -> Result<Motion, MotionError> {
    if !(frame_time_secs.is_finite() && frame_time_secs > 0.0) {
        return Err(MotionError::BadFrameTime(frame_time_secs));
    }
    let num_frames = frames_at(motion.num_frames(), motion.frame_time_secs(), frame_time_secs);
    resample_with(motion, num_frames, frame_time_secs)
}

fn resample_with(
    motion: &Motion,
    num_frames: usize,
    frame_time_secs: f64,
) -> Result<Motion, MotionError> {
    // Frame i of the output sits at time i * new_dt; source frame s at s * old_dt. The last
    // output frame may fall past the last source frame by less than one frame: it is clamped.
    let ratio = frame_time_secs / motion.frame_time_secs();
    let resampled = motion.from_fn(num_frames, |frame, rotations, translations| {
        sample(motion, frame as f64 * ratio, rotations, translations)
    })?;
    resampled.with_frame_time(frame_time_secs)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::skeleton::{Joint, Skeleton};

    fn turning(num_frames: usize, frame_time: f64) -> Motion {
        let skeleton = Arc::new(
            Skeleton::new(vec![Joint {
                name: "root".into(),
                parent: None,
                offset: DVec3::ZERO,
                end_site: None,
                has_translation: true,
            }])
            .unwrap(),
        );
        // Turns at 1 rad/s about y and moves at 1 unit/s along x.
        let rotations =
            (0..num_frames).map(|f| DQuat::from_rotation_y(f as f64 * frame_time)).collect();
        let translations =
            (0..num_frames).map(|f| DVec3::new(f as f64 * frame_time, 0.0, 0.0)).collect();
        Motion::new(skeleton, frame_time, rotations, translations).unwrap()
    }

    #[test]
    fn downsampling_keeps_duration_and_speed() {
        let motion = turning(120, 1.0 / 120.0);
        let down = resample_to_frame_time(&motion, 1.0 / 30.0).unwrap();
        assert_eq!(down.num_frames(), 30);
        assert!((down.duration_secs() - motion.duration_secs()).abs() < 1e-12);
        for frame in 0..down.num_frames() {
            let t = frame as f64 / 30.0;
            assert!((down.root_position(frame).x - t).abs() < 1e-9);
            let expected = DQuat::from_rotation_y(t);
            assert!(crate::rotation::angle_between(down.rotation(frame, 0), expected) < 1e-9);
        }
    }

    #[test]
    fn upsampling_interpolates_between_frames() {
        let motion = turning(10, 0.1);
        let up = resample_to_frame_time(&motion, 0.05).unwrap();
        assert_eq!(up.num_frames(), 20);
        assert!((up.root_position(1).x - 0.05).abs() < 1e-12);
        assert!(
            crate::rotation::angle_between(up.rotation(3, 0), DQuat::from_rotation_y(0.15)) < 1e-12
        );
        assert!(resample_to_frame_time(&motion, 0.0).is_err());
    }
}
