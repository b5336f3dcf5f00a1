//! Errors on bad input: every one names the file, the field (a JSON path, a glTF node, a CSV column)
//! and what was expected.

use std::fmt;
use std::path::{Path, PathBuf};

/// An error caused by user data: which file, which field, what was expected, what was found.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file that holds the bad value (empty when the value did not come from a file).
    pub file: PathBuf,
    /// Where in the file: a JSON path such as `object_instances[3].rotation`, a glTF node, a column.
    pub field: String,
    /// What was expected there, in words.
    pub expected: String,
    /// What was found instead (may be empty).
    pub found: String,
}

impl InputError {
    /// Builds an error for `field` of `file` that expected `expected`.
    pub fn new(file: impl AsRef<Path>, field: impl Into<String>, expected: impl Into<String>) -> Self {
        Self { file: file.as_ref().to_path_buf(), field: field.into(), expected: expected.into(), found: String::new() }
    }

    /// Adds what was found instead of the expected value.
    pub fn found(mut self, found: impl fmt::Display) -> Self {
        self.found = found.to_string();
        self
    }

    /// Sets the file, for errors built by code that only saw the value.
    pub fn in_file(mut self, file: impl AsRef<Path>) -> Self {
        self.file = file.as_ref().to_path_buf();
        self
    }

    /// Prefixes the field with an outer path, e.g. `object_instances[2]` + `rotation`.
    pub fn under(mut self, outer: &str) -> Self {
        self.field = if self.field.is_empty() {
            outer.to_string()
        } else if self.field.starts_with('[') {
            format!("{outer}{}", self.field)
        } else {
            format!("{outer}.{}", self.field)
        };
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file =
            if self.file.as_os_str().is_empty() { "<input>".to_string() } else { self.file.display().to_string() };
        write!(f, "{file}: ")?;
        if !self.field.is_empty() {
            write!(f, "field `{}`: ", self.field)?;
        }
        write!(f, "expected {}", self.expected)?;
        if !self.found.is_empty() {
            write!(f, ", found {}", self.found)?;
        }
        Ok(())
    }
}

impl std::error::Error for InputError {}

/// Result alias for input validation in `core`.
pub type Result<T, E = InputError> = std::result::Result<T, E>;

/// Checks that every component is finite, naming `field` in the error.
pub fn check_finite(values: &[f32], field: &str) -> Result<()> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(InputError::new("", field, "finite numbers").found(v));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_file_field_expected_found() {
        let e = InputError::new("a/b.json", "rotation", "4 numbers").found("3").under("object_instances[2]");
        assert_eq!(e.to_string(), "a/b.json: field `object_instances[2].rotation`: expected 4 numbers, found 3");
    }

    #[test]
    fn finite_check_rejects_nan_and_inf() {
        assert!(check_finite(&[1.0, 2.0], "x").is_ok());
        assert!(check_finite(&[1.0, f32::NAN], "x").is_err());
        assert!(check_finite(&[f32::INFINITY], "x").is_err());
    }
}
