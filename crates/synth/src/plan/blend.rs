//! Rendering a plan (section 4 of docs/algorithms.md): each piece plays at its speed, is
//! aligned to the previous one at a cut (rotation about up and floor translation, anchored on
//! the planted foot, as in Kovar, Gleicher, Pighin, Motion Graphs, SIGGRAPH 2002) and blended
//! from the previous piece's continuation with weight `2t^3 - 3t^2 + 1` (slerp of rotations,
//! kept continuous over the blend's frames by `mosum_motion::rotation::Crossfade`, lerp of the
//! aligned root); a cut into a protected piece, or into a loop's last pass, blends
//! before the cut instead, into the lead-in of that piece, so that its frames play as in the
//! source. For in-place clips the root path is then pulled back towards the source's: the
//! low-pass (Gaussian) part of the offset between the rendered and the source path is removed,
//! which keeps the character near the stage centre while the seams stay smooth.

use mosum_features::body::{rotate_plane, wrap_angle};
use mosum_features::{BodyFrame, FootJoints, FootSelection};
use mosum_motion::resample::sample;
use mosum_motion::rotation::Crossfade;
use mosum_motion::{DQuat, DVec3, Motion, world_positions};

use super::{Plan, PlanError};
use crate::cleanup::translation::{blocks, min_gap_frames, rigid_in_kept};

/// A rotation about up by `yaw` radians followed by a floor translation (file units).
#[derive(Clone, Copy, Debug)]
struct Align {
    yaw: f64,
    offset: [f64; 2],
}

impl Align {
    const IDENTITY: Align = Align { yaw: 0.0, offset: [0.0, 0.0] };

    fn point(&self, body: &BodyFrame, p: DVec3) -> DVec3 {
        let [u, v] = rotate_plane(body.plane(p), self.yaw);
        body.point([u + self.offset[0], v + self.offset[1]], body.height(p))
    }

    /// Applies the alignment to a sampled pose's root (slot 0 of the translations).
    fn pose(&self, body: &BodyFrame, rotations: &mut [DQuat], translations: &mut [DVec3]) {
        rotations[0] = body.yaw_rotation(self.yaw) * rotations[0];
        translations[0] = self.point(body, translations[0]);
    }
}

/// The alignment of the piece that starts at a cut from `from` to `to`, given the previous
/// piece's: `to` is placed where `from + 1` would have been, its heading turned to match and
/// its lowest foot (the planted one) put on the same floor spot.
fn align_at_cut(
    motion: &Motion,
    body: &BodyFrame,
    feet: &[usize],
    previous: Align,
    from: usize,
    to: usize,
) -> Align {
    let next = (from + 1).min(motion.num_frames() - 1);
    let heading = |f: usize| body.heading(motion.rotation(f, 0)).unwrap_or(0.0);
    let yaw = previous.yaw + wrap_angle(heading(next) - heading(to));
    let (here, there) = (world_positions(motion, next), world_positions(motion, to));
    let anchor = feet
        .iter()
        .copied()
        .min_by(|&a, &b| body.height(there[a]).total_cmp(&body.height(there[b])))
        .unwrap_or(0);
    let target = body.plane(previous.point(body, here[anchor]));
    let turned = rotate_plane(body.plane(there[anchor]), yaw);
    Align { yaw, offset: [target[0] - turned[0], target[1] - turned[1]] }
}

/// Weight of the outgoing motion at blend position `x` in 0..1: `2x^3 - 3x^2 + 1`.
fn outgoing_weight(x: f64) -> f64 {
    2.0 * x * x * x - 3.0 * x * x + 1.0
}

