//! A network's weights in safetensors, read for the layer sizes the first byte picks, so that the sizes
//! are fuzzed beside the file.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// The sizes of the seed corpus's networks (fuzz/seed-corpora.sh): a one-hot low level, its high level, a
/// local low level.
const SIZES: [&[usize]; 3] = [&[40, 16, 8, 4], &[40, 16, 8, 100], &[167, 16, 8, 4]];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else { return };
    let sizes = SIZES[pick as usize % SIZES.len()];
    let _ = marsnav::agent::nn::safetensors_from_bytes(bytes, sizes, std::path::Path::new("fuzz.safetensors"));
});
