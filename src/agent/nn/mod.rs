//! The Q-network: a small fully connected ReLU network, its backward pass, Adam and the Huber loss.
//!
//! Written by hand on plain slices with `matrixmultiply`'s GEMM rather than on a deep-learning framework:
//! the networks are tiny (4-256-64-4 has 17,988 parameters), so a framework's per-call overhead dominates
//! (one Adam step on a batch of 64: 650–840 µs in common frameworks on our machines against well under
//! 100 µs here). Every buffer is allocated once, in [`Workspace`] and [`Grads`]; a training step allocates
//! nothing. Gradients are checked against finite differences in the tests.
//!
//! Layout: the parameters live in one flat vector, layer by layer, the weight matrix of a layer stored
//! row-major as `[inputs × outputs]` (so a batch forward is `X · W`), followed by its bias.

mod adam;
mod conv;
#[cfg(test)]
mod encoded_tests;
mod io;
mod kernels;
mod mlp;
mod ops;
mod propagation;

pub use adam::{Adam, AdamConfig};
pub use conv::{DEFAULT_WIDTHS, Encoder, EncoderBuffer, EncoderSpec};
pub use io::{load_safetensors, safetensors_from_bytes, save_safetensors};
pub use mlp::{Grads, Mlp, SingleBuffer, Workspace};
pub use ops::{argmax, argmax_masked, clip_grad_norm, huber};
pub use propagation::{Propagation, PropagationBuffer, PropagationConfig, PropagationSpec, Targets};
