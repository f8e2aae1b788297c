//! End-to-end tests of the `mosum` binary, run in temporary folders.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{code, mosum, stderr, stdout};

/// Reads a BVH file with our own parser.
fn read(path: &Path) -> mosum_bvh::BvhFile {
    let bytes = std::fs::read(path).unwrap();
    mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap().file
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

#[test]
fn demo_writes_a_motion_and_its_labels() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["demo", "-o", "demo.bvh", "--labels", "labels.json"], dir.path());
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let demo = read(&dir.path().join("demo.bvh"));
    let seconds = demo.num_frames() as f64 * demo.frame_time_secs();
    assert!((30.0..=40.0).contains(&seconds), "{seconds} s");
    let labels: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("labels.json")).unwrap()).unwrap();
    assert!(labels["segments"].as_array().is_some_and(|s| s.len() >= 5));
}

#[test]
fn fit_gives_the_exact_length_and_keeps_the_frame_time() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    let source = read(&dir.path().join("demo.bvh"));
    for (method, length, expected) in [
        ("resample", ["--frames", "301"], 301),
        ("seam", ["--frames", "301"], 301),
        ("resample", ["--seconds", "45"], 1350),
        ("seam", ["--scale", "2.5"], (source.num_frames() as f64 * 2.5).round() as usize),
    ] {
        let name = format!("{method}-{expected}.bvh");
        let out = mosum(
            &["fit", "demo.bvh", length[0], length[1], "--method", method, "-o", &name],
            dir.path(),
        );
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let result = read(&dir.path().join(&name));
        assert_eq!(result.num_frames(), expected, "{method}");
        assert_eq!(result.frame_time_secs().to_bits(), source.frame_time_secs().to_bits());
        assert_eq!(result.num_channels(), source.num_channels());
    }
}

#[test]
fn fit_on_the_demo_flag_works_like_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = mosum(&["fit", "--demo", "--seconds", "20", "-o", "short.bvh"], dir.path());
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let result = read(&dir.path().join("short.bvh"));
    assert_eq!(result.num_frames(), 600);
}

#[test]
fn resample_copies_whole_source_frames_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    let source = read(&dir.path().join("demo.bvh"));
    let out = mosum(
        &["fit", "demo.bvh", "--scale", "0.5", "--method", "resample", "-o", "half.bvh"],
        dir.path(),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let result = read(&dir.path().join("half.bvh"));
    let (s, n) = (source.num_frames(), result.num_frames());
    for i in 0..n {
        let j = (i as f64 * (s - 1) as f64 / (n - 1) as f64).round() as usize;
        assert_eq!(result.frame(i), source.frame(j), "output frame {i} is source frame {j}");
    }
}

#[test]
fn outputs_are_never_the_input_nor_silently_replaced() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    let before = std::fs::read(dir.path().join("demo.bvh")).unwrap();

    let same =
        mosum(&["fit", "demo.bvh", "--scale", "0.5", "-o", "demo.bvh", "--force"], dir.path());
    assert_eq!(code(&same), 1);
    assert!(stderr(&same).contains("input"), "{}", stderr(&same));

    let again = mosum(&["demo", "-o", "demo.bvh"], dir.path());
    assert_eq!(code(&again), 1);
    assert!(stderr(&again).contains("--force"), "{}", stderr(&again));
    assert_eq!(std::fs::read(dir.path().join("demo.bvh")).unwrap(), before);

    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh", "--force"], dir.path())), 0);
    assert_eq!(files_in(dir.path()).len(), 1, "no temporary files are left");
}

