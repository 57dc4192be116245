//! The partial observation a query checks plans against (paper §IV-B): the scene as one view
//! shows it, and the loop that decodes candidates in ranking order until one passes.

use mpao_check::{CandidateOutcome, SceneCollider, SphereModel};
use mpao_render::observation::{observed_points, voxel_scene, ObservedPoints, Region};
use mpao_render::rgbd::OBJECT_ID_BASE;
use mpao_render::views::View;
use mpao_robot::SerialChain;
use mpao_search::label::{ObjectLabeler, Tries};
use mpao_search::search::scene_collider_with_band;
use mpao_search::theta::ThetaSet;
use mpao_world::{OrientedBox, Scene};

/// Observed points farther than this from the closed handle (horizontally) are left out (m): no
/// plan reaches them ([`mpao_search::search::PLAN_REACH`], which the full scene's collider uses
/// too).
pub const REACH_RADIUS: f64 = mpao_search::search::PLAN_REACH;
/// Observed points above this are left out (m): the highest base (1.5 m) plus the arm's reach.
pub const REACH_TOP: f64 = 2.8;

/// Clearance band of an observation's collider (m). Queried for a few candidates only, it is
/// built narrow: its cell lists answer spheres up to 8.7 cm (the Panda's largest is 7.1 cm;
/// larger spheres test every box, still exactly). With the 0.2 m band that answers 15 cm
/// spheres, one test view's observation took 18–24 ms; with this one, 11–15 ms.
pub const OBSERVATION_BAND: f64 = 0.13;

/// The scene as one view shows it (observed voxels + the articulated objects), ready to check.
pub struct Observation {
    /// The observed scene.
    pub scene: Scene,
    /// Its collider.
    pub collider: SceneCollider,
    /// What the base column may not overlap besides the voxels: the support under the seen
    /// horizontal surfaces (`mpao_render::support`).
    pub base_support: Vec<OrientedBox>,
}

impl Observation {
    /// The partial observation of object `index` of `scene` from `view` (the target's own pixels
    /// are left out: its part comes from the articulation model), with the base support.
    pub fn from_view(scene: &Scene, index: usize, view: &View) -> Self {
        Self::from_view_with(scene, index, view, true)
    }

    /// [`Observation::from_view`], with the base support under seen horizontal surfaces or
    /// without it (`base_support: false`: unseen space is free everywhere, the paper's check).
    pub fn from_view_with(scene: &Scene, index: usize, view: &View, base_support: bool) -> Self {
        let points = query_points(scene, index, view);
        let observed = voxel_scene(scene, points.voxels());
        let collider = scene_collider_with_band(&observed, OBSERVATION_BAND);
        Self {
            scene: observed,
            collider,
            base_support: if base_support {
                points.base_support()
            } else {
                Vec::new()
            },
        }
    }
}

/// The points of `view` the query keeps for object `index` of `scene`: all but the target's own
/// pixels, within [`REACH_RADIUS`] of its handle and below [`REACH_TOP`].
pub fn query_points(scene: &Scene, index: usize, view: &View) -> ObservedPoints {
    observed_points(
        &view.image,
        &view.camera,
        &[OBJECT_ID_BASE + index as u16],
        Some(Region {
            center: scene.objects[index].handle.position,
            radius: REACH_RADIUS,
            top: REACH_TOP,
        }),
    )
}

impl Observation {
    /// The labeller of object `index` over `theta` against this observation (decoding with the
    /// default SeqIK; set its `substeps` for another).
    pub fn labeler<'a>(
        &'a self,
        chain: &'a SerialChain,
        model: &'a SphereModel,
        index: usize,
        theta: &'a ThetaSet,
    ) -> ObjectLabeler<'a> {
        let mut labeler = ObjectLabeler::new(
            chain,
            model,
            &self.collider,
            &self.scene,
            &self.scene.objects[index],
            theta,
        );
        labeler.base_obstacles = &self.base_support;
        labeler
    }

    /// A feasibility checker of object `index` against this observation at `tolerances`.
    pub fn checker<'a>(
        &'a self,
        chain: &'a SerialChain,
        model: &'a SphereModel,
        index: usize,
        tolerances: mpao_decode::PlanTolerances,
    ) -> mpao_check::FeasibilityChecker<'a> {
        let mut checker = mpao_check::FeasibilityChecker::new(
            chain,
            model,
            &self.collider,
            &self.scene,
            &self.scene.objects[index],
            tolerances,
        );
        checker.add_base_obstacles(&self.base_support);
        checker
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

/// Goes down `order` with `labeler` (see [`Observation::labeler`]) and returns the first plan that
/// passes its check, decoding at most `max_tries` candidates; candidates ruled out before decoding
/// (a waypoint out of the arm's reach, a base column the observation refuses) are skipped and not
/// counted as tries (`ObjectLabeler::first_feasible_decoding`).
pub fn first_passing_plan(
    labeler: &ObjectLabeler<'_>,
    order: &[usize],
    max_tries: usize,
) -> (Option<QueryPlan>, Tries) {
    let (found, tries) = labeler.first_feasible_decoding(order, max_tries);
    (
        found.map(|(candidate, outcome)| QueryPlan { candidate, outcome }),
        tries,
    )
}

/// Radius around the target pixel within which a query needs some valid depth (pixels of a
/// 320-pixel-wide image; scaled with the width).
pub const TARGET_DEPTH_RADIUS: f64 = 10.0;

/// Whether a depth value is a measurement: finite and in front of the camera.
fn is_valid_depth(d: f32) -> bool {
    d.is_finite() && d > 0.0
}

/// Refuses a view whose depth image cannot be checked against: one with no valid depth at all,
/// or none within [`TARGET_DEPTH_RADIUS`] of the target pixel (the plan's surroundings unseen).
pub fn require_depth(view: &View) -> Result<(), crate::QueryError> {
    let img = &view.image;
    if !img.depth.iter().any(|&d| is_valid_depth(d)) {
        return Err(crate::QueryError::NoDepth {
            pixels: img.depth.len(),
        });
    }
    let radius = TARGET_DEPTH_RADIUS * f64::from(img.width) / 320.0;
    let [u, v] = view.handle_pixel;
    let (w, h) = (i64::from(img.width), i64::from(img.height));
    let span = |c: f64, n: i64| {
        let lo = ((c - radius).floor() as i64).clamp(0, n);
        let hi = ((c + radius).ceil() as i64 + 1).clamp(0, n);
        lo..hi
    };
    let near = span(v, h).any(|y| {
        span(u, w).any(|x| {
            let (dx, dy) = (x as f64 - u, y as f64 - v);
            dx * dx + dy * dy <= radius * radius && is_valid_depth(img.depth[(y * w + x) as usize])
        })
    });
    if near {
        Ok(())
    } else {
        Err(crate::QueryError::NoDepthNearTarget {
            pixel: view.handle_pixel,
            radius,
        })
    }
}
