//! A run asked for as the command line asks (`TrainRequest`), and the continuous-control world driven
//! to a goal by a simple steering rule: turn towards the goal, then drive.
//!
//! ```sh
//! cargo run --release --example continuous
//! ```

use std::path::Path;
use std::sync::atomic::AtomicBool;

use marsnav::train::{Algo, Quiet};
use marsnav::usecase::{TrainRequest, train_to_dir};
use marsnav::world::Cell;
use marsnav::world::env::{ContinuousConfig, ContinuousEnv, ResetOptions};
use marsnav::world::physics::{Command, PhysicsConfig, angle_diff};
use marsnav::world::terrain::Terrain;

fn main() -> anyhow::Result<()> {
    // `marsnav train --algo dqn-her --episodes 300 --set dqn.gamma=0.95 --no-record --out …`
    let out = std::env::temp_dir().join("marsnav-example-request");
    let request = TrainRequest {
        algo: Some(Algo::DqnHer),
        episodes: Some(300),
        set: vec!["dqn.gamma=0.95".into()],
        record: Some(false),
        out: Some(out.clone()),
        overwrite: true,
        ..TrainRequest::default()
    };
    let spec = request.spec(Path::new("runs"))?;
    let (summary, _) = train_to_dir(&spec, &mut Quiet, &AtomicBool::new(false))?;
    println!(
        "{} on {}: greedy success {:.2}, in {}",
        summary.algo,
        summary.terrain,
        summary.eval.success_rate,
        out.display()
    );

    // The continuous world: two cells east of the start, with the goal radius of the defaults.
    let physics = PhysicsConfig::default();
    let mut env = ContinuousEnv::new(Terrain::bundled("paper-10x10")?, &physics, ContinuousConfig::default(), 0)?;
    let mut obs = env.reset(ResetOptions::goal(Cell::new(2, 0)))?;
    loop {
        let bearing = (obs.goal[1] - obs.pose.y).atan2(obs.goal[0] - obs.pose.x);
        let turn = angle_diff(bearing, obs.pose.heading);
        let cmd = if turn.abs() > 0.1 {
            Command { forward: 0.0, turn: 2.0 * turn }
        } else {
            Command { forward: physics.drive.max_speed, turn }
        };
        let step = env.step(cmd);
        if step.done() {
            let p = step.obs.pose;
            println!(
                "continuous world: reward {} after {} control periods, at ({:.2}, {:.2}) m, contact {:?}",
                step.reward, step.steps, p.x, p.y, step.contact
            );
            break;
        }
        obs = step.obs;
    }
    Ok(())
}
