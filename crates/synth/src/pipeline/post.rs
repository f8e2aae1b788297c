//! After synthesis: the synthesized motion brought back to exactly the target's frames at the
//! input's frame time, the input's detail restored where frames are copies, and the clean-up.

use mosum_features::{ContactConfig, Contacts, FeatureMatrix};
use mosum_motion::{Motion, world_positions};

use super::{Method, RetimeConfig, RetimeError, Stopwatch, Synthesized};
use crate::cleanup::{CleanupReport, SourceStats, clean_up_keeping};
use crate::detail;
use crate::ends;
use crate::plan::CostTables;
use crate::timemap::{TimeMap, apply_to_motion};

/// What the steps after synthesis need: the input, its synthesis-rate copy and the settings.
pub(super) struct Post<'a> {
    pub(super) motion: &'a Motion,
    pub(super) internal: &'a Motion,
    /// Input frames per internal frame.
    pub(super) stride: f64,
    pub(super) target: usize,
    pub(super) internal_target: usize,
    pub(super) features: &'a FeatureMatrix,
    /// The clean-up's measures of the input, taken once for every candidate.
    pub(super) stats: &'a SourceStats,
    pub(super) config: &'a RetimeConfig,
    /// Transition cost tables of `internal`, shared by every plan the run draws of it.
    pub(super) costs: &'a CostTables,
}

/// A synthesized result brought back to the input's frame time and cleaned up.
pub(super) struct Finished {
    pub(super) output: Motion,
    pub(super) time_map: TimeMap,
    pub(super) cleanup: CleanupReport,
}

impl Post<'_> {
    /// Brings `synthesized` back to exactly `target` frames at the input's frame time, restores
    /// the input's detail where frames are copies, and cleans it up; laps `watch` per stage.
    pub(super) fn finish(
        &self,
        synthesized: &Synthesized,
        mut watch: Option<&mut Stopwatch>,
    ) -> Result<Finished, RetimeError> {
        let Post {
            motion, internal, stride, target, internal_target, features, stats, config, ..
        } = *self;
        // Back to exactly `target` frames at the input's frame time.
        let ends = ends::Ends {
            stride,
            target,
            internal_target,
            source_frames: internal.num_frames(),
            input_frames: motion.num_frames(),
        };
        // The synthesized motion's largest joint step from frame k to k + 1.
        let played = &synthesized.motion;
        let step = |k: usize| -> f64 {
            if k + 1 >= played.num_frames() {
                return 0.0;
            }
            let (a, b) = (world_positions(played, k), world_positions(played, k + 1));
            a.iter().zip(&b).map(|(p, q)| (*p - *q).length()).fold(0.0, f64::max)
        };
        let times = synthesized.times.times();
        let out_map = TimeMap::new(ends.output_times(times, synthesized.free.as_deref(), &step));
        let mut output = apply_to_motion(&out_map, &synthesized.motion)?
            .with_frame_time(motion.frame_time_secs())?;
        let nearest = |t: f64, len: usize| (t.round() as usize).min(len.saturating_sub(1));
        let meta = features.meta();
        let sources = detail::Sources {
            input: motion,
            internal,
            stride,
            synthesized: &synthesized.motion,
            synthesized_times: synthesized.times.times(),
            up: meta.body.up.unit(),
        };
        let restored = detail::restore(&mut output, sources, out_map.times());
        let time_map = restored.times;
        let num_feet = synthesized.contacts.num_feet();
        let mut labels = Vec::with_capacity(target * num_feet);
        for &t in out_map.times() {
            labels.extend_from_slice(
                synthesized.contacts.frame(nearest(t, synthesized.contacts.num_frames())),
            );
        }
        // Contacts as the synthesis carried them, and as the result's own feet show them (the
        // measure's labels): a kept copy's contacts are the source's, so its feet are handled where
        // a metric sees a contact too.
        let seen = Contacts::compute(&output, &meta.body, &meta.feet, &ContactConfig::default())?;
        if seen.num_feet() == num_feet && seen.num_frames() == target {
            for (label, &also) in labels.iter_mut().zip(seen.labels()) {
                *label |= also;
            }
        }
        let contacts = Contacts::from_labels(target, num_feet, labels)
            .ok_or(RetimeError::Internal("contact labels shape"))?;
        if let Some(watch) = watch.as_deref_mut() {
            watch.lap("resample output");
        }
        let cleanup = clean_up_keeping(
            &mut output,
            &contacts,
            &meta.body,
            &meta.feet,
            stats,
            &config.cleanup,
            // Content plans keep stretches of the source on purpose: the clean-up leaves them as
            // they are. A patch result's copies are incidental and its root needs the full
            // translation control (measured here: keeping them let ballet x2 drift to 2.0x the
            // source's range).
            if matches!(config.method, Method::Content(_)) { &restored.faithful } else { &[] },
        )?;
        if let Some(watch) = watch {
            watch.lap("clean-up");
        }
        Ok(Finished { output, time_map, cleanup })
    }
}
