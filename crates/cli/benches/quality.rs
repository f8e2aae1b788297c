//! Quality sweep: `mosum fit` (content and patch, 0.5x and 2x) on the shared real clips, each
//! result measured with `mosum eval --json`, printed as the markdown table of the README's
//! "What is measured" section. Run with `cargo bench -p mosum-cli --bench quality` (add a word
//! after `--` to run only the clips whose path has it); the clips come from the shared folder
//! (`MOSUM_TEST_DATA` or `../shared/bvh`).
//!
//! `-- --short` runs the same on [`SHORT`] pieces of 4-12 s cut from the clips (the clips that
//! issue 3 is checked on may be a few seconds long, where a plan has few cut points) and ends
//! with the figures that miss issue 3's bounds: foot sliding above 1.1x, drift above 1.2x, a
//! jump above the source's largest at the input's rate (with and without the step out of a
//! leading T-pose frame: the table's jump columns are without), joint speed outside 0.9-1.1x at either
//! rate; a content summary's speed miss says whether any summary that keeps every distinctive
//! window whole could play at the source's speed ([`summary_bound`]). Clips above 40 fps are
//! measured at their own rate too (`mosum eval --own-rate`: the last three columns), and the
//! issue 4 checks each content result misses at either rate are listed last
//! ([`content_misses`]). The *replays* column is the result's share of 1 s windows that nearly
//! copy the one 0.5-2 s before them (`mosum eval`'s *quick replays*: short loops replayed; no
//! bound, and the source's own share, a walk's cycles, is in the eval).

use std::path::Path;
use std::process::Command;

/// The clips of the README table.
const CLIPS: [&str; 11] = [
    "cmu/002_05.bvh",
    "cmu/01_01.bvh",
    "dance/ballet.bvh",
    "dance/cmu_05_20_daz.bvh",
    "cmu/cmu_12_01_walk.bvh",
    "cmu/cmu_martial_04.bvh",
    "dance/cmu_salsa_10.bvh",
    "dance/dancing41-1.bvh",
    "dance/pirouette.bvh",
    "formats/Brekel_03_11_2016_15_47_42_body1.bvh",
    "formats/test_freebvh.bvh",
];

/// Pieces for `--short`: clip, first and last second.
const SHORT: [(&str, f64, f64); 27] = [
    ("cmu/01_01.bvh", 0.0, 11.0),
    ("cmu/01_01.bvh", 11.0, 22.0),
    ("cmu/01_03.bvh", 0.0, 12.0),
    ("cmu/01_03.bvh", 12.0, 24.0),
    ("cmu/01_03.bvh", 24.0, 36.0),
    ("cmu/002_05.bvh", 0.0, 7.0),
    ("cmu/002_05.bvh", 7.0, 15.0),
    ("cmu/cmu_martial_04.bvh", 0.0, 5.0),
    ("cmu/cmu_martial_04.bvh", 5.0, 10.0),
    ("dance/ballet.bvh", 0.0, 12.0),
    ("dance/ballet.bvh", 12.0, 24.0),
    ("dance/ballet.bvh", 24.0, 36.0),
    ("dance/cmu_05_20_daz.bvh", 0.0, 5.0),
    ("dance/cmu_05_20_daz.bvh", 4.0, 9.0),
    ("dance/cmu_salsa_10.bvh", 0.0, 5.0),
    ("dance/cmu_salsa_10.bvh", 5.0, 10.0),
    ("dance/dancing41-1.bvh", 0.0, 11.0),
    ("dance/dancing41-1.bvh", 11.0, 22.0),
    ("dance/pirouette.bvh", 0.0, 5.0),
    ("formats/A_test.bvh", 0.0, 11.0),
    ("formats/A_test.bvh", 11.0, 22.0),
    ("formats/A_test.bvh", 22.0, 32.0),
    ("formats/Boxing_Toes.bvh", 0.0, 10.0),
    ("formats/Boxing_Toes.bvh", 10.0, 20.0),
    ("formats/Boxing_Toes.bvh", 20.0, 30.0),
    ("formats/test_mocapbank.bvh", 0.0, 8.0),
    ("formats/test_mocapbank.bvh", 7.0, 15.0),
];

