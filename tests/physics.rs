//! The physics world: collisions come from contacts, the rasterisation margin decides what grazing rocks
//! mean in both worlds, episodes replay from their seed, slip on sand changes outcomes, and a policy
//! trained on the grid keeps its success when the rover drives.

use std::sync::atomic::AtomicBool;

use marsnav::train::{Algo, TrainConfig};
use marsnav::train::{Quiet, train};
use marsnav::world::env::{Collision, Env, GridEnv, Outcome, PhysicsEnv, ResetOptions, Step};
use marsnav::world::physics::{Command, PhysicsConfig, Pose2d, RoverSim};
use marsnav::world::terrain::{Field, Rock, SandPatch};
use marsnav::world::terrain::{ObstacleSource, RasterConfig, Terrain, rasterise};
use marsnav::world::{Cell, Move};

/// An empty 5×5-cell field (15 m square) with the rover on cell `start`.
fn field(start: Cell) -> Field {
    Field::empty("test", 5, 5, 3.0, start)
}

fn rect(x0: f32, y0: f32, x1: f32, y1: f32) -> Vec<[f32; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn physics_env(f: Field, margin: f32, seed: u64) -> PhysicsEnv {
    let cfg = PhysicsConfig { raster: RasterConfig { margin, ..RasterConfig::default() }, ..PhysicsConfig::default() };
    PhysicsEnv::new(Terrain::from_field(f, &cfg.raster).unwrap(), &cfg, seed).unwrap()
}

fn go(env: &mut dyn Env, goal: Cell, moves: &[Move]) -> Vec<Step> {
    env.reset(ResetOptions::goal(goal)).unwrap();
    let mut steps = Vec::new();
    for &m in moves {
        let s = env.step(m as usize);
        steps.push(s);
        if s.done() {
            break;
        }
    }
    steps
}

#[test]
fn driving_into_a_rock_off_the_cell_centres_is_a_contact() {
    let mut f = field(Cell::new(0, 1));
    // A rock in the east part of cell (2, 1): its west face at x = 8.2, not on any cell boundary.
    f.rocks.push(Rock { vertices: vec![[8.2, 3.6], [9.0, 3.4], [9.3, 5.3], [8.2, 5.1]], height: 0.8 });
    let mut env = physics_env(f.clone(), RasterConfig::default().margin, 0);
    let steps = go(&mut env, Cell::new(4, 1), &[Move::Right, Move::Right, Move::Right]);
    assert_eq!(steps.len(), 2, "the first move is free, the second hits the rock");
    let hit = steps[1];
    assert_eq!(hit.outcome(), Some(Outcome::Collision));
    assert_eq!(hit.reward, -1.0);
    let info = hit.info.physics.expect("physics details");
    let contact = info.contact.expect("the collision carries its contact");
    assert_eq!(contact.obstacle, ObstacleSource::Rock(0));
    assert!((contact.point[0] - 8.2).abs() < 0.05 && (3.6..=5.1).contains(&contact.point[1]), "{contact:?}");
    // The rover stopped with its front on the rock's face: its centre half a rover length short of it,
    // between cell centres.
    assert!((info.pose.x - (8.2 - 1.5)).abs() < 0.1, "stopped at x = {}", info.pose.x);
    assert_eq!(hit.info.collision, Some(Collision::Obstacle(Cell::new(2, 1))));

    // The continuous simulator reports the same contact, and its range fan sees the rock first.
    let cfg = PhysicsConfig::default();
    let mut sim = RoverSim::new(&f, &cfg, 0).unwrap();
    let obs = sim.reset(Pose2d { x: 1.5, y: 4.5, heading: 0.0 }, [13.5, 4.5]).unwrap();
    let middle = obs.ranges[obs.ranges.len() / 2];
    assert!((middle - (8.2 - 1.5)).abs() < 0.05, "the forward ray reads {middle}");
    let mut contact = None;
    for _ in 0..200 {
        let s = sim.step(Command { forward: 1.0, turn: 0.0 });
        if s.contact.is_some() {
            contact = s.contact;
            break;
        }
    }
    let c = contact.expect("driving east meets the rock");
    assert_eq!(c.obstacle, ObstacleSource::Rock(0));
    assert!(c.gap <= cfg.contact.max_gap);
    assert!((sim.pose().x - 6.7).abs() < 0.1);
}

#[test]
fn the_raster_margin_decides_about_a_grazing_rock_in_both_worlds() {
    // A rock in cell (2, 2) whose east face is 0.3 m short of cell (3, 2).
    let mut f = field(Cell::new(3, 0));
    f.rocks.push(Rock { vertices: rect(7.0, 7.0, 8.7, 8.0), height: 1.0 });
    let grazed = Cell::new(3, 2);
    let tight = rasterise(&f, &RasterConfig { margin: 0.0, ..RasterConfig::default() });
    let wide = rasterise(&f, &RasterConfig::default());
    assert!(!tight.is_blocked(grazed) && wide.is_blocked(grazed));

    // With the default margin the grid refuses the cell; with none it lets the rover in.
    let wide_terrain = Terrain::from_field(f.clone(), &RasterConfig::default()).unwrap();
    let mut grid = GridEnv::new(wide_terrain, 0).unwrap();
    let s = go(&mut grid, Cell::new(3, 4), &[Move::Up, Move::Up]);
    assert_eq!(s[1].info.collision, Some(Collision::Obstacle(grazed)));
    let tight_terrain =
        Terrain::from_field(f.clone(), &RasterConfig { margin: 0.0, ..RasterConfig::default() }).unwrap();
    let mut grid = GridEnv::new(tight_terrain, 0).unwrap();
    let s = go(&mut grid, Cell::new(4, 4), &[Move::Up, Move::Up, Move::Right]);
    assert!(s.iter().all(|s| s.info.collision.is_none()), "margin 0: the grid sees no obstacle on the way");

    // Physics: driving straight into the grazed cell is free (the rover's side passes 0.45 m from the
    // rock), but turning there swings a rear corner 2.02 m out, over the rock 1.8 m from the cell's
    // centre: the margin's reason.
    let mut env = physics_env(f, 0.0, 0);
    let s = go(&mut env, Cell::new(3, 4), &[Move::Up, Move::Up]);
    assert!(s.iter().all(|s| s.info.collision.is_none()) && s[1].obs.agent == grazed);
    let s = go(&mut env, Cell::new(4, 4), &[Move::Up, Move::Up, Move::Right]);
    assert_eq!(s.len(), 3);
    let contact = s[2].info.physics.unwrap().contact.expect("turning east in the grazed cell sweeps over the rock");
    assert_eq!(contact.obstacle, ObstacleSource::Rock(0));
    assert_eq!(s[2].outcome(), Some(Outcome::Collision));
}

/// A field whose middle row is sand of slip `slip`.
fn sandy(slip: f32) -> Field {
    let mut f = field(Cell::new(0, 2));
    f.sand.push(SandPatch { vertices: rect(0.0, 6.0, 15.0, 9.0), slip });
    f
}

fn slow_moves(f: Field, seed: u64) -> PhysicsEnv {
    // A move time limit a firm-ground move just meets (about 3 s for 3 m), so that slip can cut moves short.
    let mut cfg = PhysicsConfig::default();
    cfg.drive.move_time_limit = 3.5;
    PhysicsEnv::new(Terrain::from_field(f, &cfg.raster).unwrap(), &cfg, seed).unwrap()
}

#[test]
fn the_same_seed_replays_the_same_physics_episode() {
    let moves = [Move::Right, Move::Right, Move::Up, Move::Right, Move::Down, Move::Right];
    let run = |seed| {
        let mut env = slow_moves(sandy(0.8), seed);
        go(&mut env, Cell::new(4, 2), &moves).iter().map(|s| s.info.physics.unwrap().pose).collect::<Vec<_>>()
    };
    assert_eq!(run(3), run(3), "bit for bit");
    assert_ne!(run(3), run(4), "slip noise follows the seed");
    // A reset restores the world: the same env replays an episode from the same random state.
    let mut env = slow_moves(sandy(0.8), 3);
    let state = env.random_state();
    let a: Vec<_> = go(&mut env, Cell::new(4, 2), &moves).iter().map(|s| s.info.physics.unwrap().pose).collect();
    go(&mut env, Cell::new(1, 0), &[Move::Down, Move::Right]);
    env.set_random_state(&state).unwrap();
    let b: Vec<_> = go(&mut env, Cell::new(4, 2), &moves).iter().map(|s| s.info.physics.unwrap().pose).collect();
    assert_eq!(a, b);
}

#[test]
fn slip_changes_the_outcome_distribution_on_sand() {
    // Four moves east towards a goal four cells away, over 40 seeds.
    let successes = |slip: f32| {
        (0..40)
            .filter(|&seed| {
                let mut env = slow_moves(sandy(slip), seed);
                let steps = go(&mut env, Cell::new(4, 2), &[Move::Right; 4]);
                steps.last().unwrap().outcome() == Some(Outcome::Success)
            })
            .count()
    };
    let firm = successes(0.0);
    let sand = successes(1.0);
    assert_eq!(firm, 40, "firm ground: every move arrives");
    assert!(sand < 30 && sand > 0, "sand: {sand} of 40 episodes reach the goal in four moves");
}

#[test]
fn an_ascii_map_becomes_rocks_that_rasterise_back_to_it() {
    for name in ["paper-10x10", "paper-20x20", "paper-20x30"] {
        let t = Terrain::bundled(name).unwrap();
        let f = t.field().into_owned();
        assert_eq!(f.rocks.len(), (0..t.grid.len()).filter(|&i| t.grid.is_blocked(t.grid.cell(i))).count());
        assert_eq!(rasterise(&f, &RasterConfig::default()), t.grid, "{name}");
        let back = Terrain::from_field(f, &RasterConfig::default()).unwrap();
        assert_eq!((back.grid, back.start), (t.grid, t.start));
    }
}

#[test]
fn bad_physics_input_is_refused_clearly() {
    let mut f = field(Cell::new(0, 0));
    f.rocks.push(Rock { vertices: rect(0.5, 0.5, 2.0, 2.0), height: 1.0 });
    let err = Terrain::from_field(f, &RasterConfig::default()).unwrap_err().to_string();
    assert!(err.contains("start.position") && err.contains("inside rocks[0]"), "{err}");

    let mut cfg = PhysicsConfig::default();
    cfg.rover.length = 3.4;
    let t = Terrain::bundled("paper-10x10").unwrap();
    let err = PhysicsEnv::new(t.clone(), &cfg, 0).err().expect("refused").to_string();
    assert!(err.contains("larger than a cell"), "{err}");
    cfg = PhysicsConfig::default();
    cfg.substeps = 0;
    assert!(PhysicsEnv::new(t, &cfg, 0).err().unwrap().to_string().contains("physics.substeps"));
}

#[test]
fn a_policy_trained_on_the_grid_keeps_its_success_in_physics() {
    let cfg = TrainConfig {
        algo: Algo::DqnHer,
        episodes: 10_000,
        seed: 1,
        eval_every: 0,
        dqn: marsnav::agent::DqnConfig { hidden: vec![256, 64], ..Default::default() },
        ..TrainConfig::default()
    };
    let terrain = Terrain::bundled("paper-10x10").unwrap();
    let mut grid = GridEnv::new(terrain.clone(), cfg.seed).unwrap();
    let run = train(&mut grid, &cfg, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let mut physics = PhysicsEnv::new(terrain, &PhysicsConfig::default(), cfg.seed).unwrap();
    let mut policy = run.policy(physics.task().terrain.grid.len());
    let p = marsnav::train::evaluate(&mut physics, policy.as_mut(), None).unwrap().stats;
    let g = run.final_eval.stats;
    assert!(g.success_rate >= 0.9, "grid success {:.3}", g.success_rate);
    assert!(
        (p.success_rate - g.success_rate).abs() <= 0.05,
        "grid {:.3}, physics {:.3}",
        g.success_rate,
        p.success_rate
    );
}
