//! The ladder's graph search: the cheapest path in joint motion through layers of vertices, one
//! layer per rung, an edge between consecutive layers wherever the edge test passes.
//!
//! Layers are added one at a time (so a caller can build the next layer from the vertices this
//! search has reached) and relaxed exactly: each new vertex takes the predecessor of least total
//! cost among those whose edge passes. Edges are tested lazily, cheapest first, so most vertices
//! need one or two tests.

/// Joint motion between two configurations (Euclidean norm of the difference).
pub fn joint_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Largest single-joint difference between two configurations.
pub fn largest_joint_move(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A layered search in progress: every layer's vertices, their least cost from the first layer
/// (`INFINITY`: unreachable) and predecessors.
#[derive(Clone, Debug, Default)]
pub struct LayeredSearch {
    layers: Vec<Vec<Vec<f64>>>,
    costs: Vec<Vec<f64>>,
    predecessors: Vec<Vec<usize>>,
    /// Edge tests run so far.
    pub edges_tested: usize,
}

impl LayeredSearch {
    /// An empty search.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the first layer: every vertex reachable at no cost; how many there are.
    pub fn start(&mut self, vertices: Vec<Vec<f64>>) -> usize {
        self.costs = vec![vec![0.0; vertices.len()]];
        self.predecessors = vec![vec![usize::MAX; vertices.len()]];
        self.layers = vec![vertices];
        self.layers[0].len()
    }

    /// The reachable vertices of the last layer.
    pub fn reachable_last(&self) -> Vec<&[f64]> {
        let (Some(layer), Some(costs)) = (self.layers.last(), self.costs.last()) else {
            return Vec::new();
        };
        layer
            .iter()
            .zip(costs)
            .filter(|(_, c)| c.is_finite())
            .map(|(v, _)| v.as_slice())
            .collect()
    }

    /// Adds the next layer, relaxing each vertex over the edges from the last layer's reachable
    /// vertices that move no joint more than `max_chord` and pass `edge_ok(from, to)`; how many
    /// of the new vertices are reachable.
    pub fn add_layer(
        &mut self,
        vertices: Vec<Vec<f64>>,
        max_chord: f64,
        edge_ok: &mut dyn FnMut(&[f64], &[f64]) -> bool,
    ) -> usize {
        let last = self.layers.len() - 1;
        let (prev, prev_costs) = (&self.layers[last], &self.costs[last]);
        let mut costs = vec![f64::INFINITY; vertices.len()];
        let mut predecessors = vec![usize::MAX; vertices.len()];
        let mut options: Vec<(f64, usize)> = Vec::new();
        for (k, to) in vertices.iter().enumerate() {
            options.clear();
            options.extend(
                prev.iter()
                    .zip(prev_costs)
                    .enumerate()
                    .filter(|(_, (from, c))| {
                        c.is_finite() && largest_joint_move(from, to) <= max_chord
                    })
                    .map(|(j, (from, c))| (c + joint_distance(from, to), j)),
            );
            options.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(cost, j) in &options {
                self.edges_tested += 1;
                if edge_ok(&prev[j], to) {
                    costs[k] = cost;
                    predecessors[k] = j;
                    break;
                }
            }
        }
        let reachable = costs.iter().filter(|c| c.is_finite()).count();
        self.layers.push(vertices);
        self.costs.push(costs);
        self.predecessors.push(predecessors);
        reachable
    }

    /// The cheapest path to the last layer (one configuration per layer) and its cost, if any
    /// vertex of the last layer is reachable.
    pub fn cheapest_path(&self) -> Option<(Vec<Vec<f64>>, f64)> {
        let costs = self.costs.last()?;
        let (mut k, &cost) = costs
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_finite())
            .min_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(&b.0)))?;
        let mut path = Vec::with_capacity(self.layers.len());
        for layer in (0..self.layers.len()).rev() {
            path.push(self.layers[layer][k].clone());
            k = self.predecessors[layer][k];
        }
        path.reverse();
        Some((path, cost))
    }

    /// Vertices over all layers.
    pub fn vertex_count(&self) -> usize {
        self.layers.iter().map(Vec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three layers on a line; the edge test refuses jumps over 1.5: the search must take the
    /// detour through 1.0 rather than the cheaper-looking but refused 0 → 2 step.
    #[test]
    fn the_cheapest_valid_path_is_found_and_refused_edges_are_avoided() {
        let mut search = LayeredSearch::new();
        assert_eq!(search.start(vec![vec![0.0], vec![5.0]]), 2);
        let mut ok = |a: &[f64], b: &[f64]| (a[0] - b[0]).abs() <= 1.5;
        assert_eq!(
            search.add_layer(vec![vec![1.0], vec![4.0]], 10.0, &mut ok),
            2
        );
        assert_eq!(
            search.add_layer(vec![vec![2.0], vec![9.0]], 10.0, &mut ok),
            1
        );
        let (path, cost) = search.cheapest_path().unwrap();
        assert_eq!(path, vec![vec![0.0], vec![1.0], vec![2.0]]);
        assert!((cost - 2.0).abs() < 1e-12);
        // 4.0 → 2.0 is refused (2.0 apart), 5 → 4 → 2 is not a path.
        let mut none = |_: &[f64], _: &[f64]| false;
        assert_eq!(search.add_layer(vec![vec![2.5]], 10.0, &mut none), 0);
        assert!(search.cheapest_path().is_none());
    }

    #[test]
    fn a_chord_beyond_the_largest_move_is_never_tested() {
        let mut search = LayeredSearch::new();
        search.start(vec![vec![0.0, 0.0]]);
        let mut tested = 0;
        let mut ok = |_: &[f64], _: &[f64]| {
            tested += 1;
            true
        };
        assert_eq!(search.add_layer(vec![vec![0.0, 0.6]], 0.5, &mut ok), 0);
        assert_eq!(tested, 0);
        assert_eq!(search.edges_tested, 0);
    }
}
