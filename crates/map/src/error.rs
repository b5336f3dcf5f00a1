//! The mappers' error type.

/// Why an update or query failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// An input has the wrong shape or non-finite values.
    #[error("bad mapper input: {0}")]
    Shape(String),
    /// The payload does not fit this mapper.
    #[error("payload: {0}")]
    Payload(String),
    /// A query is missing or malformed.
    #[error("query: {0}")]
    Query(String),
}
