//! The benchmark suites: fixed, versioned sets of fields, by name (`marsnav suite NAME`; [`run_suite`]
//! runs one).
//!
//! A suite's name carries its version (`standard-v1`): its sets, seeds and goal counts never change
//! under that name, so that figures from different releases and machines compare. The held-out
//! suites' seeds (7000 and up) lie outside every seed range the project trained, validated or reported
//! on before the suite existed. The validation suites hold the sets the project's choices are made on
//! (seeds 1000–1009 and 3000–3599), none of them a training field or a held-out one: choose on them,
//! report on the held-out ones.
//!
//! [`run_suite`]: super::run_suite

use crate::error::Error;

/// One set of a suite: fields named as `--terrain` names them, goals per field.
#[derive(Clone, Copy, Debug)]
pub struct SuiteSet {
    /// The set's name in the table.
    pub name: &'static str,
    /// Its fields.
    pub specs: &'static [&'static str],
    /// Goals per field (`None`: every reachable goal).
    pub goals: Option<usize>,
}

/// A named, versioned suite.
#[derive(Clone, Copy, Debug)]
pub struct Suite {
    /// Its name, version included.
    pub name: &'static str,
    /// What it is for.
    pub about: &'static str,
    /// Whether its fields are held out: no choice of the project looked at them. A validation suite's
    /// are the fields choices are made on, so its figures are not held out.
    pub held_out: bool,
    /// Its sets, in the table's order.
    pub sets: &'static [SuiteSet],
}

