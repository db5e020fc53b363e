//! A set of fields as a user names it — terrain files, bundled maps, generator specs with seed ranges,
//! pool files naming presets, sizes and seed ranges — with the fields that hold no task left out and
//! said so, rather than sinking the set.
//!
//! A **pool file** is a TOML file of `[[fields]]` entries, each a preset with its size and seeds, or
//! any terrain a `--terrain` names:
//!
//! ```toml
//! [[fields]]
//! preset = "gusev"
//! cells = "30x30"
//! seeds = "0-199"
//!
//! [[fields]]
//! preset = "jezero"
//! cells = "60x60"
//! seeds = "0-49"
//!
//! [[fields]]
//! terrain = "paper-20x30"
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, io_error};
use crate::world::env::EvalSet;
use crate::world::terrain::{GenSpec, RasterConfig, Terrain};

pub use crate::world::env::SPEC_SEPARATOR;

/// One entry of a pool file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoolEntry {
    preset: Option<String>,
    cells: Option<String>,
    seeds: Option<String>,
    terrain: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoolFile {
    #[serde(default)]
    fields: Vec<PoolEntry>,
}

/// Whether `spec` names a pool file: an existing file ending in `.toml`.
pub fn is_pool_file(spec: &str) -> bool {
    Path::new(spec).extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) && Path::new(spec).is_file()
}

/// The specs a pool file names, in its order: `gen:PRESET[:WxH][:SEEDS]` for a preset entry, the
/// terrain as written (a relative file path taken from the pool file's folder) for a terrain entry.
pub fn read_pool_file(path: &Path) -> Result<Vec<String>, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
    let at = path.display();
    let file: PoolFile =
        toml::from_str(&text).map_err(|e| Error::Config(format!("{at}: {}", e.message().trim_end())))?;
    if file.fields.is_empty() {
        return Err(Error::Config(format!(
            "{at}: the pool file names no fields: add [[fields]] entries (preset, cells, seeds; or terrain)"
        )));
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    file.fields
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let bad = |why: &str| Error::Config(format!("{at}: entry {} of [[fields]]: {why}", i + 1));
            match (&e.terrain, &e.preset) {
                (Some(t), None) if e.cells.is_none() && e.seeds.is_none() => {
                    let beside = dir.join(t);
                    Ok(if !Path::new(t).is_absolute() && beside.exists() {
                        beside.display().to_string()
                    } else {
                        t.clone()
                    })
                }
                (Some(_), _) => Err(bad("a terrain entry takes no preset, cells or seeds")),
                (None, None) => Err(bad("name a preset (with cells and seeds) or a terrain")),
                (None, Some(p)) => {
                    let mut spec = format!("gen:{p}:{}", e.cells.as_deref().unwrap_or("30x30"));
                    if let Some(s) = &e.seeds {
                        spec = format!("{spec}:{s}");
                    }
                    GenSpec::parse(&spec)?;
                    Ok(spec)
                }
            }
        })
        .collect()
}

/// `specs` with every pool file replaced by the specs it names.
pub fn expand_specs(specs: &[String]) -> Result<Vec<String>, Error> {
    let mut out = Vec::new();
    for s in specs {
        if is_pool_file(s) {
            out.extend(read_pool_file(Path::new(s))?);
        } else {
            out.push(s.clone());
        }
    }
    Ok(out)
}

/// The fields of one or more specs, those without a reachable goal left out.
#[derive(Clone, Debug)]
pub struct FieldSet {
    /// The fields with goals, in the order named.
    pub fields: Vec<Terrain>,
    /// The names of the fields left out: no free cell can be reached from their start.
    pub skipped: Vec<String>,
    /// Fields named in all (kept and skipped).
    pub named: usize,
    /// Each spec with the number of fields of it kept and, for a generator spec, their seeds.
    sources: Vec<(String, Option<GenSpec>, Vec<u64>)>,
}

impl FieldSet {
    /// One line on the fields left out, if any: `2 of 16 fields have no reachable goal (jezero-20x20-s1,
    /// jezero-20x20-s14): skipped`.
    pub fn note(&self) -> Option<String> {
        if self.skipped.is_empty() {
            return None;
        }
        let shown: Vec<&str> = self.skipped.iter().take(8).map(String::as_str).collect();
        let more = if self.skipped.len() > shown.len() { ", …" } else { "" };
        let n = self.skipped.len();
        let verb = if n == 1 { "has" } else { "have" };
        Some(format!("{n} of {} fields {verb} no reachable goal ({}{more}): skipped", self.named, shown.join(", ")))
    }

