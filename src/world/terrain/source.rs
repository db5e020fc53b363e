//! How a user names a terrain: a terrain file, a generator spec `gen:…`, or a bundled map.

use std::path::Path;

use super::ascii::parse_ascii;
use super::field::Field;
use super::generate::{GeneratorConfig, generate};
use super::map::Terrain;
use super::raster::RasterConfig;
use crate::error::{Error, io_error};

/// The terrains shipped with marsnav: the three reference maps of the paper's experiments.
pub const BUNDLED: [(&str, &str); 3] = [
    ("paper-10x10", include_str!("../../../terrains/paper-10x10.txt")),
    ("paper-20x20", include_str!("../../../terrains/paper-20x20.txt")),
    ("paper-20x30", include_str!("../../../terrains/paper-20x30.txt")),
];

/// The terrain `marsnav train` uses when none is given.
pub const DEFAULT_TERRAIN: &str = "paper-10x10";

impl Terrain {
    /// A bundled terrain by name (see [`BUNDLED`]).
    pub fn bundled(name: &str) -> Result<Self, Error> {
        let (n, text) = BUNDLED.iter().find(|(n, _)| *n == name).ok_or_else(|| Error::Unknown {
            what: "bundled terrain",
            given: name.to_string(),
            valid: bundled_names(),
        })?;
        parse_ascii(text, n)
    }

    /// Reads a terrain file: a continuous field (`.json`, rasterised under `raster`) or an ASCII grid.
    pub fn from_file(path: &Path, raster: &RasterConfig) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        let source = path.display().to_string();
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        let mut t = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
            let mut field = Field::from_json(&text, &source)?;
            if field.name.is_empty() {
                field.name = stem.clone().unwrap_or_default();
            }
            Self::from_field(field, raster).map_err(|e| match e {
                Error::Terrain { reason, .. } => Error::Terrain { name: source.clone(), reason },
                e => e,
            })?
        } else {
            parse_ascii(&text, &source)?
        };
        t.name = stem.unwrap_or(t.name);
        Ok(t)
    }

    /// A terrain from what a user typed: the path of a terrain file (a field file rasterised under
    /// `raster`), a generator spec `gen:PRESET[:WxH][:SEED]` ([`GenSpec`]), or the name of a bundled
    /// terrain.
    pub fn resolve(spec: &str, raster: &RasterConfig) -> Result<Self, Error> {
        if let Some(g) = GenSpec::parse(spec)? {
            if let Some(last) = g.last_seed {
                return Err(Error::Terrain {
                    name: spec.to_string(),
                    reason: format!(
                        "seeds {}-{last} make a pool, which only training draws from; name one seed",
                        g.seed
                    ),
                });
            }
            return g.terrain(raster);
        }
        let path = Path::new(spec);
        if path.exists() {
            return Self::from_file(path, raster);
        }
        if BUNDLED.iter().any(|(n, _)| *n == spec) {
            return Self::bundled(spec);
        }
        Err(Error::Terrain {
            name: spec.to_string(),
            reason: format!(
                "no such file, not a generator spec (gen:PRESET[:WxH][:SEED]), and not a bundled terrain ({})",
                bundled_names()
            ),
        })
    }
}

/// A generated field named on the command line: `gen:PRESET[:WxH][:SEED]`, e.g. `gen:gusev:30x30:7`
/// (defaults: 30×30 cells, seed 0, start cell (0, 0)); `SEED` may be a range `A-B`, a pool of fields
/// (seeds A to B) that training draws from ([`crate::train::PoolConfig`]).
#[derive(Clone, Debug, PartialEq)]
pub struct GenSpec {
    /// The site preset.
    pub preset: String,
    /// Columns and rows.
    pub cells: [u16; 2],
    /// The generator's seed (the first of a pool).
    pub seed: u64,
    /// The last seed of a pool (`None`: one field).
    pub last_seed: Option<u64>,
}

