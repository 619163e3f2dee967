//! Prints a policy's Q values along a greedy episode: `cargo run --release -p trainer-cli
//! --example inspect_q -- POLICY.json SCENARIO.json` (a debugging aid for training).

use uav_core::qnet::{PolicyFile, QPolicy, argmax};
use uav_core::scenario::Scenario;
use uav_core::world::World;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = PolicyFile::from_json(&std::fs::read_to_string(&args[1]).unwrap()).unwrap();
    let scenario = Scenario::from_json(&std::fs::read_to_string(&args[2]).unwrap()).unwrap();
    let mut policy = QPolicy::from_file(&file).unwrap();
    let mut world = World::new(policy.env(), &scenario).unwrap();
    let mut ret = 0.0;
    let mut rewards = Vec::new();
    let mut qs = Vec::new();
    while !world.is_done() {
        let q = policy.evaluate(&world).to_vec();
        let a = argmax(&q);
        let out = world.step(a);
        ret += out.reward;
        rewards.push(out.reward);
        qs.push((
            world.time_s(),
            q[a],
            q.iter().cloned().fold(f32::INFINITY, f32::min),
            a,
            (world.uav().destination - world.uav().position).length(),
        ));
    }
    // Discounted return-to-go with γ = 0.99 against the greedy Q.
    let mut g = 0.0;
    let mut togo = vec![0.0; rewards.len()];
    for i in (0..rewards.len()).rev() {
        g = rewards[i] + 0.99 * g;
        togo[i] = g;
    }
    for (i, (t, qa, qmin, a, d)) in qs.iter().enumerate().step_by(4) {
        println!(
            "t {t:5.0}  Q(a*) {qa:8.2}  min Q {qmin:8.2}  return-to-go {:8.2}  a {a:2}  dist {d:5.1}",
            togo[i]
        );
    }
    println!("return {ret:.2}, status {:?}", world.status());
}