/// Writes seconds `from..to` of the clip at `path` (the frames it has) to `out`.
fn cut(path: &Path, from: f64, to: f64, out: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let file = mosum_bvh::parse(&bytes, &Default::default()).map_err(|e| e.to_string())?.file;
    let frame =
        |secs: f64| ((secs / file.frame_time_secs()).round() as usize).min(file.num_frames());
    let frames = frame(from)..frame(to);
    let values: Vec<f64> = frames.clone().flat_map(|f| file.frame(f).to_vec()).collect();
    let piece = mosum_bvh::BvhFile::new(
        file.joints().to_vec(),
        file.frame_time_secs(),
        frames.len(),
        values,
    )
    .map_err(|e| e.to_string())?;
    std::fs::write(out, mosum_bvh::write(&piece)).map_err(|e| e.to_string())
}

/// The issue 3 bounds that the figures of one result miss, as words.
fn misses(physical: &serde_json::Value, own: &serde_json::Value) -> Vec<String> {
    let mut missed = Vec::new();
    let mut check = |what: &str, value: Option<f64>, ok: &dyn Fn(f64) -> bool| {
        if let Some(v) = value.filter(|v| !ok(*v)) {
            missed.push(format!("{what} {v:.2}"));
        }
    };
    check("sliding", number(physical, "foot_sliding"), &|v| v <= 1.1);
    check("drift", number(physical, "drift"), &|v| v <= 1.2);
    check("jump", number(own, "largest_jump"), &|v| v <= 1.0 + 1e-3);
    check("jump after pose", number(own, "motion_jump"), &|v| v <= 1.0 + 1e-3);
    let speed = |v: f64| (0.9..=1.1).contains(&v);
    check("speed", number(physical, "joint_speed"), &speed);
    check("speed at own fps", number(own, "joint_speed"), &speed);
    // On a clip that starts with a T-pose and its settle, the same without their steps: a
    // result that leaves them out measures slower than it plays.
    let lead_in = |m: &serde_json::Value| {
        number(m, "motion_speed").filter(|v| Some(*v) != number(m, "joint_speed"))
    };
    if missed.iter().any(|m| m.starts_with("speed")) {
        let (at_30, at_own) = (lead_in(physical), lead_in(own));
        if at_30.is_some() || at_own.is_some() {
            let said = |v: Option<f64>| v.map_or_else(|| "-".into(), |v| format!("{v:.2}"));
            let ok = at_30.is_none_or(speed) && at_own.is_none_or(speed);
            let verdict = if ok { "within" } else { "still off" };
            missed.push(format!(
                "(after the T-pose lead-in: {verdict}, {} and {} at own fps)",
                said(at_30),
                said(at_own)
            ));
        }
    }
    missed
}

/// `value[key]` as a number, or of `value[key].ratio` for the physical measures.
fn number(value: &serde_json::Value, key: &str) -> Option<f64> {
    let field = &value[key];
    field.as_f64().or_else(|| field["ratio"].as_f64())
}

fn cell(value: Option<f64>) -> String {
    value.map_or_else(|| "-".into(), |v| format!("{v:.2}"))
}

/// Per-frame joint speeds, the frames inside distinctive windows, the windows (frames) and the
/// rate (frames per second) they are at.
type Profile = (Vec<f64>, Vec<bool>, Vec<std::ops::Range<usize>>, f64);

