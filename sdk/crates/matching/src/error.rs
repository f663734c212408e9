//! The one error type of the matching crate.
//!
//! Every variant says which input is wrong and how, so a method plugin can pass the message
//! straight to the user (a wrong sequence length in a YAML file, matrices from runs that do
//! not cover the same places, and so on).

/// Why a matcher refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchingError {
    /// A parameter is out of its valid range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user writes it.
        name: &'static str,
        /// Its value, formatted.
        value: String,
        /// What the valid range is.
        reason: String,
    },
    /// The matrix is too small for the operation.
    #[error("matrix {name:?} is {n_ref}x{n_query} (ref x query): {reason}")]
    TooSmall {
        /// The matrix's name.
        name: String,
        /// Its number of rows.
        n_ref: usize,
        /// Its number of columns.
        n_query: usize,
        /// What size is needed.
        reason: String,
    },
    /// The matrix's kind does not suit the operation.
    #[error("matrix {name:?} is a {found:?} matrix: {reason}")]
    WrongKind {
        /// The matrix's name.
        name: String,
        /// Its kind.
        found: eventlab_core::MatrixKind,
        /// What the operation needs.
        reason: String,
    },
    /// The matrix breaks its own invariants (data length or place-id count).
    #[error("matrix {name:?} is malformed: {reason}")]
    Malformed {
        /// The matrix's name.
        name: String,
        /// What is inconsistent.
        reason: String,
    },
    /// Several matrices that must agree do not.
    #[error("matrix {index} ({name:?}) does not match matrix 0 ({first:?}): {reason}")]
    Mismatch {
        /// Position of the disagreeing matrix in the input list.
        index: usize,
        /// Its name.
        name: String,
        /// The first matrix's name.
        first: String,
        /// What differs.
        reason: String,
    },
    /// Descriptor sets have inconsistent lengths.
    #[error("descriptors: {0}")]
    Descriptors(String),
}

/// Checks that `m` is internally consistent (data and id lengths match its shape).
pub(crate) fn check_matrix(m: &eventlab_core::ScoreMatrix) -> Result<(), MatchingError> {
    let bad = |reason: String| MatchingError::Malformed {
        name: m.name.clone(),
        reason,
    };
    if m.data.len() != m.n_ref * m.n_query {
        return Err(bad(format!(
            "{} values for a {}x{} matrix",
            m.data.len(),
            m.n_ref,
            m.n_query
        )));
    }
    if m.ref_place_ids.len() != m.n_ref {
        return Err(bad(format!(
            "{} reference place ids for {} rows",
            m.ref_place_ids.len(),
            m.n_ref
        )));
    }
    if m.query_place_ids.len() != m.n_query {
        return Err(bad(format!(
            "{} query place ids for {} columns",
            m.query_place_ids.len(),
            m.n_query
        )));
    }
    Ok(())
}
