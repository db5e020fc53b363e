//! A convolutional encoder in front of a Q-network's layers: it reads the local observation's crop (the
//! belief cell by cell, [`LocalLayout::crop`]) and hands the layers a few hundred features in its place.
//!
//! **Why.** The cells that decide which way round a rock field goes lie 5 to 22 cells from the rover
//! (docs/perception.md, "Which moves the window settles"). The coarse rings give them only as fractions
//! of blocks, which do not say where a gap is; the crop gives them cell by cell, and a convolution reads
//! a 41 × 41 crop in about as many multiply-adds as the first layer spends on the window and rings,
//! where a dense layer over it would cost ten times as much.
//!
//! **What it computes.** Three 3 × 3 convolutions of stride 2 without padding, ReLU after each: a crop
//! of 41 × 41 cells becomes 20 × 20, 9 × 9 and 4 × 4 positions of [`DEFAULT_WIDTHS`] channels, and the
//! last positions' channels are the features. Inputs and outputs alike are positions row-major from the
//! south-west, each position's channels together (the crop's cells: blocked, unknown, visited).
//!
//! **Why by hand**, as the layers are: the encoder is small (about 217 k multiply-adds a crop), so a
//! framework's overhead per call would dominate. A convolution this narrow (8 and 16 channels) also
//! suits a GEMM badly: an im2col matrix and the GEMM's packing of it cost more than the products (a
//! first version spent 60 % of training there). Each output position instead keeps its channels in
//! registers and adds the weight rows scaled by its inputs, which for a kernel row lie together.
//! Gradients are checked against finite differences in the tests.
//!
//! The encoder is not equivariant under the grid's symmetries: as for the layers, symmetric acting and
//! turned replay give it the eight turned crops.

use serde::{Deserialize, Serialize};

use crate::world::sensing::LocalLayout;

/// Side of every kernel, in positions.
pub const KERNEL: usize = 3;

/// Stride of every convolution.
pub const STRIDE: usize = 2;

/// Output channels of the three convolutions.
pub const DEFAULT_WIDTHS: [usize; 3] = [8, 16, 16];

/// The shape of an encoder: what it reads and how wide each convolution is.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct EncoderSpec {
    /// Cells a side of the crop.
    pub side: usize,
    /// Channels per cell.
    pub channels: usize,
    /// Where the crop begins among the network's inputs.
    pub offset: usize,
    /// Output channels of each convolution, first first.
    pub widths: Vec<usize>,
}

impl EncoderSpec {
    /// The encoder of `layout`'s crop with the default widths; `None` without a crop.
    pub fn of(layout: LocalLayout) -> Option<Self> {
        (layout.crop > 0).then(|| Self {
            side: 2 * layout.crop as usize + 1,
            channels: layout.channels(),
            offset: layout.crop_offset(),
            widths: DEFAULT_WIDTHS.to_vec(),
        })
    }

    /// Why the spec cannot be built, if it cannot: no convolution, a zero width or channel count, or a
    /// crop too small for its convolutions.
    pub fn check(&self) -> Result<(), String> {
        if self.widths.is_empty() || self.widths.contains(&0) || self.channels == 0 {
            return Err(format!("an encoder needs convolutions and channels, got {self:?}"));
        }
        if self.widths.len() > 8 || self.widths.iter().any(|&w| w > 1024) || self.side > 1024 || self.channels > 16 {
            return Err(format!("an encoder of this size is not one this release builds: {self:?}"));
        }
        let mut side = self.side;
        for _ in &self.widths {
            if side < KERNEL {
                return Err(format!(
                    "a crop of {} cells is too small for {} convolutions",
                    self.side,
                    self.widths.len()
                ));
            }
            side = out_side(side);
        }
        Ok(())
    }
}

/// Positions a side after one convolution of a side of `side`.
fn out_side(side: usize) -> usize {
    (side - KERNEL) / STRIDE + 1
}

/// One convolution: its sides, channels and where its parameters sit among the encoder's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Conv {
    side_in: usize,
    c_in: usize,
    side_out: usize,
    c_out: usize,
    /// Offset of the `[K × c_out]` weight matrix (`K = KERNEL² · c_in`, kernel rows, then columns, then
    /// input channels).
    w: usize,
    /// Offset of the `c_out` biases.
    b: usize,
}

impl Conv {
    /// Inputs of one output position: the kernel's cells times the input channels.
    fn k(&self) -> usize {
        KERNEL * KERNEL * self.c_in
    }

    /// Output positions.
    fn positions(&self) -> usize {
        self.side_out * self.side_out
    }
}