/// A clip's frame-to-frame joint speeds (world units per frame, averaged over the joints) and
/// which frames its distinctive windows cover, at the metrics' rate (30 fps above 40), with
/// the windows as frame ranges; `None` where the clip does not load.
fn profile(clip: &Path) -> Option<Profile> {
    let bytes = std::fs::read(clip).ok()?;
    let motion = mosum_bvh::parse(&bytes, &Default::default()).ok()?.file.to_motion().ok()?;
    let metrics = mosum_metrics::MetricsConfig::default();
    let rate = metrics.rate_for(motion.fps());
    let motion = if rate < motion.fps() {
        mosum_motion::resample::resample_to_frame_time(&motion, 1.0 / rate).ok()?
    } else {
        motion
    };
    let windows = mosum_analysis::distinctive_windows(&motion, &metrics.distinctive()).ok()?;
    let n = motion.num_frames();
    if n < 2 {
        return None;
    }
    let world = mosum_motion::world_positions_all(&motion);
    let joints = motion.num_joints().max(1);
    let speed: Vec<f64> = (0..n)
        .map(|f| {
            let (a, b) = if f + 1 < n { (f, f + 1) } else { (f - 1, f) };
            let step = |j: usize| (world[b * joints + j] - world[a * joints + j]).length();
            (0..joints).map(step).sum::<f64>() / joints as f64
        })
        .collect();
    let ranges: Vec<_> = windows.iter().map(|w| w.start_frame.min(n)..w.end_frame.min(n)).collect();
    let mut in_window = vec![false; n];
    for w in &ranges {
        in_window[w.clone()].fill(true);
    }
    Some((speed, in_window, ranges, motion.fps()))
}

/// What a 0.5x summary that keeps every distinctive window whole can play at, as words: the
/// windows' frames (at the metrics' rate, 30 fps above 40) against the target, and the mean
/// joint speed (over the clip's, frame-to-frame steps averaged over the joints) of the windows
/// filled with the calmest or the liveliest of the other frames: when 1 lies outside that
/// range (or the windows alone exceed the target), the miss is structural. About: the plan
/// also needs cut points and blends.
fn summary_bound(clip: &Path) -> String {
    let Some((speed, in_window, _, _)) = profile(clip) else { return String::new() };
    let n = speed.len();
    let mean = speed.iter().sum::<f64>() / n as f64;
    let kept: f64 = (0..n).filter(|&f| in_window[f]).map(|f| speed[f]).sum();
    let count = in_window.iter().filter(|&&w| w).count();
    let target = n / 2;
    if count >= target || mean <= 0.0 {
        return format!(" (structural: the windows alone are {count} of the {target} frames)");
    }
    let mut rest: Vec<f64> = (0..n).filter(|&f| !in_window[f]).map(|f| speed[f]).collect();
    rest.sort_by(f64::total_cmp);
    let fill = target - count;
    let ratio = |sum: f64| (kept + sum) / target as f64 / mean;
    let (calm, lively) =
        (ratio(rest[..fill].iter().sum()), ratio(rest[rest.len() - fill..].iter().sum()));
    let verdict = if (calm..=lively).contains(&1.0) { "reachable" } else { "structural" };
    format!(
        " ({verdict}: windows {count} of {target} frames, speed with the calmest to the \
         liveliest fill {calm:.2}-{lively:.2})"
    )
}

/// Shortest replayed stretch the bound of [`expansion_bound`] counts, seconds (the plan's
/// default `min_run_secs`).
const SHORTEST_LOOP_SECS: f64 = 0.5;

