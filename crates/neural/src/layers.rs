//! The building blocks of the three models: 1-D convolutions over time (feature channels as
//! channels, never 2-D over the motion matrix), an optionally spectrally normalized variant for
//! the discriminators, a small linear layer, plain convolutional stacks and sinusoidal
//! embeddings. Weights are initialized from a seeded generator so training is reproducible.

use std::sync::{Arc, Mutex};

use burn::module::{Module, Param};
use burn::tensor::activation::leaky_relu;
use burn::tensor::module::conv1d;
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::backend::gaussian;

/// Slope of the leaky ReLU of every stack.
pub(crate) const LEAK: f64 = 0.2;

fn uniform(rng: &mut ChaCha8Rng, count: usize, bound: f32) -> Vec<f32> {
    (0..count).map(|_| rng.random_range(-bound..=bound)).collect()
}

/// A 1-D convolution over time with "same" zero padding (odd kernels).
///
/// input `[batch, in, frames]` -> output `[batch, out, frames]`; weight `[out, in, kernel]`.
/// With `spectral` set, the weight is divided by its largest singular value (of the
/// `[out, in * kernel]` matrix), estimated by one power iteration per forward pass on a
/// persistent vector (Miyato et al., Spectral Normalization for GANs, ICLR 2018): this keeps a
/// discriminator 1-Lipschitz per layer.
#[derive(Module, Debug)]
pub(crate) struct Conv {
    weight: Param<Tensor<3>>,
    bias: Param<Tensor<1>>,
    padding: usize,
    dilation: usize,
    #[module(skip)]
    power: Option<Arc<Mutex<Vec<f32>>>>,
}

impl Conv {
    /// A convolution `input -> output` channels with an odd `kernel`, weights uniform in
    /// `+-1/sqrt(fan_in)` times `gain`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        input: usize,
        output: usize,
        kernel: usize,
        dilation: usize,
        spectral: bool,
        gain: f32,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Conv {
        let fan_in = (input * kernel).max(1) as f32;
        let bound = gain / fan_in.sqrt();
        let weight = Tensor::from_data(
            TensorData::new(uniform(rng, output * input * kernel, bound), [output, input, kernel]),
            device,
        );
        let bias = Tensor::from_data(TensorData::new(vec![0.0f32; output], [output]), device);
        let power = spectral.then(|| {
            let mut u = gaussian(rng, output);
            let norm = u.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-6);
            u.iter_mut().for_each(|v| *v /= norm);
            Arc::new(Mutex::new(u))
        });
        Conv {
            weight: Param::from_tensor(weight),
            bias: Param::from_tensor(bias),
            padding: (kernel / 2) * dilation,
            dilation,
            power,
        }
    }

    fn effective_weight(&self) -> Tensor<3> {
        let weight = self.weight.val();
        let Some(power) = &self.power else { return weight };
        let [out, input, kernel] = weight.dims();
        let device = weight.device();
        let matrix = weight.clone().reshape([out, input * kernel]);
        let detached = matrix.clone().detach();
        let mut guard = power.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let u = Tensor::<2>::from_data(TensorData::new(guard.clone(), [1, out]), &device);
        let v = normalize_row(u.matmul(detached.clone()));
        let u = normalize_row(v.clone().matmul(detached.transpose()));
        if let Ok(values) = u.clone().into_data().try_into_vec::<f32>() {
            *guard = values;
        }
        drop(guard);
        let sigma = (u.matmul(matrix) * v).sum_dim(1).reshape([1, 1, 1]);
        weight / (sigma + 1e-6)
    }

    /// Applies the convolution: `[batch, in, frames]` -> `[batch, out, frames]`.
    pub(crate) fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let options = ConvOptions::new([1], [self.padding], [self.dilation], 1);
        conv1d(x, self.effective_weight(), Some(self.bias.val()), options)
    }
}

fn normalize_row(x: Tensor<2>) -> Tensor<2> {
    let norm = x.clone().powf_scalar(2.0).sum_dim(1).sqrt() + 1e-8;
    x / norm
}

/// A dense layer `x [batch, in] -> [batch, out]`, `x W + b`.
#[derive(Module, Debug)]
pub(crate) struct Linear {
    weight: Param<Tensor<2>>,
    bias: Param<Tensor<1>>,
}

impl Linear {
    /// A layer `input -> output` with weights uniform in `+-1/sqrt(input)`.
    pub(crate) fn new(
        input: usize,
        output: usize,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Linear {
        let bound = 1.0 / (input.max(1) as f32).sqrt();
        let weight = Tensor::from_data(
            TensorData::new(uniform(rng, input * output, bound), [input, output]),
            device,
        );
        let bias = Tensor::from_data(TensorData::new(vec![0.0f32; output], [output]), device);
        Linear { weight: Param::from_tensor(weight), bias: Param::from_tensor(bias) }
    }

    /// `[batch, in] -> [batch, out]`.
    pub(crate) fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let out = self.weight.dims()[1];
        x.matmul(self.weight.val()) + self.bias.val().reshape([1, out])
    }
}

/// A stack of convolutions `input -> hidden -> ... -> output` (`layers` of them, kernel
/// `kernel`), leaky ReLU between them and none after the last. Receptive field
/// `layers * (kernel - 1) + 1` frames.
#[derive(Module, Debug)]
pub(crate) struct ConvStack {
    convs: Vec<Conv>,
}

impl ConvStack {
    /// The stack; `spectral` normalizes every layer (discriminators); `last_gain` scales the
    /// initial weights of the last layer (small for residual generators).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        input: usize,
        hidden: usize,
        output: usize,
        layers: usize,
        kernel: usize,
        spectral: bool,
        last_gain: f32,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> ConvStack {
        let layers = layers.max(1);
        let convs = (0..layers)
            .map(|i| {
                let a = if i == 0 { input } else { hidden };
                let b = if i + 1 == layers { output } else { hidden };
                let gain = if i + 1 == layers { last_gain } else { 1.0 };
                Conv::new(a, b, kernel, 1, spectral, gain, rng, device)
            })
            .collect();
        ConvStack { convs }
    }

    /// `[batch, input, frames]` -> `[batch, output, frames]`.
    pub(crate) fn forward(&self, mut x: Tensor<3>) -> Tensor<3> {
        let last = self.convs.len().saturating_sub(1);
        for (i, conv) in self.convs.iter().enumerate() {
            x = conv.forward(x);
            if i < last {
                x = leaky_relu(x, LEAK);
            }
        }
        x
    }
}

/// Sinusoidal embeddings of `values` (one per batch item): `[batch, dim]`, the first half
/// `sin(v * f_k)`, the second `cos(v * f_k)` with `f_k = 10000^(-k / (dim / 2))` (the
/// transformer position code, used for diffusion steps by Ho et al. 2020).
pub(crate) fn sinusoidal(values: &[f32], dim: usize, device: &Device) -> Tensor<2> {
    let half = (dim / 2).max(1);
    let mut data = Vec::with_capacity(values.len() * half * 2);
    for &v in values {
        for k in 0..half {
            let f = (-(10000.0f32.ln()) * k as f32 / half as f32).exp();
            data.push((v * f).sin());
        }
        for k in 0..half {
            let f = (-(10000.0f32.ln()) * k as f32 / half as f32).exp();
            data.push((v * f).cos());
        }
    }
    Tensor::from_data(TensorData::new(data, [values.len(), half * 2]), device)
}
