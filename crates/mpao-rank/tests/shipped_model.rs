//! The models that ship inside mpao (fixed base and base motion): each must be of the world, Θ
//! and decoder mpao makes today (retrain it with the commands in docs/learning.md when this
//! fails), and their half-precision weights load and round-trip exactly.

use burn::tensor::Device;
use mpao_decode::whole_body::BaseMotion;
use mpao_rank::input::InputImage;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::ranker::Ranker;
use mpao_rank::store::save_weights_f16;
use mpao_robot::panda;
use mpao_search::dataset::world_hash;
use mpao_search::search::{select_theta, THETA_SELECTION};
use mpao_world::generate::{generate_world, Preset};

const RETRAIN: &str = "the shipped model no longer matches what mpao makes: retrain it on the \
                       `paper` preset with the commands in docs/learning.md (\"The shipped model\")";

#[test]
fn the_shipped_models_are_of_todays_paper_world_theta_and_decoder() {
    let world = generate_world(Preset::Paper, 0);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("shipped-model-paper-world");
    let _ = std::fs::remove_dir_all(&dir);
    mpao_world::io::save_world(&world, &dir).unwrap();
    let world_hash = world_hash(&dir).unwrap();
    let robot = mpao_check::Robot::panda().unwrap();
    let d = THETA_SELECTION;
    let (selected, _) = select_theta(&robot, &world, d.pool, d.sample_objects, d.seed, &|| {});
    for motion in [BaseMotion::Fixed, BaseMotion::Holonomic] {
        let shipped = ModelDir::shipped_for(motion);
        let info = shipped.info().unwrap();
        let of = shipped.describe();
        assert_eq!(
            info.options.labels_world_hash.as_deref(),
            Some(world_hash.as_str()),
            "{of}: world: {RETRAIN}"
        );
        let theta = shipped
            .theta(panda::DOF)
            .unwrap()
            .expect("the shipped model carries its Θ");
        assert_eq!(theta.hash(), selected.hash(), "{of}: Θ: {RETRAIN}");
        assert_eq!(
            info.options.theta_hash.as_deref(),
            Some(selected.hash().as_str()),
            "{of}: Θ: {RETRAIN}"
        );
        assert_eq!(
            info.options.seqik_substeps,
            mpao_decode::DEFAULT_SUBSTEPS,
            "{of}: decoder: {RETRAIN}"
        );
        assert_eq!(info.options.base_motion, motion, "{of}: base motion");
        assert_eq!(shipped.base_motion().unwrap(), motion);
        assert!(shipped.prior().is_ok() && shipped.task_prior().unwrap().is_some());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A deterministic image of the network's input size, its bytes shifted by `offset`.
fn image(width: usize, height: usize, offset: usize) -> InputImage {
    InputImage {
        width,
        height,
        rgb: (0..width * height * 3)
            .map(|i| ((i * 37 + offset) % 251) as u8)
            .collect(),
        marker: [width as f32 / 2.0, height as f32 / 2.0],
    }
}

#[test]
fn the_half_precision_weights_round_trip_exactly() {
    for motion in [BaseMotion::Fixed, BaseMotion::Holonomic] {
        round_trips(&ModelDir::shipped_for(motion), &format!("{motion:?}"));
    }
}

/// `shipped`'s network scores depend on the image, and written again in half precision and read
/// back it is the same network, bit for bit.
fn round_trips(shipped: &ModelDir, tag: &str) {
    let ranker = Ranker::open(shipped).unwrap();
    let c = ranker.config();
    let input = image(c.input_width, c.input_height, 0);
    let (scores, _) = ranker.scores(&input);
    assert_eq!(scores.len(), mpao_search::theta::SIZE);
    assert!(scores.iter().all(|s| s.is_finite()));
    // The scores depend on the image (the network is not a constant).
    let (other, _) = ranker.scores(&image(c.input_width, c.input_height, 64));
    assert!(scores.iter().zip(&other).any(|(a, b)| a != b));
    // Written again in half precision and read back: the same network, bit for bit.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("shipped-model-round-trip-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let (network, _) = shipped.network(&Device::flex()).unwrap();
    save_weights_f16(&network, &dir.join("model.safetensors")).unwrap();
    std::fs::write(
        dir.join("model.json"),
        serde_json::to_vec(ranker.info()).unwrap(),
    )
    .unwrap();
    let again = Ranker::open(&ModelDir::at(&dir)).unwrap();
    assert_eq!(again.scores(&input).0, scores);
    let _ = std::fs::remove_dir_all(&dir);
}