#[test]
fn bad_usage_exits_with_2_and_bad_input_with_1() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["fit", "--demo", "-o", "x.bvh"], dir.path())), 2, "no length");
    assert_eq!(
        code(&mosum(
            &["fit", "--demo", "--frames", "5", "--scale", "2", "-o", "x.bvh"],
            dir.path()
        )),
        2,
        "two lengths"
    );
    assert_eq!(code(&mosum(&["fit", "--frames", "5", "-o", "x.bvh"], dir.path())), 2, "no input");
    assert_eq!(code(&mosum(&["fit", "--demo", "--frames", "0", "-o", "x.bvh"], dir.path())), 1);

    std::fs::write(dir.path().join("broken.bvh"), "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n")
        .unwrap();
    let out = mosum(&["info", "broken.bvh"], dir.path());
    assert_eq!(code(&out), 1);
    let message = stderr(&out);
    assert!(message.contains("broken.bvh") && message.contains("line 4"), "{message}");
    let out = mosum(&["fit", "broken.bvh", "--frames", "10", "-o", "x.bvh"], dir.path());
    assert_eq!(code(&out), 1);
    assert!(!dir.path().join("x.bvh").exists());
    let missing = mosum(&["info", "missing.bvh"], dir.path());
    assert_eq!(code(&missing), 1);
    assert!(stderr(&missing).contains("missing.bvh"));
}

#[test]
fn info_describes_every_shared_file_without_panicking() {
    let Some(files) = mosum_testdata::bvh_files("info_describes_every_shared_file") else { return };
    let dir = tempfile::tempdir().unwrap();
    for file in files {
        let out = mosum(&["info", file.to_str().unwrap()], dir.path());
        assert_eq!(code(&out), 0, "{}: {}", file.display(), stderr(&out));
        assert!(stdout(&out).contains("frames"), "{}", file.display());
    }
    let strict = mosum_testdata::bvh_file("strict", "formats/Boxing_Toes.bvh");
    if let Some(path) = strict {
        let out = mosum(&["info", "--strict", path.to_str().unwrap()], dir.path());
        assert_eq!(code(&out), 1, "a Frames: mismatch is an error with --strict");
        assert!(stderr(&out).contains("line"), "{}", stderr(&out));
    }
}

#[test]
fn fit_works_on_real_clips_with_every_method() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "dance/cmu_05_20_daz.bvh",
        "formats/Brekel_03_11_2016_15_47_42_body1.bvh",
        "formats/bvh_example.bvh",
    ] {
        let Some(path) = mosum_testdata::bvh_file("fit_works_on_real_clips", name) else { return };
        let source = read(&path);
        for method in ["resample", "seam"] {
            for scale in ["0.5", "2"] {
                let out_name = format!("{}-{method}-{scale}.bvh", name.replace('/', "_"));
                let out = mosum(
                    &[
                        "fit",
                        path.to_str().unwrap(),
                        "--scale",
                        scale,
                        "--method",
                        method,
                        "-o",
                        &out_name,
                    ],
                    dir.path(),
                );
                assert_eq!(code(&out), 0, "{name} {method} {scale}: {}", stderr(&out));
                let result = read(&dir.path().join(&out_name));
                let expected =
                    (source.num_frames() as f64 * scale.parse::<f64>().unwrap()).round() as usize;
                assert_eq!(result.num_frames(), expected);
                assert_eq!(result.joints().len(), source.joints().len());
                assert_eq!(result.frame_time_secs().to_bits(), source.frame_time_secs().to_bits());
            }
        }
    }
}