impl GenSpec {
    /// Parses `spec`; `None` when it does not start with `gen:`.
    pub fn parse(spec: &str) -> Result<Option<Self>, Error> {
        let Some(rest) = spec.strip_prefix("gen:") else { return Ok(None) };
        let bad = |why: String| Error::Terrain { name: spec.to_string(), reason: why };
        let mut parts = rest.split(':');
        let preset = parts.next().unwrap_or_default().to_string();
        GeneratorConfig::preset(&preset)?;
        let mut g = Self { preset, cells: [30, 30], seed: 0, last_seed: None };
        if let Some(size) = parts.next() {
            g.cells = parse_cells(size).map_err(bad)?;
        }
        if let Some(seed) = parts.next() {
            let number = |t: &str| t.parse::<u64>().map_err(|_| bad(format!("seed '{t}' is not a whole number")));
            if seed.starts_with('-') {
                return Err(bad(format!("seed '{seed}' is negative: seeds are whole numbers from 0")));
            }
            match seed.split_once('-') {
                Some((a, b)) => {
                    let (a, b) = (number(a)?, number(b)?);
                    if b < a || b - a >= 10_000 {
                        return Err(bad(format!(
                            "seed range {a}-{b}: expected A-B with A ≤ B and at most 10,000 seeds"
                        )));
                    }
                    (g.seed, g.last_seed) = (a, Some(b));
                }
                None => g.seed = number(seed)?,
            }
        }
        if let Some(extra) = parts.next() {
            return Err(bad(format!("unexpected '{extra}': expected gen:PRESET[:WxH][:SEED]")));
        }
        Ok(Some(g))
    }

    /// The seeds it names: one, or a pool's range.
    pub fn seeds(&self) -> std::ops::RangeInclusive<u64> {
        self.seed..=self.last_seed.unwrap_or(self.seed)
    }

    /// The (first) field's name: `PRESET-WxH-sSEED`.
    pub fn name(&self) -> String {
        self.name_of(self.seed)
    }

    /// Whether `name` is the name of one of its fields: the same preset, size and a seed it names.
    pub fn names(&self, name: &str) -> bool {
        let prefix = format!("{}-{}x{}-s", self.preset, self.cells[0], self.cells[1]);
        // Parsed back and named again, so that `s007` or `s+7` is no field's name.
        let seed = name.strip_prefix(&prefix).and_then(|s| s.parse::<u64>().ok());
        seed.is_some_and(|s| self.seeds().contains(&s) && self.name_of(s) == name)
    }

    fn name_of(&self, seed: u64) -> String {
        format!("{}-{}x{}-s{}", self.preset, self.cells[0], self.cells[1], seed)
    }

    /// Generates the (first) field and rasterises it under `raster`.
    pub fn terrain(&self, raster: &RasterConfig) -> Result<Terrain, Error> {
        self.terrain_of(self.seed, raster)
    }

    /// Every field of the pool (one for a single seed), rasterised under `raster`.
    pub fn pool(&self, raster: &RasterConfig) -> Result<Vec<Terrain>, Error> {
        self.seeds().map(|s| self.terrain_of(s, raster)).collect()
    }

    fn terrain_of(&self, seed: u64, raster: &RasterConfig) -> Result<Terrain, Error> {
        let mut cfg = GeneratorConfig::preset(&self.preset)?;
        cfg.cells = self.cells;
        let field = generate(&cfg, seed, raster, &self.name_of(seed))?;
        Terrain::from_field(field, raster)
    }
}

/// `WxH` cells, each side from 1 to 65,535.
pub fn parse_cells(text: &str) -> Result<[u16; 2], String> {
    let (w, h) = text.split_once(['x', '×']).ok_or_else(|| format!("'{text}': expected WIDTHxHEIGHT, e.g. 30x30"))?;
    let side = |v: &str| match v.trim().parse::<u16>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!("'{text}': each side must be a whole number from 1 to {}", u16::MAX)),
    };
    Ok([side(w)?, side(h)?])
}

fn bundled_names() -> String {
    BUNDLED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_names_its_fields_and_no_others() {
        let g = GenSpec::parse("gen:gusev:30x30:5-9").unwrap().unwrap();
        assert!(g.names("gusev-30x30-s5") && g.names("gusev-30x30-s9"));
        for other in ["gusev-30x30-s4", "gusev-30x30-s10", "gusev-30x31-s5", "jezero-30x30-s5", "gusev-30x30-s05"] {
            assert!(!g.names(other), "{other}");
        }
        assert!(!g.names("gusev-30x30-s+5") && !g.names("gusev-30x30-s") && !g.names("paper-10x10"));
        let one = GenSpec::parse("gen:jezero:100x100:7000").unwrap().unwrap();
        assert!(one.names("jezero-100x100-s7000") && !one.names("jezero-100x100-s7001"));
    }
}
