//! Seconds-long training runs with tiny settings: shapes, falling losses, save and load, and
//! the skeleton check. They use the built-in demo motion, so they need no shared files.

use std::sync::Arc;

use mosum_features::{EncodeConfig, FeatureMatrix, encode};
use mosum_motion::demo::{DemoConfig, demo};
use mosum_motion::{DVec3, Joint, Motion, Skeleton};
use mosum_neural::{
    ModelConfig, ModelKind, NeuralError, NeuralModel, SampleInit, SampleOptions, TrainObserver,
    TrainOptions, TrainProgress, train,
};

const KINDS: [ModelKind; 3] = [ModelKind::Ingan, ModelKind::Sinddm, ModelKind::Ganimator];

/// The first `frames` frames of the demo motion at 30 fps, encoded.
fn demo_features(frames: usize) -> FeatureMatrix {
    let motion = demo(&DemoConfig { fps: 30.0, ..DemoConfig::default() }).motion;
    let keep: Vec<usize> = (0..frames.min(motion.num_frames())).collect();
    encode(&motion.select_frames(&keep), &EncodeConfig::default()).unwrap()
}

fn quick(kind: ModelKind, features: &FeatureMatrix, seed: u64) -> NeuralModel {
    let options = TrainOptions { seed, ..TrainOptions::default() };
    train(features, &ModelConfig::tiny(kind), &options, &mut ()).unwrap()
}

#[test]
fn each_model_samples_the_requested_length_in_the_input_layout() {
    let features = demo_features(160);
    for kind in KINDS {
        let model = quick(kind, &features, 1);
        assert_eq!(model.kind(), kind);
        assert_eq!(model.report().steps_done, ModelConfig::tiny(kind).steps());
        for frames in [80, 320, 7] {
            for init in [SampleInit::Source, SampleInit::Noise] {
                let options = SampleOptions { seed: 3, init };
                let out = model.synthesize(&features, frames, &options).unwrap();
                assert_eq!(out.num_frames(), frames, "{kind:?} {init:?}");
                assert_eq!(out.num_channels(), features.num_channels());
                assert_eq!(out.layout(), features.layout());
                assert!(out.data().iter().all(|v| v.is_finite()), "{kind:?} {init:?} {frames}");
                mosum_features::decode(&out).unwrap();
            }
        }
    }
}

/// Mean of the first and of the last `n` recorded values of loss `name`.
fn first_and_last(model: &NeuralModel, name: &str, n: usize) -> (f32, f32) {
    let history = &model.report().history;
    let k = history.names.iter().position(|x| x == name).unwrap();
    let values: Vec<f32> = history.values.iter().map(|row| row[k]).collect();
    assert!(values.len() >= 2 * n, "{name}: only {} records", values.len());
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    (mean(&values[..n]), mean(&values[values.len() - n..]))
}

#[test]
fn training_lowers_the_losses_that_must_fall() {
    let features = demo_features(120);
    let mut ingan = ModelConfig::tiny(ModelKind::Ingan);
    if let ModelConfig::Ingan(c) = &mut ingan {
        // The full range of lengths from the start, so the task does not get harder.
        c.widen_fraction = 0.01;
        c.steps = 200;
        c.learning_rate = 2e-3;
        // The reconstruction dominates, so the optimizer must bring it down.
        c.reconstruction_weight = 100.0;
        // Only InGAN's resize, whose inverse pass starts far from the clip (the inverse of a
        // time map starts near it, the decoder's correction being small at first).
        c.map_share = 0.0;
    }
    let mut sinddm = ModelConfig::tiny(ModelKind::Sinddm);
    sinddm.set_steps(150);
    let mut ganimator = ModelConfig::tiny(ModelKind::Ganimator);
    if let ModelConfig::Ganimator(c) = &mut ganimator {
        c.levels = 1;
        c.coarsest_fraction = 1.0;
        c.steps_per_level = 150;
        c.hidden = 16;
        c.learning_rate = 3e-3;
    }
    for (config, loss) in [(ingan, "rec"), (sinddm, "denoise"), (ganimator, "rec")] {
        let model = train(&features, &config, &TrainOptions::default(), &mut ()).unwrap();
        let (first, last) = first_and_last(&model, loss, 10);
        eprintln!("{:?} {loss}: {first} -> {last}", config.kind());
        assert!(last < 0.8 * first, "{:?} {loss}: {first} -> {last}", config.kind());
    }
}

