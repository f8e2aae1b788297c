//! Arranging a clip to another length at its own speed, the starting point of
//! [`SampleInit::Source`](crate::SampleInit::Source) for all three models.
//!
//! Resizing a clip in time (what InGAN's geometric retarget does, Shocher et al. 2019, sect. 3)
//! changes the speed of everything in it, and a fully convolutional network cannot undo that
//! locally. The three papers reproduce the clip from a fixed input on a *reconstruction path*
//! (GANimator, Li et al. 2022, sect. 4.2: the fixed noise `z*` at the coarsest level; SinGAN and
//! SinDDM likewise); for another length we rearrange that input instead: a time map that plays
//! the source at speed 1 and jumps back (longer results) or ahead (shorter ones) where a short
//! window around the jump looks most like the window it replaces (the transition cost of
//! "Video Textures", Schödl et al., SIGGRAPH 2000, sect. 3). The networks then smooth the seams.
//!
//! A time map gives, for each output frame, the source frame it comes from.

use burn::tensor::{Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::NeuralError;
use crate::backend::values;

/// Frames a segment between two jumps should have at least, for a clip of `frames` frames.
fn margin(frames: usize) -> usize {
    (frames / 12).max(2)
}

/// Builds a time map of `target` frames over `frames` source frames; `choose(lo, hi, d)` picks
/// the source frame `a` in `lo..=hi` where a jump of `d` frames (back when expanding, ahead when
/// shortening) starts.
fn build(
    frames: usize,
    target: usize,
    mut choose: impl FnMut(usize, usize, isize) -> usize,
) -> Vec<usize> {
    let target = target.max(1);
    if frames <= 1 {
        return vec![0; target];
    }
    let m = margin(frames).min(frames / 4).max(1);
    let mut map = Vec::with_capacity(target);
    if target <= frames {
        let d = frames - target;
        if d == 0 {
            return (0..frames).collect();
        }
        // One jump ahead from `a` to `a + d`.
        if target < 2 * m || m > frames - d - m {
            let start = (frames - target) / 2;
            return (start..start + target).collect();
        }
        let a = choose(m, frames - d - m, d as isize);
        map.extend(0..a);
        map.extend(a + d..frames);
    } else {
        // Jumps back of about equal lengths, each at most what leaves a margin either side.
        let extra = target - frames;
        let longest = (frames.saturating_sub(2 * m) * 9 / 10).max(1);
        let jumps = extra.div_ceil(longest);
        let mut position = 0usize;
        for j in 0..jumps {
            let d = extra / jumps + usize::from(j < extra % jumps);
            let lo = (position + m).max(d).min(frames - 1);
            let hi = (frames - m).max(lo).min(frames - 1);
            let a = choose(lo, hi, -(d as isize)).clamp(lo, hi).max(position + 1).max(d);
            map.extend(position..a);
            position = a - d;
        }
        map.extend(position..frames);
    }
    map.resize(target, frames - 1);
    map
}

/// The time map of `target` frames over the clip `x` (`[1, channels, frames]`) with the jumps
/// at the most similar windows: the cost of jumping from `a` to `b` is the summed squared
/// distance between the frames around `a` and those around `b`.
pub(crate) fn best_map(x: &Tensor<3>, target: usize) -> Result<Vec<usize>, NeuralError> {
    let [_, channels, frames] = x.dims();
    let flat = values(x.clone())?;
    // Squared distances between every pair of frames.
    let mut rows = vec![0.0f32; frames * channels];
    for c in 0..channels {
        for t in 0..frames {
            rows[t * channels + c] = flat[c * frames + t];
        }
    }
    let mut distance = vec![0.0f32; frames * frames];
    for i in 0..frames {
        let ri = &rows[i * channels..(i + 1) * channels];
        for j in i + 1..frames {
            let rj = &rows[j * channels..(j + 1) * channels];
            let d: f32 = ri.iter().zip(rj).map(|(a, b)| (a - b) * (a - b)).sum();
            distance[i * frames + j] = d;
            distance[j * frames + i] = d;
        }
    }
    let half = (frames / 40).clamp(1, 8) as isize;
    let cost = |a: usize, b: usize| -> f32 {
        (-half..=half)
            .map(|u| {
                let i = (a as isize + u).clamp(0, frames as isize - 1) as usize;
                let j = (b as isize + u).clamp(0, frames as isize - 1) as usize;
                distance[i * frames + j]
            })
            .sum()
    };
    Ok(build(frames, target, |lo, hi, d| {
        (lo..=hi)
            .filter(|&a| (a as isize + d) >= 0 && ((a as isize + d) as usize) < frames)
            .min_by(|&a, &b| {
                let ca = cost(a, (a as isize + d) as usize);
                let cb = cost(b, (b as isize + d) as usize);
                ca.total_cmp(&cb)
            })
            .unwrap_or(lo)
    }))
}

/// A time map of `target` frames over `frames` frames with the jumps at random places.
pub(crate) fn random_map(rng: &mut ChaCha8Rng, frames: usize, target: usize) -> Vec<usize> {
    build(frames, target, |lo, hi, _| rng.random_range(lo..=hi.max(lo)))
}

/// `x` (`[batch, channels, frames]`) played along `map`: `[batch, channels, map.len()]`
/// (differentiable: one product with a 0/1 matrix).
pub(crate) fn warp_time(x: Tensor<3>, map: &[usize]) -> Tensor<3> {
    let [batch, channels, frames] = x.dims();
    let to = map.len();
    if to == frames && map.iter().enumerate().all(|(i, &s)| i == s) {
        return x;
    }
    let mut m = vec![0.0f32; frames * to];
    for (t, &s) in map.iter().enumerate() {
        m[s.min(frames - 1) * to + t] = 1.0;
    }
    let device = x.device();
    let m = Tensor::<2>::from_data(TensorData::new(m, [frames, to]), &device);
    x.reshape([batch * channels, frames]).matmul(m).reshape([batch, channels, to])
}

/// The way back from a clip made along `map` (over `frames` frames): `(inverse, present)`,
/// where `inverse[k]` is the first output frame that shows source frame `present[k]`, for every
/// source frame the map shows, in order. Playing the result along `inverse` gives the source
/// played along `present` (the whole source when the map drops nothing).
pub(crate) fn inverse_map(map: &[usize], frames: usize) -> (Vec<usize>, Vec<usize>) {
    let mut first = vec![None; frames];
    for (t, &s) in map.iter().enumerate() {
        if let Some(slot) = first.get_mut(s) {
            slot.get_or_insert(t);
        }
    }
    first.iter().enumerate().filter_map(|(s, t)| t.map(|t| (t, s))).unzip()
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;
    use crate::backend::default_device;

    fn check(map: &[usize], frames: usize, target: usize) {
        assert_eq!(map.len(), target);
        assert!(map.iter().all(|&s| s < frames));
        // Speed 1 everywhere but at a few jumps.
        let jumps = map.windows(2).filter(|w| w[1] != w[0] + 1).count();
        assert!(jumps <= 1 + target / frames.max(1), "{jumps} jumps in {map:?}");
    }

    #[test]
    fn maps_have_the_length_asked_and_play_at_speed_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for (frames, target) in [(120, 60), (120, 240), (120, 30), (120, 500), (20, 7)] {
            check(&random_map(&mut rng, frames, target), frames, target);
        }
        // Too short to jump far: still the length asked, within the clip.
        let map = random_map(&mut rng, 3, 9);
        assert_eq!(map.len(), 9);
        assert!(map.iter().all(|&s| s < 3));
        assert_eq!(random_map(&mut rng, 50, 50), (0..50).collect::<Vec<_>>());
    }

    #[test]
    fn the_best_jump_of_a_periodic_clip_is_a_whole_period() {
        // A sine of period 20: an expansion by 20 frames should loop back exactly one period.
        let frames = 100;
        let data: Vec<f32> = (0..frames)
            .flat_map(|t| {
                let p = t as f32 * std::f32::consts::TAU / 20.0;
                [p.sin(), p.cos()]
            })
            .collect();
        let mut channels_first = vec![0.0f32; data.len()];
        for t in 0..frames {
            for c in 0..2 {
                channels_first[c * frames + t] = data[t * 2 + c];
            }
        }
        let x = Tensor::<3>::from_data(
            TensorData::new(channels_first, [1, 2, frames]),
            &default_device(),
        );
        let map = best_map(&x, frames + 20).unwrap();
        check(&map, frames, frames + 20);
        let warped = warp_time(x, &map);
        assert_eq!(warped.dims(), [1, 2, frames + 20]);
        let rows = values(warped).unwrap();
        // The warped sine is still smooth: no step larger than the sine's own.
        let steps = rows[..frames + 20].windows(2).map(|w| (w[1] - w[0]).abs());
        assert!(steps.fold(0.0f32, f32::max) < 0.35);
        let (inverse, present) = inverse_map(&map, frames);
        assert_eq!(present, (0..frames).collect::<Vec<_>>());
        assert!(inverse.iter().all(|&t| map[t] < frames));
    }
}