/// A convolutional encoder as built from its spec. Its parameters live in the network's flat vector
/// (see [`Mlp::encoded`](super::Mlp::encoded)); the encoder knows only where.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "EncoderSpec", into = "EncoderSpec")]
pub struct Encoder {
    spec: EncoderSpec,
    convs: Vec<Conv>,
}

impl From<Encoder> for EncoderSpec {
    fn from(e: Encoder) -> Self {
        e.spec
    }
}

impl TryFrom<EncoderSpec> for Encoder {
    type Error = String;
    /// A spec read from a file: checked before it is built.
    fn try_from(spec: EncoderSpec) -> Result<Self, String> {
        spec.check()?;
        Ok(Self::new(spec))
    }
}

/// Reusable buffers of an encoder for batches of up to `capacity` crops.
#[derive(Clone, Debug, Default)]
pub struct EncoderBuffer {
    capacity: usize,
    /// Each convolution's output after ReLU, `[capacity · positions × c_out]`.
    acts: Vec<Vec<f32>>,
    /// The backpropagated error of one convolution's output, and of its input.
    delta: [Vec<f32>; 2],
    /// One convolution's weights transposed, and one kernel row's dot products (backward only).
    transposed: Vec<f32>,
    dots: Vec<f32>,
}

impl Encoder {
    /// The encoder of `spec`.
    ///
    /// # Panics
    /// If the spec does not pass [`EncoderSpec::check`] (the configuration validates the crop first).
    pub fn new(spec: EncoderSpec) -> Self {
        if let Err(e) = spec.check() {
            panic!("{e}");
        }
        let (mut side, mut c_in, mut at) = (spec.side, spec.channels, 0);
        let convs = spec
            .widths
            .iter()
            .map(|&c_out| {
                let conv = Conv { side_in: side, c_in, side_out: out_side(side), c_out, w: at, b: 0 };
                let conv = Conv { b: at + conv.k() * c_out, ..conv };
                at = conv.b + c_out;
                (side, c_in) = (conv.side_out, c_out);
                conv
            })
            .collect();
        Self { spec, convs }
    }

    /// Its spec.
    pub fn spec(&self) -> &EncoderSpec {
        &self.spec
    }

    /// Inputs it reads: the crop's cells times their channels.
    pub fn n_inputs(&self) -> usize {
        self.spec.side * self.spec.side * self.spec.channels
    }

    /// Features it gives the layers.
    pub fn n_features(&self) -> usize {
        let last = self.convs.last().expect("at least one convolution");
        last.positions() * last.c_out
    }

    /// Its parameters in all.
    pub fn n_params(&self) -> usize {
        self.convs.last().map_or(0, |c| c.b + c.c_out)
    }

    /// Multiply-adds of one crop.
    pub fn macs(&self) -> usize {
        self.convs.iter().map(|c| c.positions() * c.k() * c.c_out).sum()
    }

    /// Starting parameters, as PyTorch's `nn.Conv2d` draws them: uniform in ±1/√fan_in.
    pub fn initial_params(&self, rng: &mut impl rand::Rng) -> Vec<f32> {
        use rand::RngExt;
        let mut params = vec![0.0; self.n_params()];
        for c in &self.convs {
            let bound = 1.0 / (c.k() as f32).sqrt();
            for p in &mut params[c.w..c.b + c.c_out] {
                *p = rng.random_range(-bound..bound);
            }
        }
        params
    }

    /// Buffers for batches of up to `capacity` crops.
    pub fn buffer(&self, capacity: usize) -> EncoderBuffer {
        let widest = self.convs.iter().map(|c| (c.positions() * c.c_out).max(c.side_in * c.side_in * c.c_in)).max();
        let widest = capacity * widest.unwrap_or(0);
        EncoderBuffer {
            capacity,
            acts: self.convs.iter().map(|c| vec![0.0; capacity * c.positions() * c.c_out]).collect(),
            delta: [vec![0.0; widest], vec![0.0; widest]],
            transposed: vec![0.0; self.convs.iter().map(|c| c.k() * c.c_out).max().unwrap_or(0)],
            dots: vec![0.0; self.convs.iter().map(|c| KERNEL * c.c_in).max().unwrap_or(0)],
        }
    }

