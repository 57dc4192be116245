//! Ranking metrics against the labels: average precision and success@k.

/// Candidate indices sorted by descending score (ties by index, so the order is deterministic).
pub fn ranking(scores: &[f32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
    order
}

/// Average precision of `order` against 0/1 `labels`: the mean, over positives, of the precision
/// at each positive's rank. `None` when there is no positive.
pub fn average_precision(order: &[usize], labels: &[u8]) -> Option<f64> {
    let mut hits = 0usize;
    let mut sum = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        if labels[i] != 0 {
            hits += 1;
            sum += hits as f64 / (rank + 1) as f64;
        }
    }
    (hits > 0).then(|| sum / hits as f64)
}

/// 1-based rank of the first positive in `order`, if any.
pub fn first_hit(order: &[usize], labels: &[u8]) -> Option<usize> {
    order.iter().position(|&i| labels[i] != 0).map(|p| p + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn average_precision_by_hand() {
        // Positives at ranks 1 and 3: (1/1 + 2/3) / 2.
        let labels = [1u8, 0, 1, 0];
        let ap = average_precision(&[0, 1, 2, 3], &labels).unwrap();
        assert!((ap - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
        assert_eq!(average_precision(&[0, 1], &[0, 0]), None);
        assert_eq!(first_hit(&[3, 1, 2, 0], &labels), Some(3));
    }

    #[test]
    fn ranking_sorts_descending_with_index_ties() {
        assert_eq!(ranking(&[0.5, 2.0, 0.5, -1.0]), vec![1, 0, 2, 3]);
    }
}
