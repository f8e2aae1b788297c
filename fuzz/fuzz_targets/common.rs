//! Valid motions built from arbitrary bytes, shared by the fuzz targets: a skeleton of 1-12
//! joints (each joint's parent before it), finite offsets, and finite frames.

use std::sync::Arc;

use mosum_motion::{DQuat, DVec3, Joint, Motion, Skeleton};

/// Reads bytes one at a time, yielding zeros when they run out.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn byte(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }

    /// A value in -range..range.
    pub fn signed(&mut self, range: f64) -> f64 {
        (f64::from(self.byte()) / 127.5 - 1.0) * range
    }
}

/// A motion of up to `max_frames` frames on a skeleton of up to 12 joints, from `bytes`.
pub fn motion(bytes: &mut Bytes<'_>, max_frames: usize) -> Option<Motion> {
    let joints = 1 + usize::from(bytes.byte()) % 12;
    let names = ["Hips", "Spine", "Head", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg",
                 "RightLeg", "RightFoot", "LeftArm", "RightArm", "Neck"];
    let mut list = Vec::with_capacity(joints);
    for index in 0..joints {
        let parent = (index > 0).then(|| usize::from(bytes.byte()) % index);
        let offset = DVec3::new(bytes.signed(20.0), bytes.signed(40.0), bytes.signed(20.0));
        list.push(Joint {
            name: names[index].to_string(),
            parent,
            offset,
            end_site: (bytes.byte() % 2 == 0).then(|| DVec3::new(0.0, -5.0, 3.0)),
            has_translation: index > 0 && bytes.byte() % 7 == 0,
        });
    }
    let skeleton = Arc::new(Skeleton::new(list).ok()?);
    let frames = usize::from(bytes.byte()) % (max_frames + 1);
    let frame_time = [1.0 / 24.0, 1.0 / 30.0, 1.0 / 60.0, 1.0 / 120.0][usize::from(bytes.byte()) % 4];
    let translated = (0..joints).filter(|&j| j == 0 || skeleton.joint(j).has_translation).count();
    let mut rotations = Vec::with_capacity(frames * joints);
    let mut translations = Vec::with_capacity(frames * translated);
    // Smooth-ish motion: per joint a base rotation and a rate, so consecutive frames relate.
    let bases: Vec<(DQuat, DVec3)> = (0..joints)
        .map(|_| {
            let axis = DVec3::new(bytes.signed(1.0), bytes.signed(1.0), bytes.signed(1.0));
            let rate = DVec3::new(bytes.signed(0.2), bytes.signed(0.2), bytes.signed(0.2));
            (DQuat::from_scaled_axis(axis), rate)
        })
        .collect();
    let velocity = DVec3::new(bytes.signed(3.0), bytes.signed(1.0), bytes.signed(3.0));
    for frame in 0..frames {
        let t = frame as f64;
        for (base, rate) in &bases {
            rotations.push(*base * DQuat::from_scaled_axis(*rate * t));
        }
        translations.push(DVec3::new(0.0, 90.0, 0.0) + velocity * t);
        for _ in 1..translated {
            translations.push(DVec3::new(bytes.signed(10.0), bytes.signed(10.0), bytes.signed(10.0)));
        }
    }
    Motion::new(skeleton, frame_time, rotations, translations).ok()
}
