use std::sync::atomic::AtomicBool;
use marsnav::config::TrainConfig;
use marsnav::env::GridEnv;
use marsnav::terrain::Terrain;
use marsnav::train::*;
struct StopAt<'a>(u64, &'a AtomicBool);
impl TrainObserver for StopAt<'_> {
    fn on_episode(&mut self, p: &Progress) { if p.episode == self.0 { self.1.store(true, std::sync::atomic::Ordering::SeqCst); } }
}
struct Grab(Option<TrainState>);
impl TrainObserver for Grab { fn on_state(&mut self, s: &TrainState) -> marsnav::Result<()> { self.0 = Some(s.clone()); Ok(()) } }
fn main() {
    let mut c = TrainConfig { episodes: 400, eval_every: 0, seed: 9, ..TrainConfig::default() };
    (c.dqn.hidden, c.high.hidden) = (vec![32, 16], vec![32, 32]);
    for s in std::env::args().skip(1) { c.set(&s).unwrap(); }
    let t = Terrain::bundled("paper-10x10").unwrap();
    let mut env = GridEnv::new(t.clone(), 9).unwrap();
    let straight = train(&mut env, &c, &mut Quiet, &AtomicBool::new(false)).unwrap();
    let mut env2 = GridEnv::new(t.clone(), 9).unwrap();
    let again = train(&mut env2, &c, &mut Quiet, &AtomicBool::new(false)).unwrap();
    println!("two straight runs: steps {} vs {}", straight.env_steps, again.env_steps);
    let stop = AtomicBool::new(false);
    let mut env = GridEnv::new(t.clone(), 9).unwrap();
    struct Both<'a>(StopAt<'a>, Grab);
    impl TrainObserver for Both<'_> {
        fn on_episode(&mut self, p: &Progress) { self.0.on_episode(p) }
        fn on_state(&mut self, s: &TrainState) -> marsnav::Result<()> { self.1.on_state(s) }
    }
    let mut obs = Both(StopAt(200, &stop), Grab(None));
    let _ = train(&mut env, &c, &mut obs, &stop).unwrap();
    let state = obs.1.0.unwrap();
    let mut c2 = c.clone(); c2.eval_every = 200;
    let g = Grab(None);
    let mut env3 = GridEnv::new(t.clone(), 9).unwrap();
    struct First(Grab);
    impl TrainObserver for First { fn on_state(&mut self, s: &TrainState) -> marsnav::Result<()> { if self.0.0.is_none() { self.0.0 = Some(s.clone()); } Ok(()) } }
    let mut f = First(g);
    let _ = train(&mut env3, &c2, &mut f, &AtomicBool::new(false)).unwrap();
    let a = f.0.0.unwrap();
    println!("agents eq {} env eq {} buffer eq {} opt eq {} paths eq {} dec {:?} vs {:?} rng eq {} steps {} vs {}", a.agents == state.agents, a.env_random == state.env_random, a.run.buffer == state.run.buffer, a.run.option_buffers == state.run.option_buffers, a.run.paths == state.run.paths, a.run.decisions, state.run.decisions, a.run.rng == state.run.rng, a.run.env_steps, state.run.env_steps);
    let bytes = postcard::to_allocvec(&state).unwrap();
    let back: TrainState = postcard::from_bytes(&bytes).unwrap();
    println!("round trip equal: {}", back == state);
    let mut env = GridEnv::new(t, 9).unwrap();
    let resumed = train_from(&mut env, &c, Some(back), &mut Quiet, &AtomicBool::new(false)).unwrap();
    println!("same: {} steps {} vs {}", resumed.net == straight.net, resumed.env_steps, straight.env_steps);
    for (a, b) in resumed.windows.iter().zip(&straight.windows) { if a != b { println!("first diff at window {}", a.episode); break; } }
}
