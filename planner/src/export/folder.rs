//! An output folder that never destroys data: `tamp plan -o DIR`.
//!
//! [`OutputFolder::prepare`] checks the target before any work: not the working directory nor
//! one of its parents, not a folder holding an input, not a file, in a parent that exists and
//! can be written, and — unless forced — either absent, empty, or a folder tamp itself wrote
//! (its manifest, [`MANIFEST`], lists every file with its size and hash, and matches what is
//! there). [`OutputFolder::write`] writes every file into a fresh per-process temporary folder
//! beside the target (`.DIR.tamp-tmp-PID-NONCE`), then, holding a lock on the parent folder so
//! that two runs never interleave, checks the target again and swaps the new folder into place
//! (`renameat2(RENAME_EXCHANGE)` on Linux: one atomic step; elsewhere two renames). The old
//! folder is then removed file by file — only the files its manifest names — or, when it was
//! not tamp's and `force` was given, kept beside the target as `DIR.replaced-N`.
//!
//! A run killed at any moment leaves the old folder or the new one at `DIR`, never a mix; the
//! temporary folders of dead processes are removed by the next run in the same parent, again
//! only when their name and manifest show that tamp wrote them.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The manifest tamp writes into every output folder: one line per file it wrote.
pub const MANIFEST: &str = ".tamp-manifest";

/// The manifest's first line.
const MANIFEST_HEADER: &str = "tamp output folder 1";

