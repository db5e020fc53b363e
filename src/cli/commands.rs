//! `marsnav eval`, `transfer`, `record`, `terrain generate|show` and `reproduce`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use marsnav::output::{
    FileKind, agreement_figures, claim_file, detour_figures, eval_figures, eval_table, plot_field, runs_markdown,
    runs_table, teacher_moves_note,
};
use marsnav::train::{TrainObserver, merge_toml, set_key};
use marsnav::usecase::{self, FieldEval, FieldSetSpec, Goals, ReproduceSpec, RunSpec, TransferSpec, transfer_table};
use marsnav::world::terrain::{
    GenSpec, GeneratorConfig, LARGE_FIELD_CELLS, RasterConfig, Terrain, check_cells, generate, parse_cells, survey,
};

use super::args::{EvalArgs, GenerateArgs, RecordArgs, ReportArgs, ReproduceArgs, ShowArgs, SuiteArgs, TransferArgs};
use super::progress::{ProgressDisplay, Working, interrupt_flag};
use super::settings::{base_config, default_jobs, load_fields};

pub(super) fn reproduce(a: ReproduceArgs) -> Result<()> {
    let spec = ReproduceSpec {
        table: a.table,
        seeds: (0..a.seeds).collect(),
        episodes: a.episodes,
        jobs: default_jobs(a.jobs),
        out: a.out.clone(),
        config: base_config(a.config.as_deref(), &a.set)?,
        maps: a.maps.clone(),
        algos: a.algos.clone(),
    };
    let stop = interrupt_flag();
    let bars = indicatif::MultiProgress::new();
    let observer = |one: &RunSpec| -> Box<dyn TrainObserver + Send> {
        let label = format!("{} {} seed {}", one.config.algo, one.terrain.name, one.config.seed);
        Box::new(ProgressDisplay::labelled(one.config.episodes, &label, &bars).quiet_evals())
    };
    let table = usecase::reproduce(&spec, &observer, &stop)
        .with_context(|| format!("reproducing table {} into {}", a.table, a.out.display()))?;
    let _ = bars.clear();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&table)?);
    } else {
        out!("{}", table.markdown());
        outln!("\nresults in {}", a.out.display());
    }
    if table.interrupted {
        eprintln!("interrupted: the table covers the runs that ended; their folders are in {}", a.out.display());
    }
    Ok(())
}

