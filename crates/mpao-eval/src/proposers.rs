//! Fig. 6's methods as proposers: each one, given an object and the partial observation of its
//! view, goes try by try through what it proposes and returns the first plan the observation
//! accepts. A new baseline is one more [`Proposer`].

use mpao_check::Candidate;
use mpao_decode::PlanTolerances;
use mpao_query::observation::{first_passing_plan, Observation};
use mpao_search::label::Tries;
use mpao_search::theta::SIZE;
use mpao_world::ArticulatedObject;
use rand::seq::SliceRandom;
use rand::SeedableRng;

use crate::ik_init::MobileIk;
use crate::method::{loose_tolerances, EvalInputs, EvalSettings, Method};

/// One object's orders from the network: MPAO's (with the task prior), f's own (empty unless
/// [`Method::MpaoImageOnly`] runs), and the forward pass's seconds.
pub type Rankings = (Vec<usize>, Vec<usize>, f64);

/// Regressed plans of one view (sorted) and the seconds the network took.
pub type Proposals = (Vec<(Candidate, Vec<f64>)>, f64);

/// A plan a method returned: the tries it took, its candidate and its joint trajectory.
pub type Returned = (Tries, Candidate, Vec<f64>);

/// What a proposer sees of one object.
pub struct ObjectQuery<'a> {
    /// Robot, Θ and networks.
    pub inputs: &'a EvalInputs<'a>,
    /// Tries, seeds, substeps.
    pub settings: &'a EvalSettings,
    /// The partial observation of the object's view.
    pub observation: &'a Observation,
    /// The object's index in its scene.
    pub index: usize,
    /// The object.
    pub object: &'a ArticulatedObject,
    /// Its position among the evaluated objects (for what was computed per view beforehand).
    pub position: usize,
}

/// One method's attempt on one object.
pub struct Attempt {
    /// The plan that passed the observation's check, if one did within the tries.
    pub returned: Option<Returned>,
    /// Seconds of the method's own network pass (0 for methods without one).
    pub rank_seconds: f64,
}

/// A way of choosing what to decode for one object, try by try.
pub trait Proposer: Sync {
    /// The method it implements.
    fn method(&self) -> Method;
    /// Its attempt on `query`'s object; `None` when it cannot run there (no network output).
    fn attempt(&self, query: &ObjectQuery<'_>) -> Option<Attempt>;
    /// The criterion its returned plans are judged by in the full scene.
    fn judge_tolerances(&self) -> PlanTolerances {
        PlanTolerances::default()
    }
    /// Whether its plans move the base when the inputs have a whole-body chain (their states
    /// are then whole-body states).
    fn follows_base_motion(&self) -> bool {
        true
    }
}

/// Where an order over Θ comes from.
enum Order<'a> {
    /// The network's, per object: with the task prior, or f's logits alone.
    Ranked {
        rankings: &'a [Option<Rankings>],
        image_only: bool,
    },
    /// One order for every object (training-split successes).
    Fixed(Option<&'a [usize]>),
    /// A random order per object.
    Random,
}

/// Θ decoded in an order until a plan passes: MPAO, its image-only and No-NN ablations, Random.
struct ThetaOrder<'a> {
    method: Method,
    order: Order<'a>,
}

impl Proposer for ThetaOrder<'_> {
    fn method(&self) -> Method {
        self.method
    }

    fn attempt(&self, q: &ObjectQuery<'_>) -> Option<Attempt> {
        let (order, rank_seconds): (Vec<usize>, f64) = match &self.order {
            Order::Ranked {
                rankings,
                image_only,
            } => {
                let (conditioned, image, seconds) = rankings[q.position].as_ref()?;
                (
                    if *image_only { image } else { conditioned }.clone(),
                    *seconds,
                )
            }
            Order::Fixed(order) => ((*order)?.to_vec(), 0.0),
            Order::Random => {
                let mut o: Vec<usize> = (0..SIZE).collect();
                o.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(object_seed(
                    q.settings.seed,
                    &q.object.id,
                )));
                (o, 0.0)
            }
        };
        let inputs = q.inputs;
        let mut labeler = q.observation.labeler(
            &inputs.robot.chain,
            &inputs.robot.spheres,
            q.index,
            inputs.theta,
        );
        labeler.substeps = q.settings.substeps;
        labeler.whole_body = inputs.whole_body;
        let (plan, tries) = first_passing_plan(&labeler, &order, q.settings.max_tries);
        let returned = plan.map(|p| {
            (
                tries,
                inputs.theta.candidate(q.object, p.candidate),
                p.outcome.trajectory,
            )
        });
        Some(Attempt {
            returned,
            rank_seconds,
        })
    }
}

