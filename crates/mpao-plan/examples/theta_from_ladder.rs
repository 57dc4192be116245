//! Θ's arm configurations drawn from the ladder's solutions on training objects instead of
//! uniformly at random (the measurement behind docs/search.md's "Θ from the ceiling"): the
//! ladder plans an even sample of training objects per type; the first state of each plan joins
//! the paper's 20 random arms as a pool; every pool arm's feasible candidates over Θ's 704 bases
//! are counted on a sample of training objects; the 10 arms are chosen greedily to cover the most
//! (object, type-weighted) successes; the Θ is written to OUT (a world directory's theta.json).
//!
//! `cargo run --release -p mpao-plan --example theta_from_ladder -- WORLD PER_TYPE SAMPLE OUT`

use mpao_check::Robot;
use mpao_plan::ladder::{plan_objects, LadderSettings};
use mpao_search::search::{fixed_order, TargetScene, THETA_SELECTION};
use mpao_search::theta::{random_arm_pool, ThetaSet, ARMS, COLS, HEIGHTS, ROWS};
use mpao_world::{ArticulationType, Split};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = std::path::Path::new(&args[0]);
    let per_type: usize = args[1].parse().expect("PER_TYPE");
    let sample_n: usize = args[2].parse().expect("SAMPLE");
    let out = std::path::Path::new(&args[3]);
    let world = mpao_world::io::load_world(dir).expect("world");
    let robot = Robot::panda().unwrap();
    let theta = ThetaSet::read(&dir.join("theta.json"), 7).expect("theta");
    // Training objects: each type's first `per_type` in world order, for the ladder.
    let train: Vec<(usize, usize)> = world
        .scenes
        .iter()
        .enumerate()
        .filter(|(_, s)| s.split == Split::Train)
        .flat_map(|(si, s)| (0..s.objects.len()).map(move |oi| (si, oi)))
        .collect();
    let mut laddered = Vec::new();
    for t in ArticulationType::PAPER {
        let of_type: Vec<_> = train
            .iter()
            .filter(|&&(si, oi)| world.scenes[si].objects[oi].articulation == t)
            .copied()
            .collect();
        let step = (of_type.len() / per_type.max(1)).max(1);
        laddered.extend(of_type.into_iter().step_by(step).take(per_type));
    }
    let settings = LadderSettings::default();
    let results = plan_objects(
        &robot,
        &world,
        &laddered,
        &theta,
        &fixed_order(0),
        &settings,
        &|| {},
    );
    let mut pool = random_arm_pool(&robot.chain, THETA_SELECTION.pool, THETA_SELECTION.seed);
    let random = pool.len();
    for r in results
        .iter()
        .filter(|r| r.solved && r.articulation != ArticulationType::Prismatic)
    {
        pool.push(r.base.as_ref().unwrap().arm.clone());
    }
    eprintln!(
        "ladder solved {}/{} training objects; pool {} arms ({} random)",
        results.iter().filter(|r| r.solved).count(),
        results.len(),
        pool.len(),
        random
    );
    // Per pool arm, per sampled training object: feasible candidates over the 704 bases.
    let step = (train.len() / sample_n.max(1)).max(1);
    let sample: Vec<(usize, usize)> = train.iter().step_by(step).take(sample_n).copied().collect();
    let probe = ThetaSet {
        arms: pool.clone(),
        provenance: String::new(),
        heights: theta.heights,
        robot: None,
    };
    let cells = HEIGHTS.len() * ROWS * COLS;
    let counts: Vec<(ArticulationType, Vec<usize>)> = sample
        .par_iter()
        .map(|&(si, oi)| {
            let target = TargetScene::new(&world.scenes[si], oi);
            let labeler = target.labeler(&robot.chain, &robot.spheres, &probe);
            let per_arm = (0..pool.len())
                .map(|a| {
                    labeler.count_feasible(&(0..cells).map(|c| a * cells + c).collect::<Vec<_>>())
                })
                .collect();
            (world.scenes[si].objects[oi].articulation, per_arm)
        })
        .collect();
    // Greedy cover: each object counts once (weighted so every type weighs the same), the arm
    // adding the most uncovered weight first; ties to the larger feasible count, then pool order.
    let weight =
        |t: ArticulationType| 1.0 / counts.iter().filter(|(u, _)| *u == t).count().max(1) as f64;
    let mut covered = vec![false; counts.len()];
    let mut kept: Vec<usize> = Vec::new();
    while kept.len() < ARMS {
        let best = (0..pool.len())
            .filter(|a| !kept.contains(a))
            .max_by(|&a, &b| {
                let gain = |x: usize| -> (f64, usize) {
                    let g = counts
                        .iter()
                        .zip(&covered)
                        .filter(|((_, c), cov)| !**cov && c[x] > 0)
                        .map(|((t, _), _)| weight(*t))
                        .sum();
                    (g, counts.iter().map(|(_, c)| c[x]).sum())
                };
                let (ga, fa) = gain(a);
                let (gb, fb) = gain(b);
                ga.total_cmp(&gb).then(fa.cmp(&fb)).then(b.cmp(&a))
            })
            .unwrap();
        for (cov, (_, c)) in covered.iter_mut().zip(&counts) {
            *cov |= c[best] > 0;
        }
        kept.push(best);
    }
    let from_ladder = kept.iter().filter(|&&a| a >= random).count();
    let chosen = ThetaSet {
        arms: kept.iter().map(|&a| pool[a].clone()).collect(),
        provenance: format!("{} arms from a pool of {} random and {} ladder first states (ladder on {} training objects); greedy cover of {} sampled training objects, types weighted equally; {from_ladder} of the kept arms from the ladder", ARMS, random, pool.len() - random, laddered.len(), sample.len()),
        heights: theta.heights,
        robot: None,
    };
    eprintln!("{}", chosen.provenance);
    chosen.write(out).unwrap();
}
