//! Benchmark of the exact-length planner on the demo dance (1140 frames at 30 fps, 21 joints):
//! prints a table of (target factor) -> transition costs, plan and render times in ms, the
//! median of several runs. `cargo bench -p mosum-synth --bench plan`.

use std::time::Instant;

use mosum_features::{BodyConfig, BodyFrame};
use mosum_motion::demo::{DemoConfig, SegmentKind, demo};
use mosum_synth::plan::{PlanConfig, PlanInput, ScoredRange, plan, render, transition_costs};

const REPEATS: usize = 7;

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[REPEATS / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let demo = demo(&DemoConfig::default());
    let motion = &demo.motion;
    let body = BodyFrame::detect(motion, &BodyConfig::default())?;
    let protected: Vec<ScoredRange> = demo
        .labels
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Unique)
        .map(|s| ScoredRange { range: s.start_frame..s.end_frame, score: 1.0 })
        .collect();
    let mut uniqueness = vec![0.0f32; motion.num_frames()];
    for p in &protected {
        uniqueness[p.range.clone()].iter_mut().for_each(|u| *u = 1.0);
    }
    let input = PlanInput {
        motion,
        uniqueness: &uniqueness,
        protected: &protected,
        keep: &[],
        drop: &[],
        body: &body,
        costs: None,
    };
    let config = PlanConfig::default();
    let costs_ms = median_ms(|| {
        transition_costs(motion, &body, &config);
    });
    println!(
        "source: {} frames, {} joints, 30 fps; median of {REPEATS} runs",
        motion.num_frames(),
        motion.num_joints()
    );
    println!("transition costs alone: {costs_ms:.1} ms");
    println!(
        "{:>7} {:>7} {:>6} {:>6} {:>10} {:>10} {:>10}",
        "factor", "frames", "cuts", "cap", "plan ms", "render ms", "total ms"
    );
    for factor in [0.2, 0.5, 0.9, 1.5, 2.0, 5.0, 10.0] {
        let target = (motion.num_frames() as f64 * factor).round() as usize;
        let result = plan(&input, target, &config)?;
        let plan_ms = median_ms(|| {
            plan(&input, target, &config).ok();
        });
        let render_ms = median_ms(|| {
            render(&result, motion, &body).ok();
        });
        println!(
            "{factor:>7.1} {target:>7} {:>6} {:>6} {plan_ms:>10.1} {render_ms:>10.1} {:>10.1}",
            result.cuts.len(),
            result.replay_cap,
            plan_ms + render_ms
        );
    }
    Ok(())
}
