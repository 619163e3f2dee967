//! The paper's network in burn: input → 256 → 256 (Linear + BatchNorm + ReLU each) → dueling
//! heads V (1) and A (|A|), Q = V + A − mean(A); without dueling, one Q head. Weights are
//! initialised from the run's seeded generator (PyTorch's default uniform ±1/√fan_in), so the
//! same seed gives the same network. [`QNetwork::fold`] exports the inference network of
//! `uav-core` with BatchNorm and the dueling heads folded into plain dense layers.
//!
//! The network computes on feature-major activations `[features, batch]`: then BatchNorm's
//! per-feature statistics are reductions along contiguous rows and nothing is copied. (burn
//! 0.22's `BatchNorm` on `[batch, features]` input reshapes it channels-first at every call, in
//! the forward and the backward pass: 15 % of a gradient step.)

use burn::module::{Module, Param, RunningState};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use rand::RngExt;
use uav_core::qnet::{Dense, QNet};
use uav_core::rng::WorldRng;

/// A dense layer on feature-major activations: `y = W x + b` with `W` `[outputs, inputs]`
/// and `x` `[inputs, batch]`.
#[derive(Module, Debug)]
pub struct FeatureLinear {
    /// `[outputs, inputs]`.
    pub weight: Param<Tensor<2>>,
    /// `[outputs]`.
    pub bias: Param<Tensor<1>>,
}

impl FeatureLinear {
    /// PyTorch's default initialisation, U(±1/√inputs), drawn from `rng`.
    pub fn new(inputs: usize, outputs: usize, rng: &mut WorldRng, device: &Device) -> Self {
        let bound = 1.0 / (inputs as f32).sqrt();
        let w: Vec<f32> = (0..inputs * outputs)
            .map(|_| rng.random_range(-bound..bound))
            .collect();
        let b: Vec<f32> = (0..outputs)
            .map(|_| rng.random_range(-bound..bound))
            .collect();
        Self {
            weight: Param::from_tensor(Tensor::from_data(
                TensorData::new(w, [outputs, inputs]),
                device,
            )),
            bias: Param::from_tensor(Tensor::from_data(TensorData::new(b, [outputs]), device)),
        }
    }

    /// `[outputs, batch]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.weight.val().matmul(x) + self.bias.val().unsqueeze_dim::<2>(1)
    }

    /// (inputs, outputs, weights output-major as stored, bias).
    fn raw(&self) -> RawLinear {
        let [outputs, inputs] = self.weight.val().dims();
        (
            inputs,
            outputs,
            values(self.weight.val()),
            values(self.bias.val()),
        )
    }
}

/// Batch normalisation (Ioffe & Szegedy) of feature-major activations `[features, batch]`.
/// Running mean and (unbiased) variance with momentum 0.1 and ε = 1e-5, as in burn and
/// PyTorch.
#[derive(Module, Debug)]
pub struct FeatureBatchNorm {
    /// Scale γ.
    pub gamma: Param<Tensor<1>>,
    /// Shift β.
    pub beta: Param<Tensor<1>>,
    /// Running mean (for inference).
    pub running_mean: RunningState<Tensor<1>>,
    /// Running variance (for inference).
    pub running_var: RunningState<Tensor<1>>,
    /// Weight of the newest batch in the running statistics.
    pub momentum: f64,
    /// Numerical-stability term.
    pub epsilon: f64,
}

impl FeatureBatchNorm {
    /// γ = 1, β = 0, running mean 0 and variance 1.
    pub fn new(features: usize, device: &Device) -> Self {
        Self {
            gamma: Param::from_tensor(Tensor::ones([features], device)),
            beta: Param::from_tensor(Tensor::zeros([features], device)),
            running_mean: RunningState::new(Tensor::zeros([features], device)),
            running_var: RunningState::new(Tensor::ones([features], device)),
            momentum: 0.1,
            epsilon: 1e-5,
        }
    }

