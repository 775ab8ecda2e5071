//! Why an output path cannot be written as asked: [`OutputErrorKind`], the kind of
//! [`Error::Output`](crate::Error::Output).

use std::fmt;
use std::path::PathBuf;

// The marker is defined here, at the bottom of the module, because an error names it.
/// The file that marks a directory as written by aerofdi, so that it may be replaced whole.
pub const MARKER: &str = ".aerofdi-output";

/// Why an output path cannot be written as asked.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum OutputErrorKind {
    /// The output is the input `input`.
    IsInput { input: PathBuf },
    /// Writing the output folder would replace the folder holding the input `input`.
    HoldsInput { input: PathBuf },
    /// The path names no file or folder (`/`, `..`).
    NotAName,
    /// The folder `folder` of the output file does not exist.
    NoParentFolder { folder: PathBuf },
    /// The output file is a folder.
    IsAFolder,
    /// The output folder does not exist.
    NoFolder,
    /// A staged file is not in the staging folder.
    NotStaged,
    /// The output folder exists and is not a folder.
    NotAFolder,
    /// The output folder exists, is not empty and has no [`MARKER`].
    NotOurs,
    /// The folder for the C files is a file.
    CFolderIsAFile,
    /// PNG figures were asked of a build without the `png` feature.
    NoPngSupport,
}

impl fmt::Display for OutputErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let refused = |f: &mut fmt::Formatter<'_>, how: &str, input: &PathBuf| {
            write!(
                f,
                "{how} the input {}: refusing to overwrite it; choose another output",
                input.display()
            )
        };
        match self {
            OutputErrorKind::IsInput { input } => refused(f, "is", input),
            OutputErrorKind::HoldsInput { input } => {
                refused(f, "would replace the folder holding", input)
            }
            OutputErrorKind::NotAName => f.write_str("is not a file or folder name"),
            OutputErrorKind::NoParentFolder { folder } => {
                write!(f, "the folder {} does not exist", folder.display())
            }
            OutputErrorKind::IsAFolder => f.write_str("is a folder, not a file"),
            OutputErrorKind::NoFolder => f.write_str("the folder does not exist"),
            OutputErrorKind::NotStaged => f.write_str("is not in the staging folder"),
            OutputErrorKind::NotAFolder => f.write_str("exists and is not a folder"),
            OutputErrorKind::NotOurs => write!(
                f,
                "exists and was not written by aerofdi (it has no {MARKER} file): the output \
                 folder is replaced whole, so remove it or choose a new one"
            ),
            OutputErrorKind::CFolderIsAFile => {
                f.write_str("is a file: `--c` names the folder for the C files")
            }
            OutputErrorKind::NoPngSupport => {
                f.write_str("this build of aerofdi has no PNG support (cargo feature `png`)")
            }
        }
    }
}
