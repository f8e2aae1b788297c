//! Tensors on the chosen device: conversion from and to feature rows, resizing in time, and
//! seeded Gaussian noise. Every tensor of a clip is `[batch, channels, frames]` (channels first,
//! so that 1-D convolutions run over time with the feature channels as channels).

use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::NeuralError;

/// The device models train and sample on: burn's `flex` CPU backend, or the first CUDA GPU
/// with the `cuda` feature.
pub fn default_device() -> Device {
    #[cfg(feature = "cuda")]
    {
        Device::cuda(0)
    }
    #[cfg(not(feature = "cuda"))]
    {
        Device::flex()
    }
}

/// Feature rows `rows`: (frames, channels) row-major -> a tensor `[1, channels, frames]`.
pub(crate) fn rows_to_tensor(
    rows: &[f32],
    frames: usize,
    channels: usize,
    device: &Device,
) -> Tensor<3> {
    let mut data = vec![0.0f32; frames * channels];
    for (t, row) in rows.chunks_exact(channels).enumerate().take(frames) {
        for (c, &v) in row.iter().enumerate() {
            data[c * frames + t] = v;
        }
    }
    Tensor::from_data(TensorData::new(data, [1, channels, frames]), device)
}

/// A tensor `[1, channels, frames]` -> feature rows (frames, channels) row-major.
pub(crate) fn tensor_to_rows(x: Tensor<3>) -> Result<Vec<f32>, NeuralError> {
    let [_, channels, frames] = x.dims();
    let flat = values(x)?;
    let mut rows = vec![0.0f32; frames * channels];
    for c in 0..channels {
        for t in 0..frames {
            rows[t * channels + c] = flat[c * frames + t];
        }
    }
    Ok(rows)
}

/// All values of a tensor, row-major.
pub(crate) fn values<const D: usize>(x: Tensor<D>) -> Result<Vec<f32>, NeuralError> {
    x.into_data().try_into_vec::<f32>().map_err(|e| NeuralError::Tensor(format!("{e:?}")))
}

/// The single value of a one-element tensor.
pub(crate) fn scalar(x: Tensor<1>) -> f32 {
    values(x).ok().and_then(|v| v.first().copied()).unwrap_or(f32::NAN)
}

/// The resampling matrix `[from, to]` that maps a signal of `from` frames to `to` frames with
/// aligned ends (`s = t * (from - 1) / (to - 1)`), using a tent filter whose half-width is
/// the larger of one source frame and the step between output frames in source frames (linear
/// interpolation when upsampling, an area-like low-pass when downsampling). Columns sum to 1.
pub(crate) fn resample_matrix(from: usize, to: usize) -> Vec<f32> {
    let mut m = vec![0.0f32; from * to];
    if from == 0 || to == 0 {
        return m;
    }
    let step = if to > 1 { (from - 1) as f64 / (to - 1) as f64 } else { 0.0 };
    let radius = step.max(1.0);
    for t in 0..to {
        let centre = t as f64 * step;
        let lo = (centre - radius).floor().max(0.0) as usize;
        let hi = ((centre + radius).ceil() as usize).min(from - 1);
        let mut total = 0.0;
        for s in lo..=hi {
            total += (1.0 - (s as f64 - centre).abs() / radius).max(0.0);
        }
        for s in lo..=hi {
            let w = (1.0 - (s as f64 - centre).abs() / radius).max(0.0);
            let w = if total > 0.0 { w / total } else { f64::from(u8::from(s == lo)) };
            m[s * to + t] = w as f32;
        }
    }
    m
}

/// Resizes `x`: `[batch, channels, frames]` to `[batch, channels, to]` in time with
/// [`resample_matrix`] (differentiable: one matrix product).
pub(crate) fn resize_time(x: Tensor<3>, to: usize) -> Tensor<3> {
    let [batch, channels, from] = x.dims();
    if from == to {
        return x;
    }
    let device = x.device();
    let m = Tensor::<2>::from_data(TensorData::new(resample_matrix(from, to), [from, to]), &device);
    x.reshape([batch * channels, from]).matmul(m).reshape([batch, channels, to])
}

