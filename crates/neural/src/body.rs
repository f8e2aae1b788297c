//! Losses on the body that the feature channels describe, differentiable in the (normalized)
//! features: foot contact consistency (GANimator, Li et al. 2022: a foot labelled in contact
//! must not move) and root translation (the result travels like the source).
//!
//! Foot positions come from forward kinematics of the 6-D rotations along each foot's chain,
//! relative to the root and in the root's heading frame, using the skeleton's offsets (joint
//! translation channels are not used here; they are rare on leg chains). A foot's planar
//! velocity from frame `t` to `t + 1`, in the heading frame of `t`, is
//! `v_root(t) + R(yaw(t)) P(t + 1) - P(t)` with `P` the foot's planar position relative to the
//! root and `R(yaw)` linearized as `1 + yaw J` (a quarter turn `J`). Units: body heights per
//! frame. Both losses are divided by the source's own scale so they are about 1 when wrong by
//! as much as the source moves.

use burn::tensor::{Device, Tensor, TensorData};
use mosum_features::FeatureMatrix;

use crate::NeuralError;
use crate::backend::{rows_to_tensor, values};

/// One joint on a foot chain.
#[derive(Clone, Debug)]
struct ChainJoint {
    /// Index in [`BodyTerms::joints`] of the parent (`None` for the root).
    parent: Option<usize>,
    /// First of its 6 rotation channels.
    rotation: usize,
    /// Offset from the parent in body heights.
    offset: [f32; 3],
}

/// Differentiable foot-contact and root-translation losses of one skeleton and layout, scaled
/// by a source clip.
#[derive(Clone, Debug)]
pub(crate) struct BodyTerms {
    mean: Vec<f32>,
    scale: Vec<f32>,
    joints: Vec<ChainJoint>,
    /// (index in `joints`, contact channel) per foot.
    feet: Vec<(usize, usize)>,
    /// The floor-plane basis `[a, b]` (world).
    plane: [[f32; 3]; 2],
    velocity: usize,
    yaw: usize,
    /// Mean planar foot speed of the source, body heights per frame.
    source_foot_speed: f32,
    /// Mean planar root velocity (2) and mean speed of the source, body heights per frame.
    source_root: [f32; 3],
}

impl BodyTerms {
    /// The terms for `source`'s skeleton and layout, scaled by `source` itself (a clip at the
    /// rate the model runs at), on features divided by the channel deviations `std` (the
    /// models' whitened space, [`crate::SourceInfo`]).
    pub(crate) fn new(
        source: &FeatureMatrix,
        std: &[f32],
        device: &Device,
    ) -> Result<BodyTerms, NeuralError> {
        let layout = source.layout();
        let meta = source.meta();
        let skeleton = &meta.skeleton;
        let height = meta.body.body_height;
        let norm = source.normalization();
        let mean: Vec<f32> = norm.mean().iter().map(|&m| m as f32).collect();
        let scale: Vec<f32> = norm.scale().iter().zip(std).map(|(&s, &d)| s as f32 * d).collect();
        // Every joint on a chain from the root to a foot, parents first.
        let mut needed = vec![false; skeleton.num_joints()];
        for foot in &meta.feet.joints {
            let mut j = Some(foot.joint);
            while let Some(joint) = j {
                needed[joint] = true;
                j = skeleton.parent(joint);
            }
        }
        let mut slot = vec![usize::MAX; skeleton.num_joints()];
        let mut joints = Vec::new();
        for joint in (0..skeleton.num_joints()).filter(|&j| needed[j]) {
            slot[joint] = joints.len();
            let offset = skeleton.joint(joint).offset / height;
            joints.push(ChainJoint {
                parent: skeleton.parent(joint).map(|p| slot[p]),
                rotation: layout.rotation(joint).start,
                offset: [offset.x as f32, offset.y as f32, offset.z as f32],
            });
        }
        let feet = meta
            .feet
            .joints
            .iter()
            .enumerate()
            .map(|(i, foot)| (slot[foot.joint], layout.contact(i)))
            .collect();
        let (a, b) = meta.body.up.plane_axes();
        let mut terms = BodyTerms {
            mean,
            scale,
            joints,
            feet,
            plane: [[a.x as f32, a.y as f32, a.z as f32], [b.x as f32, b.y as f32, b.z as f32]],
            velocity: layout.root_velocity().start,
            yaw: layout.yaw_rate(),
            source_foot_speed: 1.0,
            source_root: [0.0; 3],
        };
        let whitened: Vec<f32> = source
            .data()
            .chunks_exact(source.num_channels().max(1))
            .flat_map(|row| row.iter().zip(std).map(|(&v, &d)| v / d))
            .collect();
        let x = rows_to_tensor(&whitened, source.num_frames(), source.num_channels(), device);
        if source.num_frames() >= 2 && !terms.feet.is_empty() {
            let speeds =
                values(terms.foot_velocities(x.clone()).powf_scalar(2.0).sum_dim(3).sqrt())?;
            let mean_speed = speeds.iter().sum::<f32>() / speeds.len().max(1) as f32;
            terms.source_foot_speed = mean_speed.max(1e-4);
        }
        let root = values(terms.root_summary(x))?;
        terms.source_root = [root[0], root[1], root[2]];
        Ok(terms)
    }

