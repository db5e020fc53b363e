//! The ASCII terrain format: a map, or an error naming the line and column.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = marsnav::world::terrain::parse_ascii(&String::from_utf8_lossy(data), "fuzz.txt");
});
