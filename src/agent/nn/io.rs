//! Weights as safetensors, in the key layout of PyTorch's `nn.Sequential(Linear, ReLU, …, Linear)`:
//! layer `i` is stored as `"{2i}.weight"` (`[out × in]`) and `"{2i}.bias"` (`[out]`), so that
//! `model.load_state_dict(safetensors.torch.load_file(path))` loads it into the same architecture. A
//! network with a value-propagation head also holds `"propagation"` (its parameters) and names the
//! head's spec in the file's metadata, so the file alone rebuilds it (in PyTorch, load such a file with
//! `strict=False`: the head is not a layer there). A network with a convolutional encoder holds
//! `"encoder"` (its parameters, each convolution's `[K × c_out]` weights then biases) and its spec in
//! the metadata the same way; its first layer's weights are `[out × (inputs but the crop + features)]`.

use std::collections::HashMap;
use std::path::Path;

use safetensors::{Dtype, SafeTensors, tensor::TensorView};

use super::conv::{Encoder, EncoderSpec};
use super::mlp::Mlp;
use super::propagation::{Propagation, PropagationConfig, PropagationSpec};
use crate::error::{Error, io_error};

/// The name of a value-propagation head's tensor and of its spec in the metadata.
const HEAD_TENSOR: &str = "propagation";

/// The name of a convolutional encoder's tensor and of its spec in the metadata.
const ENCODER_TENSOR: &str = "encoder";

/// Writes the network's weights to `path`.
pub fn save_safetensors(net: &Mlp, path: &Path) -> Result<(), Error> {
    let mut owned: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    for i in 0..net.n_layers() {
        let (w, b) = net.layer(i);
        let (n_in, n_out) = net.layer_shape(i);
        // Transpose [in × out] → [out × in], PyTorch's Linear layout.
        let mut wt = Vec::with_capacity(w.len() * 4);
        for o in 0..n_out {
            for j in 0..n_in {
                wt.extend_from_slice(&w[j * n_out + o].to_le_bytes());
            }
        }
        owned.push((format!("{}.weight", 2 * i), vec![n_out, n_in], wt));
        owned.push((format!("{}.bias", 2 * i), vec![n_out], b.iter().flat_map(|v| v.to_le_bytes()).collect()));
    }
    let mut meta = HashMap::from([("sizes".to_string(), format!("{:?}", net.sizes()))]);
    if let Some(encoder) = net.encoder() {
        let p = net.encoder_params();
        owned.push((ENCODER_TENSOR.into(), vec![p.len()], p.iter().flat_map(|v| v.to_le_bytes()).collect()));
        meta.insert(ENCODER_TENSOR.into(), serde_json::to_string(encoder.spec()).expect("a spec serialises"));
    }
    if let Some(head) = net.head() {
        let p = net.head_params();
        owned.push((HEAD_TENSOR.into(), vec![p.len()], p.iter().flat_map(|v| v.to_le_bytes()).collect()));
        meta.insert(HEAD_TENSOR.into(), serde_json::to_string(&head.spec()).expect("a spec serialises"));
    }
    let views = owned
        .iter()
        .map(|(name, shape, data)| {
            let view = TensorView::new(Dtype::F32, shape.clone(), data).expect("shape matches data");
            (name.clone(), view)
        })
        .collect::<Vec<_>>();

    let bytes = safetensors::serialize(views, Some(meta))
        .map_err(|e| Error::Checkpoint { path: path.into(), reason: e.to_string() })?;
    crate::durable::write(path, &bytes)
}

/// Reads weights from `path` into a network of layer widths `sizes`; every tensor must be present with
/// the shape `sizes` implies, and the error says which one does not fit.
pub fn load_safetensors(path: &Path, sizes: &[usize]) -> Result<Mlp, Error> {
    let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
    safetensors_from_bytes(&bytes, sizes, path)
}

