//! The network itself: layers in one flat parameter vector, forward and backward passes.

use rand::RngExt;

use super::conv::{Encoder, EncoderBuffer, EncoderSpec};
use super::kernels::{for_each_set_bit, gemm, is_sparse, nonzero_masks, sparse_affine};
use super::propagation::{Propagation, PropagationBuffer, PropagationConfig};

/// Where one layer's parameters sit in the flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
struct Layer {
    n_in: usize,
    n_out: usize,
    /// Offset of the `[n_in × n_out]` weight matrix.
    w: usize,
    /// Offset of the `n_out` biases.
    b: usize,
}

/// A multi-layer perceptron with ReLU on every hidden layer and a linear output; optionally a
/// convolutional encoder under its first layer ([`Encoder`]), which reads the observation's crop and
/// gives the first layer its features in the crop's place; and optionally a value-propagation head
/// beside its layers ([`Propagation`]) whose readout adds to the outputs. The encoder's and the head's
/// parameters follow the layers' in the same flat vector (so optimiser, target updates and gradient
/// clipping treat them as any other).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mlp {
    sizes: Vec<usize>,
    layers: Vec<Layer>,
    params: Vec<f32>,
    /// Written always (a training state's encoding is not self-describing); `policy.json` never
    /// holds a network, and a safetensors file names the head in its metadata.
    #[serde(default)]
    head: Option<Propagation>,
    #[serde(default)]
    encoder: Option<Encoder>,
}

/// Gradients of every parameter, in the layout of [`Mlp::params`].
#[derive(Clone, Debug)]
pub struct Grads(pub Vec<f32>);

/// Reusable buffers for batch forward and backward passes of one network, up to `capacity` rows.
#[derive(Clone, Debug)]
pub struct Workspace {
    capacity: usize,
    /// Output of every layer (post-activation for hidden layers), `[capacity × n_out]` each.
    acts: Vec<Vec<f32>>,
    /// Two ping-pong buffers for the backpropagated error.
    delta: [Vec<f32>; 2],
    /// Non-zero masks of one input row (sparse first layer).
    masks: Vec<u64>,
    head: PropagationBuffer,
    /// With an encoder: the first layer's input rows (`[capacity × its inputs]`), the encoder's
    /// buffers, and ∂L/∂features.
    first: Vec<f32>,
    encoder: EncoderBuffer,
    d_features: Vec<f32>,
}

/// Reusable buffers for one observation (acting), sized for the widest layer.
#[derive(Clone, Debug)]
pub struct SingleBuffer {
    a: Vec<f32>,
    b: Vec<f32>,
    /// Bit masks of the non-zero entries of `a` (see [`nonzero_masks`]).
    nonzero: Vec<u64>,
    head: PropagationBuffer,
    encoder: EncoderBuffer,
}

