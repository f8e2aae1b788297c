//! Per-group normalization of feature channels: the mean removed per channel, a scale per
//! channel or pooled per group, and a weight per group so that no group dominates distances.
//!
//! A raw value `x` of channel `c` is stored as `v = (x - mean[c]) / scale[c]` (f32) and read back
//! as `x = mean[c] + v * scale[c]` (f64). With `scale[c] = std / (weight / sqrt(num_channels))`
//! (balanced), every group adds `2 * weight^2` to the expected squared distance between two
//! random rows, whatever its channel count. The statistics travel with the matrix, so decoding
//! is exact; removing the mean also keeps f32 rounding relative to the spread, not the offset.

use serde::{Deserialize, Serialize};

use crate::error::FeatureError;
use crate::layout::{ChannelGroup, ChannelLayout};

/// How a group's channels are scaled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// One standard deviation for the whole group (root mean square over its channels): keeps
    /// the relative size of channels that measure the same thing (all rotation entries), and
    /// does not blow up near-constant channels.
    Pooled,
    /// Each channel by its own standard deviation (for groups that mix quantities).
    PerChannel,
    /// No scaling by the spread (the weight still applies).
    Unit,
}

/// Normalization of one channel group.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupNorm {
    /// Scale mode.
    pub scale: Scale,
    /// Group weight (positive): the group's share of squared distances is `weight^2`.
    pub weight: f64,
}

/// Normalization settings, one per channel group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NormalizationConfig {
    /// Root velocity, yaw rate, height (different quantities: per channel by default).
    pub root: GroupNorm,
    /// 6-D rotations.
    pub rotations: GroupNorm,
    /// Joint translations.
    pub translations: GroupNorm,
    /// Foot contacts.
    pub contacts: GroupNorm,
    /// Divide each group weight by the square root of its channel count.
    pub balance_channel_counts: bool,
    /// Standard deviations below this are raised to it (feature units: body heights, radians
    /// or unitless), so near-constant channels are not amplified into noise.
    pub min_std: f64,
}

impl Default for NormalizationConfig {
    fn default() -> Self {
        let pooled = GroupNorm { scale: Scale::Pooled, weight: 1.0 };
        NormalizationConfig {
            root: GroupNorm { scale: Scale::PerChannel, weight: 1.0 },
            rotations: pooled,
            translations: pooled,
            contacts: pooled,
            balance_channel_counts: true,
            min_std: 1e-4,
        }
    }
}

impl NormalizationConfig {
    /// The settings of one group.
    pub fn group(&self, group: ChannelGroup) -> GroupNorm {
        match group {
            ChannelGroup::Root => self.root,
            ChannelGroup::Rotations => self.rotations,
            ChannelGroup::Translations => self.translations,
            ChannelGroup::Contacts => self.contacts,
        }
    }

    /// Checks that weights and the minimum deviation are positive and finite.
    pub fn validate(&self) -> Result<(), FeatureError> {
        for (field, norm) in [
            ("normalization.root.weight", self.root),
            ("normalization.rotations.weight", self.rotations),
            ("normalization.translations.weight", self.translations),
            ("normalization.contacts.weight", self.contacts),
        ] {
            if !(norm.weight.is_finite() && norm.weight > 0.0) {
                return Err(FeatureError::Config {
                    field,
                    reason: format!("must be positive, got {}", norm.weight),
                });
            }
        }
        if !(self.min_std.is_finite() && self.min_std > 0.0) {
            return Err(FeatureError::Config {
                field: "normalization.min_std",
                reason: format!("must be positive, got {}", self.min_std),
            });
        }
        Ok(())
    }
}

/// Per-channel statistics: `v = (x - mean) / scale`; both (num_channels,).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normalization {
    mean: Vec<f64>,
    scale: Vec<f64>,
}

