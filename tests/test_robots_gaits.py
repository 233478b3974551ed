"""Issue 3's claim: standing and all five gaits run 20 s without a fall (fitted mapping);
the five gaits move forward. Real PyBullet, p.DIRECT."""

import pytest

from conftest import require

require("robots.engine.pybullet")

from cpg.paper.constants import GAIT_NAMES  # noqa: E402
from robots.experiments.runs import RunSpec, run  # noqa: E402


@pytest.mark.parametrize("gait", ("stand",) + tuple(GAIT_NAMES))
def test_twenty_seconds_without_a_fall_and_forward(gait):
    result, samples = run(RunSpec(gait=gait, mapping="fitted", duration_s=20.0, stop_on_fall=False), keep_samples=True)
    s = result.summary
    assert result.error is None
    assert s["duration_s"] == pytest.approx(20.0) and not s["fallen"], s
    if gait == "stand":
        heights = samples["com_height_m"][50:]  # from 0.5 s on
        assert max(heights) - min(heights) < 0.01
        # It settles onto its feet in the first second (about 3 cm back), then stays put.
        assert abs(samples["base_x_m"][-1] - samples["base_x_m"][100]) < 0.005
    else:
        assert s["mean_speed_m_per_s"] > 0.2, s  # after 3 s
        assert samples["base_x_m"][-1] - samples["base_x_m"][0] > 3.0
        assert result.final_gait == gait  # the network still runs the gait asked for