#[test]
fn patch_reaches_any_length_and_reports_its_run() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    let source = read(&dir.path().join("demo.bvh"));
    for (scale, name) in
        [("0.1", "tenth.bvh"), ("0.5", "half.bvh"), ("2", "double.bvh"), ("10", "ten.bvh")]
    {
        let out = mosum(
            &[
                "fit",
                "demo.bvh",
                "--scale",
                scale,
                "--method",
                "patch",
                "-o",
                name,
                "--report",
                &format!("{name}.json"),
            ],
            dir.path(),
        );
        assert_eq!(code(&out), 0, "{scale}: {}", stderr(&out));
        let result = read(&dir.path().join(name));
        let expected =
            (source.num_frames() as f64 * scale.parse::<f64>().unwrap()).round() as usize;
        assert_eq!(result.num_frames(), expected, "x{scale}");
        assert_eq!(result.frame_time_secs().to_bits(), source.frame_time_secs().to_bits());
        let report: serde_json::Value = serde_json::from_slice(
            &std::fs::read(dir.path().join(format!("{name}.json"))).unwrap(),
        )
        .unwrap();
        let run = &report["runs"][0];
        assert_eq!(run["output_frames"], expected);
        assert_eq!(run["config"]["method"]["method"], "patch");
        assert_eq!(run["config"]["method"]["patch_size"], 11);
        assert!(report["mosum_version"].is_string());
        assert!(run["timings_secs"]["stages"].as_array().is_some_and(|s| !s.is_empty()));
        // The report measures the written file exactly as `mosum eval` does.
        if matches!(scale, "0.5" | "2") {
            let eval = mosum(&["eval", "demo.bvh", name, "--json"], dir.path());
            assert_eq!(code(&eval), 0, "{}", stderr(&eval));
            let eval: serde_json::Value = serde_json::from_str(&stdout(&eval)).unwrap();
            assert_eq!(run["eval"], eval, "x{scale}");
            assert!(run["eval"]["physical"]["foot_sliding"]["ratio"].is_number());
        }
    }
}

#[test]
fn patch_variations_differ_by_seed_and_repeat_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let args = |out: &str, seed: &str| {
        vec![
            "fit",
            "--demo",
            "--scale",
            "0.5",
            "--method",
            "patch",
            "--variations",
            "2",
            "--seed",
            seed,
            "-o",
            out,
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>()
    };
    for (out, seed) in [("a.bvh", "3"), ("b.bvh", "3")] {
        let a = args(out, seed);
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let run = mosum(&refs, dir.path());
        assert_eq!(code(&run), 0, "{}", stderr(&run));
    }
    let bytes = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert_eq!(bytes("a-1.bvh"), bytes("b-1.bvh"), "same seed, same output");
    assert_eq!(bytes("a-2.bvh"), bytes("b-2.bvh"));
    assert_ne!(bytes("a-1.bvh"), bytes("a-2.bvh"), "variations differ");
    let order_keeping = mosum(
        &["fit", "--demo", "--scale", "0.5", "--method", "patch", "-o", "plain.bvh"],
        dir.path(),
    );
    assert_eq!(code(&order_keeping), 0);
    assert_ne!(bytes("plain.bvh"), bytes("a-1.bvh"));
    let misuse =
        mosum(&["fit", "--demo", "--scale", "0.5", "--variations", "2", "-o", "x.bvh"], dir.path());
    assert_eq!(code(&misuse), 1, "variations need the patch method");
}

#[test]
fn a_folder_is_processed_past_bad_files_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("clips");
    std::fs::create_dir_all(input.join("nested")).unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "clips/a.bvh"], dir.path())), 0);
    assert_eq!(code(&mosum(&["demo", "-o", "clips/nested/b.bvh", "--seed", "5"], dir.path())), 0);
    std::fs::write(input.join("broken.bvh"), "HIERARCHY\nROOT x\n{\n").unwrap();
    std::fs::write(input.join("notes.txt"), "not a clip").unwrap();

    let first = mosum(&["fit", "clips", "--scale", "0.5", "-o", "out"], dir.path());
    assert_eq!(code(&first), 1, "one file failed: {}", stderr(&first));
    let table = stdout(&first);
    assert!(table.contains("broken.bvh") && table.contains("FAILED"), "{table}");
    assert!(table.contains("2 done") && table.contains("1 failed"), "{table}");
    let a = read(&dir.path().join("out/a.bvh"));
    assert_eq!(a.num_frames(), 570);
    assert!(dir.path().join("out/nested/b.bvh").is_file(), "relative paths are kept");
    assert!(!dir.path().join("out/broken.bvh").exists(), "no output for a failed file");
    assert!(!dir.path().join("out/notes.txt").exists());

    std::fs::remove_file(input.join("broken.bvh")).unwrap();
    let again = mosum(&["fit", "clips", "--scale", "0.5", "-o", "out"], dir.path());
    assert_eq!(code(&again), 0, "{}", stderr(&again));
    assert!(stdout(&again).contains("2 skipped"), "{}", stdout(&again));
    let forced = mosum(&["fit", "clips", "--scale", "0.5", "-o", "out", "--force"], dir.path());
    assert_eq!(code(&forced), 0);
    assert!(stdout(&forced).contains("2 done"), "{}", stdout(&forced));
}

