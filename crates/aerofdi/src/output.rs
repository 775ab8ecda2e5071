//! Output discipline shared by every command: an output never overwrites one of the command's
//! inputs, and it appears whole or not at all.
//!
//! - [`refuse_inputs`] / [`refuse_inputs_in_dir`] compare canonical paths (after symlinks and
//!   relative paths; an output that does not exist yet by its canonical parent and name) and,
//!   on Unix, the files' device and inode (hard links).
//! - [`StagedFile`]: written under a temporary name in the target's directory, renamed over the
//!   target by [`StagedFile::commit`].
//! - [`StagedFiles`]: several files of one folder (a model and its figures), written into a
//!   temporary folder and moved into place one by one, each whole.
//! - [`StagedDir`]: a temporary sibling directory, swapped in by [`StagedDir::commit`]; an existing
//!   directory is replaced only if it is empty or was written this way (it holds [`MARKER`]).
//!
//! Uncommitted temporaries are removed when dropped, and every temporary path is registered so
//! that an interrupt handler can remove them before the process exits ([`remove_temporaries_and_exit`]).

use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

/// The file that marks a directory as written by aerofdi, so that it may be replaced whole.
pub const MARKER: &str = ".aerofdi-output";

/// Temporary paths that exist (or are about to) and are not committed yet.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Makes temporary names unique within the process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The registry, also after a panic in another thread (its list stays meaningful).
fn temporaries() -> MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARIES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn unregister(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// Removes every registered temporary file and directory and ends the process with `code`,
/// holding the registry so that no commit starts in between: for an interrupt handler.
pub fn remove_temporaries_and_exit(code: i32) -> ! {
    let list = temporaries();
    for path in list.iter() {
        remove_path(path);
    }
    std::process::exit(code)
}

/// Removes a file or directory tree; a path that does not exist is fine.
fn remove_path(path: &Path) {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            let _ = std::fs::remove_dir_all(path);
        }
        Ok(_) => {
            let _ = std::fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// The canonical form of `path`: through every symlink and relative component. For a path that
/// does not exist (yet), its nearest existing ancestor, canonical, joined with the rest.
pub fn resolve(path: &Path) -> Result<PathBuf> {
    if let Ok(canonical) = path.canonicalize() {
        return Ok(canonical);
    }
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| Error::io(path, e))?
            .join(path)
    };
    let mut rest: Vec<Component> = Vec::new();
    let mut base = absolute.as_path();
    loop {
        if let Ok(canonical) = base.canonicalize() {
            let mut out = canonical;
            // The rest does not exist: it holds no symlink, so `..` is lexical.
            for c in rest.iter().rev() {
                match c {
                    Component::ParentDir => {
                        out.pop();
                    }
                    Component::CurDir => {}
                    other => out.push(other.as_os_str()),
                }
            }
            return Ok(out);
        }
        match (base.parent(), base.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                base = parent;
            }
            _ => return Ok(absolute),
        }
    }
}

