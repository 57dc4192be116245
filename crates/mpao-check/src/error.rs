//! Typed errors of the feasibility checker.

/// What can go wrong setting up a check.
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// The sphere model does not fit the robot chain.
    #[error("sphere model: {0}")]
    SphereModel(String),
    /// The sphere model's JSON does not parse.
    #[error("sphere model: not a sphere file")]
    SphereFile(#[source] serde_json::Error),
    /// A candidate is malformed (NaN, wrong length, negative height).
    #[error("candidate: field `{field}`: {reason}")]
    Candidate {
        /// The offending field.
        field: &'static str,
        /// Why.
        reason: String,
    },
}