pub(super) fn eval(a: EvalArgs) -> Result<()> {
    let cfg = a.settings.config_for("eval", a.planner.is_some())?;
    let agent = match (&a.policy, &a.planner) {
        (_, Some(p)) => usecase::Agent::Planner(*p, cfg.sensing),
        (Some(dir), None) => usecase::Agent::Policy(dir.clone()),
        (None, None) => anyhow::bail!("{NAME_AN_AGENT}"),
    };
    let fields = load_fields(&a.terrain, &cfg.physics.raster)?;
    let spec = FieldSetSpec {
        fields,
        env: a.env,
        physics: cfg.physics,
        goals: a.goals,
        named: a.named,
        seed: a.seed,
        per_episode: a.per_episode,
        agreement: a.agreement,
        settled_within: a.settled_within,
        teacher_moves: a.teacher_moves,
    };
    let (summary, _) = usecase::eval_fields(&agent, &spec)?;
    if let Some(n) = a.goals {
        let fewer: Vec<&FieldEval> = summary.fields.iter().filter(|f| f.stats.goals < n).collect();
        if let Some(f) = fewer.first() {
            eprintln!(
                "note: --goals {n}: {} of {} fields have fewer reachable goals, and run each of theirs once \
                 (e.g. {}: {})",
                fewer.len(),
                summary.fields.len(),
                f.terrain,
                f.stats.goals
            );
        }
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    match &agent {
        usecase::Agent::Planner(..) => outln!("{} planner ({} world)", summary.algo, summary.env),
        usecase::Agent::Policy(_) => outln!("{} policy {} ({} world)", summary.algo, summary.policy, summary.env),
    }
    if let Some(set) = &summary.eval_set {
        outln!("  on its training's evaluation set: {}", set.describe());
    }
    if let Some(note) = summary.trained_on_note() {
        outln!("  {note}");
    }
    if let Some(m) = &summary.teacher_moves {
        outln!("  {}", teacher_moves_note(m));
    }
    if summary.fields.len() == 1 {
        outln!("  on {}", summary.fields[0].terrain);
        out!("{}", eval_table(&summary.pooled));
        outln!("  {}", detour_figures(&summary.by_detour));
        if let Some(a) = &summary.agreement {
            outln!("  {}", agreement_figures(a));
        }
        return Ok(());
    }
    let width = summary.fields.iter().map(|f| f.terrain.len()).max().unwrap_or(0);
    for f in &summary.fields {
        outln!("  {:<width$}  {:>5} goals  {}", f.terrain, f.stats.goals, eval_figures(&f.stats));
    }
    outln!("  {:<width$}  {:>5} goals  {}", "pooled", summary.pooled.goals, eval_figures(&summary.pooled));
    outln!("  {:<width$}  {}", "", detour_figures(&summary.by_detour));
    if let Some(a) = &summary.agreement {
        outln!("  {:<width$}  {}", "", agreement_figures(a));
    }
    Ok(())
}

pub(super) fn suite(a: SuiteArgs) -> Result<()> {
    let suite = usecase::suite(&a.name)?;
    let cfg = a.settings.config_for("suite", !a.planner.is_empty())?;
    let mut agents: Vec<usecase::Agent> = a.policy.iter().cloned().map(usecase::Agent::Policy).collect();
    agents.extend(a.planner.iter().map(|&p| usecase::Agent::Planner(p, cfg.sensing)));
    if agents.is_empty() {
        anyhow::bail!("name what to run: --policy DIR and/or --planner astar|dstar-lite (each repeatable)");
    }
    // Outputs are checked before anything runs: a suite can take a while.
    // STEM.md and STEM.json, the extensions added to the stem as given (`run.v2` → `run.v2.md`).
    let with = |stem: &Path, ext: &str| PathBuf::from(format!("{}.{ext}", stem.display()));
    let outputs = a.out.as_ref().map(|stem| (with(stem, "md"), with(stem, "json")));
    if let Some((md, json)) = &outputs {
        claim_file(md, FileKind::Table, a.force)?;
        claim_file(json, FileKind::Report, a.force)?;
        if let Some(dir) = md.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("making the folder {}", dir.display()))?;
        }
    }
    let spec = usecase::SuiteSpec { agents, env: a.env, physics: cfg.physics, teacher_moves: a.teacher_moves };
    let working = Working::start(&format!("suite {}", suite.name));
    let report =
        usecase::run_suite(suite, &spec, &mut |set, agent| working.say(&format!("{}: {set}, {agent}", suite.name)))
            .with_context(|| format!("running suite {}", suite.name))?;
    drop(working);
    if let Some((md, json)) = &outputs {
        marsnav::output::write_text(md, &report.markdown())?;
        marsnav::output::write_text(json, &serde_json::to_string_pretty(&report)?)?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.markdown());
    }
    Ok(())
}

/// What `eval` and `record` say when given neither a policy nor a planner.
const NAME_AN_AGENT: &str =
    "name what to run: --policy DIR (a saved policy, or a run folder) or --planner astar|dstar-lite";

/// Where a command writes by default for `policy` (a run folder or a policy folder in one): `name` in
/// the run folder, with the policy folder's name after its stem for any policy but the last (so that
/// what `policy-best/` gives does not replace what `policy/` gave), and `-TERRAIN` when it runs on
/// another terrain than its own.
fn beside_policy(policy: &Path, stem: &str, ext: &str, terrain: Option<&str>) -> PathBuf {
    let on = terrain.map_or(String::new(), |t| format!("-{}", usecase::slug(t)));
    if policy.join(marsnav::agent::POLICY_DIR).is_dir() {
        return policy.join(format!("{stem}{on}{ext}"));
    }
    let name = policy.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let suffix = if name.is_empty() || name == marsnav::agent::POLICY_DIR { String::new() } else { format!("-{name}") };
    let run = policy.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    run.join(format!("{stem}{suffix}{on}{ext}"))
}

