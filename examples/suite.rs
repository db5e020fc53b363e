//! A benchmark suite through the library: the planners (and any policy folders given) on the fixed sets
//! of a named suite (held out, or a validation suite's to choose on), one table per set and pooled.
//!
//! `cargo run --release --example suite -- [SUITE [POLICY_DIR...]]` (default: `smoke-v1`, planners only)

use marsnav::agent::planner::Planner;
use marsnav::usecase::{self, Agent, SuiteSpec};
use marsnav::world::sensing::SensingConfig;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "smoke-v1".to_string());
    let suite = usecase::suite(&name)?;
    let mut agents: Vec<Agent> = args.map(|dir| Agent::Policy(dir.into())).collect();
    agents.push(Agent::Planner(Planner::DstarLite, SensingConfig::default()));
    agents.push(Agent::Planner(Planner::Astar, SensingConfig::default()));
    let spec = SuiteSpec { agents, ..SuiteSpec::default() };
    let report = usecase::run_suite(suite, &spec, &mut |set, agent| eprintln!("{set}: {agent}"))?;
    print!("{}", report.markdown());
    Ok(())
}
