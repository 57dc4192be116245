//! Where SeqIK stops: for every candidate of the first N objects of each articulation type (train
//! split) that stands free and is within reach, the waypoint at which SeqIK fails and why.
//!
//! `cargo run --release -p mpao-search --example seqik_failures -- WORLD [N]`

use std::collections::BTreeMap;
use std::path::Path;

use mpao_check::feasibility::CandidateFailure;
use mpao_check::{FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_robot::panda;
use mpao_search::label::{reach_bound, waypoint_out_of_reach};
use mpao_search::search::TargetScene;
use mpao_search::theta::{ThetaSet, SIZE};
use mpao_world::io::load_world;
use mpao_world::{ArticulationType, Split};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let world_dir = Path::new(&args[1]);
    let per_type: usize = args.get(2).map_or(10, |n| n.parse().unwrap());
    let world = load_world(world_dir).expect("world");
    let theta = ThetaSet::read(&world_dir.join("theta.json"), 7).expect("theta.json");
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let reach = reach_bound(&chain);
    for kind in ArticulationType::ALL {
        let mut tally: BTreeMap<String, usize> = BTreeMap::new();
        let mut done = 0;
        for scene in world.scenes.iter().filter(|s| s.split == Split::Train) {
            for (index, object) in scene.objects.iter().enumerate() {
                if object.articulation != kind {
                    continue;
                }
                if done == per_type {
                    break;
                }
                done += 1;
                let target = TargetScene::new(scene, index);
                let mut checker = FeasibilityChecker::new(
                    &chain,
                    &model,
                    &target.collider,
                    &target.scene,
                    object,
                    PlanTolerances::default(),
                );
                for i in 0..SIZE {
                    let candidate = theta.candidate(object, i);
                    if waypoint_out_of_reach(&reach, checker.scene_waypoints(), &candidate) {
                        continue;
                    }
                    let out = checker.check(&candidate);
                    let key = match out.failure {
                        None => "feasible".to_string(),
                        Some(CandidateFailure::BasePlacement) => continue,
                        Some(CandidateFailure::Seqik(f)) => {
                            format!("seqik w{} {}", f.waypoint, f.reason.as_str())
                        }
                        Some(CandidateFailure::Plan(p)) => format!("plan {p:?}")
                            .split([' ', '{'])
                            .take(2)
                            .collect::<Vec<_>>()
                            .join(" "),
                    };
                    *tally.entry(key).or_default() += 1;
                }
            }
        }
        println!("{} ({done} objects)", kind.as_str());
        for (k, v) in &tally {
            println!("  {k:40} {v}");
        }
    }
}
