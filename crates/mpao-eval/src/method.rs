//! What an evaluation runs: the methods of Fig. 6, their settings and the models and robot they
//! use; shared by the query loop (`evaluate`) and the methods' proposers (`proposers`).

use mpao_decode::PlanTolerances;
use mpao_rank::imitation_train::Imitator;
use mpao_rank::ranker::Ranker;
use mpao_robot::SerialChain;
use mpao_search::theta::ThetaSet;
use serde::Serialize;

/// A way of choosing the candidates to decode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The learned ranking (MPAO): f's logits shifted by the task prior when the model has one.
    Mpao,
    /// f's logits alone, as the paper ranks (no task prior).
    MpaoImageOnly,
    /// Θ ranked by training-split success, the same for every object ("MPAO (No NN)").
    NoNetwork,
    /// Θ in a random order per object.
    RandomOrder,
    /// IK for base and arm at the first waypoint, then SeqIK with the base fixed.
    IkInitialization,
    /// Imitation learning: 100 regressed plans, sorted by their predicted error.
    ImitationLearning,
    /// The same plans judged at the loose 0.10 m / 0.10 rad criterion the paper also reports.
    ImitationLearningLoose,
}

impl Method {
    /// Every method, in the order Fig. 6 lists them.
    pub const ALL: [Method; 7] = [
        Self::Mpao,
        Self::MpaoImageOnly,
        Self::NoNetwork,
        Self::RandomOrder,
        Self::IkInitialization,
        Self::ImitationLearning,
        Self::ImitationLearningLoose,
    ];

    /// Its name on the command line (`mpao eval --methods`) and in Python (`mpao.eval`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Mpao => "mpao",
            Self::MpaoImageOnly => "mpao-image",
            Self::NoNetwork => "no-nn",
            Self::RandomOrder => "random",
            Self::IkInitialization => "ik-init",
            Self::ImitationLearning => "il",
            Self::ImitationLearningLoose => "il-loose",
        }
    }

    /// The method `name` names ([`Method::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The methods an evaluation runs when none are named: MPAO, MPAO (No NN), Random Order, IK
    /// initialization, and both imitation methods when an imitation model is given.
    pub fn defaults(with_imitation: bool) -> Vec<Method> {
        let mut methods = vec![
            Self::Mpao,
            Self::NoNetwork,
            Self::RandomOrder,
            Self::IkInitialization,
        ];
        if with_imitation {
            methods.extend([Self::ImitationLearning, Self::ImitationLearningLoose]);
        }
        methods
    }

    /// Whether it needs the imitation network.
    pub fn imitates(self) -> bool {
        matches!(self, Self::ImitationLearning | Self::ImitationLearningLoose)
    }

    /// Whether it needs the ranking network's forward pass.
    pub fn ranks(self) -> bool {
        matches!(self, Self::Mpao | Self::MpaoImageOnly)
    }

    /// Whether it needs a ranking model's directory (its network or its prior).
    pub fn needs_model(self) -> bool {
        self.ranks() || self == Self::NoNetwork
    }

    /// Display name.
    pub fn label(self) -> &'static str {
        match self {
            Self::Mpao => "MPAO",
            Self::MpaoImageOnly => "MPAO (image only)",
            Self::NoNetwork => "MPAO (No NN)",
            Self::RandomOrder => "Random Order",
            Self::IkInitialization => "IK initialization",
            Self::ImitationLearning => "Imitation Learning",
            Self::ImitationLearningLoose => "Imitation Learning (0.10 m / 0.10 rad)",
        }
    }
}

/// Evaluation settings.
#[derive(Clone, Debug)]
pub struct EvalSettings {
    /// Tries per query.
    pub max_tries: usize,
    /// Seed of views, random orders and IK seeds.
    pub seed: u64,
    /// Methods to run.
    pub methods: Vec<Method>,
    /// SeqIK's substeps for every method that decodes with SeqIK, and for the full search: the
    /// decoder the model was trained for (`TrainOptions::seqik_substeps`; 0 counts as 1).
    pub substeps: usize,
    /// Whether the internal check assumes the base support under seen horizontal surfaces
    /// (`mpao_render::support`; false: the paper's check, unseen space free everywhere).
    pub base_support: bool,
    /// Evaluate an even sample of at most this many objects per articulation type
    /// ([`crate::evaluate::sample_per_type`]); `None`: every object of the split.
    pub per_type: Option<usize>,
}

/// Everything the evaluation needs besides the world.
pub struct EvalInputs<'a> {
    /// The robot (its chain, spheres and base; its URDF for the IK-initialization baseline).
    pub robot: &'a mpao_check::Robot,
    /// Its whole-body chain when the base moves during execution (the model's labels'
    /// `base_motion`): MPAO, its ablations, Random Order, IK initialization and the full search
    /// decode with it; `None`: the base stays fixed (the paper).
    pub whole_body: Option<&'a SerialChain>,
    /// The candidate set.
    pub theta: &'a ThetaSet,
    /// The trained network (for [`Method::Mpao`]).
    pub ranker: Option<&'a Ranker>,
    /// Training-split success counts per candidate (for [`Method::NoNetwork`]).
    pub prior: Option<&'a [f64]>,
    /// The imitation network (for the imitation methods).
    pub imitator: Option<&'a Imitator>,
}

/// The loose criterion the paper also reports imitation learning at.
pub fn loose_tolerances() -> PlanTolerances {
    PlanTolerances {
        path_translation: 0.10,
        path_rotation: 0.10,
        goal_translation: 0.10,
        goal_rotation: 0.10,
        ..PlanTolerances::default()
    }
}
