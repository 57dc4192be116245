//! Where the partial observation disagrees with the full scene, candidate by candidate: for every
//! object of a split, labels all of Θ against the observation of the object's evaluation view and
//! compares with the full-scene labels of a label dataset (`mpao label`). Prints the disagreements
//! by (articulation, full-scene reason, observed reason) and the objects that lose every feasible
//! candidate or gain infeasible ones. With a model, also each object's rank (in the model's order)
//! of the first candidate feasible in the full scene and of the first the observation accepts,
//! and success within k tries of both: the ranking's share and the observation's share of a miss.
//!
//! `cargo run --release -p mpao-eval --example observation_gap -- WORLD LABELS [SPLIT [MODEL]]`

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use mpao_check::SphereModel;
use mpao_query::observation::Observation;
use mpao_rank::data::{input_of_view, map_objects, view_seed};
use mpao_rank::metrics::ranking;
use mpao_rank::ranker::Ranker;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_robot::panda;
use mpao_search::dataset::{object_path, read_object};
use mpao_search::label::{CandidateLabel, Reason};
use mpao_search::theta::ThetaSet;
use mpao_world::io::load_world;
use mpao_world::Split;

/// One object's comparison.
struct ObjectRow {
    id: String,
    kind: &'static str,
    full_feasible: usize,
    accepted_feasible: usize,
    accepted_infeasible: usize,
    /// Tries (0-based) to the first full-feasible candidate in the model's order, skipping what
    /// the full scene refuses before decoding.
    oracle_rank: Option<usize>,
    /// Tries (0-based) to the first candidate the observation accepts, skipping what the
    /// observation refuses before decoding, and whether it is full-feasible.
    passing: Option<(usize, bool)>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: observation_gap WORLD LABELS [SPLIT [MODEL]]");
        std::process::exit(2);
    }
    let (world_dir, labels_dir) = (Path::new(&args[1]), Path::new(&args[2]));
    let split = Split::parse(args.get(3).map_or("test", String::as_str)).expect("split");
    let world = load_world(world_dir).expect("world");
    let theta = ThetaSet::read(&world_dir.join("theta.json"), 7).expect("theta.json");
    let ranker = args
        .get(4)
        .map(|m| Ranker::load(Path::new(m)).expect("model"));
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let tally: Mutex<BTreeMap<(&str, &str, &str), usize>> = Mutex::default();
    let rows: Mutex<Vec<ObjectRow>> = Mutex::default();
    map_objects(&world, split, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let views = sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(0, split),
            ViewSettings::default(),
        );
        let Some(view) = views.first() else {
            return;
        };
        let full = read_object(&object_path(labels_dir, &object.id)).expect("labels");
        let observation = Observation::from_view(scene, i, view);
        let observed = observation.labeler(&chain, &model, i, &theta).label_all();
        let kind = object.articulation.as_str();
        let mut row = ObjectRow {
            id: object.id.clone(),
            kind,
            full_feasible: 0,
            accepted_feasible: 0,
            accepted_infeasible: 0,
            oracle_rank: None,
            passing: None,
        };
        {
            let mut t = tally.lock().unwrap();
            for (f, o) in full.iter().zip(&observed) {
                if f.feasible() != o.feasible() {
                    *t.entry((kind, f.reason.as_str(), o.reason.as_str()))
                        .or_default() += 1;
                }
                row.full_feasible += usize::from(f.feasible());
                row.accepted_feasible += usize::from(f.feasible() && o.feasible());
                row.accepted_infeasible += usize::from(!f.feasible() && o.feasible());
            }
        }
        if let Some(r) = &ranker {
            let order = ranking(&r.query_scores(&input_of_view(view, r.config()), object).0);
            // Tries as the query counts them: candidates refused before decoding (out of reach,
            // base placement) by the scene the walk checks against are skipped.
            let decoded = |labels: &[CandidateLabel]| -> Vec<usize> {
                order
                    .iter()
                    .copied()
                    .filter(|&c| {
                        !matches!(labels[c].reason, Reason::OutOfReach | Reason::BasePlacement)
                    })
                    .collect()
            };
            row.oracle_rank = decoded(&full).iter().position(|&c| full[c].feasible());
            let walk = decoded(&observed);
            row.passing = walk
                .iter()
                .position(|&c| observed[c].feasible())
                .map(|k| (k, full[walk[k]].feasible()));
        }
        rows.lock().unwrap().push(row);
    });
    println!("candidates where the observation disagrees (articulation, full scene, observation):");
    for (k, n) in tally.into_inner().unwrap() {
        println!("  {k:?}: {n}");
    }
    let mut rows = rows.into_inner().unwrap();
    rows.sort_by(|a, b| a.id.cmp(&b.id));
    println!("objects losing every feasible candidate or gaining infeasible ones:");
    for r in rows.iter().filter(|r| r.full_feasible > 0) {
        if r.accepted_feasible == 0 || r.accepted_infeasible > 0 {
            println!(
                "  {} {}: {} feasible, the observation accepts {} of them and {} infeasible",
                r.id, r.kind, r.full_feasible, r.accepted_feasible, r.accepted_infeasible
            );
        }
    }
    if ranker.is_none() {
        return;
    }
    println!("success within k tries: ranking with the full check (oracle) / the query");
    for kind in ["prismatic", "vertical_hinge", "down_hinge", "up_hinge"] {
        let of_kind: Vec<&ObjectRow> = rows.iter().filter(|r| r.kind == kind).collect();
        let feasible = of_kind.iter().filter(|r| r.full_feasible > 0).count();
        let mut line = format!("  {kind} ({} objects, {feasible} feasible):", of_kind.len());
        for k in [1, 5, 10, 20, 100] {
            let oracle = of_kind
                .iter()
                .filter(|r| r.oracle_rank.is_some_and(|x| x < k))
                .count();
            let query = of_kind
                .iter()
                .filter(|r| r.passing.is_some_and(|(x, ok)| ok && x < k))
                .count();
            line += &format!(" @{k} {oracle}/{query}");
        }
        println!("{line}");
    }
}
