//! Scene files (CONTRACT.md): the TOML a user writes, parsed with serde (unknown keys refused),
//! then validated once into a [`Scene`] whose every value is in range.
//!
//! Errors name the file, the key and the problem, e.g.
//! `scene.toml: conditions.pressure: must be a positive finite number (Pa), got -1`.

mod file;
mod validate;

pub use file::{
    AdhesionFile, ConditionsFile, Coupling, MaterialFile, MeasuredFile, Numbers, ScalesFile,
    SceneFile, SurfaceFile, SurfaceKind,
};
pub use validate::{
    Conditions, Extension, MAX_REALISATIONS, Scales, Scene, SurfaceSpec, relative_to,
};

use std::path::{Path, PathBuf};

/// A scene that could not be read or is invalid. Always a user-input problem (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read: {reason}")]
    Read { file: PathBuf, reason: String },
    #[error("{file}: {message}")]
    Parse { file: PathBuf, message: String },
    #[error("{file}: {key}: {problem}")]
    Invalid {
        file: PathBuf,
        key: String,
        problem: String,
    },
}

impl Scene {
    /// Read and validate a scene file. Relative profile paths are resolved against the scene
    /// file's folder.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        Scene::from_toml(&text, path)
    }

    /// Parse and validate TOML text; `origin` names the file in messages and anchors relative
    /// paths.
    pub fn from_toml(text: &str, origin: &Path) -> Result<Scene, SceneError> {
        let raw: SceneFile = toml::from_str(text).map_err(|e| SceneError::Parse {
            file: origin.to_path_buf(),
            message: one_line_toml_error(&e, text),
        })?;
        validate::validate(raw, origin)
    }
}

/// Turn toml's multi-line report into one line: "line L, column C (`the line`): message", so
/// that the key (and its table, when the message names a table) is always visible.
fn one_line_toml_error(e: &toml::de::Error, text: &str) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let start = span.start.min(text.len());
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            let col = before[line_start..].chars().count() + 1;
            let line_text: String = text[line_start..]
                .lines()
                .next()
                .unwrap_or("")
                .trim()
                .chars()
                .take(80)
                .collect();
            if line_text.is_empty() {
                format!("line {line}, column {col}: {msg}")
            } else {
                format!("line {line}, column {col} (`{line_text}`): {msg}")
            }
        }
        None => msg,
    }
}
