//! Fuzz target: arbitrary bytes into the BVH reader (lenient and strict). Whatever parses must
//! write and read back bit-identically, and survive to_motion / with_motion without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mosum_bvh::{BvhFile, ReadOptions, parse, write};

fuzz_target!(|bytes: &[u8]| {
    for strict in [false, true] {
        let Ok(parsed) = parse(bytes, &ReadOptions { strict }) else { continue };
        if strict {
            assert!(parsed.warnings.is_empty());
        }
        check_round_trip(&parsed.file);
        check_conversion(&parsed.file);
    }
});

fn check_round_trip(file: &BvhFile) {
    let text = write(file);
    let again = match parse(text.as_bytes(), &ReadOptions { strict: true }) {
        Ok(parsed) => parsed.file,
        Err(error) => panic!("written file does not parse: {error}\n{text}"),
    };
    assert_eq!(again.joints().len(), file.joints().len());
    for (a, b) in again.joints().iter().zip(file.joints()) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.parent, b.parent);
        assert_eq!(a.channels, b.channels);
        assert_eq!(a.offset.to_array().map(f64::to_bits), b.offset.to_array().map(f64::to_bits));
        assert_eq!(
            a.end_site.map(|e| e.to_array().map(f64::to_bits)),
            b.end_site.map(|e| e.to_array().map(f64::to_bits))
        );
    }
    assert_eq!(again.frame_time_secs().to_bits(), file.frame_time_secs().to_bits());
    assert_eq!(again.num_frames(), file.num_frames());
    let bits = |f: &BvhFile| f.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&again), bits(file));
}

fn check_conversion(file: &BvhFile) {
    // Keep each input cheap: conversion allocates a quaternion per joint and frame.
    if file.num_frames().saturating_mul(file.num_joints()) > 200_000 {
        return;
    }
    if let Ok(motion) = file.to_motion() {
        if let Ok(back) = file.with_motion(&motion) {
            assert_eq!(back.num_frames(), file.num_frames());
        }
        let _ = BvhFile::from_motion(&motion);
    }
}