pub(super) fn transfer(a: TransferArgs) -> Result<()> {
    let cfg = a.settings.config_for("transfer", false)?;
    let goals = match a.episodes {
        Some(n) => Goals::Sample { n: n as usize, seed: a.seed },
        None => Goals::All,
    };
    let fields = load_fields(&a.terrain, &cfg.physics.raster)?;
    let spec = TransferSpec { policy: a.policy.clone(), terrain: fields.first().cloned(), goals, physics: cfg.physics };
    let named = (!a.terrain.is_empty()).then(|| a.terrain.join("+"));
    let out = a.out.clone().unwrap_or_else(|| beside_policy(&a.policy, "transfer", "", named.as_deref()));
    // A report at its default place is this policy's on these fields: a rerun replaces it.
    usecase::check_report_dir(&out, a.force || a.out.is_none())?;
    if fields.len() > 1 {
        let report = usecase::transfer_fields(&spec, &fields)?;
        marsnav::durable::replace_dir(&out, |at| usecase::write_transfer_set(at, &report, &fields))
            .with_context(|| format!("writing {}", out.display()))?;
        if a.json {
            outln!("{}", serde_json::to_string_pretty(&report)?);
        } else {
            out!("{}", usecase::transfer_set_table(&report));
            outln!("  results in {}", out.display());
        }
        return Ok(());
    }
    let report = usecase::transfer(&spec)?;
    let shown = match &spec.terrain {
        Some(t) => t.clone(),
        None => usecase::policy_terrain(&a.policy)?,
    };
    #[cfg_attr(not(feature = "rerun"), allow(unused_mut))]
    let mut recorded: Option<usize> = None;
    marsnav::durable::replace_dir(&out, |at| {
        usecase::write_transfer(at, &report, &shown)?;
        #[cfg(feature = "rerun")]
        if !a.no_record {
            use marsnav::output::recording::{Layout, Viewer, open};
            let rec = open(&at.join("transfer.rrd"), &Viewer::None, Layout::Episodes)?;
            recorded = Some(usecase::record_disagreements(&spec, &report, &rec)?);
            let _ = rec.flush_blocking();
        }
        Ok(())
    })
    .with_context(|| format!("writing {}", out.display()))?;
    if let Some(n) = recorded {
        eprintln!("{n} episode(s) where the worlds disagree recorded in {}", out.join("transfer.rrd").display());
        eprintln!("  open it with: rerun {}", out.join("transfer.rrd").display());
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", transfer_table(&report));
        outln!("  results in {}", out.display());
    }
    Ok(())
}

pub(super) fn terrain_generate(a: GenerateArgs) -> Result<()> {
    claim_file(&a.out, FileKind::Field, a.force)?;
    let mut cfg = GeneratorConfig::preset(&a.preset)?;
    if let Some(path) = &a.config {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        cfg = merge_toml(&cfg, &text, &path.display().to_string())?;
    }
    for s in &a.set {
        cfg = set_key(&cfg, s)?;
    }
    if let Some(cells) = &a.cells {
        cfg.cells = parse_cells(cells).map_err(|e| anyhow::anyhow!("--cells {e}"))?;
    }
    if let Some(k) = a.rock_abundance {
        cfg.rocks.abundance = k;
    }
    let raster = RasterConfig { margin: a.margin, ..RasterConfig::default() };
    raster.validate(cfg.cell_size).map_err(|e| {
        anyhow::anyhow!("--margin: {}", e.to_string().replace("configuration: physics.raster.margin", "the margin"))
    })?;
    let name = a.out.file_stem().map_or_else(|| a.preset.clone(), |s| s.to_string_lossy().into_owned());
    let [w, h] = cfg.cells;
    check_cells(w as u64, h as u64)?;
    let working = (w as u64 * h as u64 >= LARGE_FIELD_CELLS)
        .then(|| Working::start(&format!("generating a {w}×{h} {} field", a.preset)));
    let field = generate(&cfg, a.seed, &raster, &name)?;
    drop(working);
    let rocks = field.rocks.len();
    let craters = field.craters.len();
    let json = field.to_json();
    marsnav::durable::write(&a.out, json.as_bytes())?;
    eprintln!(
        "{}: {}×{} cells ({} m × {} m), {rocks} rocks, {craters} craters, {} sand patches",
        a.out.display(),
        cfg.cells[0],
        cfg.cells[1],
        field.size[0],
        field.size[1],
        field.sand.len()
    );
    Ok(())
}

