//! The ranking network: output layout, the prior start, the loss against its closed form,
//! weights round trips, and training that resumes from a checkpoint exactly.

use burn::tensor::{Device, Tensor, TensorData};
use mpao_rank::data::Sample;
use mpao_rank::input::{Augmentation, InputImage};
use mpao_rank::model::{bce_with_logits, listwise_cross_entropy, prior_logits, RankNetConfig};
use mpao_rank::store::{load_weights, save_model, ModelInfo};
use mpao_rank::train::{evaluate, train, TrainEvent, TrainInit, TrainOptions};
use mpao_search::theta::SIZE;
use mpao_world::ArticulationType;

/// burn's CPU device has one random stream per process: tests that seed and initialise networks
/// take turns, as separate processes would.
static DEVICE: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn tiny() -> RankNetConfig {
    RankNetConfig {
        blocks: [1, 1, 1, 1],
        width: 4,
        hidden: 16,
        head_channels: 8,
        input_width: 32,
        input_height: 24,
    }
}

fn samples(n: usize) -> Vec<Sample> {
    (0..n)
        .map(|k| {
            let rgb = (0..32 * 24 * 3)
                .map(|i| ((i * 7 + k * 31) % 251) as u8)
                .collect();
            let labels = (0..SIZE).map(|i| u8::from((i + k) % 97 == 0)).collect();
            Sample {
                object: format!("o{k}"),
                articulation: ArticulationType::Prismatic,
                image: InputImage {
                    width: 32,
                    height: 24,
                    rgb,
                    marker: [16.0, 12.0],
                },
                labels,
            }
        })
        .collect()
}

#[test]
fn an_untrained_network_ranks_by_its_prior_in_candidate_order() {
    let _turn = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let device = Device::flex();
    device.seed(1);
    let config = tiny();
    let mut net = config.init(&device);
    // A prior that prefers high indices, with distinct values per channel, row and column.
    let counts: Vec<f64> = (0..SIZE).map(|i| (i % 50) as f64).collect();
    let logits = prior_logits(&counts, 60);
    net.set_prior_logits(&logits, &device);
    let s = &samples(1)[0];
    let (out, _) = evaluate(&net, &config, std::slice::from_ref(s), 1, &device);
    assert_eq!(out[0].len(), SIZE);
    for (i, (&a, &b)) in out[0].iter().zip(&logits).enumerate() {
        assert!((a - b).abs() < 0.2, "candidate {i}: {a} vs prior {b}");
    }
}

#[test]
fn loss_matches_the_closed_form() {
    let _turn = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let device = Device::flex();
    let x = [-30.0f32, -2.0, 0.0, 0.5, 40.0];
    let y = [0.0f32, 1.0, 1.0, 0.0, 1.0];
    let expect: f64 = x
        .iter()
        .zip(&y)
        .map(|(&x, &y)| {
            let (x, y) = (f64::from(x), f64::from(y));
            let p = 1.0 / (1.0 + (-x).exp());
            -(y * p.max(1e-300).ln() + (1.0 - y) * (1.0 - p).max(1e-300).ln())
        })
        .sum::<f64>()
        / 5.0;
    let loss = bce_with_logits(
        Tensor::<2>::from_data(TensorData::new(x.to_vec(), [1, 5]), &device),
        Tensor::<2>::from_data(TensorData::new(y.to_vec(), [1, 5]), &device),
    );
    let got = f64::from(loss.into_data().try_to_vec::<f32>().unwrap()[0]);
    assert!((got - expect).abs() < 1e-5, "{got} vs {expect}");
}

