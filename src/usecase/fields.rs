//! A set of fields as a user names it — terrain files, bundled maps, generator specs with seed ranges —
//! with the fields that hold no task left out and said so, rather than sinking the set.

use crate::error::Error;
use crate::world::env::EvalSet;
use crate::world::terrain::{GenSpec, RasterConfig, Terrain};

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

    /// The specs as given, joined: what a run or a report names the set by.
    pub fn named_as(&self) -> String {
        self.sources.iter().map(|(s, _, _)| s.as_str()).collect::<Vec<_>>().join(" ")
    }

    /// The first `n` fields of the set (all when `n` is 0 or at least their number), named as a spec that
    /// gives exactly them again, with `goals` goals drawn on each by seed 0: the evaluation set of a pool.
    /// Only a single spec can be cut this way; several keep their whole set.
    pub fn eval_set(&self, n: usize, goals: Option<usize>) -> EvalSet {
        let all = self.fields.len();
        let cut = match self.sources.as_slice() {
            [(_, Some(g), seeds)] if n > 0 && n < seeds.len() => {
                let spec = format!("gen:{}:{}x{}:{}-{}", g.preset, g.cells[0], g.cells[1], g.seed, seeds[n - 1]);
                Some((spec, n))
            }
            _ => None,
        };
        let (terrain, fields) = cut.unwrap_or_else(|| (self.named_as(), all));
        EvalSet { terrain, fields, goals, seed: 0 }
    }
}

/// The fields `specs` name, each a terrain file, a bundled name or a generator spec (a seed range
/// `gen:PRESET:WxH:A-B` gives one field per seed), rasterised under `raster`. Fields whose start reaches
/// no other free cell are left out ([`FieldSet::note`] says which); the set is refused only when none is
/// left, or when it names nothing.
pub fn field_set(specs: &[String], raster: &RasterConfig) -> Result<FieldSet, Error> {
    let mut set = FieldSet { fields: Vec::new(), skipped: Vec::new(), named: 0, sources: Vec::new() };
    for spec in specs {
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
}