/// Why an output folder cannot be used or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FolderError {
    /// The target is the working directory or one of its parents.
    #[error("output folder {}: it is the working directory or holds it; nothing was changed, choose a new folder", path.display())]
    WorkingDirectory {
        /// The target.
        path: PathBuf,
    },
    /// The target holds one of the command's inputs.
    #[error("output folder {}: it holds the input {}; nothing was changed, choose another folder", path.display(), input.display())]
    HoldsInput {
        /// The target.
        path: PathBuf,
        /// The input inside it.
        input: PathBuf,
    },
    /// The target exists and is not a folder (a file, a link).
    #[error("output folder {}: it exists and is not a folder ({what}); nothing was changed", path.display())]
    NotAFolder {
        /// The target.
        path: PathBuf,
        /// What it is.
        what: &'static str,
    },
    /// The target names no folder (`..`, empty).
    #[error("output folder {}: expected the path of a folder to create or replace", path.display())]
    BadName {
        /// The target as given.
        path: PathBuf,
    },
    /// The parent folder does not exist.
    #[error("output folder {}: its parent {} does not exist", path.display(), parent.display())]
    NoParent {
        /// The target.
        path: PathBuf,
        /// The missing parent.
        parent: PathBuf,
    },
    /// The parent folder cannot be written.
    #[error("output folder {}: cannot write into its parent {}", path.display(), parent.display())]
    ParentNotWritable {
        /// The target.
        path: PathBuf,
        /// The parent.
        parent: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The target holds files tamp did not write (or tamp's files were changed).
    #[error("output folder {}: it is not empty and not a folder tamp wrote ({reason}); nothing was changed; choose another folder, or give --force to replace it (its contents are then kept as {}.replaced-N)", path.display(), path.display())]
    NotTampOutput {
        /// The target.
        path: PathBuf,
        /// What differs from tamp's manifest.
        reason: NotTamps,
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

/// Why a folder is not one tamp wrote, or no longer as tamp wrote it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NotTamps {
    /// It has no manifest that can be read.
    #[error("no readable {MANIFEST}")]
    NoManifest,
    /// Its manifest is not in tamp's format.
    #[error("{MANIFEST} is not tamp's")]
    ForeignManifest,
    /// It holds a file the manifest does not list.
    #[error("{0} is not a file tamp wrote")]
    Unlisted(String),
    /// A file the manifest lists is gone.
    #[error("{0} is missing")]
    Missing(String),
    /// A file the manifest lists cannot be read.
    #[error("{0} cannot be read")]
    Unreadable(String),
    /// A file differs from what the manifest says (size, hash, or not a file).
    #[error("{0} was changed")]
    Changed(String),
}

impl FolderError {
    /// True when the fault is the file system's (a full disk), not the path given.
    pub fn is_io(&self) -> bool {
        matches!(self, FolderError::Io { .. })
    }
}

fn io<'a>(action: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> FolderError + 'a {
    move |source| FolderError::Io {
        action,
        path: path.to_owned(),
        source,
    }
}

/// A checked output folder, ready to be written once the work is done.
#[derive(Debug, Clone)]
pub struct OutputFolder {
    /// The target as given (for messages).
    given: PathBuf,
    /// Its parent, canonical.
    parent: PathBuf,
    /// Its last component.
    name: String,
    /// Replace a folder that is not tamp's (kept aside, never deleted).
    force: bool,
}

/// What is at the target now.
#[derive(Debug, PartialEq, Eq)]
enum Existing {
    /// Nothing.
    Absent,
    /// An empty folder.
    Empty,
    /// A folder tamp wrote: the files its manifest lists.
    Tamp(Vec<String>),
    /// Anything else, with the reason.
    Foreign(NotTamps),
}

impl OutputFolder {
    /// Checks `dir` as an output folder before any work (see the module's documentation);
    /// `inputs` are the command's input files (cell, URDF, sidecar).
    ///
    /// # Errors
    /// A [`FolderError`] naming the folder and why it cannot be used; nothing is changed.
    pub fn prepare(dir: &Path, inputs: &[&Path], force: bool) -> Result<Self, FolderError> {
        let bad_name = || FolderError::BadName {
            path: dir.to_owned(),
        };
        // `.`, `..`, `a/..`: the folder they name (when it exists)
        let resolved;
        let path = match dir.components().next_back() {
            Some(std::path::Component::Normal(_)) => dir,
            _ => {
                resolved = std::fs::canonicalize(dir).map_err(|_| bad_name())?;
                resolved.as_path()
            }
        };
        let name = match path.components().next_back() {
            Some(std::path::Component::Normal(n)) => n.to_str().ok_or_else(bad_name)?.to_owned(),
            Some(std::path::Component::CurDir) | Some(std::path::Component::RootDir) => {
                return Err(FolderError::WorkingDirectory {
                    path: dir.to_owned(),
                })
            }
            _ => return Err(bad_name()),
        };
        let parent_given = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        let parent = match std::fs::canonicalize(&parent_given) {
            Ok(p) if p.is_dir() => p,
            _ => {
                return Err(FolderError::NoParent {
                    path: dir.to_owned(),
                    parent: parent_given,
                })
            }
        };
        let folder = OutputFolder {
            given: dir.to_owned(),
            parent,
            name,
            force,
        };
        let target = folder.target();
        if let Ok(cwd) = std::env::current_dir().and_then(std::fs::canonicalize) {
            if cwd.starts_with(&target) {
                return Err(FolderError::WorkingDirectory {
                    path: dir.to_owned(),
                });
            }
        }
        for input in inputs {
            if let Ok(p) = std::fs::canonicalize(input) {
                if p.starts_with(&target) {
                    return Err(FolderError::HoldsInput {
                        path: dir.to_owned(),
                        input: input.to_path_buf(),
                    });
                }
            }
        }
        {
            // under the lock, so that another run's exchange is not seen half done
            let lock = File::open(&folder.parent).map_err(io("open", &folder.parent))?;
            lock.lock().map_err(io("lock", &folder.parent))?;
            folder.replaceable()?;
        }
        folder.check_writable()?;
        Ok(folder)
    }

    /// The target: the canonical parent joined with the name.
    pub fn target(&self) -> PathBuf {
        self.parent.join(&self.name)
    }

    /// The target as the user gave it.
    pub fn given(&self) -> &Path {
        &self.given
    }

    /// The target may be replaced: it is absent, empty, tamp's, or `force` was given (and it
    /// is a folder).
    fn replaceable(&self) -> Result<Existing, FolderError> {
        let existing = inspect(&self.target()).map_err(|e| match e {
            Inspect::NotAFolder(what) => FolderError::NotAFolder {
                path: self.given.clone(),
                what,
            },
            Inspect::Io(source) => FolderError::Io {
                action: "read",
                path: self.given.clone(),
                source,
            },
        })?;
        match existing {
            Existing::Foreign(reason) if !self.force => Err(FolderError::NotTampOutput {
                path: self.given.clone(),
                reason,
            }),
            other => Ok(other),
        }
    }

    /// A file can be created in the parent (a read-only parent is refused before any work).
    fn check_writable(&self) -> Result<(), FolderError> {
        let probe = self.temp_path("probe");
        match std::fs::create_dir(&probe) {
            Ok(()) => std::fs::remove_dir(&probe).map_err(io("remove", &probe)),
            Err(source) => Err(FolderError::ParentNotWritable {
                path: self.given.clone(),
                parent: self.parent.clone(),
                source,
            }),
        }
    }

    /// `.NAME.tamp-KIND-PID-NONCE` in the parent: unique to this process and call.
    fn temp_path(&self, kind: &str) -> PathBuf {
        self.parent.join(format!(
            ".{}.tamp-{kind}-{}-{}",
            self.name,
            std::process::id(),
            nonce()
        ))
    }

    /// Writes `files` (name and bytes; plain names, no folders) as the new contents of the
    /// target, whole or not at all (see the module's documentation). Returns where the old
    /// contents were kept when they were not tamp's and `force` was given.
    ///
    /// # Errors
    /// [`FolderError::Io`] when writing fails (the target is then unchanged and the temporary
    /// folder removed); [`FolderError::NotTampOutput`] when, since [`OutputFolder::prepare`],
    /// the target became something tamp may not replace.
    pub fn write<N: AsRef<str>, S: AsRef<[u8]>>(
        &self,
        files: &[(N, S)],
    ) -> Result<Option<PathBuf>, FolderError> {
        for (name, _) in files {
            let name = name.as_ref();
            if !plain_name(name) || name == MANIFEST {
                return Err(FolderError::BadName {
                    path: self.given.join(name),
                });
            }
        }
        let tmp = self.temp_path("tmp");
        if let Err(e) = write_folder(&tmp, files) {
            remove_own(&tmp);
            return Err(e);
        }
        let lock = File::open(&self.parent).map_err(io("open", &self.parent))?;
        lock.lock().map_err(io("lock", &self.parent))?;
        self.clean_stale();
        let result = self.swap(&tmp);
        if result.is_err() {
            remove_own(&tmp);
        }
        drop(lock);
        result
    }

    /// Under the lock: check the target again and put `tmp` in its place.
    fn swap(&self, tmp: &Path) -> Result<Option<PathBuf>, FolderError> {
        let target = self.target();
        let existing = self.replaceable()?;
        if existing == Existing::Absent {
            std::fs::rename(tmp, &target).map_err(io("rename into place", &self.given))?;
            return Ok(None);
        }
        // After the exchange, `tmp` holds the old contents.
        exchange(tmp, &target).map_err(io("replace", &self.given))?;
        match existing {
            Existing::Foreign(_) => {
                let kept = self.replaced_path();
                std::fs::rename(tmp, &kept).map_err(io("keep the old contents as", &kept))?;
                Ok(Some(kept))
            }
            _ => {
                remove_own(tmp);
                Ok(None)
            }
        }
    }

    /// The first free `DIR.replaced-N`.
    fn replaced_path(&self) -> PathBuf {
        (1..)
            .map(|n| self.parent.join(format!("{}.replaced-{n}", self.name)))
            .find(|p| std::fs::symlink_metadata(p).is_err())
            .unwrap_or_else(|| self.temp_path("replaced"))
    }

    /// Removes the temporary folders of this target left by dead processes (killed runs),
    /// only those whose manifest names every file in them (or that are empty).
    fn clean_stale(&self) {
        let Ok(entries) = std::fs::read_dir(&self.parent) else {
            return;
        };
        let prefixes = [
            format!(".{}.tamp-tmp-", self.name),
            format!(".{}.tamp-probe-", self.name),
        ];
        for entry in entries.flatten() {
            let file_name = entry.file_name();
            let Some(rest) = file_name
                .to_str()
                .and_then(|n| prefixes.iter().find_map(|p| n.strip_prefix(p.as_str())))
            else {
                continue;
            };
            let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
            if pid.is_some_and(|pid| !process_alive(pid)) {
                remove_own(&entry.path());
            }
        }
    }
}

/// A file name without folders, dots-only names or control characters.
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\'])
        && !name.chars().any(char::is_control)
}

/// A number that differs from call to call and run to run.
pub(crate) fn nonce() -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!("{nanos:08x}{}", COUNT.fetch_add(1, Ordering::Relaxed))
}