/// Reads a network of layer sizes `sizes` from the bytes of a safetensors file (`path` names it in
/// errors), refusing what does not fit the sizes and weights that are not finite.
pub fn safetensors_from_bytes(bytes: &[u8], sizes: &[usize], path: &Path) -> Result<Mlp, Error> {
    let bad = |reason: String| Error::Checkpoint { path: path.into(), reason };
    let st = SafeTensors::deserialize(bytes).map_err(|e| bad(format!("not a safetensors file: {e}")))?;
    let encoder = match st_metadata(bytes).and_then(|m| m.get(ENCODER_TENSOR).cloned()) {
        Some(text) => {
            let spec: EncoderSpec = serde_json::from_str(&text).map_err(|e| bad(format!("the encoder's spec: {e}")))?;
            spec.check().map_err(|e| bad(format!("the encoder's spec: {e}")))?;
            let e = Encoder::new(spec.clone());
            if sizes.len() < 2 || spec.offset + e.n_inputs() > sizes[0] {
                return Err(bad(format!("the encoder's crop does not lie within the {} inputs", sizes[0])));
            }
            Some((spec, e))
        }
        None => None,
    };
    // Check the claimed sizes against the file before allocating a network of them.
    let mut first = sizes.to_vec();
    if let (Some((_, e)), Some(n)) = (&encoder, first.first_mut()) {
        *n = *n - e.n_inputs() + e.n_features();
    }
    let n_params = first.windows(2).try_fold(0usize, |n, p| n.checked_add(p[0].checked_mul(p[1])?.checked_add(p[1])?));
    if n_params.is_none_or(|n| n > bytes.len() / 4) {
        return Err(bad(format!("layer sizes {sizes:?} need more weights than the file holds")));
    }
    // The initial weights are overwritten below; the seed only fills them meanwhile.
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    let mut net = match &encoder {
        Some((spec, _)) => Mlp::encoded(sizes, spec.clone(), &mut rng),
        None => Mlp::new(sizes, &mut rng),
    };
    let head = match st_metadata(bytes).and_then(|m| m.get(HEAD_TENSOR).cloned()) {
        Some(text) => {
            let spec: PropagationSpec =
                serde_json::from_str(&text).map_err(|e| bad(format!("the propagation head's spec: {e}")))?;
            spec.check().map_err(|e| bad(format!("the propagation head's spec: {e}")))?;
            if spec.layout.dim() != sizes[0] {
                return Err(bad(format!(
                    "the propagation head reads {} inputs, the network {}",
                    spec.layout.dim(),
                    sizes[0]
                )));
            }
            let head = Propagation::new(spec);
            if head.n_actions() != *sizes.last().expect("sizes") {
                return Err(bad(format!(
                    "the propagation head aims {} actions, the network has {}",
                    head.n_actions(),
                    sizes.last().expect("sizes")
                )));
            }
            Some(head)
        }
        None => None,
    };
    let expected = 2 * net.n_layers() + head.is_some() as usize + encoder.is_some() as usize;
    if st.len() != expected {
        return Err(bad(format!("{} tensors, expected {expected} for layer sizes {sizes:?}", st.len())));
    }
    for i in 0..net.n_layers() {
        let (n_in, n_out) = net.layer_shape(i);
        let read = |name: String, shape: &[usize]| -> Result<Vec<f32>, Error> {
            let t = st.tensor(&name).map_err(|_| bad(format!("tensor {name} is missing")))?;
            if t.dtype() != Dtype::F32 {
                return Err(bad(format!("tensor {name} is {:?}, expected F32", t.dtype())));
            }
            if t.shape() != shape {
                return Err(bad(format!(
                    "tensor {name} has shape {:?}, expected {shape:?} for layer sizes {sizes:?}",
                    t.shape()
                )));
            }
            let values: Vec<f32> =
                t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
            // A network with a NaN or an infinity acts on garbage without a sign of it: refuse it.
            let bad_values = values.iter().filter(|v| !v.is_finite()).count();
            if bad_values > 0 {
                return Err(bad(format!(
                    "tensor {name} holds {bad_values} non-finite value(s) (NaN or infinity): the weights are damaged"
                )));
            }
            Ok(values)
        };
        let wt = read(format!("{}.weight", 2 * i), &[n_out, n_in])?;
        let b = read(format!("{}.bias", 2 * i), &[n_out])?;
        let (w, bias) = net.layer_mut(i);
        for o in 0..n_out {
            for j in 0..n_in {
                w[j * n_out + o] = wt[o * n_in + j];
            }
        }
        bias.copy_from_slice(&b);
    }
    // The encoder's parameters, then the head's, end the flat vector (the order `Mlp` keeps them in).
    if let Some((_, e)) = encoder {
        let at = net.n_params() - e.n_params();
        net.params_mut()[at..].copy_from_slice(&flat_tensor(&st, ENCODER_TENSOR, e.n_params(), &bad)?);
    }
    if let Some(head) = head {
        let n = head.n_params();
        net = net.with_head(head, &PropagationConfig::default());
        let at = net.n_params() - n;
        net.params_mut()[at..].copy_from_slice(&flat_tensor(&st, HEAD_TENSOR, n, &bad)?);
    }
    Ok(net)
}