    /// The features of `batch` crops, read from the network's input rows `x` (`batch` rows of `stride`
    /// values, the crop at the spec's offset): `[batch × n_features]`, valid until the buffer is reused.
    pub fn forward<'b>(
        &self,
        params: &[f32],
        x: &[f32],
        stride: usize,
        batch: usize,
        buf: &'b mut EncoderBuffer,
    ) -> &'b [f32] {
        assert!(batch <= buf.capacity, "batch {batch} exceeds the encoder buffer's {}", buf.capacity);
        assert_eq!(x.len(), batch * stride, "input is not [batch × stride]");
        let (at, n_in) = (self.spec.offset, self.n_inputs());
        for (l, c) in self.convs.iter().enumerate() {
            let (before, rest) = buf.acts.split_at_mut(l);
            let (w, bias) = (&params[c.w..c.b], &params[c.b..c.b + c.c_out]);
            let out_len = c.positions() * c.c_out;
            for b in 0..batch {
                let input = match l {
                    0 => &x[b * stride + at..b * stride + at + n_in],
                    _ => &before[l - 1][b * c.side_in * c.side_in * c.c_in..][..c.side_in * c.side_in * c.c_in],
                };
                let out = &mut rest[0][b * out_len..(b + 1) * out_len];
                match c.c_out {
                    8 => forward_one::<8>(c, w, bias, input, out),
                    16 => forward_one::<16>(c, w, bias, input, out),
                    _ => forward_any(c, w, bias, input, out),
                }
            }
        }
        let last = self.convs.len() - 1;
        &buf.acts[last][..batch * self.n_features()]
    }

    /// Backward pass after [`Encoder::forward`] of the same `x` and `batch`: given ∂L/∂features
    /// (`[batch × n_features]`, before the last ReLU's derivative), writes ∂L/∂θ into `grads` (the
    /// encoder's [`n_params`](Self::n_params) values, overwritten). No gradient reaches the crop.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        params: &[f32],
        x: &[f32],
        stride: usize,
        batch: usize,
        buf: &mut EncoderBuffer,
        d_features: &[f32],
        grads: &mut [f32],
    ) {
        assert_eq!(d_features.len(), batch * self.n_features(), "feature gradient is not [batch × features]");
        assert_eq!(grads.len(), self.n_params(), "one gradient per encoder parameter");
        let EncoderBuffer { acts, delta, transposed, dots, .. } = buf;
        let [d_cur, d_below] = delta;
        d_cur[..d_features.len()].copy_from_slice(d_features);
        grads.fill(0.0);
        let (at, n_in) = (self.spec.offset, self.n_inputs());
        for l in (0..self.convs.len()).rev() {
            let c = self.convs[l];
            let (out_len, in_len) = (c.positions() * c.c_out, c.side_in * c.side_in * c.c_in);
            // ReLU′ of this convolution's output.
            for (v, &a) in d_cur[..batch * out_len].iter_mut().zip(&acts[l][..batch * out_len]) {
                if a <= 0.0 {
                    *v = 0.0;
                }
            }
            let (gw, gb) = grads[c.w..c.b + c.c_out].split_at_mut(c.b - c.w);
            let w = &params[c.w..c.b];
            if l > 0 {
                d_below[..batch * in_len].fill(0.0);
                let (k, wt) = (c.k(), &mut transposed[..c.k() * c.c_out]);
                for (j, wr) in w.chunks_exact(c.c_out).enumerate() {
                    for (o, &v) in wr.iter().enumerate() {
                        wt[o * k + j] = v;
                    }
                }
            }
            for b in 0..batch {
                let input = match l {
                    0 => &x[b * stride + at..b * stride + at + n_in],
                    _ => &acts[l - 1][b * in_len..(b + 1) * in_len],
                };
                let d = &d_cur[b * out_len..(b + 1) * out_len];
                let d_in = (l > 0).then(|| &mut d_below[b * in_len..(b + 1) * in_len]);
                backward_one(&c, &transposed[..c.k() * c.c_out], input, d, gw, gb, d_in, dots);
            }
            std::mem::swap(d_cur, d_below);
        }
    }
}

/// Output positions a row of [`forward_one`] works on at once: independent accumulators, so that the
/// multiply-adds of one position do not wait for each other's results (a single chain ran at a quarter
/// of the core's rate).
const BLOCK: usize = 4;

