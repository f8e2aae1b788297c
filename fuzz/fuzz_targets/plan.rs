//! Fuzz target: arbitrary valid motions, protected ranges, `--keep`/`--drop` ranges and target
//! lengths into the exact-length planner. It must not panic; a plan it returns has exactly the
//! requested length, plays no dropped frame, and renders to a motion of that length.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use mosum_features::{BodyConfig, BodyFrame};
use mosum_synth::plan::{PlanConfig, PlanInput, ScoredRange, plan, render};

fuzz_target!(|data: &[u8]| {
    let mut bytes = common::Bytes(data);
    let Some(motion) = common::motion(&mut bytes, 240) else { return };
    let frames = motion.num_frames();
    if frames == 0 {
        return;
    }
    let Ok(body) = BodyFrame::detect(&motion, &BodyConfig::default()) else { return };
    let mut range = |bytes: &mut common::Bytes<'_>| {
        let a = usize::from(bytes.byte()) * frames / 256;
        let b = (a + usize::from(bytes.byte()) % 60).min(frames);
        a..b
    };
    let protected: Vec<ScoredRange> = (0..bytes.byte() % 4)
        .map(|_| ScoredRange { range: range(&mut bytes), score: f32::from(bytes.byte()) })
        .collect();
    let keep: Vec<_> = (0..bytes.byte() % 2).map(|_| range(&mut bytes)).collect();
    let drop: Vec<_> = (0..bytes.byte() % 2).map(|_| range(&mut bytes)).collect();
    let uniqueness: Vec<f32> = (0..frames).map(|_| f32::from(bytes.byte())).collect();
    let target = 1 + (usize::from(bytes.byte()) << 4 | usize::from(bytes.byte() >> 4)) % (4 * frames);
    let input = PlanInput {
        motion: &motion,
        uniqueness: &uniqueness,
        protected: &protected,
        keep: &keep,
        drop: &drop,
        body: &body,
    };
    // Half the inputs get a tiny table limit, so that the long-clip path (planning span by span)
    // runs on these small motions too.
    let config = match bytes.byte() {
        b if b % 2 == 0 => PlanConfig::default(),
        b => PlanConfig { max_dp_cells: 500 + usize::from(b) * 200, ..PlanConfig::default() },
    };
    let Ok(result) = plan(&input, target, &config) else { return };
    let times = result.time_map();
    assert_eq!(times.len(), target);
    for &t in times.times() {
        let frame = t.round() as usize;
        assert!(frame < frames, "time {t} past the clip");
        assert!(!drop.iter().any(|d| d.contains(&frame) && (t - frame as f64).abs() < 1e-9),
            "dropped frame {frame} played");
    }
    let rendered = render(&result, &motion, &body).expect("a plan renders");
    assert_eq!(rendered.num_frames(), target);
});
