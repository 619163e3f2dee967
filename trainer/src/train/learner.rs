//! One gradient step of Algorithm 1 (lines 22-25) in burn: forward the minibatch on the
//! autodiff device, take Q(s, a), regress onto the targets y, backward, Adam with L2.

use burn::module::Module;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Int, Tensor, TensorData};
use uav_core::qnet::QNet;

use super::config::{Loss, TrainConfig};
use super::net::{QNetwork, RawNet, values};

/// The mean of `loss` over the differences `diff` between predictions and targets.
fn mean_loss(diff: Tensor<2>, loss: Loss) -> Tensor<1> {
    match loss {
        Loss::Mse => diff.powi_scalar(2).mean(),
        Loss::Huber => {
            // 0.5 d² for |d| ≤ 1, |d| − 0.5 beyond.
            let abs = diff.abs();
            let quadratic = abs.clone().clamp_max(1.0);
            let linear = abs - quadratic.clone();
            (quadratic.powi_scalar(2).mul_scalar(0.5) + linear).mean()
        }
    }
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
    /// DQfD's large-margin loss on demonstrations: the margin l(a_E, a) for a ≠ a_E and its
    /// weight λ_E (0 turns it off).
    pub expert_margin: f32,
    /// λ_E.
    pub expert_weight: f32,
}

