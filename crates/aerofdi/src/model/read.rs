//! Writing and reading the model file: JSON, its format and version checked, then its shapes
//! and values ([`ModelFile::check`]), then the core's own check of the matrices.

use std::path::Path;

use super::{FORMAT, ModelErrorKind, ModelFile, VERSION};
use crate::error::{Error, Result};

impl ModelFile {
    /// The model as pretty JSON (deterministic: same model, same bytes).
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self)
            .map(|mut s| {
                s.push('\n');
                s
            })
            .map_err(|e| {
                Error::model(
                    "<memory>",
                    ModelErrorKind::NotSerialised {
                        message: e.to_string(),
                    },
                )
            })
    }

    /// Writes the model file.
    pub fn write(&self, path: &Path) -> Result<()> {
        let json = self.to_json()?;
        std::fs::write(path, json).map_err(|e| Error::io(path, e))
    }

    /// Reads and checks a model file.
    pub fn read(path: &Path) -> Result<ModelFile> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        ModelFile::from_json(&text, path)
    }

    /// Parses and checks model JSON; `path` is used in error messages.
    pub fn from_json(text: &str, path: &Path) -> Result<ModelFile> {
        let err = |kind: ModelErrorKind| Error::model(path, kind);
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            err(ModelErrorKind::NotJson {
                message: e.to_string(),
            })
        })?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => {
                return Err(err(ModelErrorKind::OtherFormat {
                    format: other.to_string(),
                }));
            }
            None => {
                return Err(err(ModelErrorKind::NoFormat));
            }
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == u64::from(VERSION) => {}
            Some(v) => {
                return Err(err(ModelErrorKind::UnsupportedVersion { version: v }));
            }
            None => return Err(err(ModelErrorKind::NoVersion)),
        }
        let model: ModelFile = serde_json::from_str(text).map_err(|e| {
            err(ModelErrorKind::Schema {
                message: e.to_string(),
            })
        })?;
        model.check().map_err(err)?;
        crate::bridge::ModelBuffers::new(&model)
            .check_with_core()
            .map_err(|source| err(ModelErrorKind::NotUsableByCore { source }))?;
        Ok(model)
    }
}
