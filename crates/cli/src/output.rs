//! Safe output files: never the input, never an existing file without `--force`, always written
//! to a temporary file beside the target and renamed into place, so a failure leaves nothing
//! half-written.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, bail};

/// Temporary files being written right now; removed by the interrupt handler.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// On Ctrl-C (or SIGTERM), removes the temporary files being written and exits with 130, so an
/// interrupted run leaves no partial output: finished outputs are complete, the rest absent.
pub(crate) fn install_interrupt_handler() {
    let result = ctrlc::set_handler(|| {
        // The list stays locked until the exit: a worker creates and registers its temporary
        // file under this lock, so none is created after the files are removed.
        let pending = pending();
        for path in pending.iter() {
            let _ = std::fs::remove_file(path);
        }
        eprintln!("interrupted; no partial output was left");
        std::process::exit(130);
    });
    if let Err(error) = result {
        eprintln!("warning: cannot watch for Ctrl-C: {error}");
    }
}

/// An output path that passed the checks of [`OutputPlan::check`].
#[derive(Debug)]
pub(crate) struct OutputPlan {
    path: PathBuf,
}

/// The absolute, symlink-resolved form of `path`, or of its parent joined with its file name
/// when the file does not exist yet.
fn resolved(path: &Path) -> Option<PathBuf> {
    if let Ok(full) = path.canonicalize() {
        return Some(full);
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(parent.join(path.file_name()?))
}

impl OutputPlan {
    /// Checks that `path` may be written: it is none of `inputs`, it is not a folder, its folder
    /// exists, and it does not exist unless `force`.
    pub(crate) fn check(path: &Path, inputs: &[&Path], force: bool) -> Result<OutputPlan> {
        let target = resolved(path);
        for input in inputs {
            if let (Some(a), Some(b)) = (&target, resolved(input))
                && *a == b
            {
                bail!("{}: refusing to overwrite the input; choose another output", path.display());
            }
        }
        if path.is_dir() {
            bail!("{}: is a folder; give a file name", path.display());
        }
        if let Some(parent) = path.parent()
            && !parent.as_os_str().is_empty()
            && !parent.is_dir()
        {
            bail!("{}: folder {} does not exist", path.display(), parent.display());
        }
        if path.exists() && !force {
            bail!("{}: already exists; use --force to replace it", path.display());
        }
        Ok(OutputPlan { path: path.to_path_buf() })
    }

    /// The checked path.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Writes `bytes` to a temporary file in the same folder, flushes it to disk and renames it
    /// onto the path.
    pub(crate) fn write(&self, bytes: &[u8]) -> Result<()> {
        let folder = match self.path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        // Created and registered under the lock of the pending list, so that an interrupt
        // between the two cannot leave the file behind (seen under load in the interrupted
        // folder run test).
        let (mut file, temporary) = {
            let mut pending = pending();
            let file = tempfile::Builder::new()
                .prefix(".mosum-")
                .suffix(".tmp")
                .tempfile_in(&folder)
                .with_context(|| format!("{}: cannot create a temporary file", folder.display()))?;
            let temporary = file.path().to_path_buf();
            pending.push(temporary.clone());
            (file, temporary)
        };
        let written = file
            .write_all(bytes)
            .and_then(|()| {
                // Temporary files are created private (0600); an output is an ordinary file.
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    file.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
                }
                file.as_file().sync_all()
            })
            .with_context(|| format!("{}: write failed", self.path.display()));
        let result = written.and_then(|()| {
            file.persist(&self.path).map(|_| ()).map_err(|e| e.error).with_context(|| {
                format!("{}: cannot move the result into place", self.path.display())
            })
        });
        pending().retain(|p| *p != temporary);
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_input_existing_and_missing_folder() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.bvh");
        std::fs::write(&input, "x").unwrap();
        assert!(OutputPlan::check(&input, &[&input], true).is_err());
        assert!(OutputPlan::check(&input, &[], false).is_err());
        assert!(OutputPlan::check(&input, &[], true).is_ok());
        assert!(OutputPlan::check(&dir.path().join("nope/out.bvh"), &[], false).is_err());
        assert!(OutputPlan::check(dir.path(), &[], true).is_err());
        let out = dir.path().join("out.bvh");
        let plan = OutputPlan::check(&out, &[&input], false).unwrap();
        plan.write(b"hello").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"hello");
        let leftovers = std::fs::read_dir(dir.path()).unwrap().count();
        assert_eq!(leftovers, 2, "no temporary file is left behind");
    }
}