/// IK initialization: up to `max_tries` IK solves for base + arm, each decoded with SeqIK and
/// checked against the observation; the first that passes.
struct IkInitialization;

impl Proposer for IkInitialization {
    fn method(&self) -> Method {
        Method::IkInitialization
    }

    fn attempt(&self, q: &ObjectQuery<'_>) -> Option<Attempt> {
        Some(Attempt {
            returned: ik_initialization(q),
            rank_seconds: 0.0,
        })
    }
}

fn ik_initialization(q: &ObjectQuery<'_>) -> Option<Returned> {
    let (inputs, settings) = (q.inputs, q.settings);
    let mut checker = q.observation.checker(
        &inputs.robot.chain,
        &inputs.robot.spheres,
        q.index,
        PlanTolerances::default(),
    );
    checker.set_substeps(settings.substeps);
    checker.set_whole_body(inputs.whole_body);
    let ik = MobileIk::new(
        inputs.robot,
        inputs.theta.heights,
        q.object,
        &checker.scene_waypoints()[0],
    )
    .ok()?;
    let mut rng =
        rand_chacha::ChaCha8Rng::seed_from_u64(object_seed(settings.seed ^ 0x1111, &q.object.id));
    for tries in 1..=settings.max_tries {
        let Some(candidate) = ik.propose(&mut rng) else {
            continue;
        };
        let out = checker.check(&candidate);
        if out.is_feasible() {
            let tries = Tries {
                decoded: tries,
                examined: tries,
            };
            return Some((tries, candidate, out.trajectory));
        }
    }
    None
}

/// Imitation learning: the regressed plans, sorted by their predicted error, checked in turn
/// (strict, or checked and judged at the loose 0.10 m / 0.10 rad criterion).
struct Imitation<'a> {
    loose: bool,
    proposals: &'a [Option<Proposals>],
}

impl Proposer for Imitation<'_> {
    fn method(&self) -> Method {
        if self.loose {
            Method::ImitationLearningLoose
        } else {
            Method::ImitationLearning
        }
    }

    fn attempt(&self, q: &ObjectQuery<'_>) -> Option<Attempt> {
        let (plans, seconds) = self.proposals[q.position].as_ref()?;
        Some(Attempt {
            returned: first_passing_trajectory(q, plans, self.judge_tolerances()),
            rank_seconds: *seconds,
        })
    }

    fn judge_tolerances(&self) -> PlanTolerances {
        if self.loose {
            loose_tolerances()
        } else {
            PlanTolerances::default()
        }
    }

    /// The network regresses arm trajectories: its base stays at θ0's.
    fn follows_base_motion(&self) -> bool {
        false
    }
}

/// The first of `plans` that passes the observation's check at `tolerances`, checking at most
/// `max_tries`; plans whose base column the observation refuses are skipped and not counted, as
/// the query skips such candidates before decoding.
pub(crate) fn first_passing_trajectory(
    q: &ObjectQuery<'_>,
    plans: &[(Candidate, Vec<f64>)],
    tolerances: PlanTolerances,
) -> Option<Returned> {
    let (inputs, max_tries) = (q.inputs, q.settings.max_tries);
    let (found, tries) = Tries::walk(
        &mut q.observation.checker(
            &inputs.robot.chain,
            &inputs.robot.spheres,
            q.index,
            tolerances,
        ),
        plans,
        max_tries,
        |checker, (c, _)| checker.base_refused(c),
        |checker, (c, t)| {
            let passes = checker.check_trajectory(c, t).is_feasible();
            passes.then(|| (c.clone(), t.clone()))
        },
    );
    found.map(|(c, t)| (tries, c, t))
}

/// The seed of an object's random order or IK seeds: `seed` mixed with its id.
pub(crate) fn object_seed(seed: u64, id: &str) -> u64 {
    id.bytes().fold(seed ^ 0xA076_1D64_78BD_642F, |h, b| {
        h.wrapping_mul(0x100_0000_01B3).wrapping_add(u64::from(b))
    })
}