/// What a 2x expansion that plays the clip once and fills the other half by replaying one
/// stretch of at least [`SHORTEST_LOOP_SECS`] can play at, as words: the speed range (over the
/// clip's) with the calmest to the liveliest such stretch, first among stretches outside the
/// distinctive windows, then among stretches that hold no window whole (which replays parts
/// of windows but no window). When 1 lies outside a range, the miss is structural for that
/// rule.
fn expansion_bound(clip: &Path) -> String {
    let Some((speed, in_window, windows, fps)) = profile(clip) else { return String::new() };
    let n = speed.len();
    let mean = speed.iter().sum::<f64>() / n as f64;
    let shortest = ((SHORTEST_LOOP_SECS * fps).round() as usize).max(2);
    let prefix: Vec<f64> = std::iter::once(0.0)
        .chain(speed.iter().scan(0.0, |sum, s| {
            *sum += s;
            Some(*sum)
        }))
        .collect();
    // The calmest and liveliest mean over stretches a..b, b in a + shortest..=last(a).
    let range_with = |last: &dyn Fn(usize) -> usize| -> Option<(f64, f64)> {
        let mut found: Option<(f64, f64)> = None;
        for a in 0..n {
            for b in a + shortest..=last(a).min(n) {
                let m = (prefix[b] - prefix[a]) / (b - a) as f64;
                found = Some(found.map_or((m, m), |(lo, hi)| (lo.min(m), hi.max(m))));
            }
        }
        found
    };
    // Outside the windows: up to the next window frame.
    let mut next_window = vec![n; n + 1];
    for f in (0..n).rev() {
        next_window[f] = if in_window[f] { f } else { next_window[f + 1] };
    }
    let outside = range_with(&|a| next_window[a]);
    // No window whole: before the end of every window that starts at a or later.
    let partial = range_with(&|a| {
        windows.iter().filter(|w| w.start >= a).map(|w| w.end - 1).min().unwrap_or(n)
    });
    let words = |rule: &str, found: Option<(f64, f64)>| match found {
        None => format!("{rule}: no stretch"),
        Some((lo, hi)) => {
            let ratio = |m: f64| (1.0 + m / mean) / 2.0;
            let (lo, hi) = (ratio(lo), ratio(hi));
            let verdict = if (lo..=hi).contains(&1.0) { "reachable" } else { "structural" };
            format!("{rule} {verdict} {lo:.2}-{hi:.2}")
        }
    };
    if mean <= 0.0 {
        return String::new();
    }
    format!(
        " (one replayed stretch: {}; {})",
        words("outside the windows", outside),
        words("no window whole", partial)
    )
}

/// How many times its source's largest turn a joint may turn in one frame before the bench
/// lists it (twice the clean-up's evening margin,
/// `mosum_synth::cleanup::measure::EVEN_TURN_MARGIN`; no issue bound).
const TURN_LISTED: f64 = 3.0;

/// One result's figures.
struct Row {
    /// The table cells after the clip, method and length, joined.
    cells: String,
    /// The issue 3 bounds missed, as words.
    misses: Vec<String>,
    /// The issue 4 checks missed (content results), as words.
    content: Vec<String>,
    /// The fastest joint turn, as words, where it is above [`TURN_LISTED`] at either rate.
    turn: Option<String>,
}

/// One table row: fit, eval, and the figures, with the bounds they miss; `Err` (with a reason)
/// when a step failed.
fn row(binary: &str, clip: &Path, method: &str, scale: &str, dir: &Path) -> Result<Row, String> {
    let out = dir.join(format!("{method}-{scale}.bvh"));
    let fit = Command::new(binary)
        .args(["fit", "--quiet", "--force", "--method", method, "--scale", scale, "-o"])
        .arg(&out)
        .arg(clip)
        .output()
        .map_err(|e| e.to_string())?;
    if !fit.status.success() {
        return Err(String::from_utf8_lossy(&fit.stderr).trim().to_owned());
    }
    let report = eval(binary, clip, &out, false)?;
    // At the input's own rate too, where a check at the file's rate matches its windows.
    let resampled = report["comparison_fps"] != report["source"]["fps"];
    let own_report = if resampled { eval(binary, clip, &out, true)? } else { report.clone() };
    let distinctive = &report["distinctive"];
    let physical = &report["physical"];
    let own = if physical["own_rate"].is_null() { physical } else { &physical["own_rate"] };
    let cells = [
        cell(distinctive["intact"].as_f64()),
        cell(distinctive["mean_appearances"].as_f64()),
        cell(report["coverage"].as_f64()),
        cell(number(physical, "foot_sliding")),
        cell(number(physical, "jerk")),
        cell(number(physical, "motion_jump")),
        cell(number(physical, "joint_speed")),
        cell(number(physical, "matched_speed")),
        cell(number(physical, "drift")),
        cell(number(physical, "fastest_turn")),
        cell(report["quick_replays"]["result"].as_f64()),
        // At the input's own rate (the comparison runs at 30 fps above 40 fps).
        cell(number(own, "joint_speed")),
        cell(number(own, "motion_jump")),
        cell(number(own, "fastest_turn")),
        cell(own_report["distinctive"]["intact"].as_f64()),
        cell(own_report["distinctive"]["mean_appearances"].as_f64()),
        cell(own_report["coverage"].as_f64()),
    ];
    let own_checked = resampled.then_some(&own_report);
    let content = (method == "content").then(|| content_misses(scale, &report, own_checked));
    Ok(Row {
        cells: cells.join(" | "),
        misses: misses(physical, own),
        content: content.unwrap_or_default(),
        turn: turn_words(physical, own),
    })
}