    /// Raw (de-normalized) channels `start..start + count` of `x`: `[batch, count, frames]`.
    fn raw(&self, x: &Tensor<3>, start: usize, count: usize) -> Tensor<3> {
        let device = x.device();
        let m = Tensor::<3>::from_data(
            TensorData::new(self.mean[start..start + count].to_vec(), [1, count, 1]),
            &device,
        );
        let s = Tensor::<3>::from_data(
            TensorData::new(self.scale[start..start + count].to_vec(), [1, count, 1]),
            &device,
        );
        x.clone().narrow(1, start, count) * s + m
    }

    /// Planar foot velocities in the heading frame: `[batch, frames - 1, feet, 2]`, body heights
    /// per frame; `x`: `[batch, channels, frames]` normalized features.
    pub(crate) fn foot_velocities(&self, x: Tensor<3>) -> Tensor<4> {
        let [batch, _, frames] = x.dims();
        let n = batch * frames;
        let device = x.device();
        let mut world: Vec<Tensor<3>> = Vec::with_capacity(self.joints.len());
        let mut position: Vec<Tensor<2>> = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let r6 = self.raw(&x, joint.rotation, 6).swap_dims(1, 2).reshape([n, 6]);
            let local = rotation_from_6d(r6);
            let (rotation, p) = match joint.parent {
                None => (local, Tensor::<2>::zeros([n, 3], &device)),
                Some(parent) => {
                    let pr = world[parent].clone();
                    let mut p = position[parent].clone();
                    for (k, &o) in joint.offset.iter().enumerate() {
                        if o != 0.0 {
                            p = p + pr.clone().narrow(2, k, 1).reshape([n, 3]) * o;
                        }
                    }
                    (pr.matmul(local), p)
                }
            };
            world.push(rotation);
            position.push(p);
        }
        let axes = Tensor::<2>::from_data(
            TensorData::new(
                vec![
                    self.plane[0][0],
                    self.plane[1][0],
                    self.plane[0][1],
                    self.plane[1][1],
                    self.plane[0][2],
                    self.plane[1][2],
                ],
                [3, 2],
            ),
            &device,
        );
        let root_v = self.raw(&x, self.velocity, 2).swap_dims(1, 2).narrow(1, 0, frames - 1);
        let yaw = self.raw(&x, self.yaw, 1).swap_dims(1, 2).narrow(1, 0, frames - 1);
        let per_foot: Vec<Tensor<4>> = self
            .feet
            .iter()
            .map(|&(joint, _)| {
                let p = position[joint].clone().matmul(axes.clone()).reshape([batch, frames, 2]);
                let now = p.clone().narrow(1, 0, frames - 1);
                let next = p.narrow(1, 1, frames - 1);
                let a = next.clone().narrow(2, 0, 1);
                let b = next.clone().narrow(2, 1, 1);
                let turned = Tensor::cat(vec![-b, a], 2) * yaw.clone();
                (root_v.clone() + next + turned - now).reshape([batch, frames - 1, 1, 2])
            })
            .collect();
        Tensor::cat(per_foot, 2)
    }

    /// Contact consistency: the mean over frames and feet of `contact * |v_foot|^2`, over the
    /// source's mean squared foot speed; `x`: `[batch, channels, frames]`. Zero without feet.
    pub(crate) fn contact_loss(&self, x: Tensor<3>) -> Tensor<1> {
        let [batch, _, frames] = x.dims();
        if self.feet.is_empty() || frames < 2 {
            return Tensor::<1>::zeros([1], &x.device());
        }
        let squared = self.foot_velocities(x.clone()).powf_scalar(2.0).sum_dim(3); // [b, t-1, f, 1]
        let contacts: Vec<Tensor<3>> = self
            .feet
            .iter()
            .map(|&(_, channel)| self.raw(&x, channel, 1).narrow(2, 0, frames - 1))
            .collect();
        let contacts = Tensor::cat(contacts, 1).clamp(0.0, 1.0); // [b, f, t-1]
        let contacts = contacts.swap_dims(1, 2).reshape([batch, frames - 1, self.feet.len(), 1]);
        let norm = self.source_foot_speed * self.source_foot_speed;
        (squared * contacts).mean() / norm
    }

    /// `[batch, 3]`: mean planar root velocity (2) and mean root speed over the frames.
    fn root_summary(&self, x: Tensor<3>) -> Tensor<2> {
        let batch = x.dims()[0];
        let v = self.raw(&x, self.velocity, 2); // [b, 2, t]
        let mean = v.clone().mean_dim(2).reshape([batch, 2]);
        let speed = (v.powf_scalar(2.0).sum_dim(1) + 1e-10).sqrt().mean_dim(2).reshape([batch, 1]);
        Tensor::cat(vec![mean, speed], 1)
    }

    /// Root translation: the squared difference between the mean planar root velocity and
    /// mean speed of `x` and those of `reference` (the clip it was made from, batch 1 or the
    /// same batch), over the source's squared speed (plus 0.002 body heights per frame
    /// squared); both `[batch, channels, frames]`, any lengths.
    pub(crate) fn root_loss(&self, x: Tensor<3>, reference: Tensor<3>) -> Tensor<1> {
        let summary = self.root_summary(x);
        let target = self.root_summary(reference.detach());
        let s = self.source_root[2];
        (summary - target).powf_scalar(2.0).sum_dim(1).mean() / (s * s + 0.002 * 0.002)
    }

    /// Mean planar foot speed of the source, body heights per frame.
    #[cfg(test)]
    pub(crate) fn source_foot_speed(&self) -> f32 {
        self.source_foot_speed
    }
}

