//! A training configuration file, checked.
#![no_main]

use libfuzzer_sys::fuzz_target;
use marsnav::train::TrainConfig;

fuzz_target!(|data: &[u8]| {
    if let Ok(cfg) = TrainConfig::from_toml(&String::from_utf8_lossy(data), "fuzz.toml") {
        let _ = cfg.validate();
    }
});