const fn set(name: &'static str, specs: &'static [&'static str], goals: Option<usize>) -> SuiteSet {
    SuiteSet { name, specs, goals }
}

/// The sets of `validation-v1`: the fields the project's choices were made on before `validation-v2`.
const VALIDATION_V1: [SuiteSet; 12] = [
    set("gusev 30×30 1000–1004", &["gen:gusev:30x30:1000-1004"], Some(200)),
    set("jezero 30×30 1000–1009", &["gen:jezero:30x30:1000-1009"], Some(200)),
    set("gusev 100×100 3000–3001", &["gen:gusev:100x100:3000-3001"], Some(500)),
    set("jezero 100×100 3000–3001", &["gen:jezero:100x100:3000-3001"], Some(300)),
    set("gusev 300×300 3000", &["gen:gusev:300x300:3000"], Some(200)),
    set("insight 40×40 3000–3004", &["gen:insight:40x40:3000-3004"], Some(200)),
    set("jezero 100×100 3002–3006", &["gen:jezero:100x100:3002-3006"], Some(200)),
    set("insight 40×40 3005–3014", &["gen:insight:40x40:3005-3014"], Some(200)),
    set("gusev 80×80 3000–3009", &["gen:gusev:80x80:3000-3009"], Some(100)),
    set("insight 150×150 3000–3004", &["gen:insight:150x150:3000-3004"], Some(100)),
    set("phoenix 60×60 3000–3004", &["gen:phoenix:60x60:3000-3004"], Some(100)),
    // The insight fields of 3100–3599 where the most goals lie 10 or more moves beyond the
    // straight way (16–29 %, against under 5 % for nine in ten; A*'s paths, not a policy's figures):
    // craters and their ejecta between the start and much of the field, the held-out insight
    // set's hard case, which the seed ranges above hardly hold.
    set(
        "insight 40×40, craters in the way",
        &[
            "gen:insight:40x40:3457",
            "gen:insight:40x40:3118",
            "gen:insight:40x40:3376",
            "gen:insight:40x40:3484",
            "gen:insight:40x40:3381",
            "gen:insight:40x40:3145",
            "gen:insight:40x40:3571",
            "gen:insight:40x40:3481",
            "gen:insight:40x40:3461",
            "gen:insight:40x40:3423",
            "gen:insight:40x40:3267",
            "gen:insight:40x40:3140",
        ],
        Some(100),
    ),
];

/// `validation-v2`'s sets: `validation-v1`'s and dense ground from many more starts. A field's start
/// decides most of its goals (a rover that leaves a pocket the wrong way misses nearly every far goal
/// of the field), so five dense fields of 200 goals are about five draws; these are 30 and 20.
const VALIDATION_V2: [SuiteSet; 14] = concat(
    VALIDATION_V1,
    [
        set("jezero 100×100 3007–3036", &["gen:jezero:100x100:3007-3036"], Some(40)),
        set("pathfinder 100×100 3000–3019", &["gen:pathfinder:100x100:3000-3019"], Some(50)),
    ],
);

/// `a` then `b`, as one array of `T = N + M` sets.
const fn concat<const N: usize, const M: usize, const T: usize>(a: [SuiteSet; N], b: [SuiteSet; M]) -> [SuiteSet; T] {
    assert!(N + M == T && N > 0, "concat: T must be N + M");
    let mut out = [a[0]; T];
    let mut i = 0;
    while i < T {
        out[i] = if i < N { a[i] } else { b[i - N] };
        i += 1;
    }
    out
}

/// Every suite marsnav knows.
pub const SUITES: &[Suite] = &[
    Suite {
        name: "standard-v1",
        about: "every preset, 30×30 to 300×300, and the paper's three maps",
        held_out: true,
        sets: &[
            set("gusev 30×30", &["gen:gusev:30x30:7000-7009"], Some(100)),
            set("gusev 100×100", &["gen:gusev:100x100:7000-7002"], Some(200)),
            set("gusev 300×300", &["gen:gusev:300x300:7000-7002"], Some(200)),
            set("insight 40×40", &["gen:insight:40x40:7000-7004"], Some(100)),
            set("phoenix 60×60", &["gen:phoenix:60x60:7000-7004"], Some(100)),
            set("jezero 30×30", &["gen:jezero:30x30:7000-7009"], Some(100)),
            set("jezero 100×100", &["gen:jezero:100x100:7000-7002"], Some(200)),
            set("pathfinder 30×30", &["gen:pathfinder:30x30:7000-7009"], Some(100)),
            set("paper 10×10", &["paper-10x10"], None),
            set("paper 20×20", &["paper-20x20"], None),
            set("paper 20×30", &["paper-20x30"], None),
        ],
    },
    Suite {
        name: "standard-v2",
        about: "standard-v1's presets and sizes on four to eight times the fields, fewer goals a field",
        held_out: true,
        sets: &[
            set("gusev 30×30", &["gen:gusev:30x30:7000-7039"], Some(50)),
            set("gusev 100×100", &["gen:gusev:100x100:7000-7009"], Some(100)),
            set("gusev 300×300", &["gen:gusev:300x300:7000-7005"], Some(100)),
            set("insight 40×40", &["gen:insight:40x40:7000-7039"], Some(50)),
            set("phoenix 60×60", &["gen:phoenix:60x60:7000-7019"], Some(50)),
            set("jezero 30×30", &["gen:jezero:30x30:7000-7039"], Some(50)),
            set("jezero 100×100", &["gen:jezero:100x100:7000-7009"], Some(100)),
            set("pathfinder 30×30", &["gen:pathfinder:30x30:7000-7039"], Some(50)),
            set("paper 10×10", &["paper-10x10"], None),
            set("paper 20×20", &["paper-20x20"], None),
            set("paper 20×30", &["paper-20x30"], None),
        ],
    },
    Suite {
        name: "validation-v1",
        about: "the validation fields the project's choices are made on: not held out",
        held_out: false,
        sets: &VALIDATION_V1,
    },
    Suite {
        name: "validation-v2",
        about: "validation-v1 with dense ground on many more starts: not held out",
        held_out: false,
        sets: &VALIDATION_V2,
    },
    Suite {
        name: "smoke-v1",
        about: "two small sets, for a quick check of the tooling",
        held_out: true,
        sets: &[
            set("gusev 12×12", &["gen:gusev:12x12:7000-7001"], Some(10)),
            set("paper 10×10", &["paper-10x10"], None),
        ],
    },
];

/// The suite named `name`; an unknown name is refused in one line naming the known ones.
pub fn suite(name: &str) -> Result<&'static Suite, Error> {
    SUITES.iter().find(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = SUITES.iter().map(|s| s.name).collect();
        Error::Config(format!("unknown suite '{name}': the suites are {}", known.join(", ")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suites_are_found_by_name_and_an_unknown_one_is_named() {
        assert_eq!(suite("smoke-v1").unwrap().sets.len(), 2);
        let e = suite("standard").unwrap_err().to_string();
        assert!(
            e.contains("unknown suite 'standard'")
                && e.contains("standard-v1, standard-v2, validation-v1, validation-v2, smoke-v1"),
            "{e}"
        );
        assert!(!e.contains('\n'));
        // Every set of every suite names fields that parse (generating them is the suite's run).
        for s in SUITES {
            for set in s.sets {
                for spec in set.specs {
                    assert!(
                        crate::world::terrain::GenSpec::parse(spec).unwrap().is_some()
                            || crate::world::terrain::Terrain::bundled(spec).is_ok(),
                        "{spec}"
                    );
                }
            }
        }
    }

    /// The fields of a generator spec, as (preset, size, seed).
    fn fields_of(spec: &str) -> Vec<(String, [u16; 2], u64)> {
        match crate::world::terrain::GenSpec::parse(spec).unwrap() {
            Some(g) => g.seeds().map(|s| (g.preset.clone(), g.cells, s)).collect(),
            None => Vec::new(),
        }
    }

    /// Held out means held out: no field of a validation suite is in a held-out suite or in a
    /// training pool the project ships (the recipe's pool file, the default gusev 30×30 pool), and set
    /// names are unique within a suite.
    #[test]
    fn validation_fields_are_neither_held_out_nor_trained_on() {
        let of_suite = |name: &str| -> Vec<_> {
            let s = suite(name).unwrap();
            s.sets.iter().flat_map(|set| set.specs.iter().flat_map(|spec| fields_of(spec))).collect()
        };
        let validation: Vec<_> = SUITES.iter().filter(|s| !s.held_out).flat_map(|s| of_suite(s.name)).collect();
        let held_out: Vec<_> = SUITES.iter().filter(|s| s.held_out).flat_map(|s| of_suite(s.name)).collect();
        let counts = ["validation-v1", "validation-v2", "standard-v1", "standard-v2"].map(|n| of_suite(n).len());
        assert_eq!(counts, [72, 122, 49, 206], "generated fields of each suite");
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut trained = fields_of("gen:gusev:30x30:0-199");
        for spec in crate::usecase::read_pool_file(&root.join("configs/far-subgoals-pool.toml")).unwrap() {
            trained.extend(fields_of(&spec));
        }
        for f in &validation {
            assert!(!held_out.contains(f), "{f:?} is a validation field and a held-out one");
            assert!(!trained.contains(f), "{f:?} is a validation field and a training one");
        }
        for f in &held_out {
            assert!(!trained.contains(f), "{f:?} is a held-out field and a training one");
        }
        for s in SUITES {
            let mut names: Vec<&str> = s.sets.iter().map(|set| set.name).collect();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), s.sets.len(), "{}: set names repeat", s.name);
        }
        assert!(suite("standard-v2").unwrap().held_out && !suite("validation-v1").unwrap().held_out);
        // A later version of a suite keeps its sets' names, so that tables compare row by row.
        let names = |n: &str| suite(n).unwrap().sets.iter().map(|s| s.name).collect::<Vec<_>>();
        assert_eq!(names("standard-v1"), names("standard-v2"));
        // The second validation suite adds sets after the first's, so that its tables extend v1's.
        assert_eq!(names("validation-v1"), names("validation-v2")[..VALIDATION_V1.len()]);
        assert!(!suite("validation-v2").unwrap().held_out);
    }
}
