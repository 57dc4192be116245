//! Linear interpolation of joint trajectories down to a maximum joint step (the paper's 0.01 rad).

/// Number of equal sub-steps that keep every joint's move between `a` and `b` at most `max_step`.
#[inline]
pub fn substeps(a: &[f64], b: &[f64], max_step: f64) -> usize {
    let largest = a
        .iter()
        .zip(b)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max);
    let mut k = ((largest / max_step).ceil() as usize).max(1);
    // Guard the rounding of the division: the step actually taken must not exceed max_step.
    while largest / k as f64 > max_step {
        k += 1;
    }
    k
}

/// Calls `visit(index, state)` for every state of the densified trajectory, in order, and stops
/// early when `visit` returns `false`; returns the number of states visited.
///
/// `trajectory` is row-major (`states × dof`); the densified path starts at the first state, ends
/// exactly at the last, and between consecutive input states inserts the fewest evenly spaced
/// states so that no joint moves more than `max_step`. `scratch` must hold `dof` values.
pub fn for_each_densified_state(
    trajectory: &[f64],
    dof: usize,
    max_step: f64,
    scratch: &mut [f64],
    mut visit: impl FnMut(usize, &[f64]) -> bool,
) -> usize {
    let states = trajectory.len() / dof;
    if states == 0 {
        return 0;
    }
    let mut index = 0;
    for s in 0..states.saturating_sub(1) {
        let a = &trajectory[s * dof..(s + 1) * dof];
        let b = &trajectory[(s + 1) * dof..(s + 2) * dof];
        let k = substeps(a, b, max_step);
        for j in 0..k {
            let f = j as f64 / k as f64;
            for (out, (x, y)) in scratch.iter_mut().zip(a.iter().zip(b)) {
                *out = x + (y - x) * f;
            }
            if !visit(index, &scratch[..dof]) {
                return index + 1;
            }
            index += 1;
        }
    }
    let last = &trajectory[(states - 1) * dof..];
    visit(index, last);
    index + 1
}

/// The densified trajectory as a new row-major vector (see [`for_each_densified_state`]).
pub fn densify_joint_path(trajectory: &[f64], dof: usize, max_step: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut scratch = vec![0.0; dof];
    for_each_densified_state(trajectory, dof, max_step, &mut scratch, |_, q| {
        out.extend_from_slice(q);
        true
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_never_exceed_the_limit_and_endpoints_are_exact() {
        let traj = [0.0, 0.0, 0.1, -0.05, 0.1, 0.3];
        let dense = densify_joint_path(&traj, 2, 0.01);
        let n = dense.len() / 2;
        // Segment 1 needs 10 steps, segment 2 needs ceil(0.35/0.01) = 35 steps, plus the end.
        assert_eq!(n, 10 + 35 + 1);
        assert_eq!(&dense[..2], &traj[..2]);
        assert_eq!(&dense[dense.len() - 2..], &traj[4..]);
        for w in dense.chunks(2).collect::<Vec<_>>().windows(2) {
            for j in 0..2 {
                assert!((w[1][j] - w[0][j]).abs() <= 0.01 + 1e-15);
            }
        }
    }

    #[test]
    fn identical_states_and_single_state_keep_one_substep() {
        assert_eq!(substeps(&[1.0], &[1.0], 0.01), 1);
        assert_eq!(densify_joint_path(&[0.5, 0.5], 2, 0.01), vec![0.5, 0.5]);
        assert_eq!(densify_joint_path(&[], 2, 0.01), Vec::<f64>::new());
    }

    #[test]
    fn early_stop_reports_the_visited_count() {
        let traj = [0.0, 1.0];
        let mut scratch = [0.0];
        let visited = for_each_densified_state(&traj, 1, 0.01, &mut scratch, |i, _| i < 4);
        assert_eq!(visited, 5);
    }
}
