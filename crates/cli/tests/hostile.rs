//! Hostile and extreme inputs through the real `mosum` binary. The corpus is generated here, in
//! a temporary folder: malformed files must fail with exit code 1 (never 101, a panic) and a
//! message naming the file, the line and the problem, leaving no output or temporary file;
//! legal but extreme files (a joint with `CHANNELS 0`, 10 000 joints, 1 000 levels of nesting)
//! must be read, analysed and retimed. Folder runs that fail or are interrupted must leave only
//! complete outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::{code, mosum, stderr};

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn read(path: &Path) -> mosum_bvh::BvhFile {
    let bytes = std::fs::read(path).unwrap();
    mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap().file
}

/// The hierarchy of a small valid clip: Hips (6 channels) and Chest (3), lines 1..=15.
fn hierarchy() -> Vec<String> {
    [
        "HIERARCHY",
        "ROOT Hips",
        "{",
        "\tOFFSET 0 0 0",
        "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
        "\tJOINT Chest",
        "\t{",
        "\t\tOFFSET 0 10 0",
        "\t\tCHANNELS 3 Zrotation Xrotation Yrotation",
        "\t\tEnd Site",
        "\t\t{",
        "\t\t\tOFFSET 0 10 0",
        "\t\t}",
        "\t}",
        "}",
    ]
    .map(String::from)
    .to_vec()
}