    /// Batch statistics on an autodiff device (updating the running ones), running statistics
    /// otherwise.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let gamma = self.gamma.val().unsqueeze_dim::<2>(1);
        let beta = self.beta.val().unsqueeze_dim::<2>(1);
        if x.device().is_autodiff() {
            let [_, n] = x.dims();
            let mean = x.clone().mean_dim(1); // [features, 1]
            let centered = x - mean.clone();
            let var = centered.clone().square().mean_dim(1); // biased, [features, 1]
            let scale = (var.clone() + self.epsilon).sqrt().recip() * gamma;
            let m = self.momentum;
            let unbiased = var
                .detach()
                .squeeze_dim::<1>(1)
                .mul_scalar(n as f64 / (n.max(2) - 1) as f64);
            let running_mean = self.running_mean.value_sync().mul_scalar(1.0 - m)
                + mean.detach().squeeze_dim::<1>(1).mul_scalar(m);
            let running_var =
                self.running_var.value_sync().mul_scalar(1.0 - m) + unbiased.mul_scalar(m);
            self.running_mean.update(running_mean.detach());
            self.running_var.update(running_var.detach());
            centered * scale + beta
        } else {
            let mean = self.running_mean.value().unsqueeze_dim::<2>(1);
            let var = self.running_var.value().unsqueeze_dim::<2>(1);
            (x - mean) * ((var + self.epsilon).sqrt().recip() * gamma) + beta
        }
    }
}

/// The trainable Q network.
#[derive(Module, Debug)]
pub struct QNetwork {
    hidden: Vec<FeatureLinear>,
    norms: Vec<FeatureBatchNorm>,
    value: Option<FeatureLinear>,
    advantage: FeatureLinear,
}

/// Reads a tensor's values.
pub fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().expect("f32 tensor data")
}

impl QNetwork {
    /// A freshly initialised network: `inputs` → `hidden` widths → `actions`.
    pub fn new(
        inputs: usize,
        hidden: &[usize],
        actions: usize,
        dueling: bool,
        rng: &mut WorldRng,
        device: &Device,
    ) -> Self {
        let mut layers = Vec::new();
        let mut norms = Vec::new();
        let mut width = inputs;
        for &h in hidden {
            layers.push(FeatureLinear::new(width, h, rng, device));
            norms.push(FeatureBatchNorm::new(h, device));
            width = h;
        }
        let value = dueling.then(|| FeatureLinear::new(width, 1, rng, device));
        let advantage = FeatureLinear::new(width, actions, rng, device);
        Self {
            hidden: layers,
            norms,
            value,
            advantage,
        }
    }

