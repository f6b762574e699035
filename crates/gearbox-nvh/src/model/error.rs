//! Errors of model files: each names the file, the field path and the reason.

use std::fmt;

/// One problem at one place of the model file, e.g. `coordinates[1].mass`.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    pub path: String,
    pub reason: String,
}

impl FieldError {
    pub fn new(path: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.reason)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    Io { source: String, reason: String },
    /// The text is not JSON.
    Syntax {
        source: String,
        line: usize,
        column: usize,
        reason: String,
    },
    /// The JSON does not describe a valid model: every problem found, not only the first.
    Invalid {
        source: String,
        errors: Vec<FieldError>,
    },
}

impl ModelError {
    /// All field errors (empty for I/O and syntax errors).
    pub fn field_errors(&self) -> &[FieldError] {
        match self {
            ModelError::Invalid { errors, .. } => errors,
            _ => &[],
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Io { source, reason } => {
                write!(f, "model file `{source}`: cannot be read: {reason}")
            }
            ModelError::Syntax {
                source,
                line,
                column,
                reason,
            } => write!(
                f,
                "model file `{source}`: not valid JSON at line {line}, column {column}: {reason}"
            ),
            ModelError::Invalid { source, errors } => {
                write!(f, "model file `{source}`: {} problem(s)", errors.len())?;
                for e in errors {
                    write!(f, "\n  {e}")?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for ModelError {}
