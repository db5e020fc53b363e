//! Tests of a network whose first layer reads a convolutional encoder's features: the layers and the
//! encoder together, forward and backward (each alone is tested beside its code).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::conv::EncoderSpec;
use super::kernels::is_sparse;
use super::mlp::Mlp;
use super::mlp::tests::{check_net_gradients, random_input};

/// An encoded network: inputs 3 before a 7 × 7 crop of two channels, 4 after it.
fn encoded_net(seed: u64) -> (Mlp, usize) {
    let spec = EncoderSpec { side: 7, channels: 2, offset: 3, widths: vec![3, 2] };
    let dim = 3 + 7 * 7 * 2 + 4;
    (Mlp::encoded(&[dim, 10, 3], spec, &mut ChaCha8Rng::seed_from_u64(seed)), dim)
}

#[test]
fn gradients_match_finite_differences_through_the_encoder() {
    let (m, dim) = encoded_net(6);
    assert_eq!((m.n_inputs(), m.layer_shape(0), m.encoder().unwrap().n_features()), (dim, (3 + 4 + 2, 10), 2));
    check_net_gradients(m, random_input(4 * dim, 7), 4);
}

#[test]
fn an_encoded_network_reads_the_crop_through_the_encoder() {
    let (m, dim) = encoded_net(8);
    let x = random_input(3 * dim, 9);
    let mut ws = m.workspace(3);
    let batch = m.forward(&x, 3, &mut ws).to_vec();
    let mut buf = m.single_buffer();
    for r in 0..3 {
        let one = m.forward_one(&x[r * dim..(r + 1) * dim], &mut buf);
        for (a, b) in one.iter().zip(&batch[r * 3..(r + 1) * 3]) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
    // The crop matters, and only through the encoder's parameters.
    let mut other = x[..dim].to_vec();
    for v in &mut other[3..3 + 98] {
        *v = -*v;
    }
    let (a, b) = (m.forward_one(&x[..dim], &mut buf).to_vec(), m.forward_one(&other, &mut buf).to_vec());
    assert_ne!(a, b, "a different crop, different values");
    assert_eq!(m.encoder_params().len(), m.encoder().unwrap().n_params());
    assert_eq!(m.macs(), 9 * 10 + 10 * 3 + m.encoder().unwrap().macs());
}

#[test]
fn gradients_through_the_encoder_match_for_sparse_binary_inputs() {
    let (m, dim) = encoded_net(6);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let x: Vec<f32> = (0..4 * dim).map(|_| if rng.random_range(0.0..1.0) < 0.1 { 1.0 } else { 0.0 }).collect();
    assert!(is_sparse(&x));
    check_net_gradients(m, x, 4);
}