    /// The specs as given (pool files expanded), joined by [`SPEC_SEPARATOR`]: what a run or a report
    /// names the set by.
    pub fn named_as(&self) -> String {
        self.sources.iter().map(|(s, _, _)| s.as_str()).collect::<Vec<_>>().join(SPEC_SEPARATOR)
    }

    /// The specs as given, pool files expanded.
    pub fn specs(&self) -> Vec<String> {
        self.sources.iter().map(|(s, _, _)| s.clone()).collect()
    }

    /// How many of each spec's fields (its first ones) an evaluation over `n` fields takes: `n` shared
    /// out as evenly as the specs' fields allow, so that every spec of a mixed pool is evaluated; every
    /// field when `n` is 0 or at least their number.
    fn eval_shares(&self, n: usize) -> Vec<usize> {
        let counts: Vec<usize> = self.sources.iter().map(|(_, _, seeds)| seeds.len()).collect();
        if n == 0 || n >= self.fields.len() {
            return counts;
        }
        let mut shares = vec![0; counts.len()];
        let mut left = n;
        while left > 0 {
            for (share, &count) in shares.iter_mut().zip(&counts) {
                if left > 0 && *share < count {
                    *share += 1;
                    left -= 1;
                }
            }
        }
        shares
    }

    /// `n` of the set's fields (all when `n` is 0 or at least their number), each spec's first ones
    /// (shared as evenly as the specs allow), named as specs that give exactly them again, with `goals` goals drawn
    /// on each by seed 0: the evaluation set of a pool. [`FieldSet::eval_first`] puts those fields first.
    pub fn eval_set(&self, n: usize, goals: Option<usize>) -> EvalSet {
        let (mut specs, mut fields) = (Vec::new(), 0);
        for ((spec, g, seeds), share) in self.sources.iter().zip(self.eval_shares(n)) {
            match g {
                _ if share == 0 => continue,
                Some(g) if share < seeds.len() => {
                    let last = seeds[share - 1];
                    specs.push(format!("gen:{}:{}x{}:{}-{last}", g.preset, g.cells[0], g.cells[1], g.seed));
                }
                _ => specs.push(spec.clone()),
            }
            fields += share;
        }
        EvalSet { terrain: specs.join(SPEC_SEPARATOR), fields, goals, seed: 0 }
    }

    /// The set with the fields of [`FieldSet::eval_set`]`(n, …)` first, in that set's order, and the
    /// others after: a pool's evaluation runs over its first fields, which are then exactly the ones its
    /// evaluation set names (and `marsnav eval` runs again).
    pub fn eval_first(mut self, n: usize) -> Self {
        let shares = self.eval_shares(n);
        let mut rest = std::mem::take(&mut self.fields).into_iter();
        let mut groups: Vec<Vec<Terrain>> =
            self.sources.iter().map(|(_, _, seeds)| rest.by_ref().take(seeds.len()).collect()).collect();
        let later: Vec<Vec<Terrain>> = groups.iter_mut().zip(&shares).map(|(g, &k)| g.split_off(k)).collect();
        self.fields = groups.into_iter().chain(later).flatten().collect();
        self
    }
}