/// Device and inode of an existing file (Unix), to catch hard links.
#[cfg(unix)]
fn file_id(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(_path: &Path) -> Option<(u64, u64)> {
    None
}

fn refused(output: &Path, input: &Path, how: &str) -> Error {
    Error::Output {
        path: output.to_path_buf(),
        message: format!(
            "{how} the input {}: refusing to overwrite it; choose another output",
            input.display()
        ),
    }
}

/// An error if the output file `output` is (after links) one of `inputs`.
pub fn refuse_inputs(output: &Path, inputs: &[&Path]) -> Result<()> {
    let out = resolve(output)?;
    let out_id = file_id(&out);
    for &input in inputs {
        let same_id = out_id.is_some() && file_id(input) == out_id;
        if same_id || resolve(input)? == out {
            return Err(refused(output, input, "is"));
        }
    }
    Ok(())
}

/// An error if the output directory `dir`, which is replaced whole, is or contains one of
/// `inputs`.
pub fn refuse_inputs_in_dir(dir: &Path, inputs: &[&Path]) -> Result<()> {
    let out = resolve(dir)?;
    for &input in inputs {
        if resolve(input)?.starts_with(&out) {
            return Err(refused(dir, input, "would replace the folder holding"));
        }
    }
    Ok(())
}

/// The target's directory and file name, after links: where the temporary goes.
fn split_target(target: &Path) -> Result<(PathBuf, OsString)> {
    let resolved = resolve(target)?;
    match (resolved.parent(), resolved.file_name()) {
        (Some(dir), Some(name)) => Ok((dir.to_path_buf(), name.to_os_string())),
        _ => Err(Error::Output {
            path: target.to_path_buf(),
            message: "is not a file or folder name".into(),
        }),
    }
}

/// A hidden name beside `name` in `dir`, unique in the process, ending like `name` (so that a
/// writer choosing the format by extension still sees it).
fn temporary_name(dir: &Path, name: &OsString, kind: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut temp = OsString::from(".");
    temp.push(name);
    temp.push(format!(".{kind}-{}-{n}", std::process::id()));
    if let Some(ext) = Path::new(name).extension() {
        temp.push(".");
        temp.push(ext);
    }
    dir.join(temp)
}

/// A file written under a temporary name beside its target and renamed over it when complete.
#[derive(Debug)]
pub struct StagedFile {
    temp: PathBuf,
    target: PathBuf,
    shown: PathBuf,
}

impl StagedFile {
    /// Stages `target` (a symlink is followed: the file it points to is replaced). Its directory
    /// must exist. Nothing is created yet: write to [`StagedFile::path`].
    pub fn new(target: &Path) -> Result<StagedFile> {
        let (dir, name) = split_target(target)?;
        if !dir.is_dir() {
            return Err(Error::Output {
                path: target.to_path_buf(),
                message: format!("the folder {} does not exist", dir.display()),
            });
        }
        if dir.join(&name).is_dir() {
            return Err(Error::Output {
                path: target.to_path_buf(),
                message: "is a folder, not a file".into(),
            });
        }
        let temp = temporary_name(&dir, &name, "tmp");
        temporaries().push(temp.clone());
        Ok(StagedFile {
            temp,
            target: dir.join(name),
            shown: target.to_path_buf(),
        })
    }

    /// The temporary path to write.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// `error` naming the target instead of the temporary.
    pub fn relocate(&self, error: Error) -> Error {
        error.relocated(&self.temp, &self.shown)
    }

    /// Flushes the temporary to disk and renames it over the target.
    pub fn commit(self) -> Result<()> {
        let file = std::fs::File::open(&self.temp).map_err(|e| Error::io(&self.shown, e))?;
        file.sync_all().map_err(|e| Error::io(&self.shown, e))?;
        let mut list = temporaries();
        std::fs::rename(&self.temp, &self.target).map_err(|e| Error::io(&self.shown, e))?;
        unregister(&mut list, &self.temp);
        Ok(())
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        let mut list = temporaries();
        if list.contains(&self.temp) {
            remove_path(&self.temp);
            unregister(&mut list, &self.temp);
        }
    }
}

/// Files written under their own names into a temporary folder inside their target folder, then
/// moved into the target folder one by one (each whole) by [`StagedFiles::commit`].
#[derive(Debug)]
pub struct StagedFiles {
    temp: PathBuf,
    dir: PathBuf,
    shown: PathBuf,
}

impl StagedFiles {
    /// Stages files for the existing folder `dir`.
    pub fn new(dir: &Path) -> Result<StagedFiles> {
        let resolved = resolve(dir)?;
        if !resolved.is_dir() {
            return Err(Error::Output {
                path: dir.to_path_buf(),
                message: "the folder does not exist".into(),
            });
        }
        let temp = temporary_name(&resolved, &OsString::from("aerofdi"), "tmp");
        temporaries().push(temp.clone());
        let staged = StagedFiles {
            temp,
            dir: resolved,
            shown: dir.to_path_buf(),
        };
        std::fs::create_dir(&staged.temp).map_err(|e| Error::io(&staged.temp, e))?;
        Ok(staged)
    }

    /// The temporary folder to write into.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// `error` naming the target folder instead of the temporary one.
    pub fn relocate(&self, error: Error) -> Error {
        error.relocated(&self.temp, &self.shown)
    }

    /// Where `file` (under [`StagedFiles::path`]) goes.
    pub fn final_path(&self, file: &Path) -> PathBuf {
        match file.strip_prefix(&self.temp) {
            Ok(rest) => self.shown.join(rest),
            Err(_) => file.to_path_buf(),
        }
    }

    /// Moves `files` (under [`StagedFiles::path`]) into the target folder in this order, after
    /// flushing each to disk; returns where they went.
    pub fn commit(self, files: &[PathBuf]) -> Result<Vec<PathBuf>> {
        for file in files {
            let f = std::fs::File::open(file).map_err(|e| Error::io(self.final_path(file), e))?;
            f.sync_all()
                .map_err(|e| Error::io(self.final_path(file), e))?;
        }
        let _list = temporaries();
        let mut placed = Vec::new();
        for file in files {
            let rest = file.strip_prefix(&self.temp).map_err(|_| Error::Output {
                path: file.clone(),
                message: "is not in the staging folder".into(),
            })?;
            std::fs::rename(file, self.dir.join(rest))
                .map_err(|e| Error::io(self.final_path(file), e))?;
            placed.push(self.shown.join(rest));
        }
        Ok(placed)
    }
}

impl Drop for StagedFiles {
    fn drop(&mut self) {
        let mut list = temporaries();
        remove_path(&self.temp);
        unregister(&mut list, &self.temp);
    }
}

/// A directory written as a temporary sibling and swapped in whole when complete.
#[derive(Debug)]
pub struct StagedDir {
    temp: PathBuf,
    target: PathBuf,
    shown: PathBuf,
}

impl StagedDir {
    /// Stages the directory `target` (its parents are created). An existing `target` must be a
    /// directory that is empty or holds [`MARKER`]: anything else could be the user's.
    pub fn new(target: &Path) -> Result<StagedDir> {
        let err = |message: String| Error::Output {
            path: target.to_path_buf(),
            message,
        };
        let (parent, name) = split_target(target)?;
        let resolved = parent.join(&name);
        if let Ok(meta) = std::fs::metadata(&resolved) {
            if !meta.is_dir() {
                return Err(err("exists and is not a folder".into()));
            }
            let mut entries = std::fs::read_dir(&resolved).map_err(|e| Error::io(target, e))?;
            if entries.next().is_some() && !resolved.join(MARKER).is_file() {
                return Err(err(format!(
                    "exists and was not written by aerofdi (it has no {MARKER} file): the \
                     output folder is replaced whole, so remove it or choose a new one"
                )));
            }
        }
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        let temp = temporary_name(&parent, &name, "tmp");
        temporaries().push(temp.clone());
        let staged = StagedDir {
            temp,
            target: resolved,
            shown: target.to_path_buf(),
        };
        std::fs::create_dir(&staged.temp).map_err(|e| Error::io(&staged.temp, e))?;
        let marker = staged.temp.join(MARKER);
        std::fs::write(
            &marker,
            "written by aerofdi; replaced whole by the next run\n",
        )
        .map_err(|e| Error::io(&marker, e))?;
        Ok(staged)
    }

    /// The temporary directory to write into.
    pub fn path(&self) -> &Path {
        &self.temp
    }

    /// `error` naming paths under the target instead of the temporary directory.
    pub fn relocate(&self, error: Error) -> Error {
        error.relocated(&self.temp, &self.shown)
    }

    /// Where a path under the temporary directory will be once committed.
    pub fn final_path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.temp) {
            Ok(rest) => self.shown.join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    /// Replaces the target by the temporary directory: the previous target is moved aside, the
    /// new one renamed in, the previous one removed.
    pub fn commit(self) -> Result<()> {
        let io = |e| Error::io(&self.shown, e);
        let mut list = temporaries();
        if std::fs::symlink_metadata(&self.target).is_ok() {
            let name = self
                .target
                .file_name()
                .map(OsString::from)
                .unwrap_or_default();
            let parent = self.target.parent().unwrap_or(Path::new("."));
            let old = temporary_name(parent, &name, "old");
            std::fs::rename(&self.target, &old).map_err(io)?;
            list.push(old.clone());
            if let Err(e) = std::fs::rename(&self.temp, &self.target) {
                // Put the previous result back: it is complete.
                let _ = std::fs::rename(&old, &self.target);
                unregister(&mut list, &old);
                return Err(io(e));
            }
            unregister(&mut list, &self.temp);
            remove_path(&old);
            unregister(&mut list, &old);
        } else {
            std::fs::rename(&self.temp, &self.target).map_err(io)?;
            unregister(&mut list, &self.temp);
        }
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        let mut list = temporaries();
        if list.contains(&self.temp) {
            remove_path(&self.temp);
            unregister(&mut list, &self.temp);
        }
    }
}
