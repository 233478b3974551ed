"""A minimal live view in about 40 lines: the Go1 mesh walking in the browser, x1..x4 plotted.

    python examples/04_minimal_dashboard.py [--gait walk] [--port 8081] [--seconds 0 (forever)]

Open http://127.0.0.1:8081. The full dashboard is `cpg-dashboard` (app/).
"""

import argparse
import time

import numpy as np
import viser
import viser.uplot

from app.view import cached_urdf, load_urdf
from app.view import RobotView, add_ground
from robots.sim import Go1Simulation

parser = argparse.ArgumentParser()
parser.add_argument("--gait", default="walk")
parser.add_argument("--port", type=int, default=8081)
parser.add_argument("--seconds", type=float, default=0.0, help="stop after this much wall time (0: never)")
args = parser.parse_args()

server = viser.ViserServer(host="127.0.0.1", port=args.port)
add_ground(server)
robot = RobotView(server, load_urdf(cached_urdf()))
sim = Go1Simulation(args.gait, "fitted")
t, x = np.zeros(200), np.zeros((200, 4))
plot = server.gui.add_uplot(data=(t, *x.T), series=(viser.uplot.Series(label="t"),) + tuple(
    viser.uplot.Series(label=f"x{i}", stroke=c) for i, c in zip(range(1, 5), ("red", "green", "blue", "orange"))),
    aspect=2.0)
start = time.perf_counter()
while args.seconds <= 0 or time.perf_counter() - start < args.seconds:
    sim.advance(0.02)  # 20 ms of physics and network
    state = sim.state()
    robot.set_base(state.base_position_m, state.base_quat_xyzw)
    robot.set_joints(state.joint_angles_rad)
    t, x = np.roll(t, -1), np.roll(x, -1, axis=0)
    t[-1], x[-1] = state.t_s, state.neuron_x[:4]
    plot.data = (t, *x.T)
    time.sleep(max(0.0, sim.t_s - (time.perf_counter() - start)))  # keep to real time
print(f"simulated {sim.t_s:.2f} s of {args.gait}; fell: {sim.fallen()}")
server.stop()
