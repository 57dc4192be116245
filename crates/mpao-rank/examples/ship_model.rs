//! Packs a trained model directory (from `mpao train`) as the shipped model: `model.json`, the Θ,
//! the priors and `metrics.csv` copied, the weights rewritten in half precision (half the size;
//! batch-norm statistics stay f32).
//!
//! `cargo run --release -p mpao-rank --example ship_model -- MODEL_DIR crates/mpao-rank/shipped/paper-seed0`

use std::path::PathBuf;

use burn::tensor::Device;
use mpao_rank::model_dir::ModelDir;
use mpao_rank::store::save_weights_f16;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [from, to] = args.as_slice() else {
        return Err("usage: ship_model MODEL_DIR OUT_DIR".into());
    };
    let (from, to) = (PathBuf::from(from), PathBuf::from(to));
    let source = ModelDir::at(&from);
    let (network, _) = source.network(&Device::flex())?;
    source
        .theta(mpao_robot::panda::DOF)?
        .ok_or("the model records no Θ")?;
    source.prior()?;
    source
        .task_prior()?
        .ok_or("the model has no task_prior.json")?;
    std::fs::create_dir_all(&to)?;
    for name in [
        "model.json",
        "theta.json",
        "prior.json",
        "task_prior.json",
        "metrics.csv",
    ] {
        std::fs::copy(from.join(name), to.join(name))?;
    }
    save_weights_f16(&network, &to.join("model.safetensors"))?;
    let size = std::fs::metadata(to.join("model.safetensors"))?.len();
    println!(
        "wrote {} ({:.1} MB of weights)",
        to.display(),
        size as f64 / 1e6
    );
    Ok(())
}
