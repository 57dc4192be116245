//! The per-state check of a whole-body plan: at every densified state the base has moved (the
//! first three values of the state, `mpao_decode::whole_body`), so the column is placed there,
//! checked against the scene it sweeps through, and the arm's collision check runs from there.
//!
//! Each state places the arm's validator afresh (its clearance shortcuts assume a fixed base), so
//! a whole-body state costs a full measurement of every link.

use mpao_decode::whole_body::{start_from_base, BASE_DOF};
use mpao_decode::{StateValidator, StateViolation};
use mpao_robot::{KinematicsData, SerialChain};
use mpao_world::OrientedBox;

use crate::base::{upright_boxes_overlap, BaseBox, Candidate};
use crate::collision_validator::CollisionValidator;

/// Checks whole-body states with an arm's [`CollisionValidator`].
pub struct MovingBaseValidator<'v, 'a> {
    /// The arm's collision check (placed per state).
    pub arm_check: &'v mut CollisionValidator<'a>,
    /// The arm alone (the whole-body state minus the base joints).
    pub arm: &'a SerialChain,
    /// Its workspace.
    pub arm_data: &'v mut KinematicsData,
    /// Where the base started (θ0).
    pub start: &'v Candidate,
    /// The column's footprint.
    pub base: BaseBox,
    /// What the column may not overlap where it goes (empty when the base is not a body).
    pub column_obstacles: &'v [OrientedBox],
}

impl StateValidator for MovingBaseValidator<'_, '_> {
    fn check_state(
        &mut self,
        index: usize,
        q: &[f64],
        _whole_body: &KinematicsData,
        articulation: f64,
    ) -> Result<(), StateViolation> {
        let (scene_from_base, column) = self.start.moved(&start_from_base(q), &self.base);
        if self
            .column_obstacles
            .iter()
            .any(|o| upright_boxes_overlap(&column, o))
        {
            return Err(StateViolation::SceneCollision);
        }
        self.arm_check.place(scene_from_base, column);
        let arm_q = &q[BASE_DOF..];
        self.arm.forward_kinematics(self.arm_data, arm_q);
        self.arm_check
            .check_state(index, arm_q, self.arm_data, articulation)
    }
}
