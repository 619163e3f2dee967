"""PyTorch reference for the training step of `cargo bench -p trainer-cli --bench train_step`
(training_step): the same network (59 → 256 → 256 with BatchNorm + ReLU, dueling heads 1 + 35),
minibatch 256 sampled from a replay memory, double-DQN targets (online and target networks, no
grad, eval mode), MSE, Adam lr 3e-4 with L2 1e-4. Run: pip install torch; python3
tests/tools/pytorch_step.py [threads]"""
import sys
import time

import torch

threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
torch.set_num_threads(threads)
torch.manual_seed(0)
OBS, ACT, B, N = 59, 35, 256, 100_000


class Net(torch.nn.Module):
    def __init__(self):
        super().__init__()
        self.body = torch.nn.Sequential(
            torch.nn.Linear(OBS, 256), torch.nn.BatchNorm1d(256), torch.nn.ReLU(),
            torch.nn.Linear(256, 256), torch.nn.BatchNorm1d(256), torch.nn.ReLU())
        self.v = torch.nn.Linear(256, 1)
        self.a = torch.nn.Linear(256, ACT)

    def forward(self, x):
        h = self.body(x)
        a = self.a(h)
        return self.v(h) + a - a.mean(dim=1, keepdim=True)


online, target = Net(), Net()
target.load_state_dict(online.state_dict())
opt = torch.optim.Adam(online.parameters(), lr=3e-4, weight_decay=1e-4, foreach=True)
s = torch.randn(N, OBS)
s2 = torch.randn(N, OBS)
a = torch.randint(0, ACT, (N,))
r = torch.randn(N)
done = torch.zeros(N)


def step():
    idx = torch.randint(0, N, (B,))
    sb, s2b, ab, rb, db = s.index_select(0, idx), s2.index_select(0, idx), a.index_select(0, idx), r.index_select(0, idx), done.index_select(0, idx)
    with torch.no_grad():
        online.eval()
        best = online(s2b).argmax(dim=1, keepdim=True)
        y = rb + 0.99 * (1 - db) * target(s2b).gather(1, best).squeeze(1)
        online.train()
    q = online(sb).gather(1, ab.unsqueeze(1)).squeeze(1)
    loss = torch.nn.functional.mse_loss(q, y)
    opt.zero_grad(set_to_none=True)
    loss.backward()
    opt.step()


for _ in range(50):
    step()
best = 0.0
for rep in range(5):
    t = time.perf_counter()
    for _ in range(300):
        step()
    rate = 300 / (time.perf_counter() - t)
    best = max(best, rate)
print(f"PyTorch {torch.__version__}, {threads} thread(s): best {best:.0f} training steps/s")
