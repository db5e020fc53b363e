//! `marsnav train`: one run, several seeds, or a resumed run, with progress and recordings.

use std::io::IsTerminal;
use std::path::Path;

use anyhow::{Context, Result};
use marsnav::output::{SeedsSummary, run_header, seeds_table, summary_table};
use marsnav::train::{TrainConfig, TrainObserver};
use marsnav::usecase::TrainRequest;
use marsnav::usecase::{self, FolderKind, Found, RunSpec};

use super::args::{TrainArgs, ViewerArgs};
use super::progress::{ProgressDisplay, interrupt_flag};
use super::settings::{default_jobs, note_unreachable};

pub(super) fn train(a: TrainArgs) -> Result<()> {
    if let Some(dir) = &a.resume {
        if let Found::Ours(FolderKind::Seeds { seeds }) = usecase::inspect_folder(dir)? {
            return resume_several(dir, &seeds, a.episodes, default_jobs(a.jobs), a.json);
        }
        return resume(dir, a.episodes, a.json);
    }
    let request = TrainRequest {
        config: a.config.clone(),
        obs: a.obs,
        algo: a.algo,
        levels: a.levels,
        env: a.env,
        episodes: a.episodes,
        seed: a.seed,
        set: a.set.clone(),
        record: a.no_record.then_some(false),
        record_every: a.record_every,
        terrain: a.terrain.clone(),
        out: a.out.clone(),
        overwrite: a.overwrite,
        settings: Default::default(),
    };
    let spec = request.spec(Path::new("runs"))?;
    // Checked before the folder is cleared or made: a run that cannot start leaves nothing behind.
    for note in usecase::check_run(&spec)? {
        eprintln!("note: {note}");
    }
    if spec.config.pool.fields.is_empty() {
        note_unreachable(&spec.terrain)?;
    }
    let spec = request.start(Path::new("runs"))?;
    if std::io::stderr().is_terminal() {
        // Above the progress bar: what runs, and where (the summary repeats it on stdout at the end).
        let on = usecase::trained_on(&spec)?;
        let s = spec.config.seed;
        let seeds = if a.seeds > 1 { format!("seeds {s}–{}", s + a.seeds - 1) } else { format!("seed {s}") };
        let header = run_header(spec.config.algo, Some(spec.config.obs), &on.terrain, on.fields, on.env);
        eprintln!("training {header}, {seeds}, into {}", spec.out.display());
    }
    if a.seeds > 1 {
        return train_several(&spec, a.seeds, default_jobs(a.jobs), a.json, &a.viewer);
    }
    let stop = interrupt_flag();
    let progress = ProgressDisplay::new(spec.config.episodes);
    let training = || format!("training into {}", spec.out.display());
    let summary = match recorder(&spec, &a.viewer, progress)? {
        #[cfg(feature = "rerun")]
        Recorded::Yes(mut rec) => {
            let (summary, _) = usecase::train_to_dir(&spec, rec.as_mut(), &stop).with_context(training)?;
            rec.flush();
            rec.inner().finish();
            summary
        }
        Recorded::No(mut progress) => {
            let (summary, _) = usecase::train_to_dir(&spec, &mut progress, &stop).with_context(training)?;
            progress.finish();
            summary
        }
    };
    report_single(&summary, &spec.out, a.json)
}

/// A run's observer, with or without a recording.
enum Recorded<O: TrainObserver> {
    /// `recording.rrd` in the run folder.
    #[cfg(feature = "rerun")]
    Yes(Box<marsnav::output::recording::RunRecorder<O>>),
    /// No recording.
    No(O),
}

/// The observer of `spec`'s run: `inner`, under a recorder into `OUT/recording.rrd` when recording is on.
fn recorder<O: TrainObserver>(spec: &RunSpec, viewer: &ViewerArgs, inner: O) -> Result<Recorded<O>> {
    if !spec.config.record.enabled {
        return Ok(Recorded::No(inner));
    }
    #[cfg(feature = "rerun")]
    {
        use marsnav::output::recording::{Layout, RecordSetup, RunRecorder, open};
        let viewer = viewer.viewer()?;
        std::fs::create_dir_all(&spec.out).with_context(|| format!("creating {}", spec.out.display()))?;
        let rec = open(&spec.out.join("recording.rrd"), &viewer, Layout::Training)?;
        let c = &spec.config;
        let setup =
            RecordSetup { hazard_height: c.physics.raster.hazard_height, rover: c.physics.rover, encoding: c.obs };
        Ok(Recorded::Yes(Box::new(RunRecorder::new(rec, &spec.terrain, setup, c.record.clone(), inner)?)))
    }
    #[cfg(not(feature = "rerun"))]
    {
        if viewer.spawn || viewer.connect.is_some() {
            anyhow::bail!("this marsnav was built without the rerun feature: no recording, no viewer");
        }
        Ok(Recorded::No(inner))
    }
}

