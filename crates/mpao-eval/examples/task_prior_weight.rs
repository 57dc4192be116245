//! Chooses the task prior's weight: ranks one view of every object of a split (validation by
//! default) by f's logits shifted by `w ×` the task prior for several `w`, and prints success
//! within k tries judged by the full-scene labels (the ranking alone, no partial observation).
//!
//! `cargo run --release -p mpao-eval --example task_prior_weight -- WORLD LABELS MODEL [SPLIT]`

use std::collections::BTreeMap;
use std::path::Path;

use mpao_rank::data::{input_of_view, map_objects, read_labels, view_seed};
use mpao_rank::metrics::{first_hit, ranking};
use mpao_rank::ranker::Ranker;
use mpao_rank::task_prior::TaskPrior;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_world::io::load_world;
use mpao_world::Split;

const WEIGHTS: [f32; 5] = [0.0, 0.25, 0.5, 1.0, 2.0];

/// One object's type and, per weight, the rank of its first feasible candidate.
type ObjectRanks = (&'static str, Vec<Option<usize>>);

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: task_prior_weight WORLD LABELS MODEL [SPLIT]");
        std::process::exit(2);
    }
    let (world_dir, labels_dir) = (Path::new(&args[1]), Path::new(&args[2]));
    let ranker = Ranker::load(Path::new(&args[3])).expect("model");
    let split = Split::parse(args.get(4).map_or("val", String::as_str)).expect("split");
    let world = load_world(world_dir).expect("world");
    let labels_set =
        mpao_search::dataset::LabelSet::open(labels_dir, world_dir).expect("labels of this world");
    let prior = TaskPrior::from_labels(&world, &labels_set).expect("training labels");
    let rows: Vec<Option<ObjectRanks>> = map_objects(&world, split, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let view = sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(0, split),
            ViewSettings::default(),
        )
        .into_iter()
        .next()?;
        let labels = read_labels(&labels_set, &object.id).expect("labels");
        let scores = ranker.scores(&input_of_view(&view, ranker.config())).0;
        let ranks = WEIGHTS
            .iter()
            .map(|&w| {
                let mut shifted = scores.clone();
                prior.condition_with(&mut shifted, object, w);
                first_hit(&ranking(&shifted), &labels)
            })
            .collect();
        Some((object.articulation.as_str(), ranks))
    });
    let mut by_type: BTreeMap<&str, Vec<&Vec<Option<usize>>>> = BTreeMap::new();
    for (kind, ranks) in rows.iter().flatten() {
        by_type.entry(kind).or_default().push(ranks);
    }
    println!("| type | w | objects | solvable | @1 | @5 | @10 | @20 |\n|---|---|---|---|---|---|---|---|");
    for (kind, objects) in &by_type {
        for (wi, w) in WEIGHTS.iter().enumerate() {
            let at = |k: usize| {
                objects
                    .iter()
                    .filter(|r| r[wi].is_some_and(|x| x <= k))
                    .count()
            };
            println!(
                "| {kind} | {w} | {} | {} | {} | {} | {} | {} |",
                objects.len(),
                objects.iter().filter(|r| r[wi].is_some()).count(),
                at(1),
                at(5),
                at(10),
                at(20)
            );
        }
    }
}