pub(super) fn terrain_show(a: ShowArgs) -> Result<()> {
    if let Some(png) = &a.png {
        claim_file(png, FileKind::Picture, a.force)?;
    }
    let cfg = a.settings.config_for("terrain show", false)?;
    let raster = cfg.physics.raster;
    let working = match GenSpec::parse(&a.terrain) {
        Ok(Some(g)) if g.cells[0] as u64 * g.cells[1] as u64 >= LARGE_FIELD_CELLS => {
            check_cells(g.cells[0] as u64, g.cells[1] as u64)?;
            Some(Working::start(&format!("generating {}: {}×{} cells", a.terrain, g.cells[0], g.cells[1])))
        }
        _ => None,
    };
    let terrain = Terrain::resolve(&a.terrain, &raster)?;
    let s = survey(&terrain, raster.hazard_height);
    drop(working);
    if let Some(png) = &a.png {
        plot_field(png, &terrain.name, &terrain, raster.hazard_height)?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&s)?);
        return Ok(());
    }
    outln!("{}: {}×{} cells, {} m × {} m", s.name, s.cells[0], s.cells[1], s.size_m[0], s.size_m[1]);
    outln!(
        "  rocks {} ({} obstacles, ≥ {} m high), rock cover {:.2} %{}",
        s.rocks,
        s.hazard_rocks,
        raster.hazard_height,
        // `+ 0.0` turns a negative zero (a field without rocks) into 0.
        100.0 * s.rock_area_fraction + 0.0,
        s.estimated_abundance.map_or(String::new(), |k| format!(
            ", rock abundance k ≈ {k:.3} (Golombek–Rapp, from the cover of rocks ≥ {:.2} m)",
            s.smallest_rock_m
        ))
    );
    outln!("  craters {}, sand patches {}", s.craters, s.sand_patches);
    outln!(
        "  blocked cells {:.1} % (margin {} m), reachable cells {}, unreachable free cells {}",
        100.0 * s.obstacle_fraction,
        raster.margin,
        s.reachable_cells,
        s.unreachable_cells
    );
    if let Some(png) = &a.png {
        outln!("  picture in {}", png.display());
    }
    Ok(())
}

#[cfg(feature = "rerun")]
pub(super) fn record(a: RecordArgs) -> Result<()> {
    use marsnav::output::recording::{Layout, open};
    use marsnav::usecase::{RecordSpec, record_planner, record_policy};
    let cfg = a.settings.config_for("record", a.target.planner.is_some())?;
    let spec = RecordSpec {
        eval: a.target.eval_spec(&cfg)?,
        episodes: a.episodes.map(|n| n as usize),
        seed: a.seed,
        goals: a.goals.clone(),
    };
    let env = spec.eval.env;
    let out = match (&a.out, &a.target.policy, &a.target.planner) {
        (Some(out), _, _) => out.clone(),
        (None, Some(policy), _) => beside_policy(policy, &format!("record-{env}"), ".rrd", a.target.terrain.as_deref()),
        (None, None, Some(p)) => PathBuf::from(format!("record-{p}-{env}.rrd")),
        (None, None, None) => anyhow::bail!("{NAME_AN_AGENT}"),
    };
    // A recording at its default place in a run folder is that policy's: a rerun replaces it.
    claim_file(&out, FileKind::Recording, a.force || (a.out.is_none() && a.target.policy.is_some()))?;
    let viewer = a.viewer.viewer()?;
    let mut report = None;
    marsnav::durable::write_via(&out, |at| {
        let rec = open(at, &viewer, Layout::Episodes)?;
        report = Some(match (&a.target.policy, &a.target.planner) {
            (_, Some(p)) => record_planner(*p, &cfg.sensing, &spec, &rec)?,
            (Some(policy), None) => record_policy(policy, &spec, &rec)?,
            (None, None) => unreachable!("refused above"),
        });
        let _ = rec.flush_blocking();
        Ok(())
    })?;
    let report = report.expect("recorded");
    outln!("{} greedy episodes ({} world) recorded in {}", report.stats.goals, env, out.display());
    out!("{}", eval_table(&report.stats));
    eprintln!("open it with: rerun {}", out.display());
    Ok(())
}

#[cfg(not(feature = "rerun"))]
pub(super) fn record(_: RecordArgs) -> Result<()> {
    anyhow::bail!("this marsnav was built without the rerun feature: `record` is not available")
}

pub(super) fn report(a: ReportArgs) -> Result<()> {
    let rows = a.dirs.iter().map(|d| usecase::read_run(d)).collect::<Result<Vec<_>, _>>()?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else if a.markdown {
        let dirs: Vec<String> = a.dirs.iter().map(|d| d.display().to_string()).collect();
        out!("{}", runs_markdown(&rows, &format!("marsnav report {} --markdown", dirs.join(" "))));
    } else {
        out!("{}", runs_table(&rows));
    }
    Ok(())
}
