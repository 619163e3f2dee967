//! The folded network of a policy file run through burn: batched inference for the trainer's
//! double-DQN targets. The browser and the CLI use `uav_core`'s plain forward pass, which
//! measures faster at batch 1 (`cargo bench -p trainer-cli --bench train_step`, the
//! `inference` group), and the test below checks that both give the same Q values.

use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};

use uav_core::qnet::QNet;

/// A [`QNet`] as burn tensors on one device.
#[derive(Clone, Debug)]
pub struct BurnQNet {
    layers: Vec<(Tensor<2>, Tensor<1>)>,
    inputs: usize,
    outputs: usize,
}

impl BurnQNet {
    /// Uploads the network's weights to `device`.
    pub fn new(net: &QNet, device: &Device) -> Self {
        let layers = net
            .layers()
            .iter()
            .map(|l| {
                let w = Tensor::<2>::from_data(
                    TensorData::new(l.weights.clone(), [l.inputs, l.outputs]),
                    device,
                );
                let b =
                    Tensor::<1>::from_data(TensorData::new(l.bias.clone(), [l.outputs]), device);
                (w, b)
            })
            .collect();
        Self {
            layers,
            inputs: net.inputs(),
            outputs: net.outputs(),
        }
    }

    /// Q values `[batch, actions]` of `[batch, inputs]` standardised observations.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut h = x;
        for (k, (w, b)) in self.layers.iter().enumerate() {
            h = h.matmul(w.clone()) + b.clone().unsqueeze::<2>();
            if k != last {
                h = relu(h);
            }
        }
        h
    }

    /// Q values of `batch` observations laid out row-major in `xs`, row-major in the result.
    pub fn forward_batch(&self, xs: &[f32], batch: usize, device: &Device) -> Vec<f32> {
        assert_eq!(xs.len(), batch * self.inputs, "input of the wrong size");
        let x = Tensor::<2>::from_data(TensorData::new(xs.to_vec(), [batch, self.inputs]), device);
        let q = self
            .forward(x)
            .into_data()
            .try_to_vec::<f32>()
            .expect("f32 output");
        debug_assert_eq!(q.len(), batch * self.outputs);
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use uav_core::qnet::{Dense, Scratch};
    use uav_core::rng::{SeedableRng, WorldRng};

    #[test]
    fn burn_and_the_plain_forward_pass_agree() {
        let mut rng = WorldRng::seed_from_u64(3);
        let mut dense = |i: usize, o: usize| Dense {
            inputs: i,
            outputs: o,
            weights: (0..i * o).map(|_| rng.random_range(-0.3f32..0.3)).collect(),
            bias: (0..o).map(|_| rng.random_range(-0.1f32..0.1)).collect(),
        };
        let net = QNet::new(vec![dense(7, 16), dense(16, 16), dense(16, 5)]);
        let xs: Vec<f32> = (0..4 * 7).map(|k| (k as f32 * 0.37).sin()).collect();
        let device = Device::flex();
        let batched = BurnQNet::new(&net, &device).forward_batch(&xs, 4, &device);
        let mut scratch = Scratch::default();
        let mut q = vec![0.0; 5];
        for (row, x) in xs.chunks(7).enumerate() {
            net.forward(x, &mut scratch, &mut q);
            for (a, (p, b)) in q.iter().zip(&batched[row * 5..(row + 1) * 5]).enumerate() {
                assert!(
                    (p - b).abs() < 1e-5,
                    "row {row}, action {a}: plain {p}, burn {b}"
                );
            }
        }
    }
}
