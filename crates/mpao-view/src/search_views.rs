//! The 3D views of a full-information search's found plans (`mpao search --report DIR`'s
//! `plans/`): each found candidate decoded again with the search's decoding and drawn, and an
//! index linking them.

use std::path::Path;

use mpao_check::{FeasibilityChecker, Robot};
use mpao_decode::PlanTolerances;
use mpao_search::search::{Decoding, ObjectSearch, TargetScene};
use mpao_search::theta::ThetaSet;
use mpao_world::World;

use crate::drawn_plan::{draw_plan, PlanToDraw, WrittenView};
use crate::ViewError;

/// What a search's views are drawn from.
pub struct SearchViews<'a> {
    /// The searched world.
    pub world: &'a World,
    /// The Θ it searched.
    pub theta: &'a ThetaSet,
    /// The robot.
    pub robot: &'a Robot,
    /// The decoding it searched with.
    pub decoding: Decoding<'a>,
}

impl SearchViews<'_> {
    /// Decodes the first `limit` found plans of `results` again and writes their views under
    /// `dir/OBJECT/`, with `dir/index.md` linking them; returns the views written.
    pub fn write(
        &self,
        dir: &Path,
        results: &[ObjectSearch],
        limit: usize,
    ) -> Result<Vec<WrittenView>, ViewError> {
        let found: Vec<(&ObjectSearch, usize)> = results
            .iter()
            // Plans from between Θ's cells are not Θ's candidates: their views are not redrawn.
            .filter(|r| !r.between_cells)
            .filter_map(|r| r.found.map(|i| (r, i)))
            .take(limit)
            .collect();
        let mut written = Vec::new();
        if found.is_empty() {
            return Ok(written);
        }
        let mut index = String::from("# 3D views of the found plans\n\nOpen a page from disk, or serve it with `mpao view DIR`.\n\n");
        for (r, i) in found {
            if let Some(view) = self.draw_one(dir, r, i)? {
                index += &format!(
                    "- [{}]({}/plan.html) ({}, candidate {i})\n",
                    r.object,
                    r.object,
                    r.articulation.as_str()
                );
                written.push(view);
            }
        }
        crate::write_atomically(&dir.join("index.md"), index.as_bytes())?;
        Ok(written)
    }

    /// Decodes candidate `i` of `r`'s object again and draws it under `dir/OBJECT/`; `None` when
    /// SeqIK decodes no state.
    fn draw_one(
        &self,
        dir: &Path,
        r: &ObjectSearch,
        i: usize,
    ) -> Result<Option<WrittenView>, ViewError> {
        let (scene, k) = self.world.object_index(&r.object).ok_or_else(|| {
            ViewError::Input(format!(
                "{}: a searched object is not in the world",
                r.object
            ))
        })?;
        let object = &scene.objects[k];
        let candidate = self.theta.candidate(object, i);
        let target = TargetScene::new(scene, k);
        let mut checker = FeasibilityChecker::new(
            &self.robot.chain,
            &self.robot.spheres,
            &target.collider,
            &target.scene,
            object,
            PlanTolerances::default(),
        );
        checker.set_substeps(self.decoding.substeps);
        checker.set_whole_body(self.decoding.whole_body);
        checker.set_base_model(self.decoding.base_model);
        checker.set_grasp_turned(r.grasp_turned);
        let outcome = checker.check(&candidate);
        let trajectory: Vec<Vec<f64>> = outcome
            .trajectory
            .chunks(checker.state_dof())
            .map(<[f64]>::to_vec)
            .collect();
        if trajectory.is_empty() {
            return Ok(None);
        }
        let title = format!(
            "mpao search: {} with candidate {i} after {} tries",
            r.object, r.tries
        );
        let plan = PlanToDraw {
            candidate: &candidate,
            trajectory: &trajectory,
            base_moves: checker.base_moves(),
            feasible: Some(outcome.is_feasible()),
            title,
        };
        draw_plan(&dir.join(&r.object), self.robot, scene, k, plan).map(Some)
    }
}