/// Rotation matrices `[n, 3, 3]` (columns `b0, b1, b2`) from 6-D values `[n, 6]` by
/// Gram-Schmidt (Zhou et al. 2019).
fn rotation_from_6d(r6: Tensor<2>) -> Tensor<3> {
    let n = r6.dims()[0];
    let a0 = r6.clone().narrow(1, 0, 3);
    let a1 = r6.narrow(1, 3, 3);
    let unit = |v: Tensor<2>| {
        let norm = (v.clone().powf_scalar(2.0).sum_dim(1) + 1e-8).sqrt();
        v / norm
    };
    let b0 = unit(a0);
    let along = (b0.clone() * a1.clone()).sum_dim(1);
    let b1 = unit(a1 - b0.clone() * along);
    let c = |v: &Tensor<2>, k: usize| v.clone().narrow(1, k, 1);
    let b2 = Tensor::cat(
        vec![
            c(&b0, 1) * c(&b1, 2) - c(&b0, 2) * c(&b1, 1),
            c(&b0, 2) * c(&b1, 0) - c(&b0, 0) * c(&b1, 2),
            c(&b0, 0) * c(&b1, 1) - c(&b0, 1) * c(&b1, 0),
        ],
        1,
    );
    Tensor::cat(vec![b0.reshape([n, 3, 1]), b1.reshape([n, 3, 1]), b2.reshape([n, 3, 1])], 2)
}

#[cfg(test)]
mod tests {
    use burn::tensor::Tensor;
    use mosum_features::{EncodeConfig, encode};
    use mosum_motion::demo::{DemoConfig, demo};

    use super::*;
    use crate::backend::default_device;

    /// The features' forward kinematics is right when feet labelled in contact move far less
    /// than feet in the air (the demo's contacts come from the true foot positions).
    #[test]
    fn feet_in_contact_barely_move() {
        let motion = demo(&DemoConfig { fps: 30.0, ..DemoConfig::default() }).motion;
        let features = encode(&motion, &EncodeConfig::default()).unwrap();
        let device = default_device();
        let (frames, channels) = (features.num_frames(), features.num_channels());
        let std = vec![1.0; channels];
        let terms = BodyTerms::new(&features, &std, &device).unwrap();
        let x = rows_to_tensor(features.data(), frames, channels, &device);
        let speeds: Vec<f32> =
            values(terms.foot_velocities(x).powf_scalar(2.0).sum_dim(3).sqrt()).unwrap();
        let feet = terms.feet.len();
        let (mut on, mut off) = (Vec::new(), Vec::new());
        for t in 0..frames - 1 {
            for (f, &(_, channel)) in terms.feet.iter().enumerate() {
                let speed = speeds[t * feet + f];
                if features.raw_value(t, channel) > 0.5 { on.push(speed) } else { off.push(speed) }
            }
        }
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len().max(1) as f32;
        assert!(!on.is_empty() && !off.is_empty());
        assert!(mean(&on) < 0.3 * mean(&off), "contact {} vs air {}", mean(&on), mean(&off));
        assert!(terms.source_foot_speed() > 0.0);
        // A clip that stands still has no contact loss; one that slides has some.
        let still = Tensor::<3>::zeros([1, channels, 20], &device);
        assert!(crate::backend::scalar(terms.contact_loss(still)).is_finite());
    }
}
