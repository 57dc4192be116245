//! The models that ship inside mpao: the ranking network trained on the `paper` preset (seed 0),
//! with its Θ and priors, once on fixed-base labels (the paper's setting) and once on labels with
//! base motion (`mpao label --base-motion holonomic`). Both are embedded in the binary, so
//! `mpao plan` and `mpao eval` rank without a `--model` wherever the binary is copied, with the
//! base fixed or moving. How they were made: `shipped/README.md` and docs/learning.md;
//! `tests/shipped_model.rs` refuses them once the world generator, Θ or the decoder they were
//! trained for no longer match what mpao produces.

use mpao_decode::whole_body::BaseMotion;

/// A model that ships inside mpao: its name (a directory under `crates/mpao-rank/shipped/`) and
/// its files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shipped {
    /// The directory's name.
    pub name: &'static str,
    files: &'static [(&'static str, &'static [u8])],
}

/// Embeds the five files of the shipped model directory `$dir`.
macro_rules! shipped_files {
    ($dir:literal) => {
        &[
            (
                "model.json",
                include_bytes!(concat!("../shipped/", $dir, "/model.json")),
            ),
            (
                "model.safetensors",
                include_bytes!(concat!("../shipped/", $dir, "/model.safetensors")),
            ),
            (
                "theta.json",
                include_bytes!(concat!("../shipped/", $dir, "/theta.json")),
            ),
            (
                "prior.json",
                include_bytes!(concat!("../shipped/", $dir, "/prior.json")),
            ),
            (
                "task_prior.json",
                include_bytes!(concat!("../shipped/", $dir, "/task_prior.json")),
            ),
        ]
    };
}

/// The fixed-base model (the paper's setting; the default of `--model`).
pub const FIXED: Shipped = Shipped {
    name: "paper-seed0",
    files: shipped_files!("paper-seed0"),
};

/// The model trained on labels with base motion (`--base-motion holonomic`).
pub const HOLONOMIC: Shipped = Shipped {
    name: "paper-seed0-holonomic",
    files: shipped_files!("paper-seed0-holonomic"),
};

impl Shipped {
    /// The shipped model whose labels were made with `motion`.
    pub fn for_motion(motion: BaseMotion) -> Self {
        match motion {
            BaseMotion::Fixed => FIXED,
            BaseMotion::Holonomic => HOLONOMIC,
        }
    }

    /// The bytes of this model's file `name`, if it has one.
    pub fn file(&self, name: &str) -> Option<&'static [u8]> {
        self.files.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
    }
}