/// Plays `plan` on `motion` (the motion it was planned on) and blends across its seams;
/// `target_frames` frames at the motion's frame time, same skeleton.
pub fn render(plan: &Plan, motion: &Motion, body: &BodyFrame) -> Result<Motion, PlanError> {
    if motion.num_frames() != plan.source_frames {
        return Err(PlanError::Shape {
            what: "motion frames",
            expected: plan.source_frames,
            found: motion.num_frames(),
        });
    }
    let feet = FootJoints::detect(motion, &FootSelection::Auto)?.indices();
    let (joints, slots) = (motion.num_joints(), motion.translated_joints().len());
    let frames = plan.target_frames;
    let mut rotations = vec![DQuat::IDENTITY; frames * joints];
    let mut translations = vec![DVec3::ZERO; frames * slots];
    let mut source_root = Vec::with_capacity(frames);
    let (mut other_rotations, mut other_translations) =
        (vec![DQuat::IDENTITY; joints], vec![DVec3::ZERO; slots]);
    let mut align = Align::IDENTITY;
    let mut aligns = Vec::with_capacity(plan.pieces.len());
    let times = plan.time_map();
    for (index, piece) in plan.pieces.iter().enumerate() {
        let cut = plan.cuts.iter().find(|c| c.output_frame == piece.output_start);
        let previous = align;
        let previous_speed = index.checked_sub(1).map_or(1.0, |i| plan.pieces[i].speed);
        if let Some(cut) = cut {
            align = align_at_cut(motion, body, &feet, previous, cut.from, cut.to);
        }
        aligns.push((piece.output_start, align));
        let mut fades = vec![Crossfade::new(); joints];
        for j in 0..piece.frames {
            let out = piece.output_start + j;
            let time = times.times()[out];
            let rot = &mut rotations[out * joints..(out + 1) * joints];
            let trans = &mut translations[out * slots..(out + 1) * slots];
            sample(motion, time, rot, trans);
            source_root.push(trans[0]);
            align.pose(body, rot, trans);
            let Some(cut) = cut.filter(|_| j < piece.blend_in_frames) else { continue };
            let continuation = (cut.from + 1) as f64 + j as f64 * previous_speed;
            sample(motion, continuation, &mut other_rotations, &mut other_translations);
            previous.pose(body, &mut other_rotations, &mut other_translations);
            let w = outgoing_weight((j + 1) as f64 / (piece.blend_in_frames + 1) as f64);
            for ((q, o), fade) in rot.iter_mut().zip(&other_rotations).zip(&mut fades) {
                *q = fade.blend(*q, *o, w);
            }
            for (t, o) in trans.iter_mut().zip(&other_translations) {
                *t = t.lerp(*o, w);
            }
        }
    }
    // Cuts into protected pieces blend before the cut, from the piece before it to the lead-in
    // of the later piece (aligned as that piece is), weight `3t^2 - 2t^3` on the lead-in.
    for cut in plan.cuts.iter().filter(|c| c.blend_before_frames > 0) {
        let Some(&(_, next)) = aligns.iter().find(|(start, _)| *start == cut.output_frame) else {
            continue;
        };
        let before = cut.blend_before_frames;
        let mut fades = vec![Crossfade::new(); joints];
        for k in 0..before {
            let out = cut.output_frame - before + k;
            let lead_in = (cut.to + k) as f64 - before as f64;
            sample(motion, lead_in.max(0.0), &mut other_rotations, &mut other_translations);
            next.pose(body, &mut other_rotations, &mut other_translations);
            let x = (k + 1) as f64 / (before + 1) as f64;
            let w = x * x * (3.0 - 2.0 * x);
            let rot = &mut rotations[out * joints..(out + 1) * joints];
            for ((q, o), fade) in rot.iter_mut().zip(&other_rotations).zip(&mut fades) {
                *q = fade.blend(*q, *o, w);
            }
            let trans = &mut translations[out * slots..(out + 1) * slots];
            for (t, o) in trans.iter_mut().zip(&other_translations) {
                *t = t.lerp(*o, w);
            }
        }
    }
    correct_drift(plan, motion, body, &source_root, &mut translations, slots);
    Ok(Motion::new(
        motion.skeleton_arc().clone(),
        motion.frame_time_secs(),
        rotations,
        translations,
    )?)
}

/// Largest spread (body heights) of the drift correction over a block of protected frames
/// for which the block moves rigidly instead (see [`correct_drift`]). *Measured here*, 2x
/// renders: ballet's first 12 s, 0.026 (made rigid, its replayed capture step no longer
/// grows); formats/A_test's first 11 s, 0.14 (made rigid, its root drifted to 1.9 times the
/// source's range: it stays smooth); cmu/01_03 12-24 s, 1.02.
const RIGID_MAX_SPREAD: f64 = 0.05;

