"""Generates tests/data/rvo2_reference.json: ORCA velocities computed by the RVO2 C++ library
(2.0.3, through the `pyrvo` bindings) for random crowds with polygon obstacles, and a short
multi-step run. The Rust test `orca_matches_rvo2` replays them against uav-core's port.

Run once, by hand, when the reference should change:
    pip install pyrvo==0.4.3
    python3 tests/tools/rvo2_reference.py > tests/data/rvo2_reference.json
RVO2 computes in f32, so the test compares with a tolerance.
"""
import json
import math
import random

import pyrvo

OBSTACLE_SETS = [
    [],
    # A rectangle and a triangle (counter-clockwise), like the default map's zones.
    [[(10, 10), (20, 10), (20, 25), (10, 25)], [(26, 5), (36, 5), (36, 15)]],
    # A concave L shape.
    [[(12, 12), (28, 12), (28, 18), (18, 18), (18, 28), (12, 28)]],
]


def inside(p, poly):
    x, y = p
    c = False
    j = len(poly) - 1
    for i in range(len(poly)):
        xi, yi = poly[i]
        xj, yj = poly[j]
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            c = not c
        j = i
    return c


def dist_to_poly(p, poly):
    best = 1e9
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        ab = (b[0] - a[0], b[1] - a[1])
        ap = (p[0] - a[0], p[1] - a[1])
        t = max(0.0, min(1.0, (ap[0] * ab[0] + ap[1] * ab[1]) / (ab[0] ** 2 + ab[1] ** 2)))
        q = (a[0] + t * ab[0], a[1] + t * ab[1])
        best = min(best, math.hypot(p[0] - q[0], p[1] - q[1]))
    return best


def f32(x):
    # Values go through f32 in RVO2; store exactly what it saw.
    import struct
    return struct.unpack("f", struct.pack("f", x))[0]


def single_step_cases(rng, count):
    cases = []
    for k in range(count):
        obstacles = OBSTACLE_SETS[k % len(OBSTACLE_SETS)]
        params = {
            "neighbor_dist": f32(rng.choice([5.0, 10.0, 15.0])),
            "max_neighbors": rng.randint(1, 10),
            "time_horizon": f32(rng.choice([2.0, 5.0, 10.0])),
            "time_horizon_obst": f32(rng.choice([2.0, 5.0, 10.0])),
            "time_step": f32(rng.choice([0.25, 1.0])),
        }
        n = rng.randint(2, 20)
        agents = []
        while len(agents) < n:
            p = (f32(rng.uniform(0, 40)), f32(rng.uniform(0, 40)))
            r = f32(rng.uniform(0.5, 1.5))
            if any(inside(p, poly) or dist_to_poly(p, poly) < r for poly in obstacles):
                continue
            ms = f32(rng.uniform(1.0, 5.0))
            ang = rng.uniform(0, 2 * math.pi)
            sp = rng.uniform(0, ms)
            v = (f32(sp * math.cos(ang)), f32(sp * math.sin(ang)))
            ang = rng.uniform(0, 2 * math.pi)
            sp = rng.uniform(0, 1.5 * ms)
            pref = (f32(sp * math.cos(ang)), f32(sp * math.sin(ang)))
            agents.append({"position": p, "velocity": v, "radius": r, "max_speed": ms, "pref_velocity": pref})
        sim = pyrvo.RVOSimulator()
        sim.set_time_step(params["time_step"])
        for a in agents:
            sim.add_agent(a["position"], params["neighbor_dist"], params["max_neighbors"], params["time_horizon"],
                          params["time_horizon_obst"], a["radius"], a["max_speed"], a["velocity"])
        for i, a in enumerate(agents):
            sim.set_agent_pref_velocity(i, a["pref_velocity"])
        for poly in obstacles:
            sim.add_obstacle(poly)
        sim.process_obstacles()
        sim.do_step()
        out = []
        for i in range(n):
            v = sim.get_agent_velocity(i)
            out.append((v.x, v.y))
        cases.append({"params": params, "obstacles": obstacles, "agents": agents, "new_velocities": out})
    return cases


def multi_step_case(rng):
    """Twelve agents swap across a slightly jittered circle (a perfect circle deadlocks in RVO2
    itself); positions every 10 steps for 150 steps."""
    n, radius = 12, 30.0
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(0.25)
    sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 1.5, 2.0)
    starts, goals = [], []
    for i in range(n):
        ang = i * 2 * math.pi / n + rng.uniform(-0.05, 0.05)
        rr = radius + rng.uniform(-1, 1)
        p = (f32(rr * math.cos(ang)), f32(rr * math.sin(ang)))
        starts.append(p)
        goals.append((-p[0], -p[1]))
        sim.add_agent(p)
    frames = []
    for s in range(150):
        for i in range(n):
            q = sim.get_agent_position(i)
            g = (goals[i][0] - q.x, goals[i][1] - q.y)
            length = math.hypot(*g)
            if length * length > 1:
                g = (g[0] / length, g[1] / length)
            sim.set_agent_pref_velocity(i, g)
        sim.do_step()
        if (s + 1) % 10 == 0:
            frames.append([(sim.get_agent_position(i).x, sim.get_agent_position(i).y) for i in range(n)])
    return {"starts": starts, "goals": goals, "frames_every": 10, "frames": frames}


if __name__ == "__main__":
    rng = random.Random(20221)
    data = {"generator": "tests/tools/rvo2_reference.py with pyrvo 0.4.3 (RVO2 2.0.3)",
            "single_step": single_step_cases(rng, 240), "circle": multi_step_case(rng)}
    print(json.dumps(data, separators=(",", ":")))