/// The fastest joint turn at the metrics' rate and at the input's own, where either is above
/// [`TURN_LISTED`] times the source's.
fn turn_words(physical: &serde_json::Value, own: &serde_json::Value) -> Option<String> {
    let words = |m: &serde_json::Value| {
        let turn = &m["fastest_turn"];
        let ratio = turn["ratio"].as_f64()?;
        let joint = turn["joint"].as_str().unwrap_or("?");
        let at = turn["at_secs"].as_f64().map_or_else(String::new, |at| format!(" at {at:.2} s"));
        Some((ratio, format!("{ratio:.2}x ({joint}{at})")))
    };
    let (at_30, at_own) = (words(physical)?, words(own)?);
    (at_30.0 > TURN_LISTED || at_own.0 > TURN_LISTED)
        .then(|| format!("{}, {} at own fps", at_30.1, at_own.1))
}

/// `mosum eval --json` (with `--own-rate` when `own_rate`) of `result` against `clip`.
fn eval(
    binary: &str,
    clip: &Path,
    result: &Path,
    own_rate: bool,
) -> Result<serde_json::Value, String> {
    let mut command = Command::new(binary);
    command.args(["eval", "--json"]).arg(clip).arg(result);
    if own_rate {
        command.arg("--own-rate");
    }
    let eval = command.output().map_err(|e| e.to_string())?;
    if !eval.status.success() {
        return Err(String::from_utf8_lossy(&eval.stderr).trim().to_owned());
    }
    serde_json::from_slice(&eval.stdout).map_err(|e| e.to_string())
}

/// The issue 4 checks that a content result misses, at the metrics' rate and at the input's
/// own (`own`, for clips compared at another), as words: at 0.5x at least 95% of the
/// distinctive windows intact; at 2x every window found and the distinctive ones about once
/// (mean appearances 0.95-1.1; a miss names the source's own count, and is structural when
/// that count is above the band too and the result's no higher).
fn content_misses(
    scale: &str,
    report: &serde_json::Value,
    own: Option<&serde_json::Value>,
) -> Vec<String> {
    let mut missed = Vec::new();
    let rates = std::iter::once(("", report)).chain(own.map(|own| (" at own fps", own)));
    for (rate, r) in rates {
        let intact = r["distinctive"]["intact"].as_f64().unwrap_or(1.0);
        let appears = r["distinctive"]["mean_appearances"].as_f64().unwrap_or(1.0);
        let coverage = r["coverage"].as_f64().unwrap_or(1.0);
        if scale == "0.5" && intact < 0.95 {
            missed.push(format!("intact{rate} {intact:.2}"));
        }
        if scale == "2" && coverage < 1.0 {
            missed.push(format!("coverage{rate} {coverage:.3}"));
        }
        if scale == "2" && !(0.95..=1.1).contains(&appears) {
            // A source that repeats its distinctive windows within the intact threshold shows
            // them more than once in itself: above the band, a faithful copy would miss too.
            let own = r["distinctive"]["source_mean_appearances"].as_f64().unwrap_or(1.0);
            let why = if own > 1.1 && appears <= own { "structural: " } else { "" };
            missed.push(format!("appears{rate} {appears:.2} ({why}the source itself {own:.2})"));
        }
    }
    missed
}