#[test]
fn an_interrupted_run_leaves_no_partial_files() {
    let dir = tempfile::tempdir().unwrap();
    // A 100x resample writes about 60 MB, so some of these interrupts land while it writes.
    let mut interrupted = 0;
    for delay_ms in [100u64, 300, 600, 1000, 1500, 2500] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mosum"))
            .args([
                "fit", "--demo", "--scale", "100", "--method", "resample", "-o", "big.bvh",
                "--force",
            ])
            .current_dir(dir.path())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let status = child.wait().unwrap();
        let leftovers: Vec<PathBuf> = files_in(dir.path())
            .into_iter()
            .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().contains(".tmp")))
            .collect();
        assert!(leftovers.is_empty(), "after {delay_ms} ms: {leftovers:?}");
        let out = dir.path().join("big.bvh");
        if !status.success() {
            assert_eq!(status.code(), Some(130), "after {delay_ms} ms: {status:?}");
            interrupted += 1;
        }
        if out.exists() {
            // Either this run or an earlier one finished: the file is whole.
            assert_eq!(read(&out).num_frames(), 114_000);
        }
    }
    assert!(interrupted > 0, "at least one run was interrupted");
}

#[test]
fn eval_compares_a_result_with_its_source() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    assert_eq!(
        code(&mosum(&["fit", "demo.bvh", "--scale", "0.5", "-o", "half.bvh"], dir.path())),
        0
    );
    let same = mosum(&["eval", "demo.bvh", "demo.bvh", "--json"], dir.path());
    assert_eq!(code(&same), 0, "{}", stderr(&same));
    let json: serde_json::Value = serde_json::from_slice(&same.stdout).unwrap();
    assert_eq!(json["coverage"], 1.0, "{json}");
    let half = mosum(&["eval", "demo.bvh", "half.bvh"], dir.path());
    assert_eq!(code(&half), 0, "{}", stderr(&half));
    assert!(stdout(&half).contains("coverage"), "{}", stdout(&half));
    // A summary leaves parts of the source out, and says which.
    let half_json = mosum(&["eval", "demo.bvh", "half.bvh", "--json"], dir.path());
    let half_json: serde_json::Value = serde_json::from_slice(&half_json.stdout).unwrap();
    let uncovered = half_json["uncovered"].as_array().unwrap();
    assert!(
        !uncovered.is_empty()
            && uncovered[0]["end_secs"].as_f64() > uncovered[0]["start_secs"].as_f64()
    );
    assert!(stdout(&half).contains("not found"), "{}", stdout(&half));
    std::fs::write(
        dir.path().join("other.bvh"),
        mosum_bvh::write(&read(&dir.path().join("demo.bvh"))),
    )
    .unwrap();
    let missing = mosum(&["eval", "demo.bvh", "nope.bvh"], dir.path());
    assert_eq!(code(&missing), 1);
    // A 120 fps clip is compared at 30 fps, or at its own rate with --own-rate.
    let demo = read(&dir.path().join("demo.bvh"));
    let fast = mosum_bvh::BvhFile::new(
        demo.joints().to_vec(),
        1.0 / 120.0,
        demo.num_frames(),
        (0..demo.num_frames()).flat_map(|f| demo.frame(f).to_vec()).collect(),
    )
    .unwrap();
    std::fs::write(dir.path().join("fast.bvh"), mosum_bvh::write(&fast)).unwrap();
    for (flags, rate) in [(&[][..], 30.0), (&["--own-rate"][..], 120.0)] {
        let args = [&["eval", "fast.bvh", "fast.bvh", "--json"][..], flags].concat();
        let out = mosum(&args, dir.path());
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let fps = json["comparison_fps"].as_f64().unwrap();
        assert!((fps - rate).abs() < 1e-6, "{flags:?}: {fps}");
        assert_eq!(json["coverage"], 1.0, "{flags:?}");
        assert_eq!(json["uncovered"], serde_json::json!([]), "{flags:?}");
    }
}

