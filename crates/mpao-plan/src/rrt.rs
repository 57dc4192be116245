//! RRT-Connect (Kuffner & LaValle 2000) in joint space, with random shortcutting.

use std::time::Instant;

use rand::Rng;

/// Settings of a planning query.
#[derive(Clone, Copy, Debug)]
pub struct RrtSettings {
    /// Largest joint move of one extension (rad, max-norm).
    pub step: f64,
    /// Joint resolution at which edges are checked (rad, max-norm).
    pub edge_resolution: f64,
    /// Shortcut attempts on a found path.
    pub shortcut_attempts: usize,
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            step: 0.15,
            edge_resolution: 0.02,
            shortcut_attempts: 200,
        }
    }
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Self {
            nodes: vec![root.to_vec()],
            parents: vec![usize::MAX],
        }
    }

    fn nearest(&self, q: &[f64]) -> usize {
        let dist = |a: &[f64]| a.iter().zip(q).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
        (0..self.nodes.len())
            .min_by(|&a, &b| dist(&self.nodes[a]).total_cmp(&dist(&self.nodes[b])))
            .expect("trees are never empty")
    }

    fn path_to_root(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i].clone());
            i = self.parents[i];
        }
        out
    }
}

/// Whether the straight joint-space edge `a`–`b` is valid at `resolution`.
pub fn edge_is_valid(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    valid: &mut dyn FnMut(&[f64]) -> bool,
) -> bool {
    let largest = a
        .iter()
        .zip(b)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max);
    let n = ((largest / resolution).ceil() as usize).max(1);
    let mut q = a.to_vec();
    (1..=n).all(|k| {
        let f = k as f64 / n as f64;
        for (out, (x, y)) in q.iter_mut().zip(a.iter().zip(b)) {
            *out = x + (y - x) * f;
        }
        valid(&q)
    })
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

fn extend(
    tree: &mut Tree,
    target: &[f64],
    settings: &RrtSettings,
    valid: &mut dyn FnMut(&[f64]) -> bool,
) -> Extend {
    let near = tree.nearest(target);
    let from = tree.nodes[near].clone();
    let largest = from
        .iter()
        .zip(target)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max);
    let (to, reached) = if largest <= settings.step {
        (target.to_vec(), true)
    } else {
        let f = settings.step / largest;
        (
            from.iter()
                .zip(target)
                .map(|(x, y)| x + (y - x) * f)
                .collect(),
            false,
        )
    };
    if !edge_is_valid(&from, &to, settings.edge_resolution, valid) {
        return Extend::Trapped;
    }
    tree.nodes.push(to);
    tree.parents.push(near);
    let i = tree.nodes.len() - 1;
    if reached {
        Extend::Reached(i)
    } else {
        Extend::Advanced(i)
    }
}

/// A collision-free joint path from `start` to `goal` (both included) within the joint `bounds`
/// (lower, upper per joint), or `None` by `deadline`.
pub fn rrt_connect<R: Rng>(
    start: &[f64],
    goal: &[f64],
    bounds: &[(f64, f64)],
    valid: &mut dyn FnMut(&[f64]) -> bool,
    settings: &RrtSettings,
    rng: &mut R,
    deadline: Instant,
) -> Option<Vec<Vec<f64>>> {
    if !valid(start) || !valid(goal) {
        return None;
    }
    if edge_is_valid(start, goal, settings.edge_resolution, valid) {
        return Some(vec![start.to_vec(), goal.to_vec()]);
    }
    let (mut a, mut b) = (Tree::new(start), Tree::new(goal));
    let mut a_is_start = true;
    while Instant::now() < deadline {
        let sample: Vec<f64> = bounds
            .iter()
            .map(|(l, u)| rng.random_range(*l..=*u))
            .collect();
        let new = match extend(&mut a, &sample, settings, valid) {
            Extend::Trapped => None,
            Extend::Reached(i) | Extend::Advanced(i) => Some(i),
        };
        if let Some(i) = new {
            let target = a.nodes[i].clone();
            loop {
                match extend(&mut b, &target, settings, valid) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(j) => {
                        let mut from_a = a.path_to_root(i);
                        from_a.reverse();
                        let from_b = b.path_to_root(j);
                        from_a.extend(from_b.into_iter().skip(1));
                        if !a_is_start {
                            from_a.reverse();
                        }
                        return Some(from_a);
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    None
}

/// Random shortcutting: replaces sub-paths by straight edges where those are valid.
pub fn shortcut<R: Rng>(
    path: &mut Vec<Vec<f64>>,
    valid: &mut dyn FnMut(&[f64]) -> bool,
    settings: &RrtSettings,
    rng: &mut R,
) {
    for _ in 0..settings.shortcut_attempts {
        if path.len() < 3 {
            return;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if edge_is_valid(&path[i], &path[j], settings.edge_resolution, valid) {
            path.drain(i + 1..j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn finds_a_path_around_a_wall_in_the_plane() {
        // 2-D: a wall x ∈ [0.4, 0.6] for y < 0.8 between start and goal.
        let mut valid = |q: &[f64]| !((0.4..=0.6).contains(&q[0]) && q[1] < 0.8);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let deadline = Instant::now() + std::time::Duration::from_secs(5);
        let settings = RrtSettings {
            step: 0.1,
            edge_resolution: 0.005,
            shortcut_attempts: 100,
        };
        let mut path = rrt_connect(
            &[0.1, 0.1],
            &[0.9, 0.1],
            &[(0.0, 1.0), (0.0, 1.0)],
            &mut valid,
            &settings,
            &mut rng,
            deadline,
        )
        .expect("a path");
        assert_eq!(path[0], vec![0.1, 0.1]);
        assert_eq!(path.last().unwrap(), &vec![0.9, 0.1]);
        shortcut(&mut path, &mut valid, &settings, &mut rng);
        for w in path.windows(2) {
            assert!(edge_is_valid(&w[0], &w[1], 0.005, &mut valid));
        }
        // It had to go over the wall's top.
        assert!(path.iter().any(|q| q[1] >= 0.8));
        // Blocked start: no path.
        assert!(rrt_connect(
            &[0.5, 0.1],
            &[0.9, 0.1],
            &[(0.0, 1.0), (0.0, 1.0)],
            &mut valid,
            &settings,
            &mut rng,
            deadline
        )
        .is_none());
    }
}
