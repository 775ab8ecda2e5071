//! Why a figure could not be drawn: [`FigureErrorKind`], the kind of
//! [`Error::Figure`](super::Error::Figure).

use std::fmt;

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FigureErrorKind {
    /// The plotting library failed; `message` is its account (plotters' errors are generic
    /// over the drawing backend, so their text is kept).
    Drawing { message: String },
    /// The SVG cannot be read for PNG; `message` is the SVG reader's.
    SvgUnreadable { message: String },
    /// No image of `width` × `height` pixels can be made.
    NoPixmap { width: u32, height: u32 },
    /// The PNG encoder failed; `message` is its account.
    PngEncoding { message: String },
}

impl fmt::Display for FigureErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FigureErrorKind::Drawing { message } => f.write_str(message),
            FigureErrorKind::SvgUnreadable { message } => {
                write!(f, "the SVG cannot be read for PNG: {message}")
            }
            FigureErrorKind::NoPixmap { width, height } => {
                write!(f, "no {width} × {height} pixel image can be made")
            }
            FigureErrorKind::PngEncoding { message } => write!(f, "PNG encoding failed: {message}"),
        }
    }
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, OutputErrorKind};

    /// The output and figure messages as the `format!` calls before the kinds wrote them.
    #[test]
    fn output_and_figure_messages_are_those_of_the_format_strings() {
        use OutputErrorKind as K;
        let cases: Vec<(K, &str)> = vec![
            (
                K::IsInput {
                    input: "in.csv".into(),
                },
                "is the input in.csv: refusing to overwrite it; choose another output",
            ),
            (
                K::HoldsInput {
                    input: "d/in.csv".into(),
                },
                "would replace the folder holding the input d/in.csv: refusing to overwrite it; \
                 choose another output",
            ),
            (K::NotAName, "is not a file or folder name"),
            (
                K::NoParentFolder {
                    folder: "new".into(),
                },
                "the folder new does not exist",
            ),
            (K::IsAFolder, "is a folder, not a file"),
            (K::NoFolder, "the folder does not exist"),
            (K::NotStaged, "is not in the staging folder"),
            (K::NotAFolder, "exists and is not a folder"),
            (
                K::NotOurs,
                "exists and was not written by aerofdi (it has no .aerofdi-output file): the \
                 output folder is replaced whole, so remove it or choose a new one",
            ),
            (
                K::CFolderIsAFile,
                "is a file: `--c` names the folder for the C files",
            ),
            (
                K::NoPngSupport,
                "this build of aerofdi has no PNG support (cargo feature `png`)",
            ),
        ];
        for (kind, text) in cases {
            assert_eq!(
                Error::output("out", kind).to_string(),
                format!("out: {text}")
            );
        }
        let figure = |kind| Error::Figure {
            path: "fig.svg".into(),
            kind,
        };
        let cases = [
            (
                FigureErrorKind::Drawing {
                    message: "backend".into(),
                },
                "backend",
            ),
            (
                FigureErrorKind::SvgUnreadable {
                    message: "x".into(),
                },
                "the SVG cannot be read for PNG: x",
            ),
            (
                FigureErrorKind::NoPixmap {
                    width: 0,
                    height: 4,
                },
                "no 0 × 4 pixel image can be made",
            ),
            (
                FigureErrorKind::PngEncoding {
                    message: "x".into(),
                },
                "PNG encoding failed: x",
            ),
        ];
        for (kind, text) in cases {
            assert_eq!(figure(kind).to_string(), format!("figure fig.svg: {text}"));
        }
    }
}
