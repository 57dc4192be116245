//! The model that ships inside mpao: the ranking network trained on the `paper` preset (seed 0),
//! its Θ and priors, embedded in the binary so `mpao plan` and `mpao eval` rank without a
//! `--model` wherever the binary is copied. How it was made: `shipped/README.md` and
//! docs/learning.md; `tests/shipped_model.rs` refuses it once the world generator, Θ or the
//! decoder it was trained for no longer match what mpao produces.

/// The shipped model's name (a directory under `crates/mpao-rank/shipped/`).
pub const NAME: &str = "paper-seed0";

/// The shipped model's files, by name.
const FILES: [(&str, &[u8]); 5] = [
    (
        "model.json",
        include_bytes!("../shipped/paper-seed0/model.json"),
    ),
    (
        "model.safetensors",
        include_bytes!("../shipped/paper-seed0/model.safetensors"),
    ),
    (
        "theta.json",
        include_bytes!("../shipped/paper-seed0/theta.json"),
    ),
    (
        "prior.json",
        include_bytes!("../shipped/paper-seed0/prior.json"),
    ),
    (
        "task_prior.json",
        include_bytes!("../shipped/paper-seed0/task_prior.json"),
    ),
];

/// The bytes of the shipped model's file `name`, if it has one.
pub fn file(name: &str) -> Option<&'static [u8]> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}