    /// Q values `[actions, batch]` of standardised observations `[inputs, batch]` (see
    /// [`QNetwork::input`]). BatchNorm uses batch statistics on an autodiff device and running
    /// statistics otherwise.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut h = x;
        for (l, n) in self.hidden.iter().zip(&self.norms) {
            h = relu(n.forward(l.forward(h)));
        }
        let a = self.advantage.forward(h.clone());
        match &self.value {
            // Q = V + A − mean(A), broadcasting [1, batch] over the actions.
            Some(v) => v.forward(h) + a.clone() - a.mean_dim(0),
            None => a,
        }
    }

    /// Number of actions (outputs).
    pub fn actions(&self) -> usize {
        self.advantage.weight.val().dims()[0]
    }

    /// Row-major observations `[batch × inputs]` as the feature-major input `[inputs, batch]`.
    pub fn input(states: &[f32], batch: usize, device: &Device) -> Tensor<2> {
        let inputs = states.len() / batch;
        let mut t = vec![0.0f32; states.len()];
        for (b, row) in states.chunks_exact(inputs).enumerate() {
            for (i, &x) in row.iter().enumerate() {
                t[i * batch + b] = x;
            }
        }
        Tensor::from_data(TensorData::new(t, [inputs, batch]), device)
    }

    /// Folds BatchNorm's pending running-statistics updates into its values. burn 0.22's
    /// `RunningState` keeps the newest update in a per-thread map until it is synced, and
    /// neither reading the value nor saving the module syncs it: without this a saved or folded
    /// network would carry the statistics of one update earlier. Call it on the thread that ran
    /// the forward passes (the learner's).
    pub fn sync_running_stats(&self) {
        for n in &self.norms {
            let _ = n.running_mean.value_sync();
            let _ = n.running_var.value_sync();
        }
    }

    /// Every parameter and running statistic, named, in a fixed order (for tests).
    #[cfg(test)]
    pub fn named_values(&self) -> Vec<(String, Vec<f32>)> {
        let mut out = Vec::new();
        for (k, (l, n)) in self.hidden.iter().zip(&self.norms).enumerate() {
            out.push((format!("hidden{k}.weight"), values(l.weight.val())));
            out.push((format!("hidden{k}.bias"), values(l.bias.val())));
            out.push((format!("norm{k}.gamma"), values(n.gamma.val())));
            out.push((format!("norm{k}.beta"), values(n.beta.val())));
            out.push((format!("norm{k}.mean"), values(n.running_mean.value())));
            out.push((format!("norm{k}.var"), values(n.running_var.value())));
        }
        out
    }

    /// The inference network: BatchNorm (running statistics) folded into each hidden layer,
    /// the dueling heads folded into one output layer.
    pub fn fold(&self) -> QNet {
        self.raw().fold()
    }

    /// The parameter values the fold needs, read out of burn (cheap: a copy of each tensor).
    /// The learner thread reads them; the fold itself can run elsewhere.
    pub fn raw(&self) -> RawNet {
        self.sync_running_stats();
        let head = |l: &FeatureLinear| l.raw();
        RawNet {
            hidden: self
                .hidden
                .iter()
                .zip(&self.norms)
                .map(|(l, n)| RawHidden {
                    linear: head(l),
                    gamma: values(n.gamma.val()),
                    beta: values(n.beta.val()),
                    mean: values(n.running_mean.value()),
                    var: values(n.running_var.value()),
                    epsilon: n.epsilon as f32,
                })
                .collect(),
            value: self.value.as_ref().map(head),
            advantage: head(&self.advantage),
        }
    }
}

/// A linear layer's values: (inputs, outputs, weights `[outputs × inputs]`, bias).
pub type RawLinear = (usize, usize, Vec<f32>, Vec<f32>);

/// Output-major `[outputs × inputs]` weights as the input-major layout of `Dense`.
fn input_major(inputs: usize, outputs: usize, w: &[f32]) -> Vec<f32> {
    let mut t = vec![0.0f32; inputs * outputs];
    for (o, row) in w.chunks_exact(inputs).enumerate() {
        for (i, &x) in row.iter().enumerate() {
            t[i * outputs + o] = x;
        }
    }
    t
}

/// A hidden layer's values: the linear layer and its BatchNorm.
#[derive(Clone, Debug, PartialEq)]
pub struct RawHidden {
    /// The linear layer.
    pub linear: RawLinear,
    /// BatchNorm γ.
    pub gamma: Vec<f32>,
    /// BatchNorm β.
    pub beta: Vec<f32>,
    /// Running mean.
    pub mean: Vec<f32>,
    /// Running variance.
    pub var: Vec<f32>,
    /// BatchNorm ε.
    pub epsilon: f32,
}

/// Every value of a [`QNetwork`] that inference needs.
#[derive(Clone, Debug, PartialEq)]
pub struct RawNet {
    /// Hidden layers.
    pub hidden: Vec<RawHidden>,
    /// The dueling value head, if any.
    pub value: Option<RawLinear>,
    /// The advantage head (the Q head without dueling).
    pub advantage: RawLinear,
}

