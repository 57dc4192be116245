//! One base's ladder: rungs along the task path, vertices from SeqIK's tracks, the redundancy
//! sweep and continuations of what was reached, the layered search over the chords the world's
//! checks pass.

use std::time::Instant;

use mpao_check::FeasibilityChecker;
use mpao_decode::{seqik, IkSolver, SeqIkParams};
use mpao_robot::pose::Pose;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::graph::LayeredSearch;
use super::rungs::rung_poses;
use super::sampler::{continue_vertex, push_distinct, sample_sweep, RedundancySweep};
use super::settings::LadderSettings;

/// Why no plan was found, at the furthest rung any base reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LadderFailure {
    /// Every base placement overlaps the scene.
    BasePlacement,
    /// From every free base some waypoint is beyond the arm's reach.
    OutOfReach,
    /// No IK solution at a rung.
    NoIkSolution,
    /// IK solutions at a rung, every one in collision.
    Collision,
    /// Free vertices at a rung, but no chord from the rung before passes the metric.
    Chord,
    /// The budget ran out before every base was tried.
    Budget,
}

/// Where one base's ladder stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stall {
    /// The rung no vertex was reached at.
    pub rung: usize,
    /// Why.
    pub failure: LadderFailure,
}

/// What the ladder asks of the world: whether a configuration is free, whether a chord passes.
pub trait LadderChecks {
    /// Whether arm configuration `q` is free of collisions.
    fn vertex_is_free(&mut self, q: &[f64]) -> bool;
    /// Whether the densified joint chord from `a` to `b` stays on the task path and free.
    fn chord_is_valid(&mut self, a: &[f64], b: &[f64]) -> bool;
}

impl LadderChecks for FeasibilityChecker<'_> {
    fn vertex_is_free(&mut self, q: &[f64]) -> bool {
        self.configuration_is_free(q)
    }

    fn chord_is_valid(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.chord_failure(a, b).is_none()
    }
}

/// One base's ladder: its cheapest path, or where it stalled.
pub struct BaseLadder<'s, 'a, C: LadderChecks> {
    /// The world's checks, prepared for this base.
    pub checks: &'s mut C,
    /// The IK solver.
    pub solver: &'s mut IkSolver<'a>,
    /// The redundancy sweep (`None`: six joints or fewer).
    pub sweep: Option<&'s RedundancySweep>,
    /// Resolution.
    pub settings: &'s LadderSettings,
    /// The sampler's random stream.
    pub rng: ChaCha8Rng,
    /// Vertices kept so far.
    pub vertices: usize,
    /// Edge tests so far.
    pub edges_tested: usize,
}

impl<C: LadderChecks> BaseLadder<'_, '_, C> {
    /// SeqIK's states from each of `arms`, per rung (as far as each decode got).
    fn seqik_tracks(
        &mut self,
        arms: &[Vec<f64>],
        waypoints: &[Pose],
        rungs: usize,
    ) -> Vec<Vec<Vec<f64>>> {
        let dof = self.solver.chain().dof();
        let params = SeqIkParams {
            substeps: self.settings.substeps,
            ..SeqIkParams::default()
        };
        let mut tracks = vec![Vec::new(); rungs];
        let mut trajectory = Vec::new();
        for arm in arms {
            let _ = seqik(self.solver, &params, arm, waypoints, &mut trajectory);
            for (rung, q) in trajectory.chunks(dof).enumerate() {
                push_distinct(&mut tracks[rung], q, 0.0);
            }
        }
        tracks
    }

    /// The vertices of `rung`: SeqIK's free states, then continuations of `reached` and (on
    /// sweep rungs) the sweep's, each free and distinct, up to the cap; also whether any IK
    /// solution was found.
    fn rung_vertices(
        &mut self,
        rung: usize,
        pose: &Pose,
        track: Vec<Vec<f64>>,
        reached: &[Vec<f64>],
    ) -> (Vec<Vec<f64>>, bool) {
        let (checks, settings) = (&mut *self.checks, self.settings);
        let mut vertices: Vec<Vec<f64>> = Vec::new();
        let mut solved = !track.is_empty();
        for q in track {
            if checks.vertex_is_free(&q) {
                vertices.push(q);
            }
        }
        let cap = vertices.len() + settings.max_vertices;
        let mut keep = |q: &[f64]| {
            solved = true;
            if vertices.len() < cap && checks.vertex_is_free(q) {
                push_distinct(&mut vertices, q, settings.distinct);
            }
        };
        for from in reached {
            continue_vertex(
                self.solver,
                pose,
                from,
                self.sweep,
                settings.shift,
                &mut self.rng,
                &mut keep,
            );
        }
        let sweep_here =
            rung == 0 || (settings.sweep_every > 0 && rung.is_multiple_of(settings.sweep_every));
        if sweep_here {
            let attempts = if self.sweep.is_some() {
                settings.sweep_attempts
            } else {
                settings.sweep_attempts * settings.redundancy_steps
            };
            sample_sweep(
                self.solver,
                pose,
                self.sweep,
                attempts,
                &mut self.rng,
                &mut keep,
            );
        }
        (vertices, solved)
    }

    /// Runs the ladder along `waypoints` (the task path's, in the arm's base frame), SeqIK from
    /// each of `seeds` giving tracks of vertices; with `first`, the first rung holds that
    /// configuration alone (a planner told where the arm starts).
    pub fn run(
        &mut self,
        waypoints: &[Pose],
        seeds: &[Vec<f64>],
        first: Option<&[f64]>,
        deadline: Instant,
    ) -> Result<(Vec<Vec<f64>>, f64), Stall> {
        let rungs = rung_poses(waypoints, self.settings.substeps);
        let mut tracks = self.seqik_tracks(seeds, waypoints, rungs.len());
        let mut search = LayeredSearch::new();
        for (rung, pose) in rungs.iter().enumerate() {
            if Instant::now() >= deadline {
                return Err(Stall {
                    rung,
                    failure: LadderFailure::Budget,
                });
            }
            let reached: Vec<Vec<f64>> = search
                .reachable_last()
                .into_iter()
                .map(<[f64]>::to_vec)
                .collect();
            let track = std::mem::take(&mut tracks[rung]);
            let (vertices, solved) = match first {
                Some(q) if rung == 0 => {
                    let free = self.checks.vertex_is_free(q);
                    (if free { vec![q.to_vec()] } else { Vec::new() }, true)
                }
                _ => self.rung_vertices(rung, pose, track, &reached),
            };
            self.vertices += vertices.len();
            let empty = vertices.is_empty();
            let reachable = if rung == 0 {
                search.start(vertices)
            } else {
                let checks = &mut *self.checks;
                let mut edge_ok = |a: &[f64], b: &[f64]| checks.chord_is_valid(a, b);
                search.add_layer(vertices, self.settings.max_chord, &mut edge_ok)
            };
            if reachable == 0 {
                self.edges_tested += search.edges_tested;
                let failure = match (solved, empty) {
                    (false, _) => LadderFailure::NoIkSolution,
                    (true, true) => LadderFailure::Collision,
                    (true, false) => LadderFailure::Chord,
                };
                return Err(Stall { rung, failure });
            }
        }
        self.edges_tested += search.edges_tested;
        search.cheapest_path().ok_or(Stall {
            rung: rungs.len().saturating_sub(1),
            failure: LadderFailure::Chord,
        })
    }
}
