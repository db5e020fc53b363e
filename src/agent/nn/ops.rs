//! What the learner does with a network's outputs: greedy choices, the Huber loss, gradient clipping.

use super::mlp::Grads;

/// Index of the largest value (the first one on ties).
pub fn argmax(values: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}

/// Index of the largest of `values` among those where `valid` is set (the first on ties); the plain
/// [`argmax`] when none is.
pub fn argmax_masked(values: &[f32], valid: &[bool]) -> usize {
    let mut best: Option<usize> = None;
    for (i, (&v, &ok)) in values.iter().zip(valid).enumerate() {
        if ok && best.is_none_or(|b| v > values[b]) {
            best = Some(i);
        }
    }
    best.unwrap_or_else(|| argmax(values))
}

/// Huber loss with threshold `delta`, averaged over `errors`; writes ∂loss/∂error into `grad`.
pub fn huber(errors: &[f32], delta: f32, grad: &mut [f32]) -> f32 {
    let n = errors.len() as f32;
    let mut loss = 0.0;
    for (g, &e) in grad.iter_mut().zip(errors) {
        let a = e.abs();
        if a <= delta {
            loss += 0.5 * e * e;
            *g = e / n;
        } else {
            loss += delta * (a - 0.5 * delta);
            *g = delta * e.signum() / n;
        }
    }
    loss / n
}

/// Scales `grads` so that their global L2 norm is at most `max_norm`; returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut Grads, max_norm: f32) -> f32 {
    // Sixteen partial sums, so that the reduction vectorises (a single running sum cannot be reordered).
    let mut partial = [0.0f32; 16];
    let chunks = grads.0.chunks_exact(16);
    let tail: f32 = chunks.remainder().iter().map(|g| g * g).sum();
    for c in chunks {
        for (p, g) in partial.iter_mut().zip(c) {
            *p = g.mul_add(*g, *p);
        }
    }
    let norm = (partial.iter().sum::<f32>() + tail).sqrt();
    if norm > max_norm && norm > 0.0 {
        let s = max_norm / norm;
        grads.0.iter_mut().for_each(|g| *g *= s);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huber_is_quadratic_inside_and_linear_outside() {
        let mut g = [0.0; 2];
        let loss = huber(&[0.5, -3.0], 1.0, &mut g);
        assert!((loss - (0.125 + 2.5) / 2.0).abs() < 1e-6);
        assert!((g[0] - 0.25).abs() < 1e-6 && (g[1] + 0.5).abs() < 1e-6);
    }

    #[test]
    fn clipping_bounds_the_norm() {
        let mut g = Grads(vec![3.0, 4.0]);
        assert_eq!(clip_grad_norm(&mut g, 1.0), 5.0);
        assert!((g.0[0] - 0.6).abs() < 1e-6 && (g.0[1] - 0.8).abs() < 1e-6);
    }

    #[test]
    fn argmax_takes_the_first_of_ties() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0, -1.0]), 1);
    }
}
