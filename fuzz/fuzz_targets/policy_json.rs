//! A policy's metadata, `policy.json`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("policy.json");
    let _ = marsnav::agent::PolicyMeta::from_json(&String::from_utf8_lossy(data), path);
});
