//! A training state, `state.bin`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = marsnav::train::TrainState::from_bytes(data, std::path::Path::new("state.bin"));
});