impl Normalization {
    /// Fits the statistics to raw features `raw`: (num_frames, layout.num_channels())
    /// row-major, f64. With no frames the means are 0 and the deviations `min_std`.
    pub fn fit(raw: &[f64], layout: &ChannelLayout, config: &NormalizationConfig) -> Normalization {
        let channels = layout.num_channels();
        let num_frames = raw.len().checked_div(channels).unwrap_or(0);
        let mut mean = vec![0.0; channels];
        let mut variance = vec![0.0; channels];
        if num_frames > 0 {
            for row in raw.chunks_exact(channels) {
                mean.iter_mut().zip(row).for_each(|(m, x)| *m += x);
            }
            mean.iter_mut().for_each(|m| *m /= num_frames as f64);
            for row in raw.chunks_exact(channels) {
                for ((v, x), m) in variance.iter_mut().zip(row).zip(&mean) {
                    *v += (x - m) * (x - m);
                }
            }
            variance.iter_mut().for_each(|v| *v /= num_frames as f64);
        }
        let mut scale = vec![1.0; channels];
        for group in ChannelGroup::ALL {
            let range = layout.group_range(group);
            if range.is_empty() {
                continue;
            }
            let norm = config.group(group);
            let weight = if config.balance_channel_counts {
                norm.weight / (range.len() as f64).sqrt()
            } else {
                norm.weight
            };
            let pooled = (variance[range.clone()].iter().sum::<f64>() / range.len() as f64).sqrt();
            for channel in range {
                let std = match norm.scale {
                    Scale::Pooled => pooled,
                    Scale::PerChannel => variance[channel].sqrt(),
                    Scale::Unit => 1.0,
                };
                scale[channel] = std.max(config.min_std) / weight;
            }
        }
        Normalization { mean, scale }
    }

    /// Number of channels.
    pub fn num_channels(&self) -> usize {
        self.mean.len()
    }

    /// Per-channel means; (num_channels,).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Per-channel scales (deviation over effective weight); (num_channels,).
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// The stored (f32) value of raw value `x` in `channel`.
    pub fn normalize(&self, channel: usize, x: f64) -> f32 {
        ((x - self.mean[channel]) / self.scale[channel]) as f32
    }

    /// The raw value of stored value `v` in `channel`.
    pub fn denormalize(&self, channel: usize, v: f32) -> f64 {
        self.mean[channel] + f64::from(v) * self.scale[channel]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_groups_have_equal_energy() {
        // 2 joints (12 rotation channels) and no feet: root 4 channels, rotations 12.
        let layout = ChannelLayout::new(2, &[], &[]);
        let channels = layout.num_channels();
        let num_frames = 50;
        let raw: Vec<f64> = (0..num_frames * channels)
            .map(|i| {
                let (frame, channel) = (i / channels, i % channels);
                ((frame * 7 + channel * 3) % 11) as f64 * (1.0 + channel as f64)
            })
            .collect();
        let norm = Normalization::fit(&raw, &layout, &NormalizationConfig::default());
        let energy = |group| {
            let range = layout.group_range(group);
            let mut sum = 0.0;
            for row in raw.chunks_exact(channels) {
                for c in range.clone() {
                    sum += f64::from(norm.normalize(c, row[c])).powi(2);
                }
            }
            sum / num_frames as f64
        };
        assert!((energy(ChannelGroup::Root) - 1.0).abs() < 1e-5);
        assert!((energy(ChannelGroup::Rotations) - 1.0).abs() < 1e-5);
        for (c, x) in raw.iter().take(channels).enumerate() {
            assert!(
                (norm.denormalize(c, norm.normalize(c, *x)) - x).abs() < 1e-5 * (1.0 + x.abs())
            );
        }
    }

    #[test]
    fn constant_channels_and_empty_input_stay_finite() {
        let layout = ChannelLayout::new(1, &[], &[0]);
        let raw = vec![0.5; 3 * layout.num_channels()];
        let norm = Normalization::fit(&raw, &layout, &NormalizationConfig::default());
        assert!(norm.scale().iter().all(|s| s.is_finite() && *s > 0.0));
        let empty = Normalization::fit(&[], &layout, &NormalizationConfig::default());
        assert!(empty.scale().iter().all(|s| s.is_finite() && *s > 0.0));
    }
}