/// True unless the process is known to be gone (only Linux's `/proc` is asked; elsewhere
/// every process counts as alive, so nothing is removed).
pub(crate) fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// FNV-1a, 64 bits: enough to see that a file was changed.
fn hash(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The manifest of `files`: header, then `HASH SIZE NAME` per file.
fn manifest<N: AsRef<str>, S: AsRef<[u8]>>(files: &[(N, S)]) -> String {
    let mut out = format!("{MANIFEST_HEADER}\n");
    for (name, bytes) in files {
        let (name, b) = (name.as_ref(), bytes.as_ref());
        out.push_str(&format!("{:016x} {} {name}\n", hash(b), b.len()));
    }
    out
}

/// One line of a manifest: hash, size, name.
type Entry = (u64, u64, String);

fn parse_manifest(text: &str) -> Option<Vec<Entry>> {
    let mut lines = text.lines();
    if lines.next()? != MANIFEST_HEADER {
        return None;
    }
    lines
        .map(|line| {
            let mut parts = line.splitn(3, ' ');
            let h = u64::from_str_radix(parts.next()?, 16).ok()?;
            let size = parts.next()?.parse().ok()?;
            let name = parts.next()?.to_owned();
            plain_name(&name).then_some((h, size, name))
        })
        .collect()
}

/// Writes the manifest first (so that a killed run's folder is recognised), then the files.
fn write_folder<N: AsRef<str>, S: AsRef<[u8]>>(
    tmp: &Path,
    files: &[(N, S)],
) -> Result<(), FolderError> {
    // hashed before the folder exists: a killed run leaves it empty only for an instant
    let listed = manifest(files);
    std::fs::create_dir(tmp).map_err(io("create", tmp))?;
    let path = tmp.join(MANIFEST);
    std::fs::write(&path, listed).map_err(io("write", &path))?;
    for (name, bytes) in files {
        let path = tmp.join(name.as_ref());
        let mut f = File::create_new(&path).map_err(io("create", &path))?;
        f.write_all(bytes.as_ref()).map_err(io("write", &path))?;
    }
    Ok(())
}

enum Inspect {
    NotAFolder(&'static str),
    Io(std::io::Error),
}

/// What is at `dir`: absent, empty, tamp's (its manifest matches every file, size and hash) or
/// foreign (with the reason).
fn inspect(dir: &Path) -> Result<Existing, Inspect> {
    let meta = match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Existing::Absent),
        Err(e) => return Err(Inspect::Io(e)),
        Ok(m) => m,
    };
    if meta.file_type().is_symlink() {
        return Err(Inspect::NotAFolder("a symbolic link"));
    }
    if !meta.is_dir() {
        return Err(Inspect::NotAFolder("a file"));
    }
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(Inspect::Io)? {
        let entry = entry.map_err(Inspect::Io)?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    if names.is_empty() {
        return Ok(Existing::Empty);
    }
    Ok(match matches_manifest(dir, &names) {
        Ok(listed) => Existing::Tamp(listed),
        Err(reason) => Existing::Foreign(reason),
    })
}

/// The files of tamp's manifest in `dir` when they are exactly what is there (`names`), same
/// sizes and hashes; else why not.
fn matches_manifest(dir: &Path, names: &[String]) -> Result<Vec<String>, NotTamps> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).map_err(|_| NotTamps::NoManifest)?;
    let entries = parse_manifest(&text).ok_or(NotTamps::ForeignManifest)?;
    for name in names {
        if name != MANIFEST && !entries.iter().any(|e| &e.2 == name) {
            return Err(NotTamps::Unlisted(name.clone()));
        }
    }
    for (h, size, name) in &entries {
        let path = dir.join(name);
        let meta = std::fs::symlink_metadata(&path).map_err(|_| NotTamps::Missing(name.clone()))?;
        if !meta.is_file() || meta.len() != *size {
            return Err(NotTamps::Changed(name.clone()));
        }
        let bytes = std::fs::read(&path).map_err(|_| NotTamps::Unreadable(name.clone()))?;
        if hash(&bytes) != *h {
            return Err(NotTamps::Changed(name.clone()));
        }
    }
    Ok(entries.into_iter().map(|e| e.2).collect())
}