/// The fields `specs` name, each a terrain file, a bundled name, a generator spec (a seed range
/// `gen:PRESET:WxH:A-B` gives one field per seed) or a pool file ([`read_pool_file`]), rasterised under
/// `raster`. Fields whose start reaches no other free cell are left out ([`FieldSet::note`] says which);
/// the set is refused only when none is left, or when it names nothing.
pub fn field_set(specs: &[String], raster: &RasterConfig) -> Result<FieldSet, Error> {
    let mut set = FieldSet { fields: Vec::new(), skipped: Vec::new(), named: 0, sources: Vec::new() };
    for spec in &expand_specs(specs)? {
        let (terrains, g) = match GenSpec::parse(spec)? {
            Some(g) => (g.pool(raster)?, Some(g)),
            None => (vec![Terrain::resolve(spec, raster)?], None),
        };
        let mut seeds = Vec::new();
        for (i, t) in terrains.into_iter().enumerate() {
            set.named += 1;
            if t.has_goals() {
                seeds.push(g.as_ref().map_or(0, |g| g.seed + i as u64));
                set.fields.push(t);
            } else {
                set.skipped.push(t.name);
            }
        }
        set.sources.push((spec.clone(), g, seeds));
    }
    if set.named == 0 {
        return Err(Error::Config("the field set is empty: name at least one terrain".into()));
    }
    if set.fields.is_empty() {
        if let [name] = set.skipped.as_slice() {
            return Err(Error::NoGoals { name: name.clone() });
        }
        return Err(Error::Terrain {
            name: set.named_as(),
            reason: format!(
                "none of its {} fields has a free cell reachable from the start: there is no goal to run",
                set.named
            ),
        });
    }
    Ok(set)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_without_goals_are_left_out_and_named() {
        let raster = RasterConfig::default();
        let d = tempfile::tempdir().unwrap();
        let walled = |name: &str| {
            let path = d.path().join(name);
            std::fs::write(&path, "S#.\n##.\n...\n").unwrap();
            path.display().to_string()
        };
        let (a, b) = (walled("a.txt"), walled("b.txt"));
        let set = field_set(&[a.clone(), "paper-10x10".into(), b.clone()], &raster).unwrap();
        assert_eq!((set.named, set.fields.len()), (3, 1));
        assert_eq!(set.skipped, ["a", "b"]);
        assert_eq!(set.note().unwrap(), "2 of 3 fields have no reachable goal (a, b): skipped");
        // One field without goals is the field's own error; a set without any says how many it named.
        assert!(matches!(field_set(std::slice::from_ref(&a), &raster), Err(Error::NoGoals { .. })));
        let e = field_set(&[a, b], &raster).unwrap_err();
        assert!(e.to_string().contains("none of its 2 fields"), "{e}");
    }

    #[test]
    fn a_pools_first_fields_are_named_by_a_spec_that_gives_them_again() {
        let raster = RasterConfig::default();
        let set = field_set(&["gen:gusev:10x10:4-13".into()], &raster).unwrap();
        assert!(set.note().is_none());
        let e = set.eval_set(3, Some(20));
        assert_eq!((e.terrain.as_str(), e.fields, e.goals), ("gen:gusev:10x10:4-6", 3, Some(20)));
        assert_eq!(set.eval_set(0, None).terrain, "gen:gusev:10x10:4-13");
        assert_eq!(set.eval_set(50, None).fields, 10);
        let again = field_set(&[e.terrain], &raster).unwrap();
        assert_eq!(
            again.fields.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(),
            ["gusev-10x10-s4", "gusev-10x10-s5", "gusev-10x10-s6"]
        );
    }

    #[test]
    fn a_mixed_pool_is_evaluated_on_every_spec_and_its_evaluation_fields_come_first() {
        let raster = RasterConfig::default();
        let specs = ["gen:gusev:10x10:0-5".to_string(), "paper-10x10".into(), "gen:jezero:12x12:0-5".into()];
        let set = field_set(&specs, &raster).unwrap();
        let names = |s: &FieldSet| s.fields.iter().map(|t| t.name.clone()).collect::<Vec<_>>();
        assert_eq!(set.named_as(), specs.join(" + "));
        let e = set.eval_set(5, None);
        assert_eq!(e.fields, 5);
        let again = field_set(&e.specs(), &raster).unwrap();
        assert_eq!(again.fields.len(), 5);
        let first = set.clone().eval_first(5);
        assert_eq!(names(&first)[..5], names(&again)[..], "the evaluation set is the pool's first fields");
        assert_eq!(first.fields.len(), set.fields.len());
        assert!(names(&again).iter().any(|n| n.starts_with("jezero")), "every spec evaluated: {e:?}");
        assert!(names(&again).contains(&"paper-10x10".to_string()));
    }

    #[test]
    fn pool_files_name_presets_sizes_and_seeds() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("mine.txt"), "S..\n...\n...\n").unwrap();
        let path = d.path().join("pool.toml");
        let text = "[[fields]]\npreset = \"gusev\"\ncells = \"10x10\"\nseeds = \"0-2\"\n\n\
                    [[fields]]\nterrain = \"mine.txt\"\n";
        std::fs::write(&path, text).unwrap();
        let p = path.display().to_string();
        assert!(is_pool_file(&p));
        let specs = read_pool_file(&path).unwrap();
        assert_eq!(specs, ["gen:gusev:10x10:0-2".to_string(), d.path().join("mine.txt").display().to_string()]);
        assert_eq!(field_set(&[p], &RasterConfig::default()).unwrap().fields.len(), 4);
        let bad = |text: &str| {
            std::fs::write(&path, text).unwrap();
            read_pool_file(&path).unwrap_err().to_string()
        };
        assert!(bad("").contains("names no fields"), "{}", bad(""));
        assert!(bad("[[fields]]\ncells = \"9x9\"\n").contains("entry 1 of [[fields]]"));
        assert!(bad("[[fields]]\nterrain = \"a\"\nseeds = \"1\"\n").contains("takes no preset"));
        assert!(bad("[[fields]]\npreset = \"nowhere\"\n").contains("nowhere"));
        assert!(bad("[[fieldz]]\n").contains("fieldz"));
    }
}
