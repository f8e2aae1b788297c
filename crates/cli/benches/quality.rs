//! Quality sweep: `mosum fit` (content and patch, 0.5x and 2x) on the shared real clips, each
//! result measured with `mosum eval --json`, printed as the markdown table of the README's
//! "What is measured" section. Run with `cargo bench -p mosum-cli --bench quality` (add a word
//! after `--` to run only the clips whose path has it); the clips come from the shared folder
//! (`MOSUM_TEST_DATA` or `../shared/bvh`).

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

/// `value[key]` as a number, or of `value[key].ratio` for the physical measures.
fn number(value: &serde_json::Value, key: &str) -> Option<f64> {
    let field = &value[key];
    field.as_f64().or_else(|| field["ratio"].as_f64())
}

fn cell(value: Option<f64>) -> String {
    value.map_or_else(|| "-".into(), |v| format!("{v:.2}"))
}

/// One table row: fit, eval, and the figures; `None` (with a reason) when a step failed.
fn row(binary: &str, clip: &Path, method: &str, scale: &str, dir: &Path) -> Result<String, String> {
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
    let eval = Command::new(binary)
        .args(["eval", "--json"])
        .arg(clip)
        .arg(&out)
        .output()
        .map_err(|e| e.to_string())?;
    if !eval.status.success() {
        return Err(String::from_utf8_lossy(&eval.stderr).trim().to_owned());
    }
    let report: serde_json::Value =
        serde_json::from_slice(&eval.stdout).map_err(|e| e.to_string())?;
    let distinctive = &report["distinctive"];
    let physical = &report["physical"];
    let own = if physical["own_rate"].is_null() { physical } else { &physical["own_rate"] };
    let cells = [
        cell(distinctive["intact"].as_f64()),
        cell(distinctive["mean_appearances"].as_f64()),
        cell(report["coverage"].as_f64()),
        cell(number(physical, "foot_sliding")),
        cell(number(physical, "jerk")),
        cell(number(physical, "largest_jump")),
        cell(number(physical, "joint_speed")),
        cell(number(physical, "matched_speed")),
        cell(number(physical, "drift")),
        // At the input's own rate (the comparison runs at 30 fps above 40 fps).
        cell(number(own, "joint_speed")),
        cell(number(own, "largest_jump")),
    ];
    Ok(cells.join(" | "))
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
    let word = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    println!(
        "| clip | method | length | intact | appears | coverage | sliding | jerk | jump | speed \
         | matched | drift | speed, own fps | jump, own fps |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for clip in CLIPS.iter().filter(|c| word.as_ref().is_none_or(|w| c.contains(w.as_str()))) {
        let path = data.join(clip);
        let name =
            Path::new(clip).file_stem().map_or_else(String::new, |s| s.to_string_lossy().into());
        for method in ["content", "patch"] {
            for scale in ["0.5", "2"] {
                match row(binary, &path, method, scale, dir.path()) {
                    Ok(cells) => println!("| {name} | {method} | {scale}x | {cells} |"),
                    Err(reason) => println!("| {name} | {method} | {scale}x | failed: {reason} |"),
                }
            }
        }
    }
}
