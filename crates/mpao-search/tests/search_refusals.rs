//! Full search says why it found nothing: a handle the hand cannot close around is refused
//! before any candidate is tried, and an object where every candidate fails names the verdict
//! most of them stopped at.

use mpao_check::Robot;
use mpao_search::search::{fixed_order, search_split, Decoding};
use mpao_search::theta::{random_arm_pool, ThetaSet};
use mpao_world::generate::{generate_world, Preset};
use mpao_world::{Category, Split};

#[test]
fn a_pull_too_close_to_its_face_is_refused_untried_and_failures_name_their_stage() {
    let robot = Robot::panda().unwrap();
    let mut world = generate_world(Preset::Small, 0);
    let scene = world
        .scenes
        .iter_mut()
        .find(|s| s.split == Split::Train)
        .unwrap();
    let slim = scene
        .objects
        .iter_mut()
        .find(|o| o.category == Category::Drawer)
        .unwrap();
    // The pull 8 mm off the face: the Panda's fingertips reach 10.1 mm past the grasp point.
    let f = &slim.face;
    let standoff = (slim.handle.position - f.center).dot(&f.normal);
    slim.handle.position += f.normal * (0.008 - standoff);
    let slim_id = slim.id.clone();
    let theta = ThetaSet {
        arms: random_arm_pool(&robot.chain, 10, 3),
        provenance: "test".into(),
        ..Default::default()
    };
    let results = search_split(
        &robot.chain,
        &robot.spheres,
        &world,
        Split::Train,
        &theta,
        &fixed_order(0),
        &Decoding::fixed(3),
        &|| {},
    );
    let refused = results.iter().find(|r| r.object == slim_id).unwrap();
    assert_eq!((refused.found, refused.tries), (None, 0));
    let why = refused.refused.as_deref().unwrap();
    assert!(why.contains("stands 8.0 mm off the face"), "{why}");
    assert!(why.contains("need ≥ 10.1 mm"), "{why}");
    // Every other object was searched; those with no plan say what stopped most candidates.
    let others: Vec<_> = results.iter().filter(|r| r.object != slim_id).collect();
    assert!(others.iter().all(|r| r.refused.is_none() && r.tries > 0));
    let failed: Vec<_> = others.iter().filter(|r| r.found.is_none()).collect();
    assert!(!failed.is_empty());
    for r in failed {
        let stage = r.dominant_failure.unwrap();
        assert!(
            mpao_search::label::Reason::ALL
                .iter()
                .any(|x| x.as_str() == stage && stage != "feasible"),
            "{stage}"
        );
    }
    assert!(others
        .iter()
        .filter(|r| r.found.is_some())
        .all(|r| r.dominant_failure.is_none()));
}