#[test]
fn render_draws_gifs_and_contact_sheets_and_analyze_plots() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(code(&mosum(&["demo", "-o", "demo.bvh"], dir.path())), 0);
    let sheet =
        mosum(&["render", "demo.bvh", "--demo", "-o", "sheet.png", "--columns", "4"], dir.path());
    assert_eq!(code(&sheet), 0, "{}", stderr(&sheet));
    let png = std::fs::read(dir.path().join("sheet.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let gif = mosum(&["render", "--demo", "-o", "preview.gif"], dir.path());
    assert_eq!(code(&gif), 0, "{}", stderr(&gif));
    assert_eq!(&std::fs::read(dir.path().join("preview.gif")).unwrap()[..3], b"GIF");
    let plot =
        mosum(&["analyze", "--demo", "--plot", "timeline.png", "-o", "timeline.json"], dir.path());
    assert_eq!(code(&plot), 0, "{}", stderr(&plot));
    assert_eq!(&std::fs::read(dir.path().join("timeline.png")).unwrap()[1..4], b"PNG");
    let bad = mosum(&["render", "--demo", "-o", "x.jpg"], dir.path());
    assert_eq!(code(&bad), 1);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(dir.path().join("sheet.png")).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o644, "outputs are ordinary files, not private temporaries");
    }
}

/// A nameless eight-legged crab (three joints a leg), Y up, about four times wider than tall,
/// tapping its legs in two alternating groups (each leg lifts for a third of a 1 s cycle and
/// stands still otherwise) while its body sways: 300 frames at 30 fps.
fn crab_bvh() -> String {
    let legs = 8;
    let mut text = String::from("HIERARCHY\nROOT b\n{\n  OFFSET 0 0 0\n");
    text.push_str("  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for leg in 0..legs {
        let angle = std::f64::consts::TAU * (leg as f64 + 0.5) / legs as f64;
        let (x, z) = (angle.cos(), angle.sin());
        let channels = "CHANNELS 3 Zrotation Xrotation Yrotation";
        text.push_str(&format!(
            "  JOINT s{leg}a\n  {{\n    OFFSET {:.3} 0 {:.3}\n",
            8.0 * x,
            8.0 * z
        ));
        text.push_str(&format!("    {channels}\n    JOINT s{leg}b\n    {{\n"));
        text.push_str(&format!(
            "      OFFSET {:.3} 6 {:.3}\n      {channels}\n",
            14.0 * x,
            14.0 * z
        ));
        text.push_str(&format!("      JOINT s{leg}c\n      {{\n"));
        text.push_str(&format!(
            "        OFFSET {:.3} -16 {:.3}\n        {channels}\n",
            10.0 * x,
            10.0 * z
        ));
        text.push_str("        End Site\n        {\n          OFFSET 0 -1 0\n        }\n");
        text.push_str("      }\n    }\n  }\n");
    }
    text.push_str("}\nMOTION\nFrames: 300\nFrame Time: 0.0333333\n");
    for f in 0..300 {
        let t = f as f64 / 30.0;
        let sway = 2.0 * (std::f64::consts::TAU * t / 3.0).sin();
        let mut row =
            vec![sway, 11.0, 0.0, 0.0, 0.0, 3.0 * (std::f64::consts::TAU * t / 4.0).sin()];
        for leg in 0..legs {
            let phase = (t + if leg % 2 == 0 { 0.0 } else { 0.5 }).fract();
            let lift =
                if phase < 1.0 / 3.0 { (std::f64::consts::PI * 3.0 * phase).sin() } else { 0.0 };
            row.extend([0.0, 0.0, 0.0, 0.0, -25.0 * lift, 0.0, 0.0, 25.0 * lift, 0.0]);
        }
        let line: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    text
}

#[test]
fn a_crab_stands_on_its_eight_legs_and_retimes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("crab.bvh"), crab_bvh()).unwrap();
    let out = mosum(&["info", "crab.bvh"], dir.path());
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let info = stdout(&out);
    assert!(info.contains("+Y"), "{info}");
    assert!(info.contains("8 (found by geometry)"), "{info}");
    for method in ["content", "patch"] {
        for (scale, frames) in [("0.5", 150), ("2", 600)] {
            let name = format!("crab-{method}-{scale}.bvh");
            let args = ["fit", "crab.bvh", "--scale", scale, "--method", method, "-o", &name];
            let out = mosum(&args, dir.path());
            assert_eq!(code(&out), 0, "{method} {scale}: {}", stderr(&out));
            assert_eq!(common::frames(&dir.path().join(&name)), frames, "{method} {scale}");
        }
    }
}