/// The `n` finite F32 values of the one-dimensional tensor `name`.
fn flat_tensor(st: &SafeTensors, name: &str, n: usize, bad: &dyn Fn(String) -> Error) -> Result<Vec<f32>, Error> {
    let t = st.tensor(name).map_err(|_| bad(format!("tensor {name} is missing")))?;
    let values: Vec<f32> = t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    if t.dtype() != Dtype::F32 || t.shape() != [n] || values.iter().any(|v| !v.is_finite()) {
        return Err(bad(format!("tensor {name} is not {n} finite F32 values")));
    }
    Ok(values)
}

/// The metadata of a safetensors file's header.
fn st_metadata(bytes: &[u8]) -> Option<HashMap<String, String>> {
    let (_, meta) = SafeTensors::read_metadata(bytes).ok()?;
    meta.metadata().clone()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn round_trips_and_rejects_other_shapes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.safetensors");
        let net = Mlp::new(&[4, 8, 3], &mut rand_chacha::ChaCha8Rng::seed_from_u64(9));
        save_safetensors(&net, &path).unwrap();
        assert_eq!(load_safetensors(&path, &[4, 8, 3]).unwrap(), net);
        let err = load_safetensors(&path, &[4, 9, 3]).unwrap_err().to_string();
        assert!(err.contains("0.weight") && err.contains("[8, 4]") && err.contains("[9, 4]"), "{err}");
        let err = load_safetensors(&path, &[4, 8, 8, 3]).unwrap_err().to_string();
        assert!(err.contains("expected 6"), "{err}");
    }

    #[test]
    fn an_encoder_round_trips_with_its_spec() {
        use crate::world::sensing::LocalLayout;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.safetensors");
        let layout = LocalLayout { window: 4, scales: 1, trace: true, crop: 8 };
        let spec = EncoderSpec::of(layout).unwrap();
        let net = Mlp::encoded(&[layout.dim(), 8, 4], spec.clone(), &mut rand_chacha::ChaCha8Rng::seed_from_u64(4));
        save_safetensors(&net, &path).unwrap();
        let back = load_safetensors(&path, &[layout.dim(), 8, 4]).unwrap();
        assert_eq!(back, net);
        assert_eq!(back.encoder().unwrap().spec(), &spec);
        // The first layer is stored with the features in the crop's place.
        let bytes = std::fs::read(&path).unwrap();
        let st = SafeTensors::deserialize(&bytes).unwrap();
        let features = back.encoder().unwrap().n_features();
        assert_eq!(st.tensor("0.weight").unwrap().shape(), [8, layout.dim() - 17 * 17 * 3 + features]);
        // A crop that does not lie within the inputs is refused in a sentence.
        let err = load_safetensors(&path, &[100, 8, 4]).unwrap_err().to_string();
        assert!(err.contains("crop does not lie within the 100 inputs"), "{err}");
    }

    #[test]
    fn a_value_propagation_head_round_trips_with_its_spec() {
        use crate::agent::nn::{Propagation, PropagationConfig, PropagationSpec, Targets};
        use crate::world::sensing::{GoalDistance, LocalLayout};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.safetensors");
        let layout = LocalLayout { window: 4, scales: 2, trace: true, crop: 0 };
        let spec = PropagationSpec { layout, distance: GoalDistance::Capped, targets: Targets::Moves };
        let mut net = Mlp::new(&[layout.dim(), 8, 4], &mut rand_chacha::ChaCha8Rng::seed_from_u64(4))
            .with_head(Propagation::new(spec), &PropagationConfig::default());
        let at = net.n_params() - 5;
        net.params_mut()[at..].copy_from_slice(&[1.5, 0.25, -0.5, 0.1, 0.75]);
        save_safetensors(&net, &path).unwrap();
        let back = load_safetensors(&path, &[layout.dim(), 8, 4]).unwrap();
        assert_eq!(back, net);
        assert_eq!(back.head().unwrap().spec(), spec);
        // The head's spec must fit the network it is stored with.
        let err = load_safetensors(&path, &[layout.dim() + 1, 8, 4]).unwrap_err().to_string();
        assert!(err.contains("propagation head reads"), "{err}");
        // A spec naming more rings than there are is refused, not built.
        let bytes = std::fs::read(&path).unwrap();
        let (from, to) = (br#"\"scales\":2"#, br#"\"scales\":9"#);
        let at = bytes.windows(from.len()).position(|w| w == from).expect("the spec names its rings");
        let mut damaged = bytes.clone();
        damaged[at..at + to.len()].copy_from_slice(to);
        let err = safetensors_from_bytes(&damaged, &[layout.dim(), 8, 4], &path).unwrap_err().to_string();
        assert!(err.contains("1 to 3 coarse rings") && err.contains("9 rings"), "{err}");
    }
}
