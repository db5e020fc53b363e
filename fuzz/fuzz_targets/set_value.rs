//! A `--set KEY=VALUE` assignment over the default configuration.
#![no_main]

use libfuzzer_sys::fuzz_target;
use marsnav::train::TrainConfig;

fuzz_target!(|data: &[u8]| {
    let mut cfg = TrainConfig::default();
    if cfg.set(&String::from_utf8_lossy(data)).is_ok() {
        let _ = cfg.validate();
    }
});