/// A leg of [`quadruped_bvh`] at `offset` from its parent, `indent` spaces in.
fn quadruped_leg(name: &str, offset: [f64; 3], indent: usize) -> String {
    let pad = " ".repeat(indent);
    let channels = "CHANNELS 3 Zrotation Xrotation Yrotation";
    let [x, y, z] = offset;
    let mut text = format!("{pad}JOINT {name}Upper\n{pad}{{\n{pad}  OFFSET {x} {y} {z}\n");
    text += &format!("{pad}  {channels}\n{pad}  JOINT {name}Lower\n{pad}  {{\n");
    text += &format!("{pad}    OFFSET 0 -20 0\n{pad}    {channels}\n{pad}    JOINT {name}Paw\n");
    text += &format!("{pad}    {{\n{pad}      OFFSET 0 -20 2\n{pad}      {channels}\n");
    text += &format!("{pad}      End Site\n{pad}      {{\n{pad}        OFFSET 0 -3 4\n");
    text += &format!("{pad}      }}\n{pad}    }}\n{pad}  }}\n{pad}}}\n");
    text
}

/// A four-legged animal (pelvis, tail, spine, chest, neck, head; legs of upper, lower and paw
/// named `...Paw`), Y up, walking along +Z at 50 units per second with a four-beat gait (each
/// paw swings forward for 30% of a 1 s cycle and stands otherwise): 300 frames at 30 fps.
fn quadruped_bvh() -> String {
    let channels = "CHANNELS 3 Zrotation Xrotation Yrotation";
    let mut text = String::from("HIERARCHY\nROOT Pelvis\n{\n  OFFSET 0 0 0\n");
    text += "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    text += &quadruped_leg("LeftHind", [8.0, -4.0, 0.0], 2);
    text += &quadruped_leg("RightHind", [-8.0, -4.0, 0.0], 2);
    text += &format!("  JOINT Tail\n  {{\n    OFFSET 0 2 -6\n    {channels}\n");
    text += "    End Site\n    {\n      OFFSET 0 4 -25\n    }\n  }\n";
    text += &format!("  JOINT Spine\n  {{\n    OFFSET 0 2 10\n    {channels}\n");
    text += &format!("    JOINT Chest\n    {{\n      OFFSET 0 0 30\n      {channels}\n");
    text += &quadruped_leg("LeftFore", [8.0, -4.0, 0.0], 6);
    text += &quadruped_leg("RightFore", [-8.0, -4.0, 0.0], 6);
    text += &format!("      JOINT Neck\n      {{\n        OFFSET 0 4 6\n        {channels}\n");
    text += "        JOINT Head\n        {\n          OFFSET 0 12 8\n";
    text += &format!("          {channels}\n          End Site\n          {{\n");
    text += "            OFFSET 0 0 12\n          }\n        }\n      }\n    }\n  }\n}\n";
    text += "MOTION\nFrames: 300\nFrame Time: 0.0333333\n";
    let tau = std::f64::consts::TAU;
    for f in 0..300 {
        let t = f as f64 / 30.0;
        let mut row = vec![0.0, 47.0 + 0.8 * (tau * 2.0 * t).sin(), 50.0 * t];
        row.extend([2.0 * (tau * t).sin(), 0.0, 0.0]);
        let leg = |phase: f64| {
            let p = (t + phase).fract();
            let (swing, knee) = if p < 0.3 {
                let s = p / 0.3;
                (25.0 - 50.0 * s, 30.0 * (std::f64::consts::PI * s).sin())
            } else {
                (-25.0 + 50.0 * (p - 0.3) / 0.7, 0.0)
            };
            [0.0, swing, 0.0, 0.0, -knee, 0.0, 0.0, 0.5 * knee, 0.0]
        };
        row.extend(leg(0.75)); // left hind
        row.extend(leg(0.25)); // right hind
        row.extend([0.0, 10.0 * (tau * t).sin(), 15.0 * (tau * 0.5 * t).sin()]);
        row.extend([0.0; 6]); // spine, chest
        row.extend(leg(0.0)); // left fore
        row.extend(leg(0.5)); // right fore
        row.extend([0.0; 3]); // neck
        row.extend([0.0, 5.0 * (tau * 2.0 * t).sin(), 0.0]);
        let line: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
        text += &line.join(" ");
        text.push('\n');
    }
    text
}