impl Mlp {
    /// A network with layer widths `sizes` (input first, output last), initialised as PyTorch's
    /// `nn.Linear` is: weights and biases uniform in ±1/√fan_in.
    ///
    /// # Panics
    /// If fewer than two sizes are given or a size is zero (a programming error, not user input: the
    /// configuration layer validates hidden sizes before building a network).
    pub fn new(sizes: &[usize], rng: &mut impl rand::Rng) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&s| s > 0), "bad layer sizes {sizes:?}");
        let mut layers = Vec::with_capacity(sizes.len() - 1);
        let mut offset = 0;
        for pair in sizes.windows(2) {
            let (n_in, n_out) = (pair[0], pair[1]);
            layers.push(Layer { n_in, n_out, w: offset, b: offset + n_in * n_out });
            offset += n_in * n_out + n_out;
        }
        let mut params = vec![0.0; offset];
        for layer in &layers {
            let bound = 1.0 / (layer.n_in as f32).sqrt();
            for p in &mut params[layer.w..layer.b + layer.n_out] {
                *p = rng.random_range(-bound..bound);
            }
        }
        Self { sizes: sizes.to_vec(), layers, params, head: None, encoder: None }
    }

    /// A network of layer widths `sizes` (the observation's inputs first) whose first layer reads the
    /// inputs but the crop, then the features of a convolutional encoder of `spec` over the crop; the
    /// encoder's parameters drawn after the layers'.
    ///
    /// # Panics
    /// If the spec does not pass [`EncoderSpec::check`] or its crop does not lie within the inputs
    /// (programming errors: the trainer builds both from one layout).
    pub fn encoded(sizes: &[usize], spec: EncoderSpec, rng: &mut impl rand::Rng) -> Self {
        let encoder = Encoder::new(spec);
        assert!(encoder.spec().offset + encoder.n_inputs() <= sizes[0], "the crop lies within the network's inputs");
        let mut first = sizes.to_vec();
        first[0] = sizes[0] - encoder.n_inputs() + encoder.n_features();
        let mut net = Self::new(&first, rng);
        net.sizes[0] = sizes[0];
        net.params.extend(encoder.initial_params(rng));
        net.encoder = Some(encoder);
        net
    }

    /// Its convolutional encoder, if it has one.
    pub fn encoder(&self) -> Option<&Encoder> {
        self.encoder.as_ref()
    }

    /// The encoder's parameters (empty without one).
    pub fn encoder_params(&self) -> &[f32] {
        &self.params[self.layers_len()..self.head_at()]
    }

    /// Where the head's parameters begin: after the layers' and the encoder's.
    fn head_at(&self) -> usize {
        self.layers_len() + self.encoder.as_ref().map_or(0, Encoder::n_params)
    }

    /// Inputs and outputs of layer `i` (the first layer's inputs are the encoder's features in the
    /// crop's place).
    pub fn layer_shape(&self, i: usize) -> (usize, usize) {
        (self.layers[i].n_in, self.layers[i].n_out)
    }

    /// The network with value-propagation head `head` beside its layers, its parameters at the start
    /// `start` gives ([`Propagation::initial_params`]).
    ///
    /// # Panics
    /// If the head aims at another number of actions than the network has outputs, or reads more
    /// inputs than it has (programming errors: the trainer builds both from one configuration).
    pub fn with_head(mut self, head: Propagation, start: &PropagationConfig) -> Self {
        assert!(self.head.is_none(), "one head a network");
        assert_eq!(head.n_actions(), self.n_outputs(), "the head's actions are the network's outputs");
        assert_eq!(head.spec().layout.dim(), self.n_inputs(), "the head reads the network's inputs");
        assert_eq!(self.params.len(), self.head_at(), "the head's parameters come last");
        self.params.extend(head.initial_params(start));
        self.head = Some(head);
        self
    }

    /// Its value-propagation head, if it has one.
    pub fn head(&self) -> Option<&Propagation> {
        self.head.as_ref()
    }

    /// The head's parameters (empty without one): a cost weight per channel, the cost's bias, the
    /// readout's scale.
    pub fn head_params(&self) -> &[f32] {
        &self.params[self.head_at()..]
    }

    /// Parameters of the layers alone.
    fn layers_len(&self) -> usize {
        self.layers.last().map_or(0, |l| l.b + l.n_out)
    }

    /// Layer widths, input first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.sizes[0]
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        *self.sizes.last().expect("at least two sizes")
    }

    /// All parameters, layer by layer (weights `[in × out]` row-major, then biases).
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// Mutable access to the parameters (for optimisers and tests).
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// Multiply–accumulate operations of one forward pass of one observation.
    pub fn macs(&self) -> usize {
        self.layers.iter().map(|l| l.n_in * l.n_out).sum::<usize>() + self.encoder.as_ref().map_or(0, Encoder::macs)
    }

    /// Weight matrix (`[in × out]`, row-major) and bias of layer `i`.
    pub fn layer(&self, i: usize) -> (&[f32], &[f32]) {
        let l = self.layers[i];
        (&self.params[l.w..l.b], &self.params[l.b..l.b + l.n_out])
    }

    /// Mutable weight matrix and bias of layer `i`.
    pub fn layer_mut(&mut self, i: usize) -> (&mut [f32], &mut [f32]) {
        let l = self.layers[i];
        let (w, b) = self.params[l.w..l.b + l.n_out].split_at_mut(l.n_in * l.n_out);
        (w, b)
    }

    /// Number of layers with parameters.
    pub fn n_layers(&self) -> usize {
        self.layers.len()
    }

    /// A zeroed gradient vector for this network.
    pub fn grads(&self) -> Grads {
        Grads(vec![0.0; self.params.len()])
    }

    /// Buffers for batches of up to `capacity` rows.
    pub fn workspace(&self, capacity: usize) -> Workspace {
        let widest = *self.sizes.iter().max().expect("sizes");
        Workspace {
            capacity,
            acts: self.layers.iter().map(|l| vec![0.0; capacity * l.n_out]).collect(),
            delta: [vec![0.0; capacity * widest], vec![0.0; capacity * widest]],
            masks: Vec::with_capacity(self.sizes[0].div_ceil(64)),
            head: self.head.as_ref().map(Propagation::buffer).unwrap_or_default(),
            first: self.encoder.as_ref().map_or(Vec::new(), |_| vec![0.0; capacity * self.layers[0].n_in]),
            encoder: self.encoder.as_ref().map(|e| e.buffer(capacity)).unwrap_or_default(),
            d_features: self.encoder.as_ref().map_or(Vec::new(), |e| vec![0.0; capacity * e.n_features()]),
        }
    }

    /// Buffers for [`Mlp::forward_one`].
    pub fn single_buffer(&self) -> SingleBuffer {
        let widest = *self.sizes.iter().max().expect("sizes");
        SingleBuffer {
            a: vec![0.0; widest],
            b: vec![0.0; widest],
            nonzero: Vec::with_capacity(widest.div_ceil(64)),
            head: self.head.as_ref().map(Propagation::buffer).unwrap_or_default(),
            encoder: self.encoder.as_ref().map(|e| e.buffer(1)).unwrap_or_default(),
        }
    }

    /// Writes the first layer's input for the observation row `x`: its inputs but the crop, then the
    /// encoder's `features` of it.
    fn first_input(e: &Encoder, x: &[f32], features: &[f32], out: &mut [f32]) {
        let (at, end) = (e.spec().offset, e.spec().offset + e.n_inputs());
        let rest = x.len() - end;
        out[..at].copy_from_slice(&x[..at]);
        out[at..at + rest].copy_from_slice(&x[end..]);
        out[at + rest..at + rest + features.len()].copy_from_slice(features);
    }

    /// Copies the parameters of `other` (a hard target-network update).
    pub fn copy_from(&mut self, other: &Mlp) {
        assert_eq!(self.sizes, other.sizes, "copy between networks of different shapes");
        self.params.copy_from_slice(&other.params);
    }

    /// Polyak averaging: `self ← τ·other + (1 − τ)·self` (a soft target-network update).
    pub fn soft_update_from(&mut self, other: &Mlp, tau: f32) {
        assert_eq!(self.sizes, other.sizes, "update between networks of different shapes");
        for (t, &o) in self.params.iter_mut().zip(&other.params) {
            *t += tau * (o - *t);
        }
    }

    /// Forward pass of one observation; returns the outputs (valid until the buffer is reused).
    ///
    /// A matrix–vector product done as a sum of weight rows scaled by the inputs, skipping the inputs
    /// that ReLU zeroed: about half of every hidden layer, so about half the work of a dense product.
    pub fn forward_one<'b>(&self, x: &[f32], buf: &'b mut SingleBuffer) -> &'b [f32] {
        debug_assert_eq!(x.len(), self.n_inputs());
        let SingleBuffer { a, b, nonzero, head, encoder } = buf;
        match &self.encoder {
            Some(e) => {
                let features = e.forward(self.encoder_params(), x, x.len(), 1, encoder);
                Self::first_input(e, x, features, &mut a[..self.layers[0].n_in]);
            }
            None => a[..x.len()].copy_from_slice(x),
        }
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            let out = &mut b[..l.n_out];
            nonzero_masks(&a[..l.n_in], nonzero);
            sparse_affine(&self.params[l.w..l.b], &self.params[l.b..l.b + l.n_out], &a[..l.n_in], nonzero, out);
            if i != last {
                for o in out.iter_mut() {
                    *o = o.max(0.0);
                }
            }
            std::mem::swap(a, b);
        }
        let q = &mut a[..self.n_outputs()];
        if let Some(h) = &self.head {
            h.add(self.head_params(), x, q, head);
        }
        q
    }

    /// Forward pass of `batch` rows of `x` (`[batch × n_inputs]`, row-major). Returns the outputs
    /// `[batch × n_outputs]`; the workspace keeps every layer's activations for [`Mlp::backward`].
    pub fn forward<'w>(&self, x: &[f32], batch: usize, ws: &'w mut Workspace) -> &'w [f32] {
        assert!(batch <= ws.capacity, "batch {batch} exceeds workspace capacity {}", ws.capacity);
        assert_eq!(x.len(), batch * self.n_inputs(), "input is not [batch × inputs]");
        let last = self.layers.len() - 1;
        let x0: &[f32] = match &self.encoder {
            Some(e) => {
                let features = e.forward(self.encoder_params(), x, self.n_inputs(), batch, &mut ws.encoder);
                let (n0, f) = (self.layers[0].n_in, e.n_features());
                for ((out, xr), fr) in
                    ws.first.chunks_exact_mut(n0).zip(x.chunks_exact(self.n_inputs())).zip(features.chunks_exact(f))
                {
                    Self::first_input(e, xr, fr, out);
                }
                &ws.first[..batch * n0]
            }
            None => x,
        };
        for (i, l) in self.layers.iter().enumerate() {
            let (before, rest) = ws.acts.split_at_mut(i);
            let input: &[f32] = if i == 0 { x0 } else { &before[i - 1][..batch * l.n_in] };
            let out = &mut rest[0][..batch * l.n_out];
            let bias = &self.params[l.b..l.b + l.n_out];
            // out[batch × n_out] += input[batch × n_in] · W[n_in × n_out]
            let w = &self.params[l.w..l.b];
            if i == 0 && is_sparse(x0) {
                for (row, xr) in out.chunks_exact_mut(l.n_out).zip(x0.chunks_exact(l.n_in)) {
                    nonzero_masks(xr, &mut ws.masks);
                    sparse_affine(w, bias, xr, &ws.masks, row);
                }
            } else {
                for row in out.chunks_exact_mut(l.n_out) {
                    row.copy_from_slice(bias);
                }
                gemm(batch, l.n_in, l.n_out, input, (l.n_in, 1), w, (l.n_out, 1), 1.0, out);
            }
            if i != last {
                for v in out.iter_mut() {
                    *v = v.max(0.0);
                }
            }
        }
        let (n_in, n_out) = (self.n_inputs(), self.n_outputs());
        if let Some(h) = &self.head {
            let params = &self.params[self.head_at()..];
            for (q, xr) in ws.acts[last][..batch * n_out].chunks_exact_mut(n_out).zip(x.chunks_exact(n_in)) {
                h.add(params, xr, q, &mut ws.head);
            }
        }
        &ws.acts[last][..batch * n_out]
    }

    /// Backward pass after [`Mlp::forward`] on the same `x` and `batch`: given ∂L/∂output
    /// (`[batch × n_outputs]`), writes ∂L/∂θ into `grads` (overwriting it).
    pub fn backward(&self, x: &[f32], batch: usize, ws: &mut Workspace, d_out: &[f32], grads: &mut Grads) {
        assert_eq!(d_out.len(), batch * self.n_outputs(), "output gradient is not [batch × outputs]");
        let Workspace { acts, delta, masks, head, first, encoder, d_features, .. } = ws;
        let x0: &[f32] = if self.encoder.is_some() { &first[..batch * self.layers[0].n_in] } else { x };
        let [d_cur, d_prev] = delta;
        d_cur[..d_out.len()].copy_from_slice(d_out);
        let g = &mut grads.0;
        if let Some(h) = &self.head {
            let at = self.head_at();
            let (n_in, n_out) = (self.n_inputs(), self.n_outputs());
            g[at..].fill(0.0);
            for (dq, xr) in d_out.chunks_exact(n_out).zip(x.chunks_exact(n_in)) {
                h.backward(&self.params[at..], xr, dq, &mut g[at..], head);
            }
        }
        for i in (0..self.layers.len()).rev() {
            let l = self.layers[i];
            let input: &[f32] = if i == 0 { x0 } else { &acts[i - 1][..batch * l.n_in] };
            let d = &d_cur[..batch * l.n_out];
            // ∂L/∂W[n_in × n_out] = inputᵀ · δ
            let gw = &mut g[l.w..l.b];
            if i == 0 && is_sparse(x0) {
                gw.fill(0.0);
                for (dr, xr) in d.chunks_exact(l.n_out).zip(x0.chunks_exact(l.n_in)) {
                    nonzero_masks(xr, masks);
                    for_each_set_bit(masks, |j| {
                        let v = xr[j];
                        for (gv, &dv) in gw[j * l.n_out..(j + 1) * l.n_out].iter_mut().zip(dr) {
                            *gv = v.mul_add(dv, *gv);
                        }
                    });
                }
            } else {
                gemm(l.n_in, batch, l.n_out, input, (1, l.n_in), d, (l.n_out, 1), 0.0, gw);
            }
            // ∂L/∂b = column sums of δ
            let gb = &mut g[l.b..l.b + l.n_out];
            gb.fill(0.0);
            for row in d.chunks_exact(l.n_out) {
                for (s, &v) in gb.iter_mut().zip(row) {
                    *s += v;
                }
            }
            if i > 0 {
                // δ_prev[batch × n_in] = δ · Wᵀ, masked by ReLU′ of the layer below.
                let dp = &mut d_prev[..batch * l.n_in];
                gemm(batch, l.n_out, l.n_in, d, (l.n_out, 1), &self.params[l.w..l.b], (1, l.n_out), 0.0, dp);
                for (v, &a) in dp.iter_mut().zip(input) {
                    if a <= 0.0 {
                        *v = 0.0;
                    }
                }
                std::mem::swap(d_cur, d_prev);
            } else if let Some(e) = &self.encoder {
                // ∂L/∂features[batch × F] = δ · W_fᵀ, W_f the first layer's last F weight rows (the
                // features' rows); the encoder applies its own ReLU′.
                let f = e.n_features();
                let wf = &self.params[l.w + (l.n_in - f) * l.n_out..l.b];
                let df = &mut d_features[..batch * f];
                gemm(batch, l.n_out, f, d, (l.n_out, 1), wf, (1, l.n_out), 0.0, df);
                let (at, end) = (self.layers_len(), self.head_at());
                e.backward(&self.params[at..end], x, self.n_inputs(), batch, encoder, df, &mut g[at..end]);
            }
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn net(sizes: &[usize], seed: u64) -> Mlp {
        Mlp::new(sizes, &mut ChaCha8Rng::seed_from_u64(seed))
    }

    pub fn random_input(n: usize, seed: u64) -> Vec<f32> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
    }

    #[test]
    fn paper_network_has_the_papers_parameter_count() {
        let m = net(&[4, 256, 64, 4], 0);
        assert_eq!(m.n_params(), 17_988);
        assert_eq!(m.macs(), 4 * 256 + 256 * 64 + 64 * 4);
    }

    #[test]
    fn batch_forward_matches_single_forward() {
        let m = net(&[4, 32, 16, 4], 1);
        let x = random_input(7 * 4, 2);
        let mut ws = m.workspace(8);
        let batch = m.forward(&x, 7, &mut ws).to_vec();
        let mut buf = m.single_buffer();
        for r in 0..7 {
            let one = m.forward_one(&x[r * 4..r * 4 + 4], &mut buf);
            for (a, b) in one.iter().zip(&batch[r * 4..r * 4 + 4]) {
                assert!((a - b).abs() < 1e-5, "{a} vs {b}");
            }
        }
    }

    /// Loss used by the gradient check: ½·Σ (output · c)² with fixed coefficients c, so that every
    /// output gets a different, non-trivial upstream gradient.
    fn check_loss(m: &Mlp, x: &[f32], batch: usize, c: &[f32]) -> f64 {
        let mut ws = m.workspace(batch);
        let y = m.forward(x, batch, &mut ws);
        y.iter().zip(c).map(|(&y, &c)| 0.5 * (y as f64 * c as f64).powi(2)).sum()
    }

    #[test]
    fn gradients_match_finite_differences() {
        check_gradients(random_input(5 * 4, 4));
    }

    #[test]
    fn gradients_match_finite_differences_for_sparse_inputs() {
        // One non-zero input per row of four: the sparse first-layer path.
        let mut x = vec![0.0; 5 * 4];
        for r in 0..5 {
            x[r * 4 + r % 4] = 0.5 + r as f32 * 0.25;
        }
        assert!(is_sparse(&x));
        check_gradients(x);
    }

    #[test]
    fn sparse_and_dense_paths_agree() {
        let m = net(&[8, 16, 4], 11);
        let mut x = vec![0.0; 3 * 8];
        x[1] = 1.0;
        x[8 + 6] = -0.5;
        x[16 + 3] = 2.0;
        let mut ws = m.workspace(3);
        let sparse = m.forward(&x, 3, &mut ws).to_vec();
        let mut buf = m.single_buffer();
        for r in 0..3 {
            let one = m.forward_one(&x[r * 8..(r + 1) * 8], &mut buf);
            for (a, b) in one.iter().zip(&sparse[r * 4..(r + 1) * 4]) {
                assert!((a - b).abs() < 1e-5);
            }
        }
    }

    fn check_gradients(x: Vec<f32>) {
        check_net_gradients(net(&[4, 12, 6, 3], 3), x, 5);
    }

    /// Checks every parameter's gradient of `m` at `x` against central differences.
    pub fn check_net_gradients(mut m: Mlp, x: Vec<f32>, batch: usize) {
        let n_out = m.n_outputs();
        let c = random_input(batch * n_out, 5);
        let mut ws = m.workspace(batch);
        let y = m.forward(&x, batch, &mut ws).to_vec();
        let d_out: Vec<f32> = y.iter().zip(&c).map(|(&y, &c)| y * c * c).collect();
        let mut g = m.grads();
        m.backward(&x, batch, &mut ws, &d_out, &mut g);
        let h = 1e-3f32;
        let l0 = check_loss(&m, &x, batch, &c);
        let (mut checked, mut kinks) = (0, 0);
        for i in 0..m.n_params() {
            let orig = m.params[i];
            m.params[i] = orig + h;
            let lp = check_loss(&m, &x, batch, &c);
            m.params[i] = orig - h;
            let lm = check_loss(&m, &x, batch, &c);
            m.params[i] = orig;
            // A ReLU switching inside ±h makes the two one-sided slopes disagree: no derivative to check.
            let (right, left) = ((lp - l0) / h as f64, (l0 - lm) / h as f64);
            if (right - left).abs() > 1e-2 * right.abs().max(left.abs()).max(1e-2) {
                kinks += 1;
                continue;
            }
            let numeric = (lp - lm) / (2.0 * h as f64);
            let analytic = g.0[i] as f64;
            let tol = 1e-3 + 1e-2 * numeric.abs().max(analytic.abs());
            assert!((numeric - analytic).abs() < tol, "param {i}: numeric {numeric} analytic {analytic}");
            if analytic.abs() > 1e-4 {
                checked += 1;
            }
        }
        assert!(kinks < m.n_params() / 20, "too many kinks: {kinks}");
        assert!(checked > m.n_params() / 3, "too few non-zero gradients checked: {checked}");
    }

    #[test]
    fn soft_and_hard_updates() {
        let a = net(&[2, 3, 1], 1);
        let mut b = net(&[2, 3, 1], 2);
        let before = b.params.clone();
        b.soft_update_from(&a, 0.25);
        for ((&n, &o), &t) in b.params.iter().zip(&before).zip(&a.params) {
            assert!((n - (0.75 * o + 0.25 * t)).abs() < 1e-6);
        }
        b.copy_from(&a);
        assert_eq!(a, b);
    }
}
