//! End-to-end tests of `mosum train` and `mosum fit --model` (a few training steps).
#![cfg(feature = "neural")]

mod common;
use common::{frames, mosum, stderr};

#[test]
fn train_writes_a_model_and_its_loss_plot_and_fit_uses_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["demo", "-o", "demo.bvh"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = mosum(
        &[
            "train",
            "demo.bvh",
            "--model",
            "sinddm",
            "--steps",
            "6",
            "--checkpoint-every",
            "3",
            "-o",
            "m.mosum",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("6 steps"), "{}", stderr(&out));
    let png = std::fs::read(dir.path().join("m-loss.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let source = frames(&dir.path().join("demo.bvh"));
    for (flag, value, expected) in
        [("--frames", "301", 301), ("--scale", "0.5", source.div_ceil(2))]
    {
        let out = mosum(
            &["fit", "demo.bvh", "--model", "m.mosum", flag, value, "-o", "out.bvh", "--force"],
            dir.path(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
        let got = frames(&dir.path().join("out.bvh"));
        assert!(got.abs_diff(expected) <= 1, "{flag} {value}: {got} frames, expected {expected}");
    }
    // The model file is not overwritten without --force, and is never taken as the output.
    let again = mosum(
        &["train", "demo.bvh", "--model", "sinddm", "--steps", "2", "-o", "m.mosum"],
        dir.path(),
    );
    assert_eq!(again.status.code(), Some(1));
    let onto = mosum(
        &["fit", "demo.bvh", "--model", "m.mosum", "--frames", "50", "-o", "m.mosum", "--force"],
        dir.path(),
    );
    assert_eq!(onto.status.code(), Some(1), "{}", stderr(&onto));
}

#[test]
fn fit_refuses_a_clip_with_another_skeleton_naming_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["demo", "-o", "demo.bvh"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = mosum(
        &["train", "demo.bvh", "--model", "ingan", "--steps", "2", "-o", "m.mosum"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("demo.bvh")).unwrap();
    std::fs::write(dir.path().join("renamed.bvh"), text.replacen("ROOT Hips", "ROOT Pelvis", 1))
        .unwrap();
    let out = mosum(
        &["fit", "renamed.bvh", "--model", "m.mosum", "--frames", "100", "-o", "o.bvh"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let message = stderr(&out);
    assert!(message.contains("m.mosum") && message.contains("skeleton"), "{message}");
    assert!(!dir.path().join("o.bvh").exists());
}

#[test]
fn compare_runs_trained_models_beside_the_methods() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["demo", "-o", "demo.bvh"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    let out = mosum(
        &["train", "demo.bvh", "--model", "ganimator", "--steps", "2", "-o", "g.mosum"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let out = mosum(
        &["compare", "demo.bvh", "--scale", "0.5", "--model", "g.mosum", "--json", "-o", "cmp"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = report.to_string();
    for name in ["resample", "seam", "patch", "content", "ganimator-g"] {
        assert!(text.contains(&format!("\"{name}\"")), "{name} missing in {text}");
    }
    let written = dir.path().join("cmp").join("demo-ganimator-g.bvh");
    let source = frames(&dir.path().join("demo.bvh"));
    assert_eq!(frames(&written), source.div_ceil(2));
}
