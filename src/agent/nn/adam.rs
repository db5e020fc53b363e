//! Adam (with bias correction), the optimiser of every Q-network.

use serde::{Deserialize, Serialize};

use super::mlp::{Grads, Mlp};

/// Adam's hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdamConfig {
    /// Step size.
    pub lr: f32,
    /// Decay of the first-moment estimate.
    pub beta1: f32,
    /// Decay of the second-moment estimate.
    pub beta2: f32,
    /// Added to the denominator for numerical stability.
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self { lr: 1e-3, beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }
}

/// Below this, a moment is flushed to zero (well above the subnormal range, far below any useful value).
const TINY: f32 = 1e-30;

/// Adam's state for one network: its moments and step count, nothing of its settings (the step size
/// belongs to the schedule that passes it to every [`Adam::step`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
    t: u32,
}

impl Adam {
    /// Zero moments for `net`.
    pub fn new(net: &Mlp) -> Self {
        Self { m: vec![0.0; net.n_params()], v: vec![0.0; net.n_params()], t: 0 }
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u32 {
        self.t
    }

    /// One update of `net` along `grads` with step size `lr` and `cfg`'s moments (its `lr` unread).
    pub fn step(&mut self, net: &mut Mlp, grads: &Grads, cfg: &AdamConfig, lr: f32) {
        self.t += 1;
        let AdamConfig { beta1, beta2, eps, .. } = *cfg;
        let c1 = 1.0 - beta1.powi(self.t as i32);
        let c2 = 1.0 - beta2.powi(self.t as i32);
        let step = lr / c1;
        let c2_sqrt = c2.sqrt();
        for (((p, &g), m), v) in net.params_mut().iter_mut().zip(&grads.0).zip(&mut self.m).zip(&mut self.v) {
            // Moments of parameters whose gradient stays zero (dead ReLUs) decay into subnormal floats,
            // which the FPU handles a hundred times slower: flush them to zero instead.
            let mn = beta1 * *m + (1.0 - beta1) * g;
            let vn = beta2 * *v + (1.0 - beta2) * g * g;
            *m = if mn.abs() < TINY { 0.0 } else { mn };
            *v = if vn < TINY { 0.0 } else { vn };
            *p -= step * *m / (v.sqrt() / c2_sqrt + eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn first_step_moves_every_parameter_by_lr() {
        // With bias correction, Adam's first step is lr · sign(g) (up to eps).
        let mut net = Mlp::new(&[2, 2], &mut rand_chacha::ChaCha8Rng::seed_from_u64(0));
        let before = net.params().to_vec();
        let grads = Grads(vec![0.5, -2.0, 1e-3, 4.0, -1.0, 0.25]);
        let mut adam = Adam::new(&net);
        adam.step(&mut net, &grads, &AdamConfig::default(), 0.01);
        for ((a, b), g) in net.params().iter().zip(&before).zip(&grads.0) {
            assert!((b - a - 0.01 * g.signum()).abs() < 1e-4, "{b} -> {a} for grad {g}");
        }
    }

    #[test]
    fn minimises_a_regression() {
        // Fit y = 2·x0 − x1 with a linear net: the loss must fall by orders of magnitude.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut net = Mlp::new(&[2, 1], &mut rng);
        let mut adam = Adam::new(&net);
        let x: Vec<f32> = (0..32).map(|i| (i as f32 * 0.37).sin()).collect();
        let y: Vec<f32> = x.chunks(2).map(|r| 2.0 * r[0] - r[1]).collect();
        let mut ws = net.workspace(16);
        let mut g = net.grads();
        let loss = |net: &Mlp, ws: &mut super::super::mlp::Workspace| -> (f32, Vec<f32>) {
            let out = net.forward(&x, 16, ws);
            let d: Vec<f32> = out.iter().zip(&y).map(|(o, t)| (o - t) / 16.0).collect();
            (out.iter().zip(&y).map(|(o, t)| 0.5 * (o - t).powi(2)).sum::<f32>() / 16.0, d)
        };
        let (first, _) = loss(&net, &mut ws);
        for _ in 0..500 {
            let (_, d) = loss(&net, &mut ws);
            net.backward(&x, 16, &mut ws, &d, &mut g);
            adam.step(&mut net, &g, &AdamConfig::default(), 0.05);
        }
        let (last, _) = loss(&net, &mut ws);
        assert!(last < first * 1e-3, "loss {first} -> {last}");
    }
}
