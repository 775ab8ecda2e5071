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

mod error;

pub use self::error::{MARKER, OutputErrorKind};
use crate::error::{Error, Result};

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

/// An error if the output file `output` is (after links) one of `inputs`.
pub fn refuse_inputs(output: &Path, inputs: &[&Path]) -> Result<()> {
    let out = resolve(output)?;
    let out_id = file_id(&out);
    for &input in inputs {
        let same_id = out_id.is_some() && file_id(input) == out_id;
        if same_id || resolve(input)? == out {
            return Err(Error::output(
                output,
                OutputErrorKind::IsInput {
                    input: input.to_path_buf(),
                },
            ));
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
            return Err(Error::output(
                dir,
                OutputErrorKind::HoldsInput {
                    input: input.to_path_buf(),
                },
            ));
        }
    }
    Ok(())
}

/// The target's directory and file name, after links: where the temporary goes.
fn split_target(target: &Path) -> Result<(PathBuf, OsString)> {
    let resolved = resolve(target)?;
    match (resolved.parent(), resolved.file_name()) {
        (Some(dir), Some(name)) => Ok((dir.to_path_buf(), name.to_os_string())),
        _ => Err(Error::output(target, OutputErrorKind::NotAName)),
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

/// A registered temporary path (file or folder) standing for the user's output path `shown`:
/// removed when dropped unless committed. Every staged output dereferences to one.
#[derive(Debug)]
pub struct Temporary {
    path: PathBuf,
    shown: PathBuf,
}

impl Temporary {
    fn register(path: PathBuf, shown: &Path) -> Temporary {
        temporaries().push(path.clone());
        Temporary {
            path,
            shown: shown.to_path_buf(),
        }
    }

    /// The temporary path to write (a file, or a folder to write into).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `error` naming paths under the output instead of the temporary.
    pub fn relocate(&self, error: Error) -> Error {
        error.relocated(&self.path, &self.shown)
    }

    /// Where a path under the temporary will be once committed.
    pub fn final_path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.path) {
            Ok(rest) if rest.as_os_str().is_empty() => self.shown.clone(),
            Ok(rest) => self.shown.join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    fn io(&self, path: &Path) -> impl Fn(std::io::Error) -> Error {
        let path = self.final_path(path);
        move |e| Error::io(&path, e)
    }

    /// Flushes the file `path` (under the temporary) to disk.
    fn sync(&self, path: &Path) -> Result<()> {
        let file = std::fs::File::open(path).map_err(self.io(path))?;
        file.sync_all().map_err(self.io(path))
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        let mut list = temporaries();
        if list.contains(&self.path) {
            remove_path(&self.path);
            unregister(&mut list, &self.path);
        }
    }
}

/// A file written under a temporary name beside its target and renamed over it when complete.
#[derive(Debug)]
pub struct StagedFile {
    temp: Temporary,
    target: PathBuf,
}

impl std::ops::Deref for StagedFile {
    type Target = Temporary;
    fn deref(&self) -> &Temporary {
        &self.temp
    }
}

impl StagedFile {
    /// Stages `target` (a symlink is followed: the file it points to is replaced). Its directory
    /// must exist. Nothing is created yet: write to [`Temporary::path`].
    pub fn new(target: &Path) -> Result<StagedFile> {
        let err = |kind: OutputErrorKind| Error::output(target, kind);
        let (dir, name) = split_target(target)?;
        if !dir.is_dir() {
            return Err(err(OutputErrorKind::NoParentFolder { folder: dir }));
        }
        if dir.join(&name).is_dir() {
            return Err(err(OutputErrorKind::IsAFolder));
        }
        Ok(StagedFile {
            temp: Temporary::register(temporary_name(&dir, &name, "tmp"), target),
            target: dir.join(name),
        })
    }

    /// Flushes the temporary to disk and renames it over the target.
    pub fn commit(self) -> Result<()> {
        let temp = &self.temp;
        temp.sync(&temp.path)?;
        let mut list = temporaries();
        std::fs::rename(&temp.path, &self.target).map_err(temp.io(&temp.path))?;
        unregister(&mut list, &temp.path);
        Ok(())
    }
}

/// Files written under their own names into a temporary folder inside their target folder, then
/// moved into the target folder one by one (each whole) by [`StagedFiles::commit`].
#[derive(Debug)]
pub struct StagedFiles {
    temp: Temporary,
    dir: PathBuf,
}

impl std::ops::Deref for StagedFiles {
    type Target = Temporary;
    fn deref(&self) -> &Temporary {
        &self.temp
    }
}

impl StagedFiles {
    /// Stages files for the existing folder `dir`.
    pub fn new(dir: &Path) -> Result<StagedFiles> {
        let resolved = resolve(dir)?;
        if !resolved.is_dir() {
            return Err(Error::output(dir, OutputErrorKind::NoFolder));
        }
        let name = OsString::from("aerofdi");
        let temp = Temporary::register(temporary_name(&resolved, &name, "tmp"), dir);
        std::fs::create_dir(&temp.path).map_err(temp.io(&temp.path))?;
        Ok(StagedFiles {
            temp,
            dir: resolved,
        })
    }

    /// Moves `files` (under [`Temporary::path`]) into the target folder in this order, after
    /// flushing each to disk; returns where they went.
    pub fn commit(self, files: &[PathBuf]) -> Result<Vec<PathBuf>> {
        let temp = &self.temp;
        for file in files {
            temp.sync(file)?;
        }
        let _list = temporaries();
        let mut placed = Vec::new();
        for file in files {
            let rest = file
                .strip_prefix(&temp.path)
                .map_err(|_| Error::output(file, OutputErrorKind::NotStaged))?;
            std::fs::rename(file, self.dir.join(rest)).map_err(temp.io(file))?;
            placed.push(temp.final_path(file));
        }
        Ok(placed)
    }
}

/// A directory written as a temporary sibling and swapped in whole when complete.
#[derive(Debug)]
pub struct StagedDir {
    temp: Temporary,
    target: PathBuf,
}

impl std::ops::Deref for StagedDir {
    type Target = Temporary;
    fn deref(&self) -> &Temporary {
        &self.temp
    }
}

impl StagedDir {
    /// Stages the directory `target` (its parents are created). An existing `target` must be a
    /// directory that is empty or holds [`MARKER`]: anything else could be the user's.
    pub fn new(target: &Path) -> Result<StagedDir> {
        let err = |kind: OutputErrorKind| Error::output(target, kind);
        let (parent, name) = split_target(target)?;
        let resolved = parent.join(&name);
        if let Ok(meta) = std::fs::metadata(&resolved) {
            if !meta.is_dir() {
                return Err(err(OutputErrorKind::NotAFolder));
            }
            let mut entries = std::fs::read_dir(&resolved).map_err(|e| Error::io(target, e))?;
            if entries.next().is_some() && !resolved.join(MARKER).is_file() {
                return Err(err(OutputErrorKind::NotOurs));
            }
        }
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        let temp = Temporary::register(temporary_name(&parent, &name, "tmp"), target);
        std::fs::create_dir(&temp.path).map_err(temp.io(&temp.path))?;
        let marker = temp.path.join(MARKER);
        std::fs::write(
            &marker,
            "written by aerofdi; replaced whole by the next run\n",
        )
        .map_err(temp.io(&marker))?;
        Ok(StagedDir {
            temp,
            target: resolved,
        })
    }

    /// Replaces the target by the temporary directory: the previous target is moved aside, the
    /// new one renamed in, the previous one removed.
    pub fn commit(self) -> Result<()> {
        let temp = &self.temp;
        let io = temp.io(&temp.path);
        let mut list = temporaries();
        if std::fs::symlink_metadata(&self.target).is_ok() {
            let name = self
                .target
                .file_name()
                .map(OsString::from)
                .unwrap_or_default();
            let parent = self.target.parent().unwrap_or(Path::new("."));
            let old = temporary_name(parent, &name, "old");
            std::fs::rename(&self.target, &old).map_err(&io)?;
            list.push(old.clone());
            if let Err(e) = std::fs::rename(&temp.path, &self.target) {
                // Put the previous result back: it is complete.
                let _ = std::fs::rename(&old, &self.target);
                unregister(&mut list, &old);
                return Err(io(e));
            }
            unregister(&mut list, &temp.path);
            remove_path(&old);
            unregister(&mut list, &old);
        } else {
            std::fs::rename(&temp.path, &self.target).map_err(io)?;
            unregister(&mut list, &temp.path);
        }
        Ok(())
    }
}
