//! Test-only helper: locates the real BVH files that tests and benchmarks read in place.
//!
//! The folder is `$MOSUM_TEST_DATA` when set, else `../shared/bvh` beside the workspace root.
//! Tests that need the files call [`bvh_files`] and, when it returns `None`, print that they
//! skipped and pass.
#![warn(missing_docs)]

use std::path::{Path, PathBuf};

/// The folder that holds the shared BVH files, if it exists.
pub fn bvh_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("MOSUM_TEST_DATA") {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = workspace.join("../shared/bvh");
    dir.is_dir().then(|| dir.canonicalize().unwrap_or(dir))
}

/// Every `.bvh` file under [`bvh_dir`], sorted; `None` (after printing a skip notice to stderr)
/// when the folder cannot be found. `test` names the caller in the notice.
pub fn bvh_files(test: &str) -> Option<Vec<PathBuf>> {
    let Some(dir) = bvh_dir() else {
        #[allow(clippy::print_stderr)]
        {
            eprintln!("{test}: skipped, no shared BVH folder (set MOSUM_TEST_DATA)");
        }
        return None;
    };
    let mut files = Vec::new();
    let mut pending = vec![dir];
    while let Some(folder) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")) {
                files.push(path);
            }
        }
    }
    files.sort();
    Some(files)
}

/// One named file under [`bvh_dir`] (for example `dance/cmu_05_20_daz.bvh`), if present;
/// prints a skip notice when it is not.
pub fn bvh_file(test: &str, relative: &str) -> Option<PathBuf> {
    let path = bvh_dir()?.join(relative);
    if path.is_file() {
        Some(path)
    } else {
        #[allow(clippy::print_stderr)]
        {
            eprintln!("{test}: skipped, {relative} not found in the shared BVH folder");
        }
        None
    }
}

/// Median wall time of `repeats` runs of `run` (at least one run), for the benchmarks' tables.
pub fn median(repeats: usize, mut run: impl FnMut()) -> std::time::Duration {
    let mut times: Vec<std::time::Duration> = (0..repeats.max(1))
        .map(|_| {
            let start = std::time::Instant::now();
            run();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[times.len() / 2]
}
