//! Whole-process benchmark of `mosum fit`: wall time of the binary as a user runs it (start,
//! read, retime, write) and its peak resident memory (from the run's `--report`), printed as a
//! table. Run with `cargo bench -p mosum-cli`; the real clips come from the shared folder
//! (`MOSUM_TEST_DATA` or `../shared/bvh`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use mosum_bvh::{BvhFile, ReadOptions};

/// One measured configuration.
struct Case {
    label: String,
    input: PathBuf,
    args: Vec<String>,
    runs: usize,
    limit_secs: f64,
    limit_mib: f64,
    /// The input's channel values as f64, MiB: the data size peak memory compares with.
    data_mib: f64,
}

/// Size of `file`'s channel values as f64, MiB.
fn data_mib(file: &BvhFile) -> f64 {
    std::mem::size_of_val(file.values()) as f64 / (1024.0 * 1024.0)
}

fn read(path: &Path) -> Option<BvhFile> {
    let bytes = std::fs::read(path).ok()?;
    mosum_bvh::parse(&bytes, &ReadOptions::default()).ok().map(|p| p.file)
}

/// Concatenates the frames of `clips` that share the first clip's channel layout, repeating
/// them, until `frames` frames, keeping every `stride`-th frame (stride 4 turns 120 fps into 30).
fn long_clip(clips: &[BvhFile], frames: usize, stride: usize) -> Option<BvhFile> {
    let first = clips.first()?;
    let same: Vec<&BvhFile> = clips
        .iter()
        .filter(|c| {
            c.num_channels() == first.num_channels()
                && c.joints().iter().zip(first.joints()).all(|(a, b)| a.name == b.name)
        })
        .collect();
    let mut values = Vec::with_capacity(frames * first.num_channels());
    let mut count = 0;
    'outer: loop {
        for clip in &same {
            for f in (0..clip.num_frames()).step_by(stride) {
                values.extend_from_slice(clip.frame(f));
                count += 1;
                if count == frames {
                    break 'outer;
                }
            }
        }
    }
    BvhFile::new(first.joints().to_vec(), first.frame_time_secs() * stride as f64, frames, values)
        .ok()
}

fn run_case(binary: &str, case: &Case, dir: &Path) -> Option<(f64, f64, f64)> {
    let mut times = Vec::new();
    let mut peak: f64 = 0.0;
    for run in 0..case.runs {
        let out = dir.join(format!("out-{run}.bvh"));
        let report = dir.join(format!("out-{run}.json"));
        let started = Instant::now();
        let status = Command::new(binary)
            .arg("fit")
            .arg(&case.input)
            .args(&case.args)
            .arg("-o")
            .arg(&out)
            .arg("--report")
            .arg(&report)
            .arg("--force")
            .arg("--quiet")
            .status()
            .ok()?;
        let secs = started.elapsed().as_secs_f64();
        if !status.success() {
            return None;
        }
        times.push(secs);
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&report).ok()?).ok()?;
        peak = peak.max(report["peak_rss_mib"].as_f64().unwrap_or(f64::NAN));
    }
    times.sort_by(f64::total_cmp);
    Some((times[0], times[times.len() / 2], peak))
}

