//! A network's weights in safetensors, read for the sizes the first bytes pick (the default low level,
//! a hierarchy's high level, or a small network), so that the sizes are fuzzed beside the file.
#![no_main]

use libfuzzer_sys::fuzz_target;

const SIZES: [&[usize]; 3] = [&[40, 512, 256, 4], &[40, 512, 256, 81], &[4, 8, 4]];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else { return };
    let sizes = SIZES[pick as usize % SIZES.len()];
    let _ = marsnav::agent::nn::safetensors_from_bytes(bytes, sizes, std::path::Path::new("fuzz.safetensors"));
});