/// A moving data line of `channels` values for frame `f`.
fn data_line(f: usize, channels: usize) -> String {
    (0..channels)
        .map(|c| format!("{:.4}", 10.0 * ((f as f64) * 0.1 + c as f64).sin()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// MOTION, `Frames: declared`, the frame time and `frames` data lines.
fn motion(declared: &str, frame_time: &str, frames: usize, channels: usize) -> Vec<String> {
    let mut lines = vec![
        "MOTION".to_string(),
        format!("Frames: {declared}"),
        format!("Frame Time: {frame_time}"),
    ];
    lines.extend((0..frames).map(|f| data_line(f, channels)));
    lines
}

/// The small valid clip (frames from line 19 on).
fn clip(frames: usize) -> Vec<String> {
    let mut lines = hierarchy();
    lines.extend(motion(&frames.to_string(), "0.0333333", frames, 9));
    lines
}

fn text(lines: &[String]) -> Vec<u8> {
    let mut text = lines.join("\n");
    text.push('\n');
    text.into_bytes()
}

/// A malformed file and what the error must say: the 1-based line and a phrase of the problem.
struct Bad {
    name: &'static str,
    bytes: Vec<u8>,
    line: usize,
    problem: &'static str,
}

fn malformed_corpus() -> Vec<Bad> {
    let mut corpus = Vec::new();
    let mut add = |name, bytes, line, problem| corpus.push(Bad { name, bytes, line, problem });
    add("empty.bvh", Vec::new(), 1, "empty");
    add("blank.bvh", b"\n \n\t\n".to_vec(), 1, "empty");
    // Binary garbage: a PNG signature and pseudo-random bytes.
    let mut garbage = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    garbage.extend((0..4096).map(|_| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 24) as u8
    }));
    add("garbage.bvh", garbage, 1, "UTF-8");
    // Truncated in the hierarchy: after a whole line, and in the middle of one.
    let full = text(&clip(60));
    add("cut-hierarchy.bvh", text(&clip(60)[..9]), 9, "unexpected end of file");
    let cut = full.iter().position(|&b| b == b'1').unwrap() + 1; // "OFFSET 0 1" on line 8
    add("cut-offset.bvh", full[..cut].to_vec(), 8, "expected 3 values, found 2");
    // Truncated in the motion section: before the frame time, and inside the first data line.
    add("cut-before-frame-time.bvh", text(&clip(60)[..17]), 17, "Frame Time");
    let mut first_line = clip(60)[..19].to_vec();
    first_line[18].truncate(20);
    add("cut-first-frame.bvh", text(&first_line).split_last().unwrap().1.to_vec(), 19, "values");
    // Values that are not finite numbers.
    let mut nan = clip(60);
    nan[30] = format!("{} NaN", nan[30].rsplit_once(' ').unwrap().0);
    add("nan.bvh", text(&nan), 31, "finite number");
    let mut inf = clip(60);
    inf[40] = format!("inf {}", inf[40].split_once(' ').unwrap().1);
    add("inf.bvh", text(&inf), 41, "finite number");
    let mut overflow = clip(60);
    overflow[20] = format!("1e999 {}", overflow[20].split_once(' ').unwrap().1);
    add("overflow.bvh", text(&overflow), 21, "finite number");
    let mut nan_offset = clip(60);
    nan_offset[7] = "\t\tOFFSET 0 nan 0".into();
    add("nan-offset.bvh", text(&nan_offset), 8, "finite number");
    // Frame counts that are no count at all.
    for (name, count) in [("frames-negative.bvh", "-5"), ("frames-beyond-u64.bvh", "1e30")] {
        let mut lines = hierarchy();
        lines.extend(motion(count, "0.0333333", 60, 9));
        add(name, text(&lines), 17, "whole number of frames");
    }
    // Frame times of zero and below.
    for (name, time) in [("frame-time-zero.bvh", "0"), ("frame-time-negative.bvh", "-0.0333")] {
        let mut lines = hierarchy();
        lines.extend(motion("60", time, 60, 9));
        add(name, text(&lines), 18, "positive frame time");
    }
    // A joint name that is not UTF-8 (Latin-1 "Brust" with an umlaut byte).
    let mut latin1 = text(&clip(60));
    let at = latin1.windows(5).position(|w| w == b"Chest").unwrap();
    latin1.splice(at..at + 5, b"Br\xfcst".iter().copied());
    add("latin1-name.bvh", latin1, 6, "UTF-8");
    let mut duplicate = clip(60);
    duplicate[5] = "\tJOINT Hips".into();
    add("duplicate-name.bvh", text(&duplicate), 6, "unique joint names");
    let mut channel = clip(60);
    channel[8] = "\t\tCHANNELS 3 Zrotation Wrotation Yrotation".into();
    add("unknown-channel.bvh", text(&channel), 9, "channel name");
    let mut count = clip(60);
    count[8] = "\t\tCHANNELS 4 Zrotation Xrotation Yrotation".into();
    add("channel-count.bvh", text(&count), 9, "CHANNELS declares 4");
    let mut short = clip(60);
    short[30] = data_line(11, 8);
    add("short-line.bvh", text(&short), 31, "expected 9 values, found 8");
    let mut long = clip(60);
    long[30] = data_line(11, 10);
    add("long-line.bvh", text(&long), 31, "expected 9 values, found 10");
    corpus
}

/// Runs the three commands on `name` and checks the failure and that `out` stays empty.
fn assert_rejected(dir: &Path, name: &str, line: usize, problem: &str, strict: bool) {
    let output = format!("out/{name}");
    let mut commands = vec![
        vec!["fit", name, "--scale", "0.5", "-o", output.as_str()],
        vec!["info", name],
        vec!["analyze", name],
    ];
    if strict {
        commands.iter_mut().for_each(|c| c.insert(1, "--strict"));
    }
    for args in commands {
        let run = mosum(&args, dir);
        let message = stderr(&run);
        assert_eq!(
            code(&run),
            1,
            "{args:?}: exit code {} (101 is a panic):\n{message}",
            code(&run)
        );
        assert!(message.contains(name), "{args:?}: the message names the file:\n{message}");
        let at = format!("line {line}:");
        assert!(message.contains(&at), "{args:?}: the message names {at}\n{message}");
        assert!(message.contains(problem), "{args:?}: the message says '{problem}':\n{message}");
        assert!(!message.contains("panicked"), "{args:?}:\n{message}");
        let left = files_under(&dir.join("out"));
        assert!(left.is_empty(), "{args:?}: files left in the output folder: {left:?}");
    }
}

#[test]
fn malformed_files_fail_with_the_file_line_and_problem_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    let corpus = malformed_corpus();
    for bad in &corpus {
        std::fs::write(dir.path().join(bad.name), &bad.bytes).unwrap();
    }
    for bad in &corpus {
        assert_rejected(dir.path(), bad.name, bad.line, bad.problem, false);
    }
}

#[test]
fn frame_count_mismatches_warn_with_the_line_and_never_trust_the_declared_count() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    // Frames: 10^12 with 90 data lines: the real count is used. Allocating for the declared
    // count (10^12 x 9 values) would abort the process.
    let mut huge = hierarchy();
    huge.extend(motion("1000000000000", "0.0333333", 90, 9));
    std::fs::write(dir.path().join("declared-huge.bvh"), text(&huge)).unwrap();
    // Truncated in the middle of a data line after 70 complete frames of 80 declared.
    let full = text(&clip(80));
    let line_71 =
        1 + full.iter().enumerate().filter(|&(_, &b)| b == b'\n').nth(18 + 70 - 1).unwrap().0;
    std::fs::write(dir.path().join("cut-in-data.bvh"), &full[..line_71 + 25]).unwrap();
    for (name, frames, warnings) in [
        ("declared-huge.bvh", 90, vec!["line 17:", "1000000000000", "using all 90"]),
        ("cut-in-data.bvh", 70, vec!["line 17:", "line 89:", "truncated last frame"]),
    ] {
        let output = format!("out/{name}");
        let run = mosum(&["fit", name, "--scale", "0.5", "-o", &output], dir.path());
        let message = stderr(&run);
        assert_eq!(code(&run), 0, "{name}: {message}");
        for warning in &warnings {
            assert!(message.contains(warning), "{name}: warns '{warning}':\n{message}");
        }
        assert!(message.contains(name), "{message}");
        assert_eq!(read(&dir.path().join(&output)).num_frames(), frames / 2);
        for command in ["info", "analyze"] {
            let run = mosum(&[command, name], dir.path());
            assert_eq!(code(&run), 0, "{command} {name}: {}", stderr(&run));
        }
    }
    std::fs::remove_dir_all(dir.path().join("out")).unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    // With --strict each is an error naming the line.
    assert_rejected(dir.path(), "declared-huge.bvh", 17, "declares 1000000000000 frames", true);
    assert_rejected(dir.path(), "cut-in-data.bvh", 89, "expected 9 values", true);
}

