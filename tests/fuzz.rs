//! Every parser of user input, fed mutated copies of valid inputs: each returns a value or an error,
//! never panics, hangs or allocates without bound.
//!
//! A seeded byte-mutation loop (flips, insertions, deletions, repeated chunks, truncations, and numbers
//! that break ranges spliced in) over the bundled files and the files a run writes; 10,000 cases per
//! parser, `MARSNAV_FUZZ_CASES` for more. A panic is reported with the input that caused it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use marsnav::agent::PolicyMeta;
use marsnav::agent::nn::safetensors_from_bytes;
use marsnav::train::{TrainConfig, TrainState};
use marsnav::world::terrain::{Field, GenSpec, RasterConfig, Terrain, parse_ascii};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Tokens spliced into inputs: numbers at and past every range, and text that parsers trip over.
const TOKENS: &[&str] = &[
    "-1",
    "0",
    "-0",
    "1e40",
    "-1e40",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "18446744073709551615",
    "4294967296",
    "65536",
    "999999999999",
    "1000000000000",
    "0.0",
    "1e-45",
    "\"\"",
    "[]",
    "{}",
    "null",
    "true",
    ":",
    "-",
    "x",
    "\u{0}",
    "\u{fffd}",
    "99999x99999",
    "1000000x1000000",
    "0-18446744073709551615",
];

fn cases() -> usize {
    std::env::var("MARSNAV_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10_000)
}

/// One mutated copy of `base`.
fn mutate(base: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut v = base.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let at = if v.is_empty() { 0 } else { rng.random_range(0..v.len()) };
        match rng.random_range(0..7) {
            0 if !v.is_empty() => v[at] ^= 1 << rng.random_range(0..8),
            1 => v.insert(at, rng.random()),
            2 if !v.is_empty() => {
                v.remove(at);
            }
            3 if !v.is_empty() => {
                let end = (at + rng.random_range(1..64)).min(v.len());
                let chunk = v[at..end].to_vec();
                for _ in 0..rng.random_range(1..8) {
                    v.splice(at..at, chunk.iter().copied());
                }
            }
            4 => v.truncate(at),
            _ => {
                // Replace a run of digits (or a random spot) with a token.
                let token = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                let start = (0..v.len()).find(|&i| i >= at && v[i].is_ascii_digit()).unwrap_or(at);
                let end = (start..v.len()).find(|&i| !v[i].is_ascii_digit() && v[i] != b'.').unwrap_or(v.len());
                v.splice(start..end.max(start), token.iter().copied());
            }
        }
    }
    v
}

