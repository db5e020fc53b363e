//! Drive the rover directly in the continuous simulator: speed and turn-rate commands, range readings,
//! contacts; then the same field through the discrete-action wrapper, one grid move at a time.
//!
//! `cargo run --release --example drive`

use marsnav::world::env::{Env, PhysicsEnv, ResetOptions};
use marsnav::world::physics::{Command, PhysicsConfig, Pose2d, RoverSim};
use marsnav::world::terrain::Terrain;
use marsnav::world::terrain::{Field, Rock, SandPatch};
use marsnav::world::{Cell, Move};

fn main() -> anyhow::Result<()> {
    // A 30 m × 15 m field: a rock ahead of the rover, a sand patch beyond it.
    let mut field = Field::empty("demo", 10, 5, 3.0, Cell::new(0, 2));
    field.rocks.push(Rock { vertices: vec![[13.0, 6.4], [14.6, 6.8], [14.2, 8.6], [12.8, 8.2]], height: 0.8 });
    field.sand.push(SandPatch { vertices: vec![[18.0, 0.0], [30.0, 0.0], [30.0, 15.0], [18.0, 15.0]], slip: 0.6 });
    let cfg = PhysicsConfig::default();

    // Continuous control: drive east at 1 m/s until the rover touches the rock.
    let mut sim = RoverSim::new(&field, &cfg, 0)?;
    let obs = sim.reset(Pose2d { x: 1.5, y: 7.5, heading: 0.0 }, [28.5, 7.5])?;
    println!("forward ray reads {:.2} m; fan: {:?}", obs.ranges[obs.ranges.len() / 2], obs.ranges);
    loop {
        let step = sim.step(Command { forward: 1.0, turn: 0.0 });
        if let Some(c) = step.contact {
            println!(
                "contact with {:?} at ({:.2}, {:.2}) after {:.1} s; rover centre at x = {:.2}",
                c.obstacle, c.point[0], c.point[1], c.time, step.obs.pose.x
            );
            break;
        }
    }

    // The discrete-action wrapper: the same field as a grid task; moves are drives to cell centres.
    let terrain = Terrain::from_field(field, &cfg.raster)?;
    let g = &terrain.grid;
    let blocked: Vec<String> =
        (0..g.len()).map(|i| g.cell(i)).filter(|&c| g.is_blocked(c)).map(|c| c.to_string()).collect();
    println!("blocked cells (the rock and the raster margin around it): {}", blocked.join(" "));
    let mut env = PhysicsEnv::new(terrain, &cfg, 0)?;
    env.reset(ResetOptions::goal(Cell::new(9, 2)))?;
    // Around the rock's blocked cells (rows 1–3 of column 4) along row 4, then down onto the sand.
    let mut plan = vec![Move::Up, Move::Up];
    plan.extend([Move::Right; 9]);
    plan.extend([Move::Down, Move::Down]);
    for m in plan {
        let s = env.step(m as usize);
        let p = s.info.physics.expect("physics details");
        println!(
            "{m:?}: cell {} pose ({:.2}, {:.2}, {:+.2} rad) t = {:5.1} s slip {:.1}{}",
            s.obs.agent,
            p.pose.x,
            p.pose.y,
            p.pose.heading,
            p.sim_time,
            p.slip,
            s.outcome().map_or(String::new(), |o| format!("  → {o:?}"))
        );
        if s.done() {
            break;
        }
    }
    Ok(())
}