/// One crop through one convolution, `CO` output channels held in registers: each output position
/// starts at the bias and adds, per kernel row, the weight rows scaled by the row's inputs (a kernel
/// row's cells and channels lie together in the input, and its weight rows together in `w`), [`BLOCK`]
/// positions of a row at a time. Each output adds its terms in the same order either way.
fn forward_one<const CO: usize>(c: &Conv, w: &[f32], bias: &[f32], input: &[f32], out: &mut [f32]) {
    let row = KERNEL * c.c_in;
    let bias: [f32; CO] = bias.try_into().expect("CO biases");
    for oy in 0..c.side_out {
        let mut ox = 0;
        while ox < c.side_out {
            let n = BLOCK.min(c.side_out - ox);
            let mut acc = [bias; BLOCK];
            for ky in 0..KERNEL {
                let base = (STRIDE * oy + ky) * c.side_in;
                let start: [usize; BLOCK] = std::array::from_fn(|q| (base + STRIDE * (ox + q.min(n - 1))) * c.c_in);
                let ws = &w[ky * row * CO..(ky + 1) * row * CO];
                for (j, wr) in ws.chunks_exact(CO).enumerate() {
                    let wr: &[f32; CO] = wr.try_into().expect("CO weights");
                    for q in 0..BLOCK {
                        let v = input[start[q] + j];
                        for k in 0..CO {
                            acc[q][k] = v.mul_add(wr[k], acc[q][k]);
                        }
                    }
                }
            }
            for (q, a) in acc.iter().enumerate().take(n) {
                let o = (oy * c.side_out + ox + q) * CO;
                for (d, &v) in out[o..o + CO].iter_mut().zip(a) {
                    *d = v.max(0.0);
                }
            }
            ox += n;
        }
    }
}

/// [`forward_one`] for any number of output channels.
fn forward_any(c: &Conv, w: &[f32], bias: &[f32], input: &[f32], out: &mut [f32]) {
    let (row, co) = (KERNEL * c.c_in, c.c_out);
    for oy in 0..c.side_out {
        for ox in 0..c.side_out {
            let acc = &mut out[(oy * c.side_out + ox) * co..][..co];
            acc.copy_from_slice(bias);
            for ky in 0..KERNEL {
                let start = ((STRIDE * oy + ky) * c.side_in + STRIDE * ox) * c.c_in;
                let ws = &w[ky * row * co..(ky + 1) * row * co];
                for (&v, wr) in input[start..start + row].iter().zip(ws.chunks_exact(co)) {
                    for (a, &wv) in acc.iter_mut().zip(wr) {
                        *a = v.mul_add(wv, *a);
                    }
                }
            }
            for a in acc.iter_mut() {
                *a = a.max(0.0);
            }
        }
    }
}