fn main() {
    let binary = env!("CARGO_BIN_EXE_mosum");
    let Some(data) = mosum_testdata::bvh_dir() else {
        println!("fit bench: skipped, no shared BVH folder (set MOSUM_TEST_DATA)");
        return;
    };
    let dir = match tempfile::tempdir() {
        Ok(dir) => dir,
        Err(error) => {
            println!("fit bench: cannot make a temporary folder: {error}");
            return;
        }
    };
    let daz = data.join("dance/cmu_05_20_daz.bvh");
    let daz_clips: Vec<BvhFile> = [
        "dance/cmu_05_20_daz.bvh",
        "dance/cmu_salsa_10.bvh",
        "cmu/cmu_martial_04.bvh",
        "dance/pirouette.bvh",
    ]
    .iter()
    .filter_map(|name| read(&data.join(name)))
    .collect();
    let daz_mib = daz_clips.first().map_or(0.0, data_mib);
    let mut cases = Vec::new();
    for method in ["content", "patch", "resample", "seam"] {
        for scale in ["0.5", "2"] {
            cases.push(Case {
                label: format!("cmu_05_20_daz (1096 fr, 120 fps) x{scale} {method}"),
                input: daz.clone(),
                args: vec!["--scale".into(), scale.into(), "--method".into(), method.into()],
                runs: 5,
                // The content-aware default's goal is 1 s (analysis, plan and polish); the others 0.5 s.
                limit_secs: if method == "content" { 1.0 } else { 0.5 },
                limit_mib: 300.0,
                data_mib: daz_mib,
            });
        }
    }
    // Clips planned at their own rate (at most 40 fps: no resampling to the synthesis rate),
    // near the 1,100 frames: the demo (1,140 frames, 30 fps) and the ballet (1,057
    // frames, 24 fps). The content method's goal is 1 s here too.
    let demo = dir.path().join("demo.bvh");
    let wrote_demo = Command::new(binary)
        .args(["demo", "-q", "-o"])
        .arg(&demo)
        .status()
        .is_ok_and(|status| status.success());
    let native = [
        (wrote_demo.then_some(demo), "demo (1140 fr, 30 fps)", ["0.4", "2.5"]),
        (Some(data.join("dance/ballet.bvh")), "ballet (1057 fr, 24 fps)", ["0.5", "2"]),
    ];
    for (input, name, scales) in native {
        let Some(input) = input.filter(|path| path.exists()) else { continue };
        let mib = read(&input).as_ref().map_or(0.0, data_mib);
        for scale in scales {
            cases.push(Case {
                label: format!("{name} x{scale} content"),
                input: input.clone(),
                args: vec!["--scale".into(), scale.into()],
                runs: 5,
                limit_secs: 1.0,
                limit_mib: 300.0,
                data_mib: mib,
            });
        }
    }
    for (stride, fps) in [(1, 120), (4, 30)] {
        if let Some(long) = long_clip(&daz_clips, 20_000, stride) {
            let path = dir.path().join(format!("long-{fps}.bvh"));
            if std::fs::write(&path, mosum_bvh::write(&long)).is_ok() {
                cases.push(Case {
                    label: format!("4 Daz clips concatenated (20000 fr, {fps} fps) x2 patch"),
                    input: path.clone(),
                    args: vec!["--scale".into(), "2".into(), "--method".into(), "patch".into()],
                    runs: 1,
                    limit_secs: 10.0,
                    limit_mib: 2048.0,
                    data_mib: data_mib(&long),
                });
                // The content-aware default on a long clip: its summary tables are the largest
                // that one table may hold at 120 fps (5,000 x 2,500 cells).
                cases.push(Case {
                    label: format!("4 Daz clips concatenated (20000 fr, {fps} fps) x0.5 content"),
                    input: path,
                    args: vec!["--scale".into(), "0.5".into()],
                    runs: 1,
                    limit_secs: 20.0,
                    limit_mib: 2048.0,
                    data_mib: data_mib(&long),
                });
            }
        }
    }
    // Huge inputs: 100 000 frames (a 14-minute clip at 120 fps, 55 minutes at 30 fps), read,
    // analysed and summarized content-aware; memory a small multiple of the data.
    for (stride, fps, limit_secs) in [(1, 120, 60.0), (4, 30, 240.0)] {
        if let Some(huge) = long_clip(&daz_clips, 100_000, stride) {
            let path = dir.path().join(format!("huge-{fps}.bvh"));
            if std::fs::write(&path, mosum_bvh::write(&huge)).is_ok() {
                let data = data_mib(&huge);
                cases.push(Case {
                    label: format!("4 Daz clips concatenated (100000 fr, {fps} fps) x0.5 content"),
                    input: path,
                    args: vec!["--scale".into(), "0.5".into()],
                    runs: 1,
                    limit_secs,
                    limit_mib: 8.0 * data,
                    data_mib: data,
                });
            }
        }
    }
    // `cargo bench -p mosum-cli --bench fit -- WORD` runs only the cases whose label has WORD.
    if let Some(word) = std::env::args().skip(1).find(|a| !a.starts_with('-')) {
        cases.retain(|case| case.label.contains(&word));
    }
    println!("| case | best wall s | median wall s | peak MiB | data MiB | goal |");
    println!("|---|---|---|---|---|---|");
    for case in &cases {
        match run_case(binary, case, dir.path()) {
            Some((best, median, peak)) => {
                let ok = median < case.limit_secs && peak < case.limit_mib;
                println!(
                    "| {} | {best:.3} | {median:.3} | {peak:.0} | {:.1} | < {} s, < {:.0} MiB: {} |",
                    case.label,
                    case.data_mib,
                    case.limit_secs,
                    case.limit_mib,
                    if ok { "met" } else { "MISSED" }
                );
            }
            None => println!("| {} | failed | | | | |", case.label),
        }
    }
}