/// `train --resume DIR`.
fn resume(dir: &Path, episodes: Option<u64>, json: bool) -> Result<()> {
    let stop = interrupt_flag();
    match usecase::resume_point(dir).with_context(|| format!("resuming {}", dir.display()))? {
        usecase::ResumePoint { state_episode: None, .. } => {
            eprintln!("note: {} holds no training state yet: the run starts over from episode 0", dir.display())
        }
        usecase::ResumePoint { state_episode: Some(s), policy_episode: Some(p) } if p > s => eprintln!(
            "note: the run was stopped while saving its evaluation at episode {p}: it goes back to the one at \
             episode {s} and continues from there"
        ),
        _ => {}
    }
    let planned = match episodes {
        Some(n) => n,
        None => TrainConfig::from_file(&dir.join("config.toml"))?.episodes,
    };
    let mut progress = ProgressDisplay::new(planned);
    let (summary, _) = usecase::resume_dir(dir, episodes, &mut progress, &stop)
        .with_context(|| format!("resuming {}", dir.display()))?;
    progress.finish();
    report_single(&summary, dir, json)
}

/// `train --seeds N`: seeds `spec.config.seed` onwards, `jobs` at a time, a progress bar each (and a
/// recording each, in its seed's folder).
fn train_several(spec: &RunSpec, n: u64, jobs: usize, json: bool, viewer: &ViewerArgs) -> Result<()> {
    let seeds: Vec<u64> = (spec.config.seed..spec.config.seed + n).collect();
    let stop = interrupt_flag();
    let bars = indicatif::MultiProgress::new();
    let episodes = spec.config.episodes;
    // One viewer for all seeds would interleave their runs: each seed records to its own file only.
    if viewer.spawn || viewer.connect.is_some() {
        eprintln!(
            "note: with --seeds no viewer is used; each seed's recording is in its folder (OUT/seed-S/recording.rrd)"
        );
    }
    let observer = |one: &RunSpec| -> Box<dyn TrainObserver + Send> {
        let progress = ProgressDisplay::labelled(episodes, &format!("seed {}", one.config.seed), &bars);
        match recorder(one, &ViewerArgs::default(), progress) {
            #[cfg(feature = "rerun")]
            Ok(Recorded::Yes(rec)) => rec,
            Ok(Recorded::No(progress)) => Box::new(progress),
            Err(e) => {
                eprintln!("note: seed {}: no recording ({e:#})", one.config.seed);
                Box::new(ProgressDisplay::labelled(episodes, &format!("seed {}", one.config.seed), &bars))
            }
        }
    };
    let summary = usecase::train_seeds(spec, &seeds, jobs, &observer, &stop)
        .with_context(|| format!("training into {}", spec.out.display()))?;
    let _ = bars.clear();
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        out!("{}", seeds_table(&summary));
        outln!("  results in {}", spec.out.display());
    }
    say_interrupted_seeds(&summary, &spec.out);
    Ok(())
}

/// For an interrupted multi-seed run: which seeds did not finish, and the command that finishes them.
fn say_interrupted_seeds(summary: &SeedsSummary, out: &Path) {
    if !summary.interrupted {
        return;
    }
    let unfinished: Vec<String> = summary
        .seeds
        .iter()
        .filter(|&&seed| summary.per_seed.iter().find(|r| r.seed == seed).is_none_or(|r| r.interrupted))
        .map(u64::to_string)
        .collect();
    eprintln!(
        "interrupted: seed(s) {} did not finish; what ran is in {}; `marsnav train --resume {}` continues every \
         unfinished seed and writes the aggregate again",
        unfinished.join(", "),
        out.display(),
        out.display()
    );
}

/// `train --resume DIR` on a folder of several seeds: every unfinished seed continued, `jobs` at a time,
/// a progress bar each, then the aggregate again.
fn resume_several(dir: &Path, seeds: &[u64], episodes: Option<u64>, jobs: usize, json: bool) -> Result<()> {
    let stop = interrupt_flag();
    let bars = indicatif::MultiProgress::new();
    let observer = |one: &RunSpec| -> Box<dyn TrainObserver + Send> {
        Box::new(ProgressDisplay::labelled(one.config.episodes, &format!("seed {}", one.config.seed), &bars))
    };
    eprintln!("resuming {} seeds in {}", seeds.len(), dir.display());
    let summary = usecase::resume_seeds(dir, episodes, jobs, &observer, &stop)
        .with_context(|| format!("resuming {}", dir.display()))?;
    let _ = bars.clear();
    if json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        out!("{}", seeds_table(&summary));
        outln!("  results in {}", dir.display());
    }
    say_interrupted_seeds(&summary, dir);
    Ok(())
}

fn report_single(summary: &marsnav::output::Summary, out: &Path, json: bool) -> Result<()> {
    if summary.updates == 0 {
        eprintln!(
            "note: no gradient step was taken: the run ended before dqn.learning_starts env steps; \
             train longer or lower dqn.learning_starts"
        );
    }
    if json {
        outln!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        out!("{}", summary_table(summary));
        outln!("  results in {}", out.display());
    }
    if summary.interrupted {
        eprintln!(
            "interrupted: the checkpoint and results of the {} episodes run are in {}; `marsnav train --resume {}` continues",
            summary.episodes,
            out.display(),
            out.display()
        );
    }
    #[cfg(feature = "rerun")]
    if out.join("recording.rrd").exists() {
        eprintln!("  open the recording with: rerun {}", out.join("recording.rrd").display());
    }
    Ok(())
}
