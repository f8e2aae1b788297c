//! What the end-to-end tests share: running the real `mosum` binary and reading what it wrote.
// Each test binary uses its own subset of these.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `mosum ARGS` in `dir` and waits for it.
pub(crate) fn mosum(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mosum"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mosum binary runs")
}

/// The exit code, -1 when killed by a signal.
pub(crate) fn code(output: &Output) -> i32 {
    output.status.code().unwrap_or(-1)
}

/// Standard error as text.
pub(crate) fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Standard output as text.
pub(crate) fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Number of frames of a BVH file, read with our own parser.
pub(crate) fn frames(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap().file.num_frames()
}