/// Issue 3 on a quadruped: its four paws are found by name and stand, and a walk summarized
/// and expanded keeps its feet, its root within 1.2x of the source's range (the expansion turns
/// round) and its speed, by both methods.
#[test]
fn a_walking_quadruped_retimes_on_its_own_floor() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("dog.bvh"), quadruped_bvh()).unwrap();
    let out = mosum(&["info", "dog.bvh"], dir.path());
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let info = stdout(&out);
    assert!(info.contains("4 (found by names)"), "{info}");
    for method in ["content", "patch"] {
        for (scale, frames) in [("0.5", 150), ("2", 600)] {
            let name = format!("dog-{method}-{scale}.bvh");
            let args = ["fit", "dog.bvh", "--scale", scale, "--method", method, "-o", &name];
            let out = mosum(&args, dir.path());
            assert_eq!(code(&out), 0, "{method} {scale}: {}", stderr(&out));
            assert_eq!(common::frames(&dir.path().join(&name)), frames, "{method} {scale}");
            let eval = mosum(&["eval", "dog.bvh", &name, "--json"], dir.path());
            assert_eq!(code(&eval), 0, "{}", stderr(&eval));
            let eval: serde_json::Value = serde_json::from_str(&stdout(&eval)).unwrap();
            let ratio = |what: &str| eval["physical"][what]["ratio"].as_f64().unwrap();
            let case = format!("{method} {scale}");
            assert!(ratio("drift") <= 1.2, "{case}: drift {}", ratio("drift"));
            assert!(ratio("foot_sliding") <= 1.1, "{case}: sliding {}", ratio("foot_sliding"));
            assert!(ratio("largest_jump") <= 1.0 + 1e-6, "{case}: jump {}", ratio("largest_jump"));
            let speed = ratio("joint_speed");
            assert!((0.9..=1.1).contains(&speed), "{case}: joint speed {speed}");
        }
    }
}

/// A summary too short for the demo's unique figures says which it cut, unless asked to be
/// quiet; one that holds them says nothing.
#[test]
fn fit_warns_of_unique_segments_it_could_not_play_whole() {
    let dir = tempfile::tempdir().unwrap();
    let fit = |scale: &str, quiet: bool| {
        let mut args = vec!["fit", "--demo", "--scale", scale, "-o", "out.bvh", "--force"];
        if quiet {
            args.push("--quiet");
        }
        let out = mosum(&args, dir.path());
        assert_eq!(code(&out), 0, "{}", stderr(&out));
        stderr(&out)
    };
    let short = fit("0.2", false);
    assert!(short.contains("warning: demo: ") && short.contains(" of the 3 unique segments"));
    assert!(short.contains("the result 7.60 s) not played whole: "), "{short}");
    assert!(short.contains("% of it played)"), "{short}");
    assert_eq!(fit("0.2", true), "");
    let held = fit("0.4", false);
    assert!(!held.contains("warning"), "{held}");
}
