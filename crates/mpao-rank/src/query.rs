//! The MPAO query (paper §IV-B): rank Θ, decode candidates in ranking order with SeqIK, check
//! each plan against the partial observation of the view, and return the first that passes.

use mpao_check::{CandidateOutcome, SceneCollider, SphereModel};
use mpao_render::observation::observed_scene;
use mpao_render::rgbd::OBJECT_ID_BASE;
use mpao_render::views::View;
use mpao_robot::SerialChain;
use mpao_search::label::ObjectLabeler;
use mpao_search::search::scene_collider;
use mpao_search::theta::ThetaSet;
use mpao_world::Scene;

/// The scene as one view shows it (observed voxels + the articulated objects), ready to check.
pub struct Observation {
    /// The observed scene.
    pub scene: Scene,
    /// Its collider.
    pub collider: SceneCollider,
}

impl Observation {
    /// The partial observation of object `index` of `scene` from `view` (the target's own pixels
    /// are left out: its part comes from the articulation model).
    pub fn from_view(scene: &Scene, index: usize, view: &View) -> Self {
        let observed = observed_scene(
            scene,
            &view.image,
            &view.camera,
            &[OBJECT_ID_BASE + index as u16],
        );
        let collider = scene_collider(&observed);
        Self {
            scene: observed,
            collider,
        }
    }
}

/// The plan a query returns.
#[derive(Clone, Debug)]
pub struct QueryPlan {
    /// Index into Θ of the candidate that produced it.
    pub candidate: usize,
    /// The internal check's verdict and the decoded trajectory.
    pub outcome: CandidateOutcome,
}

/// Decodes candidates of `order` (at most `max_tries`) for object `index` and returns the first
/// plan that passes the check in `observation`, with the number of candidates tried.
pub fn first_passing_plan(
    chain: &SerialChain,
    model: &SphereModel,
    observation: &Observation,
    index: usize,
    theta: &ThetaSet,
    order: &[usize],
    max_tries: usize,
) -> (Option<QueryPlan>, usize) {
    let object = &observation.scene.objects[index];
    let labeler = ObjectLabeler::new(
        chain,
        model,
        &observation.collider,
        &observation.scene,
        object,
        theta,
    );
    let order = &order[..order.len().min(max_tries)];
    let (found, tries) = labeler.first_feasible(order);
    (
        found.map(|(candidate, outcome)| QueryPlan { candidate, outcome }),
        tries,
    )
}