/// Removes a folder tamp wrote: the files its manifest names, the manifest, the folder; leaves
/// everything (and so the folder) when something else is in it.
fn remove_own(dir: &Path) {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        // a folder killed before its manifest was written is still empty
        let _ = std::fs::remove_dir(dir);
        return;
    };
    let Some(entries) = parse_manifest(&text) else {
        // killed while writing the manifest, which is written before any other file: a folder
        // holding that manifest alone is still tamp's
        let only_manifest = std::fs::read_dir(dir).is_ok_and(|listing| {
            listing
                .flatten()
                .all(|e| e.file_name() == MANIFEST && e.file_type().is_ok_and(|t| t.is_file()))
        });
        if only_manifest {
            let _ = std::fs::remove_file(dir.join(MANIFEST));
            let _ = std::fs::remove_dir(dir);
        }
        return;
    };
    let Ok(listing) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in listing.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if !is_file || (name != MANIFEST && !entries.iter().any(|e| e.2 == name)) {
            return;
        }
    }
    for (_, _, name) in &entries {
        let _ = std::fs::remove_file(dir.join(name));
    }
    let _ = std::fs::remove_file(dir.join(MANIFEST));
    let _ = std::fs::remove_dir(dir);
}

/// Swaps two existing paths in one atomic step (Linux: `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt as _;
    let ca = CString::new(a.as_os_str().as_bytes())?;
    let cb = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both pointers are valid NUL-terminated strings that outlive the call;
    // renameat2 reads them only.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Swaps two existing paths by three renames (no atomic exchange on this platform: a kill
/// between them leaves the old contents under a temporary name and no target).
#[cfg(not(target_os = "linux"))]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    let aside = a.with_extension("aside");
    std::fs::rename(b, &aside)?;
    std::fs::rename(a, b)?;
    std::fs::rename(&aside, a)
}

#[cfg(test)]
#[path = "folder_tests.rs"]
mod tests;
