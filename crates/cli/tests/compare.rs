//! End-to-end tests of `mosum compare`: every method, one table or JSON, optional result files.

mod common;
use common::{frames, mosum};

#[test]
fn compare_runs_every_method_to_the_same_length() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["compare", "--demo", "--frames", "400", "--json", "-o", "out"], dir.path());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["target_frames"], 400);
    let methods = report["methods"].as_array().unwrap();
    let names: Vec<&str> = methods.iter().map(|m| m["method"].as_str().unwrap()).collect();
    assert_eq!(names, ["resample", "seam", "patch", "content"]);
    for method in methods {
        let name = method["method"].as_str().unwrap();
        assert_eq!(method["frames"], 400, "{name}");
        assert!(method["wall_secs"].as_f64().unwrap() >= 0.0);
        let evaluation = &method["evaluation"];
        assert_eq!(evaluation["result"]["num_frames"], 400, "{name}");
        let coverage = evaluation["coverage"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&coverage), "{name}: coverage {coverage}");
        assert_eq!(frames(&dir.path().join(format!("out/demo-{name}.bvh"))), 400);
    }
    // The content-aware default keeps the demo's unique figures; resampling does not.
    let intact = |i: usize| methods[i]["evaluation"]["distinctive"]["intact"].as_f64().unwrap();
    assert!(intact(3) > intact(0), "content {} vs resample {}", intact(3), intact(0));

    // The table names every method, and the results are not overwritten without --force.
    let again = mosum(&["compare", "--demo", "--frames", "400", "-o", "out"], dir.path());
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("already exists"));
    let table = mosum(&["compare", "--demo", "--scale", "0.5"], dir.path());
    assert!(table.status.success());
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(text.contains("| method"), "{text}");
    for name in ["resample", "seam", "patch", "content"] {
        assert!(text.lines().any(|l| l.starts_with(&format!("| {name} "))), "{name}: {text}");
    }
}

#[test]
fn compare_refuses_options_it_cannot_honour() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["compare", "--demo", "--scale", "2", "--variations", "3"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--variations"));
    let out = mosum(&["compare", "--demo"], dir.path());
    assert_eq!(out.status.code(), Some(2), "a length is required");
    std::fs::write(dir.path().join("file"), "x").unwrap();
    let out = mosum(&["compare", "--demo", "--scale", "0.5", "-o", "file"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("file: is not a folder"));
}