#[test]
fn a_saved_model_loads_and_samples_the_same_output_for_the_same_seed() {
    let features = demo_features(120);
    for kind in KINDS {
        let model = quick(kind, &features, 5);
        let bytes = model.to_bytes().unwrap();
        let loaded = NeuralModel::from_bytes(&bytes).unwrap();
        assert_eq!(loaded.config(), model.config());
        assert_eq!(loaded.source(), model.source());
        assert_eq!(loaded.report(), model.report());
        for init in [SampleInit::Source, SampleInit::Noise] {
            let options = SampleOptions { seed: 11, init };
            let a = model.synthesize(&features, 90, &options).unwrap();
            let b = loaded.synthesize(&features, 90, &options).unwrap();
            assert_eq!(a.data(), b.data(), "{kind:?} {init:?}");
            // Sampling from the source is deterministic for the GANs (a time map, no noise);
            // SinDDM's starts from noise either way.
            if kind == ModelKind::Sinddm || init == SampleInit::Noise {
                let other = SampleOptions { seed: 12, init };
                let c = loaded.synthesize(&features, 90, &other).unwrap();
                assert_ne!(a.data(), c.data(), "{kind:?} {init:?}: the seed changes the noise");
            }
        }
        assert_eq!(NeuralModel::from_bytes(&bytes).unwrap().to_bytes().unwrap(), bytes);
        assert!(NeuralModel::from_bytes(&bytes[..bytes.len() - 1]).is_err());
        assert!(NeuralModel::from_bytes(b"not a model").is_err());
    }
}

#[test]
fn the_same_seed_trains_the_same_model() {
    let features = demo_features(100);
    let options = SampleOptions { seed: 4, init: SampleInit::Noise };
    let sample = |seed| {
        let model = quick(ModelKind::Sinddm, &features, seed);
        model.synthesize(&features, 60, &options).unwrap().data().to_vec()
    };
    let (a, b, c) = (sample(9), sample(9), sample(10));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn a_clip_with_another_skeleton_is_refused() {
    let features = demo_features(100);
    let model = quick(ModelKind::Ingan, &features, 0);
    let joint = |name: &str, parent, y| Joint {
        name: name.into(),
        parent,
        offset: DVec3::new(0.0, y, 0.0),
        end_site: None,
        has_translation: false,
    };
    let skeleton =
        Skeleton::new(vec![joint("Hips", None, 1.0), joint("LeftFoot", Some(0), -0.9)]).unwrap();
    let other = Motion::rest(Arc::new(skeleton), 1.0 / 30.0, 40);
    let other = encode(&other, &EncodeConfig::default()).unwrap();
    let error = model.synthesize(&other, 20, &SampleOptions::default()).unwrap_err();
    assert!(matches!(error, NeuralError::Mismatch(_)), "{error}");
    assert!(error.to_string().contains("skeleton"), "{error}");
}

#[derive(Default)]
struct Counting {
    steps: usize,
    checkpoints: Vec<usize>,
    stop_after: Option<usize>,
}

impl TrainObserver for Counting {
    fn progress(&mut self, progress: &TrainProgress<'_>) {
        self.steps = progress.step;
        assert!(!progress.losses.is_empty());
    }
    fn checkpoint(&mut self, model: &NeuralModel) {
        self.checkpoints.push(model.report().steps_done);
        NeuralModel::from_bytes(&model.to_bytes().unwrap()).unwrap();
    }
    fn should_stop(&mut self) -> bool {
        self.stop_after.is_some_and(|n| self.steps >= n)
    }
}

#[test]
fn checkpoints_and_early_stops_are_reported() {
    let features = demo_features(100);
    let options = TrainOptions { checkpoint_every: 4, ..TrainOptions::default() };
    let mut observer = Counting { stop_after: Some(10), ..Counting::default() };
    let config = ModelConfig::tiny(ModelKind::Ganimator);
    let model = train(&features, &config, &options, &mut observer).unwrap();
    assert_eq!(observer.checkpoints, vec![4, 8]);
    assert_eq!(model.report().steps_done, 10);
    assert!(model.report().stopped_early.is_some());
    model.synthesize(&features, 50, &SampleOptions::default()).unwrap();
}
