//! What a field of a given size costs in memory, checked against the machine before anything of that
//! size is made.

use crate::error::Error;

/// Peak bytes per cell of making a field and its grid (generation, rasterisation, the survey), rounded
/// up from the densest preset: `marsnav terrain show gen:pathfinder:1000x1000:0` peaks at 219 MB, gusev
/// at 41 MB, jezero at 163 MB (docs/reliability.md).
pub const BYTES_PER_CELL: u64 = 256;

/// Fields of at least this many cells take long enough to make that the command line says so.
pub const LARGE_FIELD_CELLS: u64 = 1 << 20;

/// The machine's memory in bytes (`MemTotal` of `/proc/meminfo`), where the system tells.
pub fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Bytes as people read them: `38.4 GB`, `512 MB`.
fn human(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e12 {
        format!("{:.1} TB", b / 1e12)
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.0} MB", (b / 1e6).max(1.0))
    }
}

/// Refuses a field of `width` × `height` cells whose making would need more memory than the machine has
/// (estimated at [`BYTES_PER_CELL`]), naming the estimate; accepts any size where the machine's memory
/// is unknown.
pub fn check_cells(width: u64, height: u64) -> Result<(), Error> {
    let needed = width.saturating_mul(height).saturating_mul(BYTES_PER_CELL);
    match machine_memory() {
        Some(have) if needed > have => Err(Error::TooLarge {
            what: format!("a field of {width}×{height} cells"),
            needed: human(needed),
            available: human(have),
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_beyond_the_machine_are_refused_with_the_estimate() {
        assert!(check_cells(5000, 5000).is_ok());
        if machine_memory().is_some() {
            let e = check_cells(65535, 65535).unwrap_err().to_string();
            assert!(e.contains("65535×65535") && e.contains("1.1 TB needed"), "{e}");
            assert!(check_cells(u64::MAX, u64::MAX).is_err(), "no overflow");
        }
        assert_eq!(human(38_400_000_000), "38.4 GB");
        assert_eq!(human(5_000), "1 MB");
    }
}
