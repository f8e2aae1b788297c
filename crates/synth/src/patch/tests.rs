//! Behaviour tests of patch-based synthesis (GenMM, Li et al. 2023): exact lengths, identity,
//! order keeping, completeness, blend quality, determinism, band versus exact search.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// A smooth random-phase sinusoid mixture: (frames, cols), row-major, values about within [-1, 1].
fn sinusoids(frames: usize, cols: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let waves: Vec<[f32; 6]> = (0..cols)
        .map(|_| {
            let mut w = [0.0f32; 6];
            for pair in w.chunks_exact_mut(2) {
                pair[0] = rng.random_range(0.01..0.08); // cycles per frame
                pair[1] = rng.random_range(0.0..std::f32::consts::TAU);
            }
            w
        })
        .collect();
    let mut out = Vec::with_capacity(frames * cols);
    for t in 0..frames {
        for w in &waves {
            let value: f32 = w
                .chunks_exact(2)
                .map(|p| (std::f32::consts::TAU * p[0] * t as f32 + p[1]).sin() / 3.0)
                .sum();
            out.push(value);
        }
    }
    out
}

/// `segments` distinct segments of `length` frames each: segment s is a sinusoid mixture with its
/// own seed, offset by `2 * s` in every channel, so no patch of one resembles another.
fn segments(segments: usize, length: usize, cols: usize) -> Vec<f32> {
    let mut out = Vec::new();
    for s in 0..segments {
        let part = sinusoids(length, cols, 100 + s as u64);
        out.extend(part.iter().map(|v| v + 2.0 * s as f32));
    }
    out
}

fn run(data: &[f32], cols: usize, target: usize, config: &PatchConfig, seed: u64) -> PatchResult {
    let source = MatrixRef::new(data, cols).unwrap();
    synthesize(source, target, config, Some(seed), &mut |_| {}).unwrap()
}

/// Spearman-like check: share of consecutive output frames whose source time does not go back.
fn forward_share(times: &[f64]) -> f64 {
    let forward = times.windows(2).filter(|w| w[1] >= w[0] - 1e-9).count();
    forward as f64 / times.len().saturating_sub(1).max(1) as f64
}