/// Runs `parse` on `cases()` mutations of each of `bases`; fails on the first panic, with its input.
fn fuzz(name: &str, bases: &[Vec<u8>], seed: u64, mut parse: impl FnMut(&[u8])) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = cases();
    let mut ok = 0usize;
    for i in 0..n {
        let input = mutate(&bases[i % bases.len()], &mut rng);
        let outcome = catch_unwind(AssertUnwindSafe(|| parse(&input)));
        if outcome.is_err() {
            panic!("{name}: case {i} panicked on input {:?}", String::from_utf8_lossy(&input));
        }
        ok += 1;
    }
    eprintln!("{name}: {ok} cases, no panic");
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn read(path: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

#[test]
fn ascii_terrains() {
    let bases = [read("terrains/paper-10x10.txt"), read("terrains/paper-20x20.txt"), read("terrains/paper-20x30.txt")];
    fuzz("ascii terrain", &bases, 1, |b| {
        let _ = parse_ascii(&text(b), "fuzz.txt");
    });
}

#[test]
fn field_json() {
    let raster = RasterConfig::default();
    let gusev = GenSpec::parse("gen:gusev:16x12:3").unwrap().unwrap().terrain(&raster).unwrap();
    let jezero = GenSpec::parse("gen:jezero:10x10:1").unwrap().unwrap().terrain(&raster).unwrap();
    let bases: Vec<Vec<u8>> =
        [gusev, jezero].iter().map(|t| t.field.as_ref().unwrap().to_json().into_bytes()).collect();
    fuzz("field json", &bases, 2, |b| {
        if let Ok(field) = Field::from_json(&text(b), "fuzz.json") {
            // A field that reads must also rasterise into a terrain or refuse, whatever its numbers.
            let _ = Terrain::from_field(field, &raster);
        }
    });
}

#[test]
fn toml_configs_and_set_values() {
    let base = TrainConfig::default().to_toml().into_bytes();
    let local = TrainConfig::defaults_for(marsnav::world::env::ObsEncoding::Local).to_toml().into_bytes();
    let paper = read("configs/paper-moves.toml");
    fuzz("toml config", &[base, local, paper], 3, |b| {
        if let Ok(cfg) = TrainConfig::from_toml(&text(b), "fuzz.toml") {
            let _ = cfg.validate();
        }
    });
    let sets: Vec<Vec<u8>> = [
        "dqn.gamma=0.9",
        "hier.levels=3",
        "sensing.window=4",
        "pool.fields=\"gen:gusev:30x30:0-9\"",
        "physics.drive.max_speed=1.5",
        "her.strategy=final",
        "episodes=100",
        "hier.window_radius=5",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    fuzz("--set value", &sets, 4, |b| {
        let mut cfg = TrainConfig::default();
        if cfg.set(&text(b)).is_ok() {
            let _ = cfg.validate();
        }
    });
}

/// A small run's folder: its `policy.json`, weights and state.
fn small_run() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let request = marsnav::usecase::TrainRequest {
        algo: Some(marsnav::train::Algo::GdhDqn),
        episodes: Some(40),
        set: vec!["dqn.buffer_size=300".into(), "high.buffer_size=100".into(), "eval_every=20".into()],
        record: Some(false),
        out: Some(d.path().join("run")),
        ..Default::default()
    };
    let spec = request.spec(Path::new("runs")).unwrap();
    marsnav::usecase::train_to_dir(&spec, &mut marsnav::train::Quiet, &std::sync::atomic::AtomicBool::new(false))
        .unwrap();
    d
}

#[test]
fn policy_metadata_weights_and_states() {
    let d = small_run();
    let run = d.path().join("run");
    let meta_path = run.join("policy/policy.json");
    let meta = std::fs::read(&meta_path).unwrap();
    fuzz("policy.json", &[meta], 5, |b| {
        let _ = PolicyMeta::from_json(&text(b), &meta_path);
    });
    let m = PolicyMeta::load(&run).unwrap();
    let weights = [
        (std::fs::read(run.join("policy/model.safetensors")).unwrap(), m.sizes.clone()),
        (std::fs::read(run.join("policy/level-1.safetensors")).unwrap(), m.high_sizes[0].clone()),
    ];
    let bases: Vec<Vec<u8>> = weights.iter().map(|(b, _)| b.clone()).collect();
    let mut i = 0;
    fuzz("safetensors", &bases, 6, |b| {
        let sizes = &weights[i % 2].1;
        i += 1;
        let _ = safetensors_from_bytes(b, sizes, Path::new("fuzz.safetensors"));
    });
    let state = std::fs::read(run.join("state.bin")).unwrap();
    fuzz("state.bin", &[state], 7, |b| {
        let _ = TrainState::from_bytes(b, Path::new("fuzz.bin"));
    });
}

#[test]
fn generator_specs_and_field_sets() {
    let raster = RasterConfig::default();
    let specs: Vec<Vec<u8>> =
        ["gen:gusev:30x30:5", "gen:jezero:12x8:0-3", "gen:pathfinder:20x20:7", "gen:insight", "gen:phoenix:9x9:2-2"]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect();
    fuzz("gen: spec", &specs, 8, |b| {
        let s = text(b);
        if let Ok(Some(g)) = GenSpec::parse(&s) {
            // Generate only small fields: the point is the parse and the checks, not the generator's speed.
            let small = g.cells[0] as u32 * g.cells[1] as u32 <= 1024;
            let few = g.last_seed.is_none_or(|last| last.saturating_sub(g.seed) < 2);
            if small && few {
                let _ = g.terrain(&raster);
            }
        }
    });
    fuzz("field set", &specs, 9, |b| {
        let s = text(b);
        // The expansion itself is what is fuzzed; only small sets are generated.
        if let Ok(Some(g)) = GenSpec::parse(&s)
            && g.cells[0] as u32 * g.cells[1] as u32 <= 256
            && g.last_seed.is_none_or(|last| last.saturating_sub(g.seed) < 3)
        {
            let _ = marsnav::usecase::field_set(&[s], &raster);
        }
    });
}

#[test]
fn mutations_change_their_input() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let base = b"S..\n.#.\n...\n".to_vec();
    let changed = (0..100).filter(|_| mutate(&base, &mut rng) != base).count();
    assert!(changed >= 95, "only {changed} of 100 mutations changed the input");
}
