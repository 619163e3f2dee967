//! The training step and inference. Run with `cargo bench -p trainer-cli --bench train_step`.
//!
//! - `learner_step/<backend>`: the gradient step alone (forward, loss, backward, Adam) on a
//!   minibatch of 256, the paper's network (59 → 256 → 256 → dueling heads, BatchNorm).
//! - `targets/<backend>`: the double-DQN targets of a minibatch: online and target network
//!   forwards on 256 next states (what the actor thread does per step).
//! - `sample_256`: drawing a minibatch from a full replay memory.
//! - `training_step/<backend>`: sample + targets + gradient step, one after the other on one
//!   thread (the trainer overlaps targets and gradient steps on two threads).
//! - `inference/*`: the folded network at batch 1 and 64: the plain forward of uav-core and
//!   burn's flex and ndarray backends.

use divan::{Bencher, black_box};
use rand::RngExt;
/// The binary's allocator (mimalloc: burn's activation-sized buffers, see `main.rs`).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use trainer_cli::train::Backend;
use trainer_cli::train::TrainConfig;
use trainer_cli::train::burn_qnet::BurnQNet;
use trainer_cli::train::learner::{Learner, LearnerConfig};
use trainer_cli::train::net::QNetwork;
use trainer_cli::train::replay::{Batch, Replay};
use uav_core::config::Setting;
use uav_core::qnet::{Algo, QNet, Scratch, argmax};
use uav_core::rng::{SeedableRng, WorldRng};

const OBS: usize = 59;
const ACTIONS: usize = 35;
const BATCH: usize = 256;

fn main() {
    // Kernels run inline on one thread, as in training (see `train::on_own_pool`).
    trainer_cli::train::on_own_pool(divan::main);
}

fn filled_replay() -> Replay {
    let mut rng = WorldRng::seed_from_u64(1);
    let mut r = Replay::new(100_000, OBS);
    let mut s = vec![0.0f32; OBS];
    let mut s2 = vec![0.0f32; OBS];
    for _ in 0..100_000 {
        s.iter_mut().for_each(|x| *x = rng.random_range(-2.0..2.0));
        s2.iter_mut().for_each(|x| *x = rng.random_range(-2.0..2.0));
        r.push(
            &s,
            rng.random_range(0..ACTIONS),
            rng.random_range(-1.0..1.0),
            &s2,
            false,
            false,
            0.99,
            u64::MAX,
        );
    }
    r
}

fn learner(backend: Backend) -> Learner {
    let device = backend.device().autodiff();
    let net = QNetwork::new(
        OBS,
        &[256, 256],
        ACTIONS,
        true,
        &mut WorldRng::seed_from_u64(2),
        &device,
    );
    Learner::new(
        net,
        &device,
        LearnerConfig {
            // The paper's training: no demonstrations, so no large-margin loss.
            expert_weight: 0.0,
            ..LearnerConfig::of(&TrainConfig::new("bench", Algo::D3qn, Setting::S1))
        },
    )
}

fn targets(online: &QNet, target: &QNet, batch: &Batch, device: &burn::tensor::Device) -> Vec<f32> {
    let qt = BurnQNet::new(target, device).forward_batch(&batch.next_states, BATCH, device);
    let qo = BurnQNet::new(online, device).forward_batch(&batch.next_states, BATCH, device);
    (0..BATCH)
        .map(|i| {
            batch.rewards[i] + 0.99 * qt[i * ACTIONS + argmax(&qo[i * ACTIONS..(i + 1) * ACTIONS])]
        })
        .collect()
}

/// The backends this build has (ndarray with the `ndarray` feature:
/// `cargo bench -p trainer-cli --bench train_step --features ndarray`).
#[cfg(feature = "ndarray")]
const BACKENDS: &[Backend] = &[Backend::Flex, Backend::Ndarray];
#[cfg(not(feature = "ndarray"))]
const BACKENDS: &[Backend] = &[Backend::Flex];

