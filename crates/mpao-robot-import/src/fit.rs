//! Spheres fitted to a link's collision surface: points sampled on the surface (every vertex and
//! area-weighted samples) are split into clusters along the link's long axis, and each cluster
//! gets the smallest sphere about its box's centre that holds all of its points. The fit covers
//! every sample by construction; [`coverage`] measures it on an independent, denser sample.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};

/// Most spheres per link.
pub const MAX_SPHERES_PER_LINK: usize = 12;
/// Lloyd iterations of the clustering.
const LLOYD_ITERATIONS: usize = 12;

/// `n` points on the surface, area-weighted (deterministic in `seed`), plus every vertex.
pub fn surface_points(triangles: &[[Vector3<f64>; 3]], n: usize, seed: u64) -> Vec<Vector3<f64>> {
    let mut points: Vec<Vector3<f64>> = triangles.iter().flatten().copied().collect();
    let areas: Vec<f64> = triangles
        .iter()
        .map(|[a, b, c]| (b - a).cross(&(c - a)).norm() / 2.0)
        .collect();
    let total: f64 = areas.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return points;
    }
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut acc = 0.0;
    for a in &areas {
        acc += a;
        cumulative.push(acc);
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n {
        let pick = rng.random_range(0.0..total);
        let i = cumulative
            .partition_point(|&c| c < pick)
            .min(triangles.len() - 1);
        let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let [a, b, c] = triangles[i];
        points.push(a + (b - a) * u + (c - a) * v);
    }
    points
}

/// Spheres `[x, y, z, r]` covering every point of `points` (non-empty).
pub fn fit_spheres(points: &[Vector3<f64>]) -> Vec<[f64; 4]> {
    let (axes, mean) = principal_axes(points);
    let coords: Vec<Vector3<f64>> = points
        .iter()
        .map(|p| axes.transpose() * (p - mean))
        .collect();
    let (lo, hi) = bounds(&coords);
    let extent = hi - lo;
    // As many spheres as the long side holds cross-sections of the second-longest.
    let cross = (extent.y / 2.0).max(0.01);
    let k = ((extent.x / cross).ceil() as usize).clamp(1, MAX_SPHERES_PER_LINK);
    let mut centres: Vec<f64> = (0..k)
        .map(|i| lo.x + extent.x * (i as f64 + 0.5) / k as f64)
        .collect();
    let mut assignment = vec![0usize; coords.len()];
    for _ in 0..LLOYD_ITERATIONS {
        for (a, c) in assignment.iter_mut().zip(&coords) {
            *a = nearest(&centres, c.x);
        }
        for (i, centre) in centres.iter_mut().enumerate() {
            let (sum, n) = coords
                .iter()
                .zip(&assignment)
                .filter(|(_, a)| **a == i)
                .fold((0.0, 0usize), |(s, n), (c, _)| (s + c.x, n + 1));
            if n > 0 {
                *centre = sum / n as f64;
            }
        }
    }
    (0..k)
        .filter_map(|i| {
            let members: Vec<Vector3<f64>> = coords
                .iter()
                .zip(&assignment)
                .filter(|(_, a)| **a == i)
                .map(|(c, _)| *c)
                .collect();
            if members.is_empty() {
                return None;
            }
            let (lo, hi) = bounds(&members);
            let centre = (lo + hi) / 2.0;
            let r = members
                .iter()
                .map(|m| (m - centre).norm())
                .fold(0.0, f64::max);
            let c = axes * centre + mean;
            Some([c.x, c.y, c.z, r.max(1e-3)])
        })
        .collect()
}

/// How far (m) the farthest of `points` lies outside every sphere (0: all covered), and how far
/// any sphere reaches beyond the points' bounding box.
pub fn coverage(points: &[Vector3<f64>], spheres: &[[f64; 4]]) -> (f64, f64) {
    let outside = points
        .iter()
        .map(|p| {
            spheres
                .iter()
                .map(|s| (p - Vector3::new(s[0], s[1], s[2])).norm() - s[3])
                .fold(f64::INFINITY, f64::min)
                .max(0.0)
        })
        .fold(0.0, f64::max);
    let (lo, hi) = bounds(points);
    let overreach = spheres
        .iter()
        .map(|s| {
            (0..3)
                .map(|a| (lo[a] - (s[a] - s[3])).max(s[a] + s[3] - hi[a]))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    (outside, overreach)
}

fn nearest(centres: &[f64], x: f64) -> usize {
    let mut best = 0;
    for (i, c) in centres.iter().enumerate() {
        if (c - x).abs() < (centres[best] - x).abs() {
            best = i;
        }
    }
    best
}

fn bounds(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    points.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

/// The points' principal axes (columns, longest first) and their mean.
fn principal_axes(points: &[Vector3<f64>]) -> (Matrix3<f64>, Vector3<f64>) {
    let mean = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let covariance = points
        .iter()
        .map(|p| (p - mean) * (p - mean).transpose())
        .sum::<Matrix3<f64>>()
        / points.len() as f64;
    let eigen = SymmetricEigen::new(covariance);
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let mut axes = Matrix3::from_columns(&order.map(|i| eigen.eigenvectors.column(i).into_owned()));
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    (axes, mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rod 0.5 m long and 0.1 m across, as triangles of its box.
    fn rod() -> Vec<[Vector3<f64>; 3]> {
        crate::geometry::box_triangles(Vector3::new(0.25, 0.05, 0.05))
    }

    #[test]
    fn a_rod_gets_a_row_of_spheres_that_covers_a_denser_sample() {
        let fit = fit_spheres(&surface_points(&rod(), 2000, 1));
        // 0.5 m of 0.1 m cross-sections: a row of spheres along x, centred on the axis.
        assert!((3..=10).contains(&fit.len()), "{fit:?}");
        assert!(
            fit.iter().all(|s| s[1].abs() < 1e-3 && s[2].abs() < 1e-3),
            "{fit:?}"
        );
        let (outside, overreach) = coverage(&surface_points(&rod(), 20_000, 2), &fit);
        assert!(outside < 0.005, "{outside}");
        // A sphere on the axis reaches past the rod's 0.05 m sides by its radius less 0.05 m,
        // and no sphere reaches past the rod's box by more than its radius.
        let largest = fit.iter().map(|s| s[3]).fold(0.0, f64::max);
        assert!(
            overreach >= largest - 0.05 - 1e-3 && overreach <= largest,
            "{overreach} {largest}"
        );
        // Halving the radii leaves points uncovered, which the measure sees.
        let small: Vec<[f64; 4]> = fit.iter().map(|s| [s[0], s[1], s[2], s[3] / 2.0]).collect();
        assert!(coverage(&surface_points(&rod(), 2000, 2), &small).0 > 0.02);
    }
}
