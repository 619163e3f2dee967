//! The same folded network run through burn (feature `burn`): batched inference for the
//! trainer's double-DQN targets and a cross-check of [`QNet::forward`]. Compiles for wasm32
//! with the flex backend; the browser serves the plain forward pass, which measures faster
//! at batch 1 (see `cargo bench -p uav-core --features burn --bench qnet`).

use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};

use super::QNet;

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
