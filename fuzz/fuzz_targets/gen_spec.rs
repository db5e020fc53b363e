//! A generator spec `gen:PRESET[:WxH][:SEED]`, and the small fields and field sets it names.
#![no_main]

use libfuzzer_sys::fuzz_target;
use marsnav::world::terrain::{GenSpec, RasterConfig};

fuzz_target!(|data: &[u8]| {
    let s = String::from_utf8_lossy(data).into_owned();
    if let Ok(Some(g)) = GenSpec::parse(&s) {
        // Only small sets are generated: the parse and the checks are what is fuzzed, not the generator's
        // speed on large fields.
        let small = g.cells[0] as u32 * g.cells[1] as u32 <= 256;
        if small && g.last_seed.is_none_or(|last| last.saturating_sub(g.seed) < 3) {
            let _ = marsnav::usecase::field_set(&[s], &RasterConfig::default());
        }
    }
});
