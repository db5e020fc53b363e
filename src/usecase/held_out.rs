//! Which evaluated fields a policy trained on. Figures over a field the policy trained on are not held
//! out, so every evaluation of a policy lists them ([`FieldSetSummary::trained_on`]), and the suite
//! names them in its report ([`SuiteRow::trained_on`]).
//!
//! A field counts as trained on when its name is one of the training terrain's names:
//! - a generator spec names the fields of its preset, size and seeds (`gen:gusev:30x30:0-199` names
//!   `gusev-30x30-s0` to `gusev-30x30-s199`);
//! - a terrain file or a bundled map names itself (a file by its stem, as every report names it).
//!
//! The check uses names, not grids. The same seed rasterised under other settings is a different grid
//! of the same ground, and a policy that trained on it has seen that ground. The pool counts whole: a
//! run draws some of its fields and meets only those, but every field of it was there to choose by.
//!
//! [`FieldSetSummary::trained_on`]: super::FieldSetSummary::trained_on
//! [`SuiteRow::trained_on`]: super::SuiteRow::trained_on

use std::path::Path;

use super::folder::listing;
use crate::world::env::SPEC_SEPARATOR;
use crate::world::terrain::GenSpec;

/// The fields a training terrain names: its generator specs, and the names of its other terrains.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainingFields {
    generated: Vec<GenSpec>,
    named: Vec<String>,
}

impl TrainingFields {
    /// The fields of `terrain` as a policy records it ([`PolicyMeta::terrain`](crate::agent::PolicyMeta::terrain)):
    /// specs joined by [`SPEC_SEPARATOR`], or one field's name.
    pub fn of(terrain: &str) -> Self {
        let mut fields = Self::default();
        for spec in terrain.split(SPEC_SEPARATOR).map(str::trim).filter(|s| !s.is_empty()) {
            // A spec that no longer parses (a preset renamed since) still names a field by itself.
            match GenSpec::parse(spec) {
                Ok(Some(g)) => fields.generated.push(g),
                _ => {
                    // A run on one terrain records the field's name, a pool the file's path, whose
                    // fields are named by the stem.
                    fields.named.push(spec.to_string());
                    if let Some(stem) = Path::new(spec).file_stem().map(|s| s.to_string_lossy())
                        && stem != spec
                    {
                        fields.named.push(stem.into_owned());
                    }
                }
            }
        }
        fields
    }

    /// Whether the field named `name` is one of them.
    pub fn contains(&self, name: &str) -> bool {
        self.generated.iter().any(|g| g.names(name)) || self.named.iter().any(|n| n == name)
    }

    /// The names among `fields` that are training fields, in order, each once.
    pub fn among<'a>(&self, fields: impl IntoIterator<Item = &'a str>) -> Vec<String> {
        let mut found: Vec<String> = Vec::new();
        for name in fields {
            if self.contains(name) && !found.iter().any(|f| f == name) {
                found.push(name.to_string());
            }
        }
        found
    }
}

/// One line on the fields of an evaluation that its policy trained on: `not held out: 2 of 20 fields
/// are fields the policy trained on (gusev-30x30-s3, gusev-30x30-s7)`; `None` when there are none.
pub fn trained_on_note(trained_on: &[String], fields: usize) -> Option<String> {
    if trained_on.is_empty() {
        return None;
    }
    let (n, of) = (trained_on.len(), fields.max(trained_on.len()));
    let what = match (n, of) {
        (1, 1) => "the field is one".to_string(),
        (n, of) if n == of => format!("all {of} fields are ones"),
        (1, of) => format!("1 of {of} fields is one"),
        (n, of) => format!("{n} of {of} fields are ones"),
    };
    Some(format!("not held out: {what} the policy trained on ({})", listing(trained_on)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pool_names_its_generated_fields_files_and_maps() {
        let t = TrainingFields::of("gen:gusev:30x30:0-199 + gen:jezero:60x60:0-49 + maps/crater.txt + paper-20x30");
        for name in ["gusev-30x30-s0", "gusev-30x30-s199", "jezero-60x60-s49", "crater", "paper-20x30"] {
            assert!(t.contains(name), "{name}");
        }
        for name in
            ["gusev-30x30-s200", "jezero-30x30-s0", "gusev-60x60-s0", "maps", "paper-10x10", "jezero-60x60-s7000"]
        {
            assert!(!t.contains(name), "{name}");
        }
        let fields = ["gusev-30x30-s7000", "gusev-30x30-s3", "paper-20x30", "gusev-30x30-s3", "jezero-60x60-s2"];
        assert_eq!(t.among(fields), ["gusev-30x30-s3", "paper-20x30", "jezero-60x60-s2"]);
    }

    #[test]
    fn a_single_field_names_itself() {
        // A run on one terrain records the field's name, not its spec.
        let t = TrainingFields::of("gusev-30x30-s4");
        assert!(t.contains("gusev-30x30-s4") && !t.contains("gusev-30x30-s5"));
        assert!(TrainingFields::of("").among(["gusev-30x30-s4"]).is_empty());
        // A spec whose preset is unknown (renamed since) still names itself.
        assert!(TrainingFields::of("gen:olympus:30x30:1").contains("gen:olympus:30x30:1"));
    }

    #[test]
    fn the_note_counts_and_names_the_fields() {
        assert_eq!(trained_on_note(&[], 5), None);
        let one = vec!["paper-10x10".to_string()];
        assert_eq!(
            trained_on_note(&one, 1).unwrap(),
            "not held out: the field is one the policy trained on (paper-10x10)"
        );
        assert_eq!(
            trained_on_note(&one, 3).unwrap(),
            "not held out: 1 of 3 fields is one the policy trained on (paper-10x10)"
        );
        let many: Vec<String> = (0..8).map(|s| format!("gusev-30x30-s{s}")).collect();
        let note = trained_on_note(&many, 20).unwrap();
        assert!(note.starts_with("not held out: 8 of 20 fields are ones the policy trained on (gusev-30x30-s0, "));
        assert!(note.ends_with("gusev-30x30-s5 and 2 more)"), "{note}");
        assert!(trained_on_note(&many, 8).unwrap().starts_with("not held out: all 8 fields are ones the policy"));
    }
}
