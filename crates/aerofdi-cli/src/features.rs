//! The optional cargo features of this binary (`png`, `parquet`: Cargo.toml), off in a default
//! build to keep the first build short. Asking for one in a build without it is an error that
//! names the feature and the command that rebuilds with it.

use aerofdi::error::{DataErrorKind, OutputErrorKind};

/// What to run to get a binary with `feature`.
fn rebuild(feature: &str) -> String {
    format!(
        "this build of aerofdi leaves out the cargo feature `{feature}`: rebuild with \
         `cargo build --release --features {feature}` in the repository (or run \
         `cargo run --release --features {feature} -- …`)"
    )
}

/// `evaluate --png` in a build without PNG support fails before the campaigns run.
pub fn require_png() -> anyhow::Result<()> {
    if aerofdi::report::PNG_SUPPORT {
        Ok(())
    } else {
        anyhow::bail!("--png: {}", rebuild("png"))
    }
}

/// `e` with the rebuild command on top when it is the library refusing a feature this build
/// leaves out (a `.parquet` flight read or written, PNG figures).
pub fn explain(e: anyhow::Error) -> anyhow::Error {
    let missing = e.chain().find_map(|cause| {
        let e = cause.downcast_ref::<aerofdi::Error>()?;
        match (e.data_kind(), e.output_kind()) {
            (Some(DataErrorKind::NoParquetSupport), _) => Some("parquet"),
            (_, Some(OutputErrorKind::NoPngSupport)) => Some("png"),
            _ => None,
        }
    });
    match missing {
        Some(feature) => e.context(rebuild(feature)),
        None => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_feature_is_named_with_its_rebuild_command() {
        let refused = aerofdi::Error::Data {
            path: "f.parquet".into(),
            row: None,
            column: None,
            kind: DataErrorKind::NoParquetSupport,
        };
        let message = format!("{:#}", explain(anyhow::Error::new(refused)));
        assert!(message.contains("cargo feature `parquet`"), "{message}");
        assert!(
            message.contains("cargo build --release --features parquet"),
            "{message}"
        );
        assert!(message.contains("f.parquet"), "{message}");
        // Other errors pass unchanged.
        let other = anyhow::anyhow!("something else");
        assert_eq!(format!("{:#}", explain(other)), "something else");
    }

    #[test]
    fn png_is_refused_exactly_when_the_library_has_no_png_support() {
        let png = require_png();
        assert_eq!(png.is_ok(), aerofdi::report::PNG_SUPPORT);
        if let Err(e) = png {
            assert!(e.to_string().contains("--features png"), "{e}");
        }
    }
}
