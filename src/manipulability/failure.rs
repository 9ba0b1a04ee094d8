//! Why an evaluation of the index failed at a posture (a numerical failure: exit 4 when it reaches the user).

/// The numerical failures of [`super::DrmWorkspace::evaluate`] and
/// [`super::DrmWorkspace::value_and_gradient`]; each is [`crate::error::Error::Numerical`] for the caller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DrmFailure {
    /// The LᵀDL factorisation of M(q) met a non-positive pivot (coordinates so large that the kinematics overflow,
    /// or a model with a massless chain).
    #[error("the joint-space inertia matrix is not positive definite")]
    InertiaNotPositiveDefinite,
    /// G = J_c M⁻¹ J_cᵀ is singular: two contact rows constrain the same motion.
    #[error("the contact constraints are redundant at this posture")]
    RedundantContacts,
    /// The prior task's Jacobian lost rank, so its projector is not differentiable (gradient only).
    #[error("the prior task's Jacobian is rank-deficient at this posture (P is not differentiable)")]
    TaskRankDeficient,
}

impl From<DrmFailure> for crate::error::Error {
    fn from(f: DrmFailure) -> Self {
        crate::error::Error::Numerical(f.to_string())
    }
}