#[divan::bench(args = BACKENDS)]
fn learner_step(bencher: Bencher, backend: Backend) {
    let replay = filled_replay();
    let mut l = learner(backend);
    let mut batch = Batch::default();
    let mut rng = WorldRng::seed_from_u64(3);
    replay.sample(BATCH, &mut rng, &mut batch);
    let y: Vec<f32> = batch.rewards.clone();
    bencher.bench_local(|| black_box(l.step(&batch.states, &batch.actions, &y)));
}

#[divan::bench(args = BACKENDS)]
fn targets_256(bencher: Bencher, backend: Backend) {
    let replay = filled_replay();
    let net = learner(backend).folded();
    let device = backend.device();
    let mut batch = Batch::default();
    replay.sample(BATCH, &mut WorldRng::seed_from_u64(3), &mut batch);
    bencher.bench_local(|| black_box(targets(&net, &net, &batch, &device)));
}

#[divan::bench]
fn sample_256(bencher: Bencher) {
    let replay = filled_replay();
    let mut batch = Batch::default();
    let mut rng = WorldRng::seed_from_u64(3);
    bencher.bench_local(|| {
        replay.sample(BATCH, &mut rng, &mut batch);
        black_box(&batch);
    });
}

#[divan::bench(args = BACKENDS)]
fn training_step(bencher: Bencher, backend: Backend) {
    let replay = filled_replay();
    let mut l = learner(backend);
    let device = backend.device();
    let mut batch = Batch::default();
    let mut rng = WorldRng::seed_from_u64(3);
    let net = l.folded();
    bencher.bench_local(|| {
        replay.sample(BATCH, &mut rng, &mut batch);
        let y = targets(&net, &net, &batch, &device);
        black_box(l.step(&batch.states, &batch.actions, &y))
    });
}

mod inference {
    use super::*;

    fn net() -> QNet {
        learner(Backend::Flex).folded()
    }

    fn inputs(n: usize) -> Vec<f32> {
        let mut rng = WorldRng::seed_from_u64(4);
        (0..n * OBS).map(|_| rng.random_range(-2.0..2.0)).collect()
    }

    #[divan::bench(args = [1, 64])]
    fn plain(bencher: Bencher, n: usize) {
        let net = net();
        let xs = inputs(n);
        let mut scratch = Scratch::default();
        let mut q = vec![0.0f32; ACTIONS];
        bencher.bench_local(|| {
            for i in 0..n {
                net.forward(&xs[i * OBS..(i + 1) * OBS], &mut scratch, &mut q);
            }
            black_box(&q);
        });
    }

    #[divan::bench(args = [1, 64])]
    fn burn_flex(bencher: Bencher, n: usize) {
        let device = Backend::Flex.device();
        let net = BurnQNet::new(&net(), &device);
        let xs = inputs(n);
        bencher.bench_local(|| black_box(net.forward_batch(&xs, n, &device)));
    }

    #[cfg(feature = "ndarray")]
    #[divan::bench(args = [1, 64])]
    fn burn_ndarray(bencher: Bencher, n: usize) {
        let device = Backend::Ndarray.device();
        let net = BurnQNet::new(&net(), &device);
        let xs = inputs(n);
        bencher.bench_local(|| black_box(net.forward_batch(&xs, n, &device)));
    }
}

/// Exporting the learner's network for the actor (BatchNorm and dueling heads folded).
#[divan::bench(args = [Backend::Flex])]
fn fold(bencher: Bencher, backend: Backend) {
    let l = learner(backend);
    bencher.bench_local(|| black_box(l.folded()));
}

/// Two learners stepping on two threads at once (checks that burn does not serialize them).
#[divan::bench(args = [1, 2])]
fn parallel_learners(bencher: Bencher, threads: usize) {
    let replay = filled_replay();
    let mut batch = Batch::default();
    replay.sample(BATCH, &mut WorldRng::seed_from_u64(3), &mut batch);
    let batch = std::sync::Arc::new(batch);
    bencher.bench_local(|| {
        std::thread::scope(|s| {
            for _ in 0..threads {
                let b = batch.clone();
                s.spawn(move || {
                    let mut l = learner(Backend::Flex);
                    for _ in 0..10 {
                        black_box(l.step(&b.states, &b.actions, &b.rewards));
                    }
                });
            }
        });
    });
}
