//! Why the ladder's first rung has no free vertex: for each object id given, IK solutions at the
//! first waypoint from Θ's bases, and what each collides with.
//!
//! `cargo run --release -p mpao-plan --example ladder_probe -- WORLD OBJECT…`

use std::collections::BTreeMap;

use mpao_check::{FeasibilityChecker, Robot};
use mpao_decode::{IkParams, IkSolver, PlanTolerances};
use mpao_plan::ladder::planner::base_placements;
use mpao_plan::ladder::sampler::{sample_sweep, RedundancySweep};
use mpao_search::label::{reach_bound, waypoint_out_of_reach};
use mpao_search::search::{fixed_order, TargetScene};
use mpao_search::theta::ThetaSet;
use rand::SeedableRng;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = std::path::Path::new(&args[0]);
    let world = mpao_world::io::load_world(dir).expect("world");
    let robot = Robot::panda().unwrap();
    let theta = ThetaSet::read(&dir.join("theta.json"), 7).expect("theta");
    let sweep = RedundancySweep::for_chain(&robot.chain, 16);
    for id in &args[1..] {
        let (si, oi) = world
            .scenes
            .iter()
            .enumerate()
            .find_map(|(si, s)| {
                s.objects
                    .iter()
                    .position(|o| &o.id == id)
                    .map(|oi| (si, oi))
            })
            .expect("object id");
        let target = TargetScene::new(&world.scenes[si], oi);
        let object = &target.scene.objects[oi];
        let mut checker = FeasibilityChecker::new(
            &robot.chain,
            &robot.spheres,
            &target.collider,
            &target.scene,
            object,
            PlanTolerances::default(),
        );
        let mut solver = IkSolver::new(&robot.chain, IkParams::default());
        let reach = reach_bound(&robot.chain);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut tally: BTreeMap<String, usize> = BTreeMap::new();
        for (c, _) in base_placements(
            object,
            &theta,
            &fixed_order(0),
            mpao_plan::ladder::BaseGrid::Theta,
        ) {
            if !checker.prepare_configuration_checks(&c)
                || waypoint_out_of_reach(&reach, checker.scene_waypoints(), &c)
            {
                continue;
            }
            let pose = c.scene_from_base().inverse() * checker.scene_waypoints()[0];
            let mut solutions = Vec::new();
            sample_sweep(&mut solver, &pose, sweep.as_ref(), 2, &mut rng, &mut |q| {
                solutions.push(q.to_vec())
            });
            for q in solutions {
                let key = match checker.chord_failure(&q, &q) {
                    None => "free".to_string(),
                    Some(f) => format!("{f:?}")
                        .split_whitespace()
                        .take(6)
                        .collect::<Vec<_>>()
                        .join(" "),
                };
                *tally.entry(key).or_default() += 1;
            }
        }
        println!(
            "{id} ({:?}, {:?}): {tally:?}",
            object.category, object.articulation
        );
    }
}