impl LearnerConfig {
    /// The optimiser settings of a training run.
    pub fn of(cfg: &TrainConfig) -> Self {
        Self {
            lr: cfg.lr,
            l2: cfg.l2,
            adam_epsilon: cfg.adam_epsilon,
            loss: cfg.loss,
            expert_margin: cfg.demonstrations.margin,
            expert_weight: cfg.demonstrations.weight,
        }
    }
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
            .with_weight_decay(if cfg.l2 > 0.0 {
                Some(WeightDecayConfig::new(cfg.l2 as f32))
            } else {
                None
            })
            .init();
        Self {
            model: Some(model),
            optim,
            device,
            cfg,
            steps: 0,
        }
    }

    /// Gradient steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// One step on `states` `[batch × inputs]`, `actions`, `targets`; returns the loss.
    pub fn step(&mut self, states: &[f32], actions: &[u32], targets: &[f32]) -> f32 {
        self.step_with_experts(states, actions, targets, &[])
    }

    /// One step where the rows with `expert[i] = 1` are demonstrations: besides the TD loss
    /// they get DQfD's large-margin loss, max_a [Q(s, a) + l(a_E, a)] − Q(s, a_E), averaged
    /// over the demonstrations and weighted by λ_E. An empty `expert` means none.
    pub fn step_with_experts(
        &mut self,
        states: &[f32],
        actions: &[u32],
        targets: &[f32],
        expert: &[f32],
    ) -> f32 {
        let n = actions.len();
        let inputs = states.len() / n;
        debug_assert_eq!(states.len(), n * inputs);
        let x = QNetwork::input(states, n, &self.device); // [inputs, n]
        let a = Tensor::<2, Int>::from_data(
            TensorData::new(
                actions.iter().map(|&a| a as i64).collect::<Vec<_>>(),
                [1, n],
            ),
            &self.device,
        );
        let y = Tensor::<2>::from_data(TensorData::new(targets.to_vec(), [1, n]), &self.device);
        let model = self.model.take().expect("the model is present");
        let q = model.forward(x); // [actions, n]
        let q_sa = q.clone().gather(0, a); // [1, n]
        let loss = mean_loss(q_sa.clone() - y, self.cfg.loss);
        let demos = expert.iter().filter(|&&e| e > 0.0).count();
        let loss = if demos > 0 && self.cfg.expert_weight > 0.0 {
            // margins[a, i] = l for a ≠ a_E(i), 0 for a = a_E(i).
            let n_actions = q.dims()[0];
            let mut margins = vec![self.cfg.expert_margin; n_actions * n];
            for (i, &a) in actions.iter().enumerate() {
                margins[a as usize * n + i] = 0.0;
            }
            let margins =
                Tensor::<2>::from_data(TensorData::new(margins, [n_actions, n]), &self.device);
            let mask =
                Tensor::<2>::from_data(TensorData::new(expert.to_vec(), [1, n]), &self.device);
            let worst = (q + margins).max_dim(0); // [1, n]
            let large_margin = ((worst - q_sa) * mask).sum().div_scalar(demos as f32);
            loss + large_margin.mul_scalar(self.cfg.expert_weight)
        } else {
            loss
        };
        let loss_value = values(loss.clone())[0];
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        self.model = Some(self.optim.step(self.cfg.lr, model, grads));
        self.steps += 1;
        loss_value
    }

    /// One step of regression onto every action's value: `states` `[batch × inputs]`,
    /// `targets` `[batch × actions]` (row-major, a teacher's Q values), loss the mean over
    /// rows and actions of the squared difference d (policy distillation's Q regression),
    /// plus `advantage_weight` times the mean squared difference of the values centred per
    /// row (d − mean_a d: how the actions rank, which a loss dominated by the values' level
    /// learns last). Returns the loss.
    pub fn step_regress(&mut self, states: &[f32], targets: &[f32], advantage_weight: f32) -> f32 {
        let model = self.model.take().expect("the model is present");
        let n_actions = model.actions();
        let n = targets.len() / n_actions;
        debug_assert_eq!(targets.len(), n * n_actions);
        let x = QNetwork::input(states, n, &self.device); // [inputs, n]
        let y = QNetwork::input(targets, n, &self.device); // [actions, n]
        let q = model.forward(x);
        let diff = q - y;
        let centred = diff.clone() - diff.clone().mean_dim(0);
        let ranking = centred.powi_scalar(2).mean().mul_scalar(advantage_weight);
        let loss = ranking + mean_loss(diff, self.cfg.loss);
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
    pub fn save(
        &self,
        model_path: &std::path::Path,
        optim_path: &std::path::Path,
    ) -> anyhow::Result<()> {
        self.model().sync_running_stats();
        self.model().clone().save_file(model_path).map_err(|e| {
            anyhow::anyhow!("cannot save the network to {}: {e:?}", model_path.display())
        })?;
        self.optim.save(optim_path).map_err(|e| {
            anyhow::anyhow!(
                "cannot save the optimiser to {}: {e:?}",
                optim_path.display()
            )
        })?;
        Ok(())
    }

    /// Loads the network and the optimiser state saved by [`Learner::save`] after `steps`
    /// gradient steps.
    pub fn load(
        &mut self,
        model_path: &std::path::Path,
        optim_path: &std::path::Path,
        steps: u64,
    ) -> anyhow::Result<()> {
        self.steps = steps;
        let model = self.model.take().expect("the model is present");
        self.model = Some(model.try_load_file(model_path).map_err(|e| {
            anyhow::anyhow!(
                "{} is truncated or corrupt ({}): the checkpoint cannot be resumed",
                model_path.display(),
                uav_core::clip::clip(&format!("{e:?}"))
            )
        })?);
        let optim = std::mem::replace(&mut self.optim, AdamConfig::new().init());
        self.optim = optim.load(optim_path).map_err(|e| {
            anyhow::anyhow!(
                "{} is truncated or corrupt ({}): the checkpoint cannot be resumed",
                optim_path.display(),
                uav_core::clip::clip(&format!("{e:?}"))
            )
        })?;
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
        let net = QNetwork::new(
            6,
            &[16, 16],
            4,
            true,
            &mut WorldRng::seed_from_u64(seed),
            &device,
        );
        Learner::new(
            net,
            &device,
            LearnerConfig {
                lr: 1e-3,
                l2: 1e-4,
                adam_epsilon: 1e-8,
                loss: Loss::Mse,
                expert_margin: 0.8,
                expert_weight: 1.0,
            },
        )
    }

    #[test]
    fn the_large_margin_loss_makes_the_demonstrated_action_the_greedy_one() {
        // Targets equal for every action: only the margin loss prefers one. After training on
        // demonstrations of action 2 in every state, the network's argmax is 2.
        let mut rng = WorldRng::seed_from_u64(4);
        let mut l = learner(2);
        let s: Vec<f32> = (0..32 * 6)
            .map(|_| rng.random_range(-1.0f32..1.0))
            .collect();
        let a = vec![2u32; 32];
        let y = vec![0.0f32; 32];
        let no_margin = l.step(&s, &a, &y);
        assert!(no_margin.is_finite());
        for _ in 0..300 {
            l.step_with_experts(&s, &a, &y, &[1.0; 32]);
        }
        let net = l.folded();
        let mut scratch = uav_core::qnet::Scratch::default();
        let mut q = vec![0.0; 4];
        for row in s.chunks(6) {
            net.forward(row, &mut scratch, &mut q);
            assert_eq!(uav_core::qnet::argmax(&q), 2, "{q:?}");
        }
    }

    #[test]
    fn saving_and_loading_continues_the_same_training() {
        let mut rng = WorldRng::seed_from_u64(9);
        let batches: Vec<(Vec<f32>, Vec<u32>, Vec<f32>)> = (0..6)
            .map(|_| {
                let s = (0..32 * 6)
                    .map(|_| rng.random_range(-1.0f32..1.0))
                    .collect();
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
        assert!(
            a.model().named_values() == b.model().named_values(),
            "training diverged after loading"
        );
        assert!(a.folded() == b.folded(), "training diverged after loading");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
