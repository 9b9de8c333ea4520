//! The logger's error type.

/// Errors of the logger.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// Rerun refused.
    #[error("rerun: {0}")]
    Rerun(String),
    /// A bad viewer address.
    #[error("viewer address '{url}': {reason}")]
    Url {
        /// The address.
        url: String,
        /// Why.
        reason: String,
    },
}

/// Any Rerun error, as text.
pub(crate) fn rr<E: std::fmt::Display>(e: E) -> VizError {
    VizError::Rerun(e.to_string())
}