/// A skeleton of `joints` joints: a root with `fan` chains of equal depth below it, every
/// joint with 3 rotation channels (the root with 6), `frames` moving frames at 30 fps.
fn generated(chains: usize, depth: usize, frames: usize) -> (String, usize) {
    let mut out = String::from(
        "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation \
         Xrotation Yrotation\n",
    );
    let mut joints = 1;
    for chain in 0..chains {
        for level in 0..depth {
            let offset = if level == 0 { format!("{} 1 0", chain % 7) } else { "0 1 0".into() };
            out.push_str(&format!(
                "JOINT J{chain}_{level}\n{{\nOFFSET {offset}\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
            ));
            joints += 1;
        }
        out.push_str("End Site\n{\nOFFSET 0 1 0\n}\n");
        out.push_str(&"}\n".repeat(depth));
    }
    out.push_str("}\nMOTION\n");
    let channels = 6 + 3 * (joints - 1);
    out.push_str(&format!("Frames: {frames}\nFrame Time: 0.0333333\n"));
    for f in 0..frames {
        out.push_str(&data_line(f, channels));
        out.push('\n');
    }
    (out, joints)
}

#[test]
fn legal_extremes_are_read_analysed_and_retimed() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    // A joint with CHANNELS 0 between two moving ones.
    let mut zero = clip(90);
    zero.splice(
        14..14,
        ["\t\tJOINT Neck", "\t\t{", "\t\t\tOFFSET 0 5 0", "\t\t\tCHANNELS 0", "\t\t}"]
            .map(String::from),
    );
    std::fs::write(dir.path().join("channels-0.bvh"), text(&zero)).unwrap();
    let (wide, wide_joints) = generated(9999, 1, 60);
    std::fs::write(dir.path().join("joints-10000.bvh"), wide).unwrap();
    let (deep, deep_joints) = generated(1, 999, 60);
    std::fs::write(dir.path().join("depth-1000.bvh"), deep).unwrap();
    assert_eq!((wide_joints, deep_joints), (10_000, 1_000));
    for (name, joints, frames) in
        [("channels-0.bvh", 3, 90), ("joints-10000.bvh", 10_000, 60), ("depth-1000.bvh", 1_000, 60)]
    {
        for command in ["info", "analyze"] {
            let run = mosum(&[command, name], dir.path());
            assert_eq!(code(&run), 0, "{command} {name}: {}", stderr(&run));
        }
        let output = format!("out/{name}");
        let run = mosum(&["fit", name, "--scale", "0.5", "-o", &output], dir.path());
        assert_eq!(code(&run), 0, "fit {name}: {}", stderr(&run));
        let result = read(&dir.path().join(&output));
        assert_eq!(result.num_joints(), joints, "{name}");
        assert_eq!(result.num_frames(), frames / 2, "{name}");
        assert_eq!(result.joints(), read(&dir.path().join(name)).joints(), "{name}: same layout");
    }
}