fn main() {
    let binary = env!("CARGO_BIN_EXE_mosum");
    let Some(data) = mosum_testdata::bvh_dir() else {
        println!("quality bench: skipped, no shared BVH folder (set MOSUM_TEST_DATA)");
        return;
    };
    let dir = match tempfile::tempdir() {
        Ok(dir) => dir,
        Err(error) => {
            println!("quality bench: cannot make a temporary folder: {error}");
            return;
        }
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let word = args.iter().find(|a| !a.starts_with('-'));
    let short = args.iter().any(|a| a == "--short");
    let chosen = |clip: &str| word.is_none_or(|w| clip.contains(w.as_str()));
    let clips: Vec<(std::path::PathBuf, String)> = if short {
        let mut pieces = Vec::new();
        for (clip, from, to) in SHORT.iter().filter(|(c, _, _)| chosen(c)) {
            let stem = Path::new(clip)
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into());
            let name = format!("{stem} {from}-{to} s");
            let out = dir.path().join(format!("{stem}-{from}.bvh"));
            match cut(&data.join(clip), *from, *to, &out) {
                Ok(()) => pieces.push((out, name)),
                Err(reason) => println!("{name}: cannot cut: {reason}"),
            }
        }
        pieces
    } else {
        let stem = |clip: &str| {
            Path::new(clip).file_stem().map_or_else(String::new, |s| s.to_string_lossy().into())
        };
        CLIPS.iter().filter(|c| chosen(c)).map(|c| (data.join(c), stem(c))).collect()
    };
    println!(
        "| clip | method | length | intact | appears | coverage | sliding | jerk | jump | speed \
         | matched | drift | turn | replays | speed, own fps | jump, own fps | turn, own fps | intact, own fps \
         | appears, own fps | coverage, own fps |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut results, mut missed) = (0, Vec::new());
    let (mut content_results, mut content_missed) = (0, Vec::new());
    let mut turns = Vec::new();
    for (path, name) in &clips {
        for method in ["content", "patch"] {
            for scale in ["0.5", "2"] {
                match row(binary, path, method, scale, dir.path()) {
                    Ok(Row { cells, misses, content, turn }) => {
                        println!("| {name} | {method} | {scale}x | {cells} |");
                        if let Some(turn) = turn {
                            turns.push(format!("{name} {method} {scale}x: {turn}"));
                        }
                        results += 1;
                        content_results += usize::from(method == "content");
                        if !content.is_empty() {
                            let mut line = format!("{name} {scale}x: {}", content.join(", "));
                            if scale == "0.5" {
                                line += &summary_bound(path);
                            }
                            content_missed.push(line);
                        }
                        if !misses.is_empty() {
                            let mut line =
                                format!("{name} {method} {scale}x: {}", misses.join(", "));
                            let speed_missed = misses.iter().any(|m| m.starts_with("speed"));
                            if method == "content" && speed_missed {
                                line += &if scale == "0.5" {
                                    summary_bound(path)
                                } else {
                                    expansion_bound(path)
                                };
                            }
                            missed.push(line);
                        }
                    }
                    Err(reason) => println!("| {name} | {method} | {scale}x | failed: {reason} |"),
                }
            }
        }
    }
    let lead_in_only = missed.iter().filter(|m| m.contains("lead-in: within")).count();
    println!(
        "\nissue 3 bounds missed by {} of {results} results ({lead_in_only} of them within once \
         the steps of a leading T-pose and its settle are left out of the speed):",
        missed.len()
    );
    for line in &missed {
        println!("- {line}");
    }
    println!(
        "\nissue 4 checks missed by {} of {content_results} content results:",
        content_missed.len()
    );
    for line in &content_missed {
        println!("- {line}");
    }
    println!(
        "\njoints turned faster than {TURN_LISTED}x their source's largest turn in one frame \
         (no issue bound; twice the clean-up's evening margin) in {} of {results} results:",
        turns.len()
    );
    for line in &turns {
        println!("- {line}");
    }
}
