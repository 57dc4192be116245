//! Which link pairs self-collision checks, found the way MoveIt's setup assistant finds them:
//! pairs of neighbouring links are skipped, and so are pairs whose spheres overlap in nearly
//! every random configuration (always touching) or in none (never able to touch).

use mpao_robot::{KinematicsData, Pose, SerialChain};
use rand::{Rng, SeedableRng};

use mpao_check::posed_spheres::PosedSpheres;
use mpao_check::robot::SkippedPair;
use mpao_check::SphereModel;

/// Share of samples in contact above which a pair counts as always touching.
pub const ALWAYS: f64 = 0.95;

/// The pairs of `model`'s links to check and those skipped, from `samples` random
/// configurations (seeded) within the joint limits. `model` must list every pair.
pub fn sampled_pairs(
    chain: &SerialChain,
    model: &SphereModel,
    samples: usize,
    seed: u64,
) -> (Vec<(usize, usize)>, Vec<SkippedPair>) {
    let n = model.links.len();
    let mut contacts = vec![0usize; n * n];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut data = KinematicsData::new(chain);
    let mut posed = PosedSpheres::new(model);
    for _ in 0..samples {
        let q: Vec<f64> = chain
            .joints()
            .iter()
            .map(|j| rng.random_range(j.sampling_range()))
            .collect();
        chain.forward_kinematics(&mut data, &q);
        posed.update(model, chain, &data, &Pose::identity());
        let placed: Vec<(Vec<_>, Vec<f64>)> = (0..n)
            .map(|i| {
                let (c, r) = posed.link(model, i);
                (c.to_vec(), r.to_vec())
            })
            .collect();
        for &(a, b) in &model.self_pairs {
            let ((ca, ra), (cb, rb)) = (&placed[a], &placed[b]);
            let touch = ca.iter().zip(ra).any(|(pa, qa)| {
                cb.iter()
                    .zip(rb)
                    .any(|(pb, qb)| (pa - pb).norm_squared() < (qa + qb) * (qa + qb))
            });
            contacts[a * n + b] += usize::from(touch);
        }
    }
    let mut checked = Vec::new();
    let mut skipped = Vec::new();
    for &(a, b) in &model.self_pairs {
        let (la, lb) = (&model.links[a], &model.links[b]);
        let joint = |j: Option<usize>| j.map_or(0, |j| j as i64 + 1);
        let share = contacts[a * n + b] as f64 / samples.max(1) as f64;
        let reason = if (joint(la.joint) - joint(lb.joint)).abs() <= 1 {
            Some("adjacent")
        } else if share >= ALWAYS {
            Some("always")
        } else if contacts[a * n + b] == 0 {
            Some("never")
        } else {
            None
        };
        match reason {
            None => checked.push((a, b)),
            Some(r) => skipped.push(SkippedPair {
                links: [la.name.clone(), lb.name.clone()],
                reason: r.into(),
            }),
        }
    }
    (checked, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_panda_s_sampled_pairs_include_every_pair_its_srdf_checks_that_can_touch() {
        let robot = mpao_check::Robot::panda().unwrap();
        // Every pair enabled, then classified by sampling.
        let names: Vec<String> = robot.spheres.links.iter().map(|l| l.name.clone()).collect();
        let mut all = Vec::new();
        for i in 0..names.len() {
            for j in i + 1..names.len() {
                all.push((names[i].as_str(), names[j].as_str()));
            }
        }
        let every = SphereModel::from_links(&robot.chain, &robot.file.spheres, &all, &[]).unwrap();
        let (checked, skipped) = sampled_pairs(&robot.chain, &every, 3000, 0);
        assert_eq!(checked.len() + skipped.len(), 55);
        // The hand and link 0 can meet (the arm folds back onto its base): checked by both.
        let has = |a: &str, b: &str| {
            checked.iter().any(|&(i, j)| {
                let (x, y) = (&names[i], &names[j]);
                (x == a && y == b) || (x == b && y == a)
            })
        };
        assert!(has("panda_link0", "panda_hand"));
        // Neighbours are never checked.
        assert!(!has("panda_link3", "panda_link4"));
        // Every checked pair but the SRDF's: the SRDF disables no pair that sampling finds touching
        // in more than a few configurations (its pairs are a subset of the ones that can touch).
        for &(i, j) in &robot.spheres.self_pairs {
            let (a, b) = (&robot.spheres.links[i].name, &robot.spheres.links[j].name);
            let reason = skipped
                .iter()
                .find(|p| p.links == [a.clone(), b.clone()])
                .map(|p| p.reason.as_str());
            assert!(
                matches!(reason, None | Some("never") | Some("adjacent")),
                "{a}–{b}: {reason:?}"
            );
        }
    }
}