#[test]
fn absurd_but_finite_values_never_panic() {
    // Each of these parses; whatever the commands make of it, they must not panic, and a
    // failure must name the file and leave no output.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("out")).unwrap();
    let mut cases: Vec<(&str, Vec<String>)> = Vec::new();
    for (name, time) in [("frame-time-tiny.bvh", "1e-300"), ("frame-time-huge.bvh", "1e300")] {
        let mut lines = hierarchy();
        lines.extend(motion("60", time, 60, 9));
        cases.push((name, lines));
    }
    let mut far = clip(60);
    far[30] = format!("1e300 {}", far[30].split_once(' ').unwrap().1);
    cases.push(("position-1e300.bvh", far));
    let mut spin = clip(60);
    spin[30] = format!("0 0 0 1e300 {}", spin[30].splitn(5, ' ').nth(4).unwrap());
    cases.push(("angle-1e300.bvh", spin));
    let mut offset = clip(60);
    offset[7] = "\t\tOFFSET 0 1e308 0".into();
    cases.push(("offset-1e308.bvh", offset));
    let mut flat = clip(60);
    for line in [3, 7, 11] {
        flat[line] = flat[line].replace("10", "0");
    }
    cases.push(("zero-bones.bvh", flat));
    cases.push(("no-frames.bvh", clip(0)));
    cases.push(("one-frame.bvh", clip(1)));
    let mut still = hierarchy();
    still.extend(motion("200", "0.0333333", 0, 9));
    still.extend((0..200).map(|_| "0 0 0 0 0 0 0 0 0".to_string()));
    cases.push(("still.bvh", still));
    let mut no_channels = vec!["HIERARCHY", "ROOT Hips", "{", "OFFSET 0 0 0", "CHANNELS 0", "}"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    no_channels.extend(motion("100", "0.0333333", 0, 0));
    no_channels.extend((0..100).map(|_| String::new()));
    cases.push(("no-channels.bvh", no_channels));
    for (name, lines) in &cases {
        std::fs::write(dir.path().join(name), text(lines)).unwrap();
    }
    for (name, _) in &cases {
        let output = format!("out/{name}");
        for args in [
            vec!["fit", name, "--scale", "0.5", "-o", output.as_str()],
            vec!["info", name],
            vec!["analyze", name],
        ] {
            let run = mosum(&args, dir.path());
            let message = stderr(&run);
            assert!(matches!(code(&run), 0 | 1), "{args:?}: exit {}:\n{message}", code(&run));
            if code(&run) == 1 {
                assert!(message.contains(name), "{args:?}: names the file:\n{message}");
            }
        }
        let written = dir.path().join(&output);
        let outputs: Vec<PathBuf> =
            cases.iter().map(|(n, _)| dir.path().join("out").join(n)).collect();
        let left: Vec<PathBuf> = files_under(&dir.path().join("out"))
            .into_iter()
            .filter(|p| !outputs.contains(p))
            .collect();
        assert!(left.is_empty(), "{name}: {left:?}");
        if written.exists() {
            let frames = read(&written).num_frames();
            assert!(frames <= 100, "{name}: {frames} frames");
        }
    }
}

#[test]
fn a_failing_folder_run_keeps_the_good_outputs_and_names_each_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(clips.join("deeper")).unwrap();
    std::fs::write(clips.join("good.bvh"), text(&clip(90))).unwrap();
    std::fs::write(clips.join("deeper/good.bvh"), text(&clip(120))).unwrap();
    let corpus = malformed_corpus();
    for bad in corpus.iter().take(6) {
        std::fs::write(clips.join("deeper").join(bad.name), &bad.bytes).unwrap();
    }
    let run = mosum(&["fit", "clips", "--scale", "0.5", "-o", "out"], dir.path());
    assert_eq!(code(&run), 1, "{}", stderr(&run));
    let table = String::from_utf8_lossy(&run.stdout).into_owned();
    for bad in corpus.iter().take(6) {
        let row = table.lines().find(|l| l.contains(bad.name)).unwrap_or_default();
        assert!(row.contains("FAILED") && row.contains(&format!("line {}", bad.line)), "{table}");
    }
    assert!(table.contains("2 done") && table.contains("6 failed"), "{table}");
    let written = files_under(&dir.path().join("out"));
    let expected = [dir.path().join("out/deeper/good.bvh"), dir.path().join("out/good.bvh")];
    assert_eq!(written, expected, "only the good files have outputs, no temporary files");
    assert_eq!(read(&expected[0]).num_frames(), 60);
    assert_eq!(read(&expected[1]).num_frames(), 45);
}

#[test]
fn an_interrupted_folder_run_leaves_only_complete_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let clips = dir.path().join("clips");
    std::fs::create_dir_all(&clips).unwrap();
    // Eight clips; each 100x resample writes about 8 MB, so interrupts land while writing.
    for i in 0..8 {
        std::fs::write(clips.join(format!("clip{i}.bvh")), text(&clip(1200))).unwrap();
    }
    let mut interrupted = 0;
    for delay_ms in [150u64, 400, 800, 1500] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mosum"))
            .args([
                "fit", "clips", "--scale", "100", "--method", "resample", "-o", "out", "--force",
            ])
            .current_dir(dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = Command::new("kill").args(["-INT", &child.id().to_string()]).status();
        let status = child.wait().unwrap();
        if !status.success() {
            assert_eq!(status.code(), Some(130), "after {delay_ms} ms: {status:?}");
            interrupted += 1;
        }
        let out = dir.path().join("out");
        let written = if out.exists() { files_under(&out) } else { Vec::new() };
        for path in &written {
            let name = path.file_name().unwrap().to_string_lossy();
            assert!(!name.contains(".tmp"), "after {delay_ms} ms: temporary file {name} left");
            assert_eq!(read(path).num_frames(), 120_000, "after {delay_ms} ms: {name} is whole");
        }
    }
    assert!(interrupted > 0, "at least one run was interrupted");
}