impl RawNet {
    /// Folds BatchNorm into the hidden layers and the dueling heads into one output layer.
    pub fn fold(&self) -> QNet {
        let mut layers = Vec::with_capacity(self.hidden.len() + 1);
        for h in &self.hidden {
            let (inputs, outputs, w, b) = &h.linear;
            // y = γ (Wx + b − μ) / √(σ² + ε) + β = (γ/s) W x + (γ/s)(b − μ) + β.
            let scale: Vec<f32> = h
                .gamma
                .iter()
                .zip(&h.var)
                .map(|(g, v)| g / (v + h.epsilon).sqrt())
                .collect();
            let mut weights = input_major(*inputs, *outputs, w);
            for row in weights.chunks_exact_mut(*outputs) {
                for (x, s) in row.iter_mut().zip(&scale) {
                    *x *= s;
                }
            }
            let bias = (0..*outputs)
                .map(|o| (b[o] - h.mean[o]) * scale[o] + h.beta[o])
                .collect();
            layers.push(Dense {
                inputs: *inputs,
                outputs: *outputs,
                weights,
                bias,
            });
        }
        let (width, actions, wa, ba) = &self.advantage;
        let (weights, bias) = match &self.value {
            Some((_, _, wv, bv)) => {
                // Q_o = V + A_o − mean A: per input row, w_v + w_a[o] − mean_o' w_a[o'].
                let mut weights = input_major(*width, *actions, wa);
                for (row, v) in weights.chunks_exact_mut(*actions).zip(wv) {
                    let shift = v - row.iter().sum::<f32>() / *actions as f32;
                    row.iter_mut().for_each(|x| *x += shift);
                }
                let shift = bv[0] - ba.iter().sum::<f32>() / *actions as f32;
                (weights, ba.iter().map(|b| b + shift).collect())
            }
            None => (input_major(*width, *actions, wa), ba.clone()),
        };
        layers.push(Dense {
            inputs: *width,
            outputs: *actions,
            weights,
            bias,
        });
        QNet::new(layers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uav_core::rng::SeedableRng;

    fn batch(rng: &mut WorldRng, n: usize, d: usize) -> Vec<f32> {
        (0..n * d).map(|_| rng.random_range(-2.0f32..2.0)).collect()
    }

    #[test]
    fn the_same_seed_gives_the_same_network() {
        let device = Device::flex();
        let a = QNetwork::new(
            5,
            &[8, 8],
            3,
            true,
            &mut WorldRng::seed_from_u64(1),
            &device,
        )
        .fold();
        let b = QNetwork::new(
            5,
            &[8, 8],
            3,
            true,
            &mut WorldRng::seed_from_u64(1),
            &device,
        )
        .fold();
        let c = QNetwork::new(
            5,
            &[8, 8],
            3,
            true,
            &mut WorldRng::seed_from_u64(2),
            &device,
        )
        .fold();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn folding_matches_burns_inference_forward() {
        // Train-mode steps move the running statistics away from 0/1 first, so the fold is
        // tested on non-trivial BatchNorm state.
        for dueling in [true, false] {
            let device = Device::flex();
            let mut rng = WorldRng::seed_from_u64(3);
            let train_device = device.clone().autodiff();
            let trained = QNetwork::new(6, &[16, 16], 4, dueling, &mut rng, &train_device);
            for _ in 0..5 {
                let _ =
                    trained.forward(QNetwork::input(&batch(&mut rng, 32, 6), 32, &train_device));
            }
            // The validation snapshot: plain device, BatchNorm on running statistics.
            let net = trained.valid();
            let folded = net.fold();
            let xs = batch(&mut rng, 10, 6);
            let burn_q = values(net.forward(QNetwork::input(&xs, 10, &device))); // [4, 10]
            let mut scratch = uav_core::qnet::Scratch::default();
            let mut q = [0.0f32; 4];
            for i in 0..10 {
                folded.forward(&xs[i * 6..(i + 1) * 6], &mut scratch, &mut q);
                for o in 0..4 {
                    let (a, b) = (q[o], burn_q[o * 10 + i]);
                    assert!(
                        (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                        "dueling {dueling}: sample {i} action {o}: folded {a} burn {b}"
                    );
                }
            }
        }
    }
}
