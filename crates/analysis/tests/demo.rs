//! The demo routine (mosum-motion's labelled dance: spin 270..390, jump 570..660 and kneel
//! 870..990 unique, three common moves danced three times each): the unique figures are found,
//! the common moves are not marked unique, and repetitions of a common move share motifs.

use std::collections::HashMap;

use mosum_analysis::{AnalysisConfig, DescriptorKind, SegmentLabel, Timeline, Weighting, analyze};
use mosum_motion::demo::{Demo, DemoConfig, Figure, SegmentKind, demo};

fn demo_timeline(config: &DemoConfig) -> (Demo, Timeline) {
    let demo = demo(config);
    let timeline = analyze(&demo.motion, &AnalysisConfig::default(), None).unwrap();
    (demo, timeline)
}

/// Share of each unique figure's frames inside Unique segments, and share of all common frames
/// inside Unique segments.
fn overlaps(demo: &Demo, timeline: &Timeline) -> (Vec<(String, f64)>, f64) {
    let unique = timeline.unique_mask();
    let mut figures = Vec::new();
    let (mut common, mut common_unique) = (0usize, 0usize);
    for segment in &demo.labels.segments {
        let hits = unique[segment.start_frame..segment.end_frame].iter().filter(|&&u| u).count();
        match segment.kind {
            SegmentKind::Unique => {
                figures.push((segment.name.clone(), hits as f64 / segment.num_frames() as f64))
            }
            SegmentKind::Common => {
                common += segment.num_frames();
                common_unique += hits;
            }
        }
    }
    (figures, common_unique as f64 / common as f64)
}

/// Checks the invariants every timeline keeps.
fn assert_well_formed(timeline: &Timeline) {
    assert_eq!(timeline.scores.len(), timeline.num_frames);
    assert_eq!(timeline.motifs.len(), timeline.num_frames);
    let mut next = 0;
    for segment in &timeline.segments {
        assert_eq!(segment.start_frame, next, "segments are contiguous");
        assert!(segment.end_frame > segment.start_frame);
        next = segment.end_frame;
    }
    assert_eq!(next, timeline.num_frames, "segments cover the clip");
    assert!(timeline.motifs.iter().all(|&m| (m as usize) < timeline.num_motifs));
    assert!(timeline.scores.iter().all(|s| s.is_finite()));
}

/// Issue item 1: every unique figure overlaps Unique segments for at least 80% of its frames,
/// and at most 15% of the common frames are marked Unique (measured with the default config:
/// spin 1.00, jump 0.92, kneel 0.98; common 0.015).
#[test]
fn demo_unique_figures_are_found_and_common_moves_are_not() {
    let (demo, timeline) = demo_timeline(&DemoConfig::default());
    assert_well_formed(&timeline);
    assert_eq!(timeline.descriptor, DescriptorKind::Landmarks);
    assert_eq!(timeline.weighting, Weighting::ClipRarity);
    let (figures, common) = overlaps(&demo, &timeline);
    eprintln!("unique figure overlap {figures:?}, common frames marked unique {common:.3}");
    for (name, share) in &figures {
        assert!(*share >= 0.8, "{name}: only {share:.2} of its frames are in Unique segments");
    }
    assert!(common <= 0.15, "{common:.3} of the common frames are marked Unique");
}

/// The same at 120 fps: the clip is analysed at 30 fps and the result mapped back to every
/// input frame.
#[test]
fn demo_at_120_fps_maps_back_to_input_frames() {
    let (demo, timeline) = demo_timeline(&DemoConfig { fps: 120.0, ..DemoConfig::default() });
    assert_well_formed(&timeline);
    assert_eq!(timeline.num_frames, demo.motion.num_frames());
    assert!((timeline.analysis_fps - 30.0).abs() < 1e-9);
    let (figures, common) = overlaps(&demo, &timeline);
    eprintln!(
        "120 fps: unique figure overlap {figures:?}, common frames marked unique {common:.3}"
    );
    for (name, share) in &figures {
        assert!(*share >= 0.8, "{name}: {share:.2}");
    }
    assert!(common <= 0.15, "{common:.3}");
}

/// The motif that dominates the first repetition of a common move is among the two leading
/// motifs of the other repetitions, and covers at least 20% of their frames.
#[test]
fn repetitions_of_a_common_move_share_their_dominant_motif() {
    let (demo, timeline) = demo_timeline(&DemoConfig::default());
    let ranked = |start: usize, end: usize| {
        let mut counts: HashMap<u32, usize> = HashMap::new();
        for &m in &timeline.motifs[start..end] {
            *counts.entry(m).or_default() += 1;
        }
        let mut counts: Vec<(u32, usize)> = counts.into_iter().collect();
        counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        counts
    };
    for figure in [Figure::StepTouch, Figure::Sway, Figure::ArmWave] {
        let reps: Vec<_> = demo.labels.segments.iter().filter(|s| s.figure == figure).collect();
        assert_eq!(reps.len(), 3);
        let dominant = ranked(reps[0].start_frame, reps[0].end_frame)[0].0;
        for rep in &reps[1..] {
            let counts = ranked(rep.start_frame, rep.end_frame);
            let share = counts.iter().find(|c| c.0 == dominant).map_or(0, |c| c.1) as f64
                / rep.num_frames() as f64;
            let leading: Vec<u32> = counts.iter().take(2).map(|c| c.0).collect();
            assert!(
                leading.contains(&dominant) && share >= 0.2,
                "{}: motif {dominant} has {share:.2}, leaders {leading:?}",
                rep.name
            );
        }
    }
    // And the common moves' segments are labelled Common for most of their frames.
    let common_frames = demo.labels.segments.iter().filter(|s| s.kind == SegmentKind::Common);
    let (mut total, mut common) = (0, 0);
    for segment in common_frames {
        for frame in segment.start_frame..segment.end_frame {
            total += 1;
            common += usize::from(timeline.label_at(frame) == Some(SegmentLabel::Common));
        }
    }
    assert!(
        common as f64 >= 0.6 * total as f64,
        "{common} of {total} common frames labelled Common"
    );
}

#[test]
fn analysis_is_deterministic_and_round_trips_through_json() {
    let (_, a) = demo_timeline(&DemoConfig::default());
    let (_, b) = demo_timeline(&DemoConfig::default());
    assert_eq!(a, b);
    let json = serde_json::to_string(&a).unwrap();
    let back: Timeline = serde_json::from_str(&json).unwrap();
    assert_eq!(back.segments, a.segments);
    assert_eq!(back.motifs, a.motifs);
    assert_eq!(back.config, a.config);
    assert_eq!(back.words.len(), a.words.len());
}
