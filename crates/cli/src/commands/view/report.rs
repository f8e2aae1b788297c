//! Reading the JSON that `mosum fit --report` writes, for the source time of every result frame
//! (`runs[].source_times`), and matching its runs to the results on the command line.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde_json::Value;

/// One run of a fit report: the file it wrote and where each of its frames came from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ReportRun {
    /// The output path as the report gives it.
    pub(crate) output: PathBuf,
    /// The (fractional) source frame of every output frame.
    pub(crate) source_times: Vec<f64>,
}

/// The parts of a fit report the viewer uses.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FitReport {
    /// The input as the report names it (a path, or `demo`).
    pub(crate) input: Option<String>,
    pub(crate) runs: Vec<ReportRun>,
}

/// Parses a fit report; `path` names it in errors.
pub(crate) fn parse(bytes: &[u8], path: &Path) -> Result<FitReport> {
    let value: Value = serde_json::from_slice(bytes).with_context(|| {
        format!("{}: not JSON (expected the report of `mosum fit`)", path.display())
    })?;
    if value.get("files").is_some() && value.get("runs").is_none() {
        bail!(
            "{}: is the report of a folder; give the report of a single `mosum fit --report`",
            path.display()
        );
    }
    let Some(runs) = value.get("runs").and_then(Value::as_array) else {
        bail!("{}: not a `mosum fit --report` file (it has no \"runs\" list)", path.display());
    };
    let mut parsed = Vec::with_capacity(runs.len());
    for (index, run) in runs.iter().enumerate() {
        let output = run.get("output").and_then(Value::as_str).with_context(|| {
            format!("{}: run {} has no \"output\" path", path.display(), index + 1)
        })?;
        let times = run.get("source_times").and_then(Value::as_array).with_context(|| {
            format!("{}: run {} has no \"source_times\" list", path.display(), index + 1)
        })?;
        let source_times = times
            .iter()
            .map(|t| t.as_f64().filter(|t| t.is_finite() && *t >= 0.0))
            .collect::<Option<Vec<f64>>>()
            .with_context(|| {
                format!(
                    "{}: run {}: \"source_times\" must hold non-negative numbers",
                    path.display(),
                    index + 1
                )
            })?;
        parsed.push(ReportRun { output: PathBuf::from(output), source_times });
    }
    let input = value.get("input").and_then(Value::as_str).map(str::to_string);
    Ok(FitReport { input, runs: parsed })
}

/// The file name of a path, for loose matching.
fn file_name(path: &Path) -> Option<&std::ffi::OsStr> {
    path.file_name()
}

/// The absolute, symlink-resolved path when it exists.
fn canonical(path: &Path) -> Option<PathBuf> {
    path.canonicalize().ok()
}

/// Which run of `report` (read from `report_path`) made `result`: the run whose output is the
/// same file (relative to the working folder or to the report's folder), else the only run
/// with the same file name, else the only run when there is one result and one run.
pub(crate) fn match_run<'a>(
    report: &'a FitReport,
    report_path: &Path,
    result: &Path,
    num_results: usize,
) -> Option<&'a ReportRun> {
    let target = canonical(result);
    let report_dir = report_path.parent().unwrap_or(Path::new(""));
    if let Some(target) = &target {
        let same = report.runs.iter().find(|run| {
            canonical(&run.output).as_ref() == Some(target)
                || canonical(&report_dir.join(&run.output)).as_ref() == Some(target)
        });
        if same.is_some() {
            return same;
        }
    }
    let named: Vec<&ReportRun> = report
        .runs
        .iter()
        .filter(|run| {
            file_name(&run.output).is_some() && file_name(&run.output) == file_name(result)
        })
        .collect();
    if named.len() == 1 {
        return Some(named[0]);
    }
    (num_results == 1 && report.runs.len() == 1).then(|| &report.runs[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(outputs: &[&str]) -> FitReport {
        let runs: Vec<Value> = outputs
            .iter()
            .map(|o| serde_json::json!({"output": o, "source_times": [0.0, 1.5, 3.0]}))
            .collect();
        let text = serde_json::json!({"input": "in.bvh", "runs": runs}).to_string();
        parse(text.as_bytes(), Path::new("r.json")).unwrap()
    }

    #[test]
    fn parses_runs_and_refuses_other_files() {
        let r = report(&["out.bvh"]);
        assert_eq!(r.input.as_deref(), Some("in.bvh"));
        assert_eq!(r.runs[0].source_times, vec![0.0, 1.5, 3.0]);
        let error = parse(b"{\"files\": []}", Path::new("b.json")).unwrap_err();
        assert!(format!("{error:#}").contains("report of a folder"), "{error:#}");
        let error = parse(b"[1, 2]", Path::new("x.json")).unwrap_err();
        assert!(format!("{error:#}").contains("x.json: not a `mosum fit --report`"), "{error:#}");
        let error = parse(b"not json", Path::new("y.json")).unwrap_err();
        assert!(format!("{error:#}").contains("y.json: not JSON"), "{error:#}");
        let bad = br#"{"runs": [{"output": "a.bvh", "source_times": [1, -2]}]}"#;
        assert!(parse(bad, Path::new("z.json")).is_err());
    }

    #[test]
    fn matches_runs_by_path_then_name_then_the_only_one() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("var-1.bvh");
        let b = dir.path().join("var-2.bvh");
        std::fs::write(&a, "x").unwrap();
        std::fs::write(&b, "x").unwrap();
        let r = report(&[a.to_str().unwrap(), "elsewhere/var-2.bvh"]);
        let report_path = dir.path().join("r.json");
        assert_eq!(match_run(&r, &report_path, &a, 2).unwrap().output, a);
        assert_eq!(
            match_run(&r, &report_path, &b, 2).unwrap().output,
            PathBuf::from("elsewhere/var-2.bvh")
        );
        let other = dir.path().join("other.bvh");
        assert!(match_run(&r, &report_path, &other, 2).is_none());
        let single = report(&["renamed.bvh"]);
        assert!(match_run(&single, &report_path, &other, 1).is_some());
        assert!(match_run(&single, &report_path, &other, 2).is_none());
    }
}
