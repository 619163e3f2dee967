"""A Python + RVO2 environment step, for comparison with `cargo bench -p uav-core --bench step`
(env_step_j20). Same work per step: ORCA for 20 other UAVs (RVO2 C++ via pyrvo) plus the typical
UAV, radio integrated over 10 sub-steps with TDMA, closest approach to each UAV, reward, and
the 59-float observation, in plain Python (math module). Run: pip install pyrvo==0.4.3;
python3 tests/tools/python_env_step.py [--steps N] [--substeps K]. With --substeps 5 the
other UAVs move by ORCA in five sub-steps a step, as in the calibrated world (the default,
one, is the non-cooperative world's). scripts/bench-eval.sh times it as a whole process
against `trainer-cli eval` flying the same number of steps."""
import argparse
import math
import random
import time

import pyrvo

parser = argparse.ArgumentParser()
parser.add_argument("--steps", type=int, default=3000)
parser.add_argument("--substeps", type=int, default=1)
args = parser.parse_args()

random.seed(1)
J, N = 20, 8
K = args.substeps
sim = pyrvo.RVOSimulator()
sim.set_time_step(1.0 / K)
sim.set_agent_defaults(10.0, 10, 5.0, 5.0, 1.0, 5.0)
goals = []
for _ in range(J):
    sim.add_agent((random.uniform(0, 100), random.uniform(0, 100)))
    goals.append((random.uniform(0, 100), random.uniform(0, 100)))
typ = sim.add_agent((10.0, 10.0))
sim.add_obstacle([(30, 55), (45, 55), (45, 75), (30, 75)])
sim.add_obstacle([(60, 20), (75, 20), (75, 40), (60, 40)])
sim.process_obstacles()
nodes = [(random.uniform(0, 100), random.uniform(0, 100), 2.0) for _ in range(N)]
remaining = [n[2] for n in nodes]
pos, heading, dest = [10.0, 10.0], 0.7, (90.0, 90.0)
P, NS, H, T = 1.2589e-3, 1e-6, 50.0, 10 ** -0.5


def step(action_speed, action_rot):
    global heading
    heading += action_rot
    v = (action_speed * math.cos(heading), action_speed * math.sin(heading))
    before = [(sim.get_agent_position(i).x, sim.get_agent_position(i).y) for i in range(J)]
    for _ in range(K):
        for i in range(J):
            p = sim.get_agent_position(i)
            g = (goals[i][0] - p.x, goals[i][1] - p.y)
            d = math.hypot(*g)
            s = min(3.0, d * K)
            sim.set_agent_pref_velocity(i, (g[0] / d * s, g[1] / d * s) if d > 0 else (0, 0))
        sim.set_agent_velocity(typ, v)
        sim.set_agent_position(typ, (pos[0], pos[1]))
        sim.do_step()
    collected = 0.0
    for k in range(10):
        s = (k + 0.5) / 10
        q = (pos[0] + v[0] * s, pos[1] + v[1] * s)
        best, bi = 1e18, -1
        for i, n in enumerate(nodes):
            if remaining[i] > 0:
                d2 = (n[0] - q[0]) ** 2 + (n[1] - q[1]) ** 2
                if d2 < best:
                    best, bi = d2, i
        if bi >= 0:
            snr = P / NS * H * (best + H * H) ** -1.5
            if snr >= T:
                got = min(remaining[bi], math.log2(1 + snr) * 0.1)
                remaining[bi] -= got
                collected += got
    dmin = 1e18
    for i in range(J):
        a = sim.get_agent_position(i)
        rx, ry = before[i][0] - pos[0], before[i][1] - pos[1]
        wx, wy = (a.x - before[i][0]) - v[0], (a.y - before[i][1]) - v[1]
        w2 = wx * wx + wy * wy
        t = max(0.0, min(1.0, -(rx * wx + ry * wy) / w2)) if w2 > 0 else 0.0
        dmin = min(dmin, math.hypot(rx + t * wx, ry + t * wy) - 2.0)
    pos[0] += v[0]
    pos[1] += v[1]
    reward = collected - (10 if dmin <= 0 else 0) - 0.05
    th = math.atan2(dest[1] - pos[1], dest[0] - pos[0])
    c, sn = math.cos(th), math.sin(th)
    obs = [v[0] * c + v[1] * sn, v[1] * c - v[0] * sn]
    near = sorted((math.hypot(sim.get_agent_position(i).x - pos[0], sim.get_agent_position(i).y - pos[1]), i) for i in range(J))
    for d, i in near[:2]:
        a = sim.get_agent_position(i)
        x, y = (a.x - pos[0]) * c + (a.y - pos[1]) * sn, (a.y - pos[1]) * c - (a.x - pos[0]) * sn
        obs += [x, y, 0, 0, d, math.atan2(y, x), 1.0]
    for i, n in sorted(enumerate(nodes), key=lambda e: (e[1][0] - pos[0]) ** 2 + (e[1][1] - pos[1]) ** 2)[:5]:
        x, y = (n[0] - pos[0]) * c + (n[1] - pos[1]) * sn, (n[1] - pos[1]) * c - (n[0] - pos[0]) * sn
        d2 = x * x + y * y
        obs += [x, y, math.sqrt(d2), math.atan2(y, x), remaining[i], P * H * (d2 + H * H) ** -1.5, 1.0]
    return reward, obs


steps = args.steps
t0 = time.perf_counter()
for k in range(steps):
    step(2.5, 0.1 if k % 2 else -0.1)
    if k % 90 == 89:
        pos[:] = [10.0, 10.0]
        remaining[:] = [n[2] for n in nodes]
dt = (time.perf_counter() - t0) / steps
print(f"Python + RVO2 environment step, J = {J}, {K} ORCA sub-steps: {dt * 1e6:.1f} µs ({steps} steps)")
