//! A single output file (`retime -o`, `report -o`, `reach --csv/--svg/--cycle-svg`): checked
//! before any work against the command's inputs and its other outputs, then written to a
//! per-process temporary file beside it (`.NAME.tamp-tmp-PID-NONCE`) and renamed into place, so
//! that it appears whole or not at all. An existing file of that name is replaced (the user
//! named it as an output); a folder, an input or another output of the same command is refused.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Why an output file cannot be used or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    /// The output is one of the command's inputs.
    #[error("output {}: it is the input {}; nothing was written, choose another file", path.display(), input.display())]
    IsInput {
        /// The output.
        path: PathBuf,
        /// The input it names.
        input: PathBuf,
    },
    /// Two outputs of the same command name one file.
    #[error("outputs {} and {} are the same file; nothing was written, give each its own", path.display(), other.display())]
    SameOutput {
        /// One output.
        path: PathBuf,
        /// The other.
        other: PathBuf,
    },
    /// The output names a folder (or nothing).
    #[error("output {}: it is a folder, not a file", path.display())]
    NotAFile {
        /// The output.
        path: PathBuf,
    },
    /// The output's folder does not exist.
    #[error("output {}: its folder {} does not exist", path.display(), parent.display())]
    NoParent {
        /// The output.
        path: PathBuf,
        /// The missing folder.
        parent: PathBuf,
    },
    /// A file system operation failed.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// What was being done.
        action: &'static str,
        /// On what.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

impl FileError {
    /// True when the fault is the file system's (a full disk), not the path given.
    pub fn is_io(&self) -> bool {
        matches!(self, FileError::Io { .. })
    }
}

/// Where `path` is: its canonical folder joined with its name (the file need not exist).
fn resolved(path: &Path) -> Result<PathBuf, FileError> {
    if let Ok(p) = std::fs::canonicalize(path) {
        return Ok(p);
    }
    let name = path.file_name().ok_or_else(|| FileError::NotAFile {
        path: path.to_owned(),
    })?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let dir = std::fs::canonicalize(parent).map_err(|_| FileError::NoParent {
        path: path.to_owned(),
        parent: parent.to_owned(),
    })?;
    Ok(dir.join(name))
}

/// Checks, before any work, that every output can be written: its folder exists, it is not a
/// folder, it is none of `inputs` and no other output names the same file.
///
/// # Errors
/// A [`FileError`] naming the output and why.
pub fn check_outputs(outputs: &[&Path], inputs: &[&Path]) -> Result<(), FileError> {
    let inputs: Vec<(PathBuf, &Path)> = inputs
        .iter()
        .filter_map(|p| std::fs::canonicalize(p).ok().map(|c| (c, *p)))
        .collect();
    let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
    for &out in outputs {
        let r = resolved(out)?;
        if r.is_dir() {
            return Err(FileError::NotAFile {
                path: out.to_owned(),
            });
        }
        if let Some((_, input)) = inputs.iter().find(|(c, _)| *c == r) {
            return Err(FileError::IsInput {
                path: out.to_owned(),
                input: input.to_path_buf(),
            });
        }
        if let Some((_, other)) = seen.iter().find(|(c, _)| *c == r) {
            return Err(FileError::SameOutput {
                path: other.to_path_buf(),
                other: out.to_owned(),
            });
        }
        seen.push((r, out));
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file beside it, renamed into place; removes the
/// temporary files of dead tamp processes for the same name first.
///
/// # Errors
/// [`FileError::Io`] (nothing is left behind), or the errors of [`check_outputs`].
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let target = resolved(path)?;
    if target.is_dir() {
        return Err(FileError::NotAFile {
            path: path.to_owned(),
        });
    }
    let (Some(dir), Some(name)) = (target.parent(), target.file_name()) else {
        return Err(FileError::NotAFile {
            path: path.to_owned(),
        });
    };
    let name = name.to_string_lossy();
    clean_stale(dir, &name);
    let tmp = dir.join(format!(
        ".{name}.tamp-tmp-{}-{}",
        std::process::id(),
        super::folder::nonce()
    ));
    let io = |action: &'static str, p: &Path| {
        let p = p.to_owned();
        move |source| FileError::Io {
            action,
            path: p,
            source,
        }
    };
    let result = std::fs::File::create_new(&tmp)
        .and_then(|mut f| f.write_all(bytes))
        .map_err(io("write", &tmp))
        .and_then(|()| std::fs::rename(&tmp, &target).map_err(io("rename into place", path)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Removes `.NAME.tamp-tmp-PID-…` files in `dir` whose process is gone (a killed run).
fn clean_stale(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.tamp-tmp-");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && pid.is_some_and(|pid| !super::folder::process_alive(pid)) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_that_is_an_input_another_output_or_a_folder_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let input = root.path().join("cell.toml");
        std::fs::write(&input, "x").unwrap();
        let via_dots = root.path().join(".").join("cell.toml");
        let err = check_outputs(&[&via_dots], &[&input]).unwrap_err();
        assert!(matches!(err, FileError::IsInput { .. }), "{err}");
        let a = root.path().join("a.csv");
        let err = check_outputs(&[&a, &root.path().join("./a.csv")], &[]).unwrap_err();
        assert!(matches!(err, FileError::SameOutput { .. }), "{err}");
        let err = check_outputs(&[root.path()], &[]).unwrap_err();
        assert!(matches!(err, FileError::NotAFile { .. }), "{err}");
        let err = check_outputs(&[&root.path().join("no/a.csv")], &[]).unwrap_err();
        assert!(matches!(err, FileError::NoParent { .. }), "{err}");
        check_outputs(&[&a, &root.path().join("b.csv")], &[&input]).unwrap();
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "x");
    }

    #[test]
    fn write_replaces_a_file_whole_and_cleans_up_after_dead_runs() {
        let root = tempfile::tempdir().unwrap();
        let path = root.path().join("out.json");
        std::fs::write(&path, "old").unwrap();
        let stale = root.path().join(".out.json.tamp-tmp-4194305-0");
        std::fs::write(&stale, "half").unwrap();
        let other = root.path().join(".out.json.tamp-tmp-x");
        std::fs::write(&other, "not ours").unwrap();
        write(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(stale.exists(), !cfg!(target_os = "linux"));
        assert!(other.exists());
        assert_eq!(
            std::fs::read_dir(root.path()).unwrap().count(),
            2 + usize::from(stale.exists())
        );
    }
}