/// One crop back through one convolution: adds to ∂L/∂W and ∂L/∂b what the output's error `d` (ReLU′
/// applied) gives, and, when `d_in` is given, to the input's error each weight row's dot product with
/// it. `wt` is `w` transposed (`[c_out × K]`), so that the dot products of a kernel row's weight rows
/// go side by side, each still summed in channel order.
#[allow(clippy::too_many_arguments)]
fn backward_one(
    c: &Conv,
    wt: &[f32],
    input: &[f32],
    d: &[f32],
    gw: &mut [f32],
    gb: &mut [f32],
    mut d_in: Option<&mut [f32]>,
    dots: &mut [f32],
) {
    let (row, co, k_all) = (KERNEL * c.c_in, c.c_out, c.k());
    for oy in 0..c.side_out {
        for ox in 0..c.side_out {
            let dp = &d[(oy * c.side_out + ox) * co..][..co];
            if dp.iter().all(|&v| v == 0.0) {
                continue;
            }
            for (s, &v) in gb.iter_mut().zip(dp) {
                *s += v;
            }
            for ky in 0..KERNEL {
                let start = ((STRIDE * oy + ky) * c.side_in + STRIDE * ox) * c.c_in;
                let span = ky * row * co..(ky + 1) * row * co;
                for (&v, gr) in input[start..start + row].iter().zip(gw[span].chunks_exact_mut(co)) {
                    for (g, &e) in gr.iter_mut().zip(dp) {
                        *g = v.mul_add(e, *g);
                    }
                }
                if let Some(d_in) = d_in.as_deref_mut() {
                    let dots = &mut dots[..row];
                    dots.fill(-0.0);
                    for (k, &e) in dp.iter().enumerate() {
                        let wk = &wt[k * k_all + ky * row..k * k_all + (ky + 1) * row];
                        for (s, &wv) in dots.iter_mut().zip(wk) {
                            *s += wv * e;
                        }
                    }
                    for (t, &s) in d_in[start..start + row].iter_mut().zip(dots.iter()) {
                        *t += s;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn spec(side: usize, channels: usize, offset: usize, widths: &[usize]) -> EncoderSpec {
        EncoderSpec { side, channels, offset, widths: widths.to_vec() }
    }

    #[test]
    fn a_crop_of_41_cells_shrinks_to_4_by_4() {
        let layout = LocalLayout { window: 4, scales: 2, trace: true, crop: 20 };
        let e = Encoder::new(EncoderSpec::of(layout).unwrap());
        assert_eq!((e.n_inputs(), e.n_features()), (41 * 41 * 3, 4 * 4 * 16));
        assert_eq!(e.macs(), 20 * 20 * 27 * 8 + 9 * 9 * 72 * 16 + 4 * 4 * 144 * 16);
        assert_eq!(e.n_params(), (27 * 8 + 8) + (72 * 16 + 16) + (144 * 16 + 16));
        assert_eq!(EncoderSpec::of(LocalLayout::window(4)), None);
        assert!(spec(5, 3, 0, &[4, 4]).check().unwrap_err().contains("too small"));
        assert!(spec(15, 3, 0, &[]).check().is_err());
    }

    /// Each output is the sum over its kernel of weights times inputs, by a plain loop, for a width the
    /// encoder keeps in registers (8) and one it does not (3).
    #[test]
    fn a_convolution_is_the_sum_over_its_kernel() {
        for co in [3, 8] {
            let e = Encoder::new(spec(7, 2, 3, &[co]));
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let params = e.initial_params(&mut rng);
            let stride = 3 + 7 * 7 * 2 + 4;
            let x: Vec<f32> = (0..2 * stride).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut buf = e.buffer(2);
            let got = e.forward(&params, &x, stride, 2, &mut buf).to_vec();
            let c = e.convs[0];
            for b in 0..2 {
                for oy in 0..3 {
                    for ox in 0..3 {
                        for o in 0..co {
                            let mut sum = params[c.b + o];
                            for ky in 0..3 {
                                for kx in 0..3 {
                                    for ch in 0..2 {
                                        let input = x[b * stride + 3 + ((2 * oy + ky) * 7 + 2 * ox + kx) * 2 + ch];
                                        sum += params[c.w + ((ky * 3 + kx) * 2 + ch) * co + o] * input;
                                    }
                                }
                            }
                            let at = ((b * 3 + oy) * 3 + ox) * co + o;
                            assert!((got[at] - sum.max(0.0)).abs() < 1e-5, "{co}: {b} ({ox}, {oy}) {o}");
                        }
                    }
                }
            }
        }
    }

    /// ∂L/∂θ of every parameter against central differences, for L = ½ Σ (feature · c)².
    #[test]
    fn gradients_match_finite_differences() {
        for widths in [[4, 5], [8, 16]] {
            check_gradients(&widths);
        }
    }

    fn check_gradients(widths: &[usize]) {
        let e = Encoder::new(spec(9, 3, 2, widths));
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut params = e.initial_params(&mut rng);
        let (stride, batch) = (2 + 9 * 9 * 3 + 1, 3);
        let x: Vec<f32> = (0..batch * stride).map(|_| rng.random_range(-1.0..1.0)).collect();
        let c: Vec<f32> = (0..batch * e.n_features()).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut buf = e.buffer(batch);
        let loss = |p: &[f32], buf: &mut EncoderBuffer| -> f64 {
            let y = e.forward(p, &x, stride, batch, buf);
            y.iter().zip(&c).map(|(&y, &c)| 0.5 * (y as f64 * c as f64).powi(2)).sum()
        };
        let y = e.forward(&params, &x, stride, batch, &mut buf).to_vec();
        let d: Vec<f32> = y.iter().zip(&c).map(|(&y, &c)| y * c * c).collect();
        let mut g = vec![f32::NAN; e.n_params()];
        e.backward(&params, &x, stride, batch, &mut buf, &d, &mut g);
        let (h, l0) = (1e-3f32, loss(&params, &mut buf));
        let (mut checked, mut kinks) = (0, 0);
        for i in 0..params.len() {
            let orig = params[i];
            params[i] = orig + h;
            let lp = loss(&params, &mut buf);
            params[i] = orig - h;
            let lm = loss(&params, &mut buf);
            params[i] = orig;
            let (right, left) = ((lp - l0) / h as f64, (l0 - lm) / h as f64);
            if (right - left).abs() > 1e-2 * right.abs().max(left.abs()).max(1e-2) {
                kinks += 1;
                continue;
            }
            let numeric = (lp - lm) / (2.0 * h as f64);
            let analytic = g[i] as f64;
            assert!(
                (numeric - analytic).abs() < 1e-3 + 1e-2 * numeric.abs().max(analytic.abs()),
                "param {i}: {numeric} vs {analytic}"
            );
            checked += (analytic.abs() > 1e-4) as usize;
        }
        assert!(kinks < params.len() / 20, "too many kinks: {kinks}");
        assert!(checked > params.len() / 3, "too few non-zero gradients checked: {checked}");
    }
}
