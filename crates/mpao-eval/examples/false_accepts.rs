//! The queries whose first accepted plan is infeasible: for every object of a split, ranks Θ for
//! its evaluation view as the query does, takes the first of the first 10 candidates the partial
//! observation accepts, and checks it in the full scene. Prints each failing one (object, try, the
//! full check's failure) and, for a base column standing on something, every static element it
//! overlaps: name, kind, how deep (the smallest inward shift of the column's sides that clears it)
//! and how many of the view's pixels show that element at all. Then the count per type.
//!
//! `cargo run --release -p mpao-eval --example false_accepts -- WORLD MODEL [SPLIT]`

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use mpao_check::base::upright_boxes_overlap;
use mpao_check::feasibility::CandidateFailure;
use mpao_check::{BaseBox, FeasibilityChecker, SphereModel};
use mpao_decode::PlanTolerances;
use mpao_query::observation::Observation;
use mpao_rank::data::{input_of_view, map_objects, view_seed};
use mpao_rank::metrics::ranking;
use mpao_rank::ranker::Ranker;
use mpao_render::rgbd::OBJECT_ID_BASE;
use mpao_render::views::{sample_views, ViewSettings};
use mpao_robot::panda;
use mpao_search::search::TargetScene;
use mpao_search::theta::ThetaSet;
use mpao_world::io::load_world;
use mpao_world::{ElementKind, OrientedBox, Split};

/// Tries per query, as in the 10-try target.
const TRIES: usize = 10;

/// How far the column's sides must move inward (m, to 1 mm) before it clears `obstacle`.
fn overlap_depth(column: &OrientedBox, obstacle: &OrientedBox) -> f64 {
    let (mut clear, mut overlapping) = (column.half_extents.x.min(column.half_extents.y), 0.0);
    while clear - overlapping > 1e-3 {
        let mid = 0.5 * (clear + overlapping);
        let mut shrunk = *column;
        shrunk.half_extents.x -= mid;
        shrunk.half_extents.y -= mid;
        if upright_boxes_overlap(&shrunk, obstacle) {
            overlapping = mid;
        } else {
            clear = mid;
        }
    }
    clear
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: false_accepts WORLD MODEL [SPLIT]");
        std::process::exit(2);
    }
    let world_dir = Path::new(&args[1]);
    let ranker = Ranker::load(Path::new(&args[2])).expect("model");
    let split = Split::parse(args.get(3).map_or("test", String::as_str)).expect("split");
    let world = load_world(world_dir).expect("world");
    let theta = ThetaSet::read(&world_dir.join("theta.json"), 7).expect("theta.json");
    let chain = panda::chain(panda::TCP_LINK).unwrap();
    let model = SphereModel::panda(&chain).unwrap();
    let substeps = ranker.info().options.seqik_substeps;
    let lines: Mutex<Vec<(String, &'static str, String)>> = Mutex::default();
    map_objects(&world, split, &|scene, render_scene, i| {
        let object = &scene.objects[i];
        let Some(view) = sample_views(
            scene,
            render_scene,
            i,
            1,
            view_seed(0, split),
            ViewSettings::default(),
        )
        .pop() else {
            return;
        };
        let observation = Observation::from_view(scene, i, &view);
        let target = TargetScene::new(scene, i);
        let tolerances = PlanTolerances::default();
        let mut full = FeasibilityChecker::new(
            &chain,
            &model,
            &target.collider,
            &target.scene,
            object,
            tolerances,
        );
        full.set_substeps(substeps);
        let order = ranking(
            &ranker
                .query_scores(&input_of_view(&view, ranker.config()), object)
                .0,
        );
        // The query's walk: candidates refused before decoding are not tries.
        let mut labeler = observation.labeler(&chain, &model, i, &theta);
        labeler.substeps = substeps;
        let (Some((c, _)), tries) = labeler.first_feasible_decoding(&order, TRIES) else {
            return;
        };
        let candidate = theta.candidate(object, c);
        let Some(failure) = full.check(&candidate).failure else {
            return;
        };
        let mut line = format!("try {}: {failure:?}", tries.decoded);
        if failure == CandidateFailure::BasePlacement {
            let column = candidate.base_box(&BaseBox::default());
            for (e, element) in target.scene.static_elements.iter().enumerate() {
                if element.kind == ElementKind::Floor
                    || !upright_boxes_overlap(&column, &element.shape)
                {
                    continue;
                }
                // Static element e is drawn with instance id e + 1 (`mpao_render::rgbd`); the
                // closed neighbours appended after them (`closed_<object id>[_handle]`) are drawn
                // as their objects.
                let drawn_as = if e < scene.static_elements.len() {
                    Some(e + 1)
                } else {
                    let id = element.name["closed_".len()..].trim_end_matches("_handle");
                    scene
                        .objects
                        .iter()
                        .position(|o| o.id == id)
                        .map(|j| usize::from(OBJECT_ID_BASE) + j)
                };
                let pixels = view
                    .image
                    .ids
                    .iter()
                    .filter(|&&id| Some(usize::from(id)) == drawn_as)
                    .count();
                line += &format!(
                    "; {} ({:?}) {:.3} m deep, {pixels} px in view",
                    element.name,
                    element.kind,
                    overlap_depth(&column, &element.shape)
                );
            }
        }
        lines
            .lock()
            .unwrap()
            .push((object.id.clone(), object.articulation.as_str(), line));
    });
    let mut lines = lines.into_inner().unwrap();
    lines.sort();
    let mut per_type: BTreeMap<&str, usize> = BTreeMap::new();
    for (id, kind, line) in &lines {
        println!("{id} {kind} {line}");
        *per_type.entry(kind).or_default() += 1;
    }
    println!(
        "queries whose first accepted plan (within {TRIES} tries) is infeasible: {per_type:?}"
    );
}