#[test]
fn training_resumes_exactly_and_weights_round_trip() {
    let _turn = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mpao_rank_resume");
    let _ = std::fs::remove_dir_all(&dir);
    let (train_set, val) = (samples(6), samples(2));
    let config = tiny();
    let options = |epochs| TrainOptions {
        epochs,
        batch_size: 3,
        learning_rate: 1e-3,
        seed: 5,
        listwise_weight: 0.05,
        seqik_substeps: mpao_decode::DEFAULT_SUBSTEPS,
        augmentation: Augmentation::default(),
        ..TrainOptions::default()
    };
    let init = TrainInit::default();
    let straight = train(
        &dir.join("a"),
        config,
        &options(2),
        &train_set,
        &val,
        &init,
        &mut |_| {},
    )
    .unwrap();
    // Run b is killed right after its first epoch's checkpoint, then rerun with the same arguments.
    let killed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        train(
            &dir.join("b"),
            config,
            &options(2),
            &train_set,
            &val,
            &init,
            &mut |e| {
                if let TrainEvent::Epoch(_) = e {
                    panic!("killed");
                }
            },
        )
    }));
    assert!(killed.is_err());
    let resumed = train(
        &dir.join("b"),
        config,
        &options(2),
        &train_set,
        &val,
        &init,
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(straight.len(), 2);
    assert_eq!(resumed.len(), 2);
    assert_eq!(straight[1].train_loss, resumed[1].train_loss);
    assert_eq!(straight[1].val_loss, resumed[1].val_loss);
    // Going on with labels of another decoder is refused, naming the checkpoint.
    let other_decoder = TrainOptions {
        seqik_substeps: 1,
        ..options(3)
    };
    let refused = train(
        &dir.join("b"),
        config,
        &other_decoder,
        &train_set,
        &val,
        &init,
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        refused.contains("state.json") && refused.contains("3 substeps, these have 1"),
        "{refused}"
    );
    let device = Device::flex();
    let a = load_weights(
        config.init(&device),
        &dir.join("a/model.safetensors"),
        false,
    )
    .unwrap();
    let b = load_weights(
        config.init(&device),
        &dir.join("b/model.safetensors"),
        false,
    )
    .unwrap();
    let (sa, _) = evaluate(&a, &config, &val, 2, &device);
    let (sb, _) = evaluate(&b, &config, &val, 2, &device);
    assert_eq!(sa, sb);
    // Save → load gives the same scores.
    let info = ModelInfo {
        format: "mpao-ranknet".into(),
        config,
        options: options(2),
        metrics: straight,
    };
    save_model(&dir.join("c"), &a, &info).unwrap();
    let c = load_weights(
        config.init(&device),
        &dir.join("c/model.safetensors"),
        false,
    )
    .unwrap();
    let (sc, _) = evaluate(&c, &config, &val, 2, &device);
    assert_eq!(sa, sc);
    // A file of another architecture is refused with the file's name.
    let other = RankNetConfig {
        hidden: 8,
        ..config
    };
    let err =
        load_weights(other.init(&device), &dir.join("c/model.safetensors"), false).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("model.safetensors"), "{err}");
    // It names the first tensor that differs (by name: `fc1.bias`, hidden 16 against 8), with both
    // shapes and both files, and no library dump.
    assert!(
        text.contains(
            "tensor `fc1.bias` has shape [16] in the weights, but the architecture needs [8]"
        ),
        "{err}"
    );
    assert!(
        text.contains("model.json") && text.contains("different models"),
        "{err}"
    );
    assert!(!text.contains('{') && !text.contains("burn"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn listwise_loss_matches_the_closed_form() {
    let _turn = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let device = Device::flex();
    // Row 0: positives 1 and 2 → −(log p1 + log p2)/2; row 1: none → not counted.
    let x = [0.5f32, 1.0, -1.0, 2.0, 0.0, 0.0];
    let y = [0.0f32, 1.0, 1.0, 0.0, 0.0, 0.0];
    let z: f64 = x[..3].iter().map(|&v| f64::from(v).exp()).sum();
    let expect = -((1.0f64.exp() / z).ln() + ((-1.0f64).exp() / z).ln()) / 2.0;
    let loss = listwise_cross_entropy(
        Tensor::<2>::from_data(TensorData::new(x.to_vec(), [2, 3]), &device),
        Tensor::<2>::from_data(TensorData::new(y.to_vec(), [2, 3]), &device),
    );
    let got = f64::from(loss.into_data().try_to_vec::<f32>().unwrap()[0]);
    assert!((got - expect).abs() < 1e-5, "{got} vs {expect}");
}
