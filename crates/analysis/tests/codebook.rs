//! Corpus codebooks: learning over clips of different rigs and frame rates, serde round trip,
//! tf-idf rarity, and analysis with a codebook on the demo.

use std::sync::Arc;

use mosum_analysis::{
    AnalysisConfig, AnalysisError, Codebook, CodebookConfig, SegmentLabel, Weighting, analyze,
};
use mosum_motion::demo::{DemoConfig, SegmentKind, demo};
use mosum_motion::{DVec3, Joint, Motion, Skeleton};

fn load(relative: &str, test: &str) -> Option<Motion> {
    let path = mosum_testdata::bvh_file(test, relative)?;
    let bytes = std::fs::read(&path).unwrap();
    let parsed = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap();
    Some(parsed.file.to_motion().unwrap())
}

/// A two-joint rig without head, hands or feet.
fn stick() -> Motion {
    let joint = |name: &str, parent, y| Joint {
        name: name.into(),
        parent,
        offset: DVec3::new(0.0, y, 0.0),
        end_site: None,
        has_translation: false,
    };
    let skeleton =
        Skeleton::new(vec![joint("base", None, 0.0), joint("tip", Some(0), 1.0)]).unwrap();
    Motion::rest(Arc::new(skeleton), 1.0 / 30.0, 40)
}

#[test]
fn learns_across_frame_rates_and_round_trips() {
    let at_30 = demo(&DemoConfig::default()).motion;
    let at_24 = demo(&DemoConfig { fps: 24.0, seed: 7, ..DemoConfig::default() }).motion;
    let config = CodebookConfig { num_motifs: 40, ..CodebookConfig::default() };
    let codebook = Codebook::learn(&[at_30.clone(), at_24], &config).unwrap();
    assert_eq!(codebook.num_clips, 2);
    assert_eq!(codebook.num_motifs(), 40);
    assert_eq!(codebook.word_frames, 20, "every clip is resampled to 30 fps");
    assert!(codebook.pca.num_dims() <= 64);
    codebook.check().unwrap();
    let json = serde_json::to_string(&codebook).unwrap();
    let back: Codebook = serde_json::from_str(&json).unwrap();
    assert_eq!(back, codebook);
    assert_eq!(back.motifs_of(&at_30).unwrap(), codebook.motifs_of(&at_30).unwrap());
    // A damaged file is refused with a reason.
    let mut broken = codebook.clone();
    broken.document_frequency.pop();
    assert!(matches!(broken.check(), Err(AnalysisError::Codebook(_))));
    assert!(Codebook::learn(&[], &config).is_err());
}

#[test]
fn rigs_without_landmarks_are_rejected_with_the_clip_index() {
    let clips = [demo(&DemoConfig::default()).motion, stick()];
    match Codebook::learn(&clips, &CodebookConfig::default()) {
        Err(AnalysisError::CorpusClip { index: 1, source }) => {
            assert!(matches!(*source, AnalysisError::MissingLandmarks { .. }), "{source}");
        }
        other => panic!("expected a corpus clip error, got {other:?}"),
    }
    let codebook = Codebook::learn(
        &clips[..1],
        &CodebookConfig { num_motifs: 20, ..CodebookConfig::default() },
    )
    .unwrap();
    let error = analyze(&stick(), &AnalysisConfig::default(), Some(&codebook)).unwrap_err();
    assert!(error.to_string().contains("head"), "{error}");
    // Without a codebook the same rig falls back to all joints.
    assert!(analyze(&stick(), &AnalysisConfig::default(), None).is_ok());
}

/// Issue item 2: a codebook learned on the demo plus three real clips of other rigs; tf-idf
/// rarity differs from the clip's own, and the unique figures are still found (measured: spin
/// 1.00, jump 0.92, kneel 0.80; the kneel's first and last 0.4 s, stepping in and out of it,
/// fall in a corpus motif shared with the other figures' transitions). With only the demo
/// (shared folder absent) the corpus has one clip.
#[test]
fn tf_idf_analysis_of_the_demo_with_a_corpus() {
    let test = "tf_idf_analysis_of_the_demo_with_a_corpus";
    let demo = demo(&DemoConfig::default());
    let mut clips = vec![demo.motion.clone()];
    for relative in ["dance/cmu_05_20_daz.bvh", "cmu/01_01.bvh", "dance/ballet.bvh"] {
        clips.extend(load(relative, test));
    }
    let codebook = Codebook::learn(&clips, &CodebookConfig::default()).unwrap();
    assert_eq!(codebook.num_clips, clips.len());
    let config = AnalysisConfig::default();
    let plain = analyze(&demo.motion, &config, None).unwrap();
    let weighted = analyze(&demo.motion, &config, Some(&codebook)).unwrap();
    assert_eq!(weighted.weighting, Weighting::TfIdf { num_clips: clips.len() });
    assert_eq!(weighted.num_motifs, codebook.num_motifs());
    assert!(weighted.motif_stats.iter().all(|s| s.idf.is_some() && s.tfidf.is_some()));
    let plain_rarity: Vec<f32> = plain.words.iter().map(|w| w.rarity).collect();
    let weighted_rarity: Vec<f32> = weighted.words.iter().map(|w| w.rarity).collect();
    assert_eq!(plain_rarity.len(), weighted_rarity.len());
    assert_ne!(plain_rarity, weighted_rarity);
    let unique = weighted.unique_mask();
    let mut shares = Vec::new();
    for segment in demo.labels.segments.iter().filter(|s| s.kind == SegmentKind::Unique) {
        let hits = unique[segment.start_frame..segment.end_frame].iter().filter(|&&u| u).count();
        shares.push((segment.name.clone(), hits as f64 / segment.num_frames() as f64));
    }
    eprintln!("with a {}-clip codebook: {shares:?}", clips.len());
    for (name, share) in &shares {
        assert!(*share >= 0.75, "{name}: {share:.2}");
    }
    assert!(weighted.segments_of(SegmentLabel::Common).count() > 0);
}

/// No frames: an empty timeline; one frame: one word, one neutral segment, zero scores.
#[test]
fn empty_and_one_frame_clips_give_trivial_timelines() {
    let rig = stick();
    let empty = Motion::rest(Arc::clone(rig.skeleton_arc()), 1.0 / 30.0, 0);
    let timeline = analyze(&empty, &AnalysisConfig::default(), None).unwrap();
    assert_eq!((timeline.num_frames, timeline.segments.len(), timeline.words.len()), (0, 0, 0));
    let one = Motion::rest(Arc::clone(rig.skeleton_arc()), 1.0 / 30.0, 1);
    let timeline = analyze(&one, &AnalysisConfig::default(), None).unwrap();
    assert_eq!(timeline.words.len(), 1);
    assert_eq!(timeline.segments.len(), 1);
    assert_eq!(timeline.segments[0].kind, SegmentLabel::Neutral);
    assert_eq!(timeline.scores, vec![0.0]);
    assert!(mosum_analysis::distinctive_windows(&one, &Default::default()).unwrap().is_empty());
}