/// The proposers of `methods`, in their order, over what was computed per view.
pub fn proposers<'a>(
    methods: &[Method],
    rankings: &'a [Option<Rankings>],
    prior_order: Option<&'a [usize]>,
    proposals: &'a [Option<Proposals>],
) -> Vec<Box<dyn Proposer + 'a>> {
    methods
        .iter()
        .map(|&method| -> Box<dyn Proposer + 'a> {
            let order = |order| Box::new(ThetaOrder { method, order });
            match method {
                Method::Mpao | Method::MpaoImageOnly => order(Order::Ranked {
                    rankings,
                    image_only: method == Method::MpaoImageOnly,
                }),
                Method::NoNetwork => order(Order::Fixed(prior_order)),
                Method::RandomOrder => order(Order::Random),
                Method::IkInitialization => Box::new(IkInitialization),
                Method::ImitationLearning | Method::ImitationLearningLoose => Box::new(Imitation {
                    loose: method == Method::ImitationLearningLoose,
                    proposals,
                }),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::EvalSettings;
    use mpao_render::rgbd::RenderScene;
    use mpao_render::views::{sample_views, ViewSettings};
    use mpao_search::search::fixed_order;
    use mpao_search::theta::random_arm_pool;
    use mpao_search::theta::ThetaSet;
    use mpao_world::generate::{generate_world, Preset};

    /// Regressed plans are walked as the query walks Θ: a plan whose base column the observation
    /// refuses is looked at but not tried, and the budget counts the plans checked.
    #[test]
    fn plans_with_a_refused_base_are_skipped_without_a_try() {
        let robot = mpao_check::Robot::panda().unwrap();
        let (chain, model) = (&robot.chain, &robot.spheres);
        let theta = ThetaSet {
            arms: random_arm_pool(chain, 10, 3),
            provenance: "test".into(),
            ..Default::default()
        };
        let settings = EvalSettings {
            max_tries: 1,
            seed: 0,
            methods: Vec::new(),
            substeps: mpao_decode::DEFAULT_SUBSTEPS,
            base_support: true,
            per_type: None,
        };
        let inputs = EvalInputs {
            robot: &robot,
            whole_body: None,
            theta: &theta,
            ranker: None,
            prior: None,
            imitator: None,
        };
        let world = generate_world(Preset::Small, 2);
        let order = fixed_order(0);
        let mut checked = 0;
        for scene in &world.scenes {
            let render_scene = RenderScene::new(scene);
            for i in 0..scene.objects.len() {
                let Some(view) =
                    sample_views(scene, &render_scene, i, 1, 0, ViewSettings::default()).pop()
                else {
                    continue;
                };
                let observation = Observation::from_view(scene, i, &view);
                let object = &observation.scene.objects[i];
                let labeler = observation.labeler(chain, model, i, &theta);
                let (Some((good, outcome)), _) = labeler.first_feasible_decoding(&order, 7040)
                else {
                    continue;
                };
                let checker = observation.checker(chain, model, i, PlanTolerances::default());
                let Some(refused) = order
                    .iter()
                    .map(|&c| theta.candidate(object, c))
                    .find(|c| checker.base_refused(c))
                else {
                    continue;
                };
                let good = theta.candidate(object, good);
                let plans = vec![
                    (refused.clone(), outcome.trajectory.clone()),
                    (good.clone(), outcome.trajectory.clone()),
                ];
                let tolerances = PlanTolerances::default();
                let query = |settings| ObjectQuery {
                    inputs: &inputs,
                    settings,
                    observation: &observation,
                    index: i,
                    object,
                    position: 0,
                };
                let found = first_passing_trajectory(&query(&settings), &plans, tolerances);
                let (tries, returned, _) = found.expect("the second plan passes");
                assert_eq!(
                    tries,
                    Tries {
                        decoded: 1,
                        examined: 2
                    }
                );
                assert_eq!(returned, good);
                // The refused plan alone is never tried, whatever the budget.
                let alone = &plans[..1];
                let five = EvalSettings {
                    max_tries: 5,
                    ..settings.clone()
                };
                assert!(first_passing_trajectory(&query(&five), alone, tolerances).is_none());
                checked += 1;
                if checked == 3 {
                    return;
                }
            }
        }
        panic!("only {checked} objects had both a refused base and a feasible plan");
    }
}