/// `count` standard normal values (Box-Muller) from `rng`.
pub(crate) fn gaussian(rng: &mut ChaCha8Rng, count: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(count + 1);
    while out.len() < count {
        let u1: f64 = rng.random::<f64>().max(1e-12);
        let u2: f64 = rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        out.push((r * a.cos()) as f32);
        out.push((r * a.sin()) as f32);
    }
    out.truncate(count);
    out
}

/// A tensor of the given shape filled with standard normal noise from `rng`.
pub(crate) fn noise<const D: usize>(
    rng: &mut ChaCha8Rng,
    shape: [usize; D],
    device: &Device,
) -> Tensor<D> {
    let count = shape.iter().product();
    Tensor::from_data(TensorData::new(gaussian(rng, count), shape), device)
}

/// A random window of `len` frames of `x` (`[1, channels, frames]`; all of it when shorter),
/// repeated over a batch of `batch` independent windows: `[batch, channels, len]`. The same
/// start frames are applied to every tensor of `xs` (they must have the same length).
pub(crate) fn random_windows(
    rng: &mut ChaCha8Rng,
    xs: &[Tensor<3>],
    len: usize,
    batch: usize,
) -> Vec<Tensor<3>> {
    let frames = xs.first().map_or(0, |x| x.dims()[2]);
    let len = len.min(frames);
    let starts: Vec<usize> =
        (0..batch).map(|_| rng.random_range(0..=frames.saturating_sub(len))).collect();
    xs.iter()
        .map(|x| {
            let windows: Vec<Tensor<3>> =
                starts.iter().map(|&s| x.clone().narrow(2, s, len)).collect();
            Tensor::cat(windows, 0)
        })
        .collect()
}

/// The frames of each pyramid level, coarsest first: `levels` lengths spaced geometrically from
/// `finest * coarsest_fraction` to `finest`, each at least `min_frames`.
pub(crate) fn pyramid_lengths(
    finest: usize,
    levels: usize,
    coarsest_fraction: f64,
    min_frames: usize,
) -> Vec<usize> {
    let levels = levels.max(1);
    (0..levels)
        .map(|i| {
            if i + 1 == levels {
                return finest;
            }
            let exponent = 1.0 - i as f64 / (levels - 1) as f64;
            let len = finest as f64 * coarsest_fraction.powf(exponent);
            (len.round() as usize).max(min_frames).min(finest)
        })
        .collect()
}

/// The lengths of a pyramid trained on `trained` (finest last) for a result of `finest`
/// frames: the same relative sizes, each at least `min_frames`.
pub(crate) fn scaled_lengths(trained: &[usize], finest: usize, min_frames: usize) -> Vec<usize> {
    let full = trained.last().copied().unwrap_or(1).max(1) as f64;
    let last = trained.len().saturating_sub(1);
    trained
        .iter()
        .enumerate()
        .map(|(i, &len)| {
            if i == last {
                finest
            } else {
                ((len as f64 * finest as f64 / full).round() as usize).max(min_frames)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resample_matrix_columns_sum_to_one_and_keep_ends() {
        for (from, to) in [(10, 10), (10, 25), (25, 10), (600, 300), (3, 1)] {
            let m = resample_matrix(from, to);
            for t in 0..to {
                let sum: f32 = (0..from).map(|s| m[s * to + t]).sum();
                assert!((sum - 1.0).abs() < 1e-5, "{from}->{to} column {t}: {sum}");
            }
            if to > 1 && from == to {
                assert!((m[0] - 1.0).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn rows_round_trip_through_a_tensor() {
        let device = default_device();
        let rows: Vec<f32> = (0..12).map(|v| v as f32).collect();
        let x = rows_to_tensor(&rows, 4, 3, &device);
        assert_eq!(x.dims(), [1, 3, 4]);
        assert_eq!(tensor_to_rows(x).unwrap(), rows);
    }

    #[test]
    fn pyramid_lengths_grow_to_the_finest() {
        let lengths = pyramid_lengths(600, 5, 0.2, 16);
        assert_eq!(lengths.len(), 5);
        assert_eq!(lengths[0], 120);
        assert_eq!(*lengths.last().unwrap(), 600);
        assert!(lengths.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(scaled_lengths(&lengths, 300, 16)[0], 60);
    }
}