/// For in-place clips: subtracts the Gaussian low-pass of (rendered - source) root floor
/// offsets from the rendered root path; a block of protected frames over which that
/// correction spreads by at most [`RIGID_MAX_SPREAD`] takes its value at the block's middle
/// instead, the frames between blocks the difference linearly.
fn correct_drift(
    plan: &Plan,
    motion: &Motion,
    body: &BodyFrame,
    source_root: &[DVec3],
    translations: &mut [DVec3],
    slots: usize,
) {
    let sigma = plan.render.drift_sigma_frames;
    if sigma <= 0.0 || source_root.is_empty() {
        return;
    }
    let planes: Vec<[f64; 2]> =
        (0..motion.num_frames()).map(|f| body.plane(motion.root_position(f))).collect();
    let count = planes.len() as f64;
    let centre = planes.iter().fold([0.0; 2], |a, p| [a[0] + p[0] / count, a[1] + p[1] / count]);
    let range =
        planes.iter().map(|p| (p[0] - centre[0]).hypot(p[1] - centre[1])).fold(0.0, f64::max);
    if range > plan.render.in_place_range * body.body_height {
        return;
    }
    let offsets: Vec<[f64; 2]> = source_root
        .iter()
        .enumerate()
        .map(|(i, &q)| {
            let (p, q) = (body.plane(translations[i * slots]), body.plane(q));
            [p[0] - q[0], p[1] - q[1]]
        })
        .collect();
    let smooth = gaussian(&offsets, sigma);
    let path: Vec<[f64; 2]> =
        (0..source_root.len()).map(|i| body.plane(translations[i * slots])).collect();
    let corrected: Vec<[f64; 2]> =
        path.iter().zip(&smooth).map(|(p, c)| [p[0] - c[0], p[1] - c[1]]).collect();
    // The protected pieces' frames (after their blend in) move rigidly where the smooth
    // correction would move them by a hair only, so that a kept copy keeps its steps exactly:
    // ballet's first 12 s at 2x replayed a capture step at 1.006 times the source's largest.
    // Protected runs closer than the Gaussian's reach move as one block, so that a gap's ramp
    // is no steeper than the Gaussian's own transitions (a 17-frame gap between two protected
    // runs took up their difference at 2.5 times the clip's joint speed: cmu/01_03 12-24 s).
    let n = path.len();
    let mut keep = vec![false; n];
    for piece in plan.pieces.iter().filter(|p| p.protected) {
        let start = (piece.output_start + piece.blend_in_frames).min(n);
        keep[start..(piece.output_start + piece.frames).min(n)].fill(true);
    }
    let min_gap = min_gap_frames(motion.frame_time_secs()).max((3.0 * sigma).ceil() as usize);
    for (start, end) in blocks(&keep, min_gap) {
        let middle = smooth[(start + end) / 2];
        let spread = smooth[start..end]
            .iter()
            .map(|c| (c[0] - middle[0]).hypot(c[1] - middle[1]))
            .fold(0.0, f64::max);
        if spread > RIGID_MAX_SPREAD * body.body_height {
            keep[start..end].fill(false);
        }
    }
    let rigid = rigid_in_kept(&path, &corrected, &keep, min_gap);
    for (i, point) in rigid.iter().enumerate() {
        let root = &mut translations[i * slots];
        *root = body.point(*point, body.height(*root));
    }
}

/// Gaussian smoothing (sigma in samples, truncated at 3 sigma, renormalized at the ends).
fn gaussian(values: &[[f64; 2]], sigma: f64) -> Vec<[f64; 2]> {
    let radius = (3.0 * sigma).ceil() as usize;
    let kernel: Vec<f64> =
        (0..=radius).map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp()).collect();
    (0..values.len())
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(radius), (i + radius + 1).min(values.len()));
            let (mut sum, mut total) = ([0.0; 2], 0.0);
            for (k, v) in values[lo..hi].iter().enumerate() {
                let w = kernel[(lo + k).abs_diff(i)];
                sum = [sum[0] + w * v[0], sum[1] + w * v[1]];
                total += w;
            }
            [sum[0] / total, sum[1] / total]
        })
        .collect()
}
