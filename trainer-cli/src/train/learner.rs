//! One gradient step of Algorithm 1 (lines 22-25) in burn: forward the minibatch on the
//! autodiff device, take Q(s, a), regress onto the targets y, backward, Adam with L2.

use burn::module::Module;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Int, Tensor, TensorData};
use uav_core::qnet::QNet;

use super::net::{QNetwork, RawNet, values};

/// The loss between Q(s, a) and y.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Loss {
    /// Mean squared error, as the paper writes it.
    Mse,
    /// Huber (smooth L1, δ = 1).
    Huber,
}

/// Optimiser settings.
#[derive(Clone, Copy, Debug)]
pub struct LearnerConfig {
    /// Adam learning rate.
    pub lr: f64,
    /// L2 regularisation (Adam's coupled weight decay).
    pub l2: f64,
    /// Adam ε.
    pub adam_epsilon: f32,
    /// Loss.
    pub loss: Loss,
}

/// The online network and its optimiser.
pub struct Learner {
    /// Always `Some` between calls; taken while the optimiser consumes it.
    model: Option<QNetwork>,
    optim: ModuleOptimizer,
    device: Device,
    cfg: LearnerConfig,
    steps: u64,
}

impl Learner {
    /// Wraps a network created on the autodiff device `device` (so its parameters track
    /// gradients from the start).
    pub fn new(model: QNetwork, device: &Device, cfg: LearnerConfig) -> Self {
        assert!(device.is_autodiff(), "the learner needs an autodiff device");
        let device = device.clone();
        let optim = AdamConfig::new()
            .with_epsilon(cfg.adam_epsilon)
            .with_weight_decay(if cfg.l2 > 0.0 { Some(WeightDecayConfig::new(cfg.l2 as f32)) } else { None })
            .init();
        Self { model: Some(model), optim, device, cfg, steps: 0 }
    }

    /// Gradient steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One step on `states` `[batch × inputs]`, `actions`, `targets`; returns the loss.
    pub fn step(&mut self, states: &[f32], actions: &[u32], targets: &[f32]) -> f32 {
        let n = actions.len();
        let inputs = states.len() / n;
        debug_assert_eq!(states.len(), n * inputs);
        let x = QNetwork::input(states, n, &self.device); // [inputs, n]
        let a = Tensor::<2, Int>::from_data(TensorData::new(actions.iter().map(|&a| a as i64).collect::<Vec<_>>(), [1, n]), &self.device);
        let y = Tensor::<2>::from_data(TensorData::new(targets.to_vec(), [1, n]), &self.device);
        let model = self.model.take().expect("the model is present");
        let q = model.forward(x); // [actions, n]
        let q_sa = q.gather(0, a); // [1, n]
        let diff = q_sa - y;
        let loss = match self.cfg.loss {
            Loss::Mse => diff.clone().powi_scalar(2).mean(),
            Loss::Huber => {
                // 0.5 d² for |d| ≤ 1, |d| − 0.5 beyond.
                let abs = diff.clone().abs();
                let quadratic = abs.clone().clamp_max(1.0);
                let linear = abs - quadratic.clone();
                (quadratic.powi_scalar(2).mul_scalar(0.5) + linear).mean()
            }
        };
        let loss_value = values(loss.clone())[0];
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        self.model = Some(self.optim.step(self.cfg.lr, model, grads));
        self.steps += 1;
        loss_value
    }

    /// The current network folded for inference.
    pub fn folded(&self) -> QNet {
        self.model().fold()
    }

    /// The current network's raw values (fold them with [`RawNet::fold`]).
    pub fn raw(&self) -> RawNet {
        self.model().raw()
    }

    /// The network (on the autodiff device).
    pub fn model(&self) -> &QNetwork {
        self.model.as_ref().expect("the model is present")
    }

    /// Saves the network and the optimiser state (burnpack files).
    pub fn save(&self, model_path: &std::path::Path, optim_path: &std::path::Path) -> anyhow::Result<()> {
        self.model().sync_running_stats();
        self.model().clone().save_file(model_path).map_err(|e| anyhow::anyhow!("cannot save the network: {e:?}"))?;
        self.optim.save(optim_path).map_err(|e| anyhow::anyhow!("cannot save the optimiser: {e:?}"))?;
        Ok(())
    }

    /// Loads the network and the optimiser state saved by [`Learner::save`] after `steps`
    /// gradient steps.
    pub fn load(&mut self, model_path: &std::path::Path, optim_path: &std::path::Path, steps: u64) -> anyhow::Result<()> {
        self.steps = steps;
        let model = self.model.take().expect("the model is present");
        self.model = Some(model.try_load_file(model_path).map_err(|e| anyhow::anyhow!("cannot load the network: {e:?}"))?);
        let optim = std::mem::replace(&mut self.optim, AdamConfig::new().init());
        self.optim = optim.load(optim_path).map_err(|e| anyhow::anyhow!("cannot load the optimiser: {e:?}"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use uav_core::rng::{SeedableRng, WorldRng};

    fn learner(seed: u64) -> Learner {
        let device = Device::flex().autodiff();
        let net = QNetwork::new(6, &[16, 16], 4, true, &mut WorldRng::seed_from_u64(seed), &device);
        Learner::new(net, &device, LearnerConfig { lr: 1e-3, l2: 1e-4, adam_epsilon: 1e-8, loss: Loss::Mse })
    }

    #[test]
    fn saving_and_loading_continues_the_same_training() {
        let mut rng = WorldRng::seed_from_u64(9);
        let batches: Vec<(Vec<f32>, Vec<u32>, Vec<f32>)> = (0..6)
            .map(|_| {
                let s = (0..32 * 6).map(|_| rng.random_range(-1.0f32..1.0)).collect();
                let a = (0..32).map(|_| rng.random_range(0..4u32)).collect();
                let y = (0..32).map(|_| rng.random_range(-5.0f32..5.0)).collect();
                (s, a, y)
            })
            .collect();
        let mut a = learner(1);
        for (s, act, y) in &batches[..3] {
            a.step(s, act, y);
        }
        let dir = std::env::temp_dir().join(format!("skyharvest-learner-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        a.save(&dir.join("m.bpk"), &dir.join("o.bpk")).unwrap();
        let mut b = learner(1);
        b.load(&dir.join("m.bpk"), &dir.join("o.bpk"), 3).unwrap();
        assert!(a.folded() == b.folded(), "the loaded network differs");

        for (k, (s, act, y)) in batches[3..].iter().enumerate() {
            let (la, lb) = (a.step(s, act, y), b.step(s, act, y));
            assert_eq!(la, lb, "step {k} after loading: loss {la} vs {lb}");
        }
        assert!(a.model().named_values() == b.model().named_values(), "training diverged after loading");
        assert!(a.folded() == b.folded(), "training diverged after loading");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
