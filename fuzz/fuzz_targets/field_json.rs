//! A continuous field file, and the rasterisation of any field that reads.
#![no_main]

use libfuzzer_sys::fuzz_target;
use marsnav::world::terrain::{Field, RasterConfig, Terrain};

fuzz_target!(|data: &[u8]| {
    if let Ok(field) = Field::from_json(&String::from_utf8_lossy(data), "fuzz.json") {
        // Bounded so that a field declaring millions of cells (refused or not) does not slow the campaign.
        let (w, h) = field.cells();
        if w as u32 * h as u32 <= 4096 {
            let _ = Terrain::from_field(field, &RasterConfig::default());
        }
    }
});