#[test]
fn output_has_exactly_the_requested_length() {
    let config = PatchConfig::default();
    for source_frames in [1usize, 2, 3, 5, 10, 11, 12, 30, 60, 121, 274] {
        let data = sinusoids(source_frames, 3, 1);
        let mut targets = vec![0, 1, 2, 3, 7, 11, 12, source_frames, 2 * source_frames];
        targets.push((source_frames as f64 * 0.1).round() as usize);
        targets.push(10 * source_frames);
        if source_frames <= 30 {
            targets.push(100 * source_frames);
        }
        for target in targets {
            let result = run(&data, 3, target, &config, 0);
            assert_eq!(result.data.len(), target * 3, "{source_frames} -> {target}");
            assert_eq!(result.source_times.len(), target, "{source_frames} -> {target}");
            let last = (source_frames - 1) as f64;
            assert!(result.source_times.times().iter().all(|&t| (0.0..=last).contains(&t)));
            assert!(result.data.iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn tiny_inputs_fall_back_to_a_resample_and_zero_channels_work() {
    let data = sinusoids(2, 4, 2);
    let result = run(&data, 4, 9, &PatchConfig::default(), 0);
    assert!(result.stats.linear_resample_fallback);
    assert_eq!(result.source_times.times()[8], 1.0);
    let none =
        synthesize(MatrixRef::new(&[], 0).unwrap(), 0, &PatchConfig::default(), None, &mut |_| {});
    assert_eq!(none.unwrap().data.len(), 0);
    let empty_rows: Vec<f32> = Vec::new();
    let source = MatrixRef::new(&empty_rows, 0).unwrap();
    assert!(matches!(
        synthesize(source, 5, &PatchConfig::default(), None, &mut |_| {}),
        Err(PatchError::EmptySource { target_frames: 5 })
    ));
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let mut data = sinusoids(100, 4, 3);
    data[4 * 37 + 2] = f32::NAN;
    let source = MatrixRef::new(&data, 4).unwrap();
    let error = synthesize(source, 50, &PatchConfig::default(), None, &mut |_| {}).unwrap_err();
    assert!(matches!(error, PatchError::NonFinite { frame: 37, channel: 2, .. }), "{error}");
    let data = sinusoids(100, 4, 3);
    let source = MatrixRef::new(&data, 4).unwrap();
    let config = PatchConfig { channel_weights: Some(vec![1.0; 3]), ..PatchConfig::default() };
    let error = synthesize(source, 50, &config, None, &mut |_| {}).unwrap_err();
    assert_eq!(error, PatchError::ChannelWeights { expected: 4, found: 3 });
    let config = PatchConfig { alpha: -1.0, ..PatchConfig::default() };
    assert!(matches!(
        synthesize(source, 50, &config, None, &mut |_| {}),
        Err(PatchError::Config(_))
    ));
}

#[test]
fn same_length_from_order_keeping_init_reproduces_the_source() {
    let data = sinusoids(300, 8, 4);
    let result = run(&data, 8, 300, &PatchConfig::default(), 0);
    let error: f32 =
        data.iter().zip(&result.data).map(|(a, b)| (a - b).abs()).sum::<f32>() / data.len() as f32;
    assert!(error < 0.01, "mean abs error {error}");
    let time_error: f64 =
        result.source_times.times().iter().enumerate().map(|(i, &t)| (t - i as f64).abs()).sum();
    assert!(time_error / 300.0 < 0.5, "mean time error {}", time_error / 300.0);
}

#[test]
fn summaries_and_expansions_keep_the_order_and_span_the_source() {
    // Eight distinct segments of 50 frames: content that differs along the clip, as in a motion.
    let data = segments(8, 50, 6);
    for (target, min_rank, min_forward) in [(40, 0.99, 0.99), (200, 0.99, 0.99), (800, 0.97, 0.7)] {
        let result = run(&data, 6, target, &PatchConfig::default(), 0);
        let times = result.source_times.times();
        let (rank, forward) = (rank_correlation(times), forward_share(times));
        assert!(rank > min_rank, "{target}: rank correlation {rank}");
        assert!(forward > min_forward, "{target}: forward share {forward}");
        assert!(times[0] < 5.0 && times[target - 1] > 394.0, "{target}: {times:?}");
    }
}

#[test]
fn an_expansion_uses_every_segment() {
    let (count, length) = (5, 60);
    let data = segments(count, length, 6);
    let result = run(&data, 6, 2 * count * length, &PatchConfig::default(), 0);
    for s in 0..count {
        let range = (s * length) as f64..((s + 1) * length) as f64;
        let used = result.source_times.times().iter().filter(|t| range.contains(t)).count();
        assert!(used >= length, "segment {s} drives only {used} output frames");
    }
}

#[test]
fn output_patches_are_close_to_source_patches() {
    let data = sinusoids(300, 10, 6);
    let source = MatrixRef::new(&data, 10).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let random: Vec<f32> = (0..600 * 10).map(|_| rng.random_range(-1.0..1.0)).collect();
    let random_distance =
        mean_nearest_patch_distance(MatrixRef::new(&random, 10).unwrap(), source, 11).unwrap();
    for target in [150, 600] {
        let result = run(&data, 10, target, &PatchConfig::default(), 0);
        let distance = mean_nearest_patch_distance(result.matrix(), source, 11).unwrap();
        assert!(distance < 0.1 * random_distance, "{target}: {distance} vs {random_distance}");
    }
}

#[test]
fn same_seed_is_bit_identical_and_seeds_differ() {
    let data = sinusoids(300, 6, 7);
    let config =
        PatchConfig { init: PatchInit::Noisy { noise_scale: 1.0 }, ..PatchConfig::default() };
    let a = run(&data, 6, 450, &config, 11);
    let b = run(&data, 6, 450, &config, 11);
    assert_eq!(a.data, b.data);
    assert_eq!(a.source_times, b.source_times);
    let c = run(&data, 6, 450, &config, 12);
    let difference: f32 =
        a.data.iter().zip(&c.data).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.data.len() as f32;
    assert!(difference > 0.01, "variations differ by only {difference}");
    // Order-keeping runs do not depend on the seed.
    let d = run(&data, 6, 450, &PatchConfig::default(), 1);
    assert_eq!(d.data, run(&data, 6, 450, &PatchConfig::default(), 2).data);
}

#[test]
fn a_band_covering_everything_agrees_with_exact_search() {
    let data = sinusoids(260, 5, 8);
    let exact = PatchConfig { search: SearchMode::Exact, ..PatchConfig::default() };
    let band =
        PatchConfig { search: SearchMode::Band { radius_frames: 1000 }, ..PatchConfig::default() };
    for target in [130, 520] {
        let (a, b) = (run(&data, 5, target, &exact, 0), run(&data, 5, target, &band, 0));
        let max_difference =
            a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(max_difference < 1e-4, "{target}: {max_difference}");
        assert!(b.stats.levels.iter().all(|l| matches!(l.search, LevelSearch::Band { .. })));
    }
}

#[test]
fn a_narrow_band_stays_close_to_exact_search_and_auto_switches() {
    let data = sinusoids(600, 8, 9);
    let source = MatrixRef::new(&data, 8).unwrap();
    let exact = PatchConfig { search: SearchMode::Exact, ..PatchConfig::default() };
    let auto = PatchConfig {
        search: SearchMode::Auto { max_exact_pairs: 20_000, band_radius_frames: 16 },
        ..PatchConfig::default()
    };
    let (a, b) = (run(&data, 8, 1200, &exact, 0), run(&data, 8, 1200, &auto, 0));
    let first = b.stats.levels.first().unwrap().search;
    let last = b.stats.levels.last().unwrap().search;
    assert_eq!((first, last), (LevelSearch::Exact, LevelSearch::Band { radius_frames: 16 }));
    let exact_distance = mean_nearest_patch_distance(a.matrix(), source, 11).unwrap();
    let band_distance = mean_nearest_patch_distance(b.matrix(), source, 11).unwrap();
    assert!(band_distance < 2.0 * exact_distance + 1e-4, "{band_distance} vs {exact_distance}");
}

#[test]
fn progress_reports_every_iteration_and_weights_of_one_change_nothing() {
    let data = sinusoids(200, 4, 10);
    let source = MatrixRef::new(&data, 4).unwrap();
    let mut calls = Vec::new();
    let config = PatchConfig::default();
    let plain = synthesize(source, 300, &config, None, &mut |p| calls.push(*p)).unwrap();
    assert_eq!(calls.len(), plain.stats.levels.len() * config.iterations_per_level);
    assert_eq!(calls.last().unwrap().target_frames, 300);
    let weighted = PatchConfig { channel_weights: Some(vec![1.0; 4]), ..PatchConfig::default() };
    assert_eq!(run(&data, 4, 300, &weighted, 0).data, plain.data);
}

/// Spearman rank correlation between output frame index and source time (ties get mean ranks).
fn rank_correlation(times: &[f64]) -> f64 {
    let n = times.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
    let mut ranks = vec![0.0f64; n];
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && times[order[end]] == times[order[start]] {
            end += 1;
        }
        let rank = (start + end - 1) as f64 / 2.0;
        order[start..end].iter().for_each(|&i| ranks[i] = rank);
        start = end;
    }
    let mean = (n - 1) as f64 / 2.0;
    let (mut cov, mut var_a, mut var_b) = (0.0, 0.0, 0.0);
    for (i, &r) in ranks.iter().enumerate() {
        cov += (i as f64 - mean) * (r - mean);
        var_a += (i as f64 - mean).powi(2);
        var_b += (r - mean).powi(2);
    }
    cov / (var_a * var_b).sqrt().max(1e-12)
}

/// Share of output frames whose source time moves by less than a quarter frame: frozen frames.
fn still_share(times: &[f64]) -> f64 {
    let still = times.windows(2).filter(|w| (w[1] - w[0]).abs() < 0.25).count();
    still as f64 / times.len().saturating_sub(1).max(1) as f64
}

#[test]
fn coherence_keeps_large_expansions_moving() {
    // Six distinct 50-frame segments: the case where plain GenMM matching freezes.
    let data = segments(6, 50, 20);
    let plain = PatchConfig { coherence: 0.0, ..PatchConfig::default() };
    let coherent = PatchConfig::default();
    // *Measured here*: x2 0.050 plain, and with coherence 0.5 / 1 / 1.5 / 2 / 2.5 / 3: 0.012 /
    // 0.008 / 0.053 / 0.010 / 0.047 / 0.013 (the matching flips between arrangements; 1 is the
    // default); at x4 coherence 3 did not help on this data (0.127 vs 0.024), though on real
    // clips it raised the joint speed of 2x and 4x expansions (see `PatchConfig::coherence`).
    let frozen = still_share(run(&data, 20, 600, &plain, 0).source_times.times());
    let moving = still_share(run(&data, 20, 600, &coherent, 0).source_times.times());
    assert!(moving < 0.5 * frozen, "x2: coherent {moving:.3} vs plain {frozen:.3}");
}

#[test]
fn planned_init_follows_the_given_source_times() {
    // Four distinct segments; the plan plays the clip at its own speed and then again (a 2x
    // expansion): the first pass must follow it.
    let (count, length, cols) = (4usize, 60usize, 6usize);
    let frames = count * length;
    let data = segments(count, length, cols);
    let source = MatrixRef::new(&data, cols).unwrap();
    let planned: Vec<f64> = (0..2 * frames).map(|i| (i % frames) as f64).collect();
    let config = PatchConfig::default();
    assert_eq!(config.init, PatchInit::Planned);
    let result =
        synthesize_from(source, 2 * frames, &config, None, Some(&planned), &mut |_| {}).unwrap();
    assert_eq!(result.data.len(), 2 * frames * cols);
    let plain = synthesize(source, 2 * frames, &config, None, &mut |_| {}).unwrap();
    let times = result.source_times.times();
    for i in (length / 2..frames - length / 2).step_by(length / 2) {
        assert!((times[i] - i as f64).abs() <= 5.0, "frame {i} shows {}", times[i]);
    }
    // Without the times, Planned is the order-keeping resample; so with times of the wrong
    // length.
    let order = PatchConfig { init: PatchInit::OrderKeeping, ..PatchConfig::default() };
    assert_eq!(plain.data, synthesize(source, 2 * frames, &order, None, &mut |_| {}).unwrap().data);
    let short =
        synthesize_from(source, 2 * frames, &config, None, Some(&planned[1..]), &mut |_| {});
    assert_eq!(short.unwrap().data, plain.data);
}
