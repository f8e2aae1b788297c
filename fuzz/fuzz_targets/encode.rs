//! Fuzz target: arbitrary valid motions into the feature encoder and back. Encoding must not
//! panic; when it succeeds, decoding must succeed with the same frame count and finite values.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;
use mosum_features::{EncodeConfig, decode, decode_contacts, encode};

fuzz_target!(|data: &[u8]| {
    let mut bytes = common::Bytes(data);
    let Some(motion) = common::motion(&mut bytes, 200) else { return };
    let Ok(features) = encode(&motion, &EncodeConfig::default()) else { return };
    assert_eq!(features.num_frames(), motion.num_frames());
    assert!(features.data().iter().all(|v| v.is_finite()));
    let back = decode(&features).expect("an encoded motion decodes");
    assert_eq!(back.num_frames(), motion.num_frames());
    for frame in 0..back.num_frames() {
        assert!(back.root_position(frame).is_finite());
    }
    assert_eq!(decode_contacts(&features).num_frames(), motion.num_frames());
});
