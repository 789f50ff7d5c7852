//! Errors of the surface module. Every message names where the problem is: the file and the
//! line (or line range) for file input, the parameter name for computed profiles.

use thiserror::Error;

/// What can go wrong while loading, cleaning or analysing a profile.
#[derive(Debug, Error)]
pub enum SurfaceError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read the profile file: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The file's content is wrong at a given line (or the first line of a range).
    #[error("{path}, line {line}: {problem}")]
    Parse {
        path: String,
        line: usize,
        problem: String,
    },
    /// A parameter (option, cut-off, window, generator setting) is out of range.
    #[error("{name} = {value}: {problem}")]
    Parameter {
        name: String,
        value: String,
        problem: String,
    },
}

impl SurfaceError {
    pub(crate) fn parse(path: &str, line: usize, problem: impl Into<String>) -> Self {
        SurfaceError::Parse {
            path: path.to_string(),
            line,
            problem: problem.into(),
        }
    }

    pub(crate) fn parameter(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        problem: impl Into<String>,
    ) -> Self {
        SurfaceError::Parameter {
            name: name.into(),
            value: value.to_string(),
            problem: problem.into(),
        }
    }
}
