//! The belief planner's margin loss on the moves (`dqn.teacher`): large-margin classification of the
//! labelled moves beside the TD loss, its gradient written by hand into the Q-values' (the network's
//! backward pass takes it from there), checked against finite differences.

/// The belief planner's margin loss over a batch's labelled transitions, and its gradient added to
/// `d_out`. `experts[i]` holds transition `i`'s labels (bit `a` for action `a`, 0 for none) and `q` its
/// `a_n` Q-values a row. For each labelled row: the action `a_m` that maximises
/// `Q(s, a) + margin·(a not labelled)` against the best labelled action `a_e`, the loss
/// `Q(s, a_m) + margin·[a_m not labelled] − Q(s, a_e)`, zero once `a_e` leads every other by the margin
/// (large-margin classification of demonstrated actions beside TD); the mean over the batch, times `w`
/// (`dqn.teacher`).
pub(crate) fn margin_loss(w: f32, margin: f32, a_n: usize, q: &[f32], experts: &[u8], d_out: &mut [f32]) -> f32 {
    if w <= 0.0 || experts.is_empty() {
        return 0.0;
    }
    let n = experts.len();
    let scale = w / n as f32;
    let mut loss = 0.0;
    for i in 0..n {
        let labels = experts[i];
        if labels == 0 {
            continue;
        }
        let row = &q[i * a_n..(i + 1) * a_n];
        let labelled = |a: usize| a < 8 && labels & (1 << a) != 0;
        let a_e = (0..a_n).filter(|&a| labelled(a)).max_by(|&x, &y| row[x].total_cmp(&row[y]));
        let Some(a_e) = a_e else { continue };
        let lifted = |a: usize| row[a] + if labelled(a) { 0.0 } else { margin };
        let a_m = (0..a_n).max_by(|&x, &y| lifted(x).total_cmp(&lifted(y))).expect("actions");
        let gap = lifted(a_m) - row[a_e];
        if gap > 0.0 {
            loss += scale * gap;
            d_out[i * a_n + a_m] += scale;
            d_out[i * a_n + a_e] -= scale;
        }
    }
    loss
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The margin loss's gradient, written by hand, against central differences of the loss in each
    /// Q-value, with labels of one move, of two, and none.
    #[test]
    fn margin_gradient_matches_finite_differences() {
        let experts = [0b0100, 0b1001, 0];
        let q = [0.30f32, 0.10, 0.25, 0.31, -0.2, 0.4, 0.0, 0.12, 0.5, 0.6, 0.7, 0.8];
        let mut grad = vec![0.0; 12];
        let loss = margin_loss(2.0, 0.05, 4, &q, &experts, &mut grad);
        assert!(loss > 0.0);
        for k in 0..12 {
            let h = 1e-3;
            let (mut up, mut down) = (q, q);
            up[k] += h;
            down[k] -= h;
            let mut scratch = vec![0.0; 12];
            let numeric = (margin_loss(2.0, 0.05, 4, &up, &experts, &mut scratch)
                - margin_loss(2.0, 0.05, 4, &down, &experts, &mut scratch))
                / (2.0 * h);
            assert!((numeric - grad[k]).abs() < 1e-3, "Q {k}: analytic {} numeric {numeric}", grad[k]);
        }
        // The unlabelled row and a row whose labelled move leads by the margin cost nothing.
        assert!(grad[8..].iter().all(|&g| g == 0.0));
        let led = [0.0f32, 0.0, 0.2, 0.1];
        assert_eq!(margin_loss(1.0, 0.05, 4, &led, &[0b0100], &mut [0.0; 4]), 0.0);
        assert_eq!(margin_loss(0.0, 0.05, 4, &q, &experts, &mut grad), 0.0, "off at weight 0");
    }
}
