"""The icons of static/icons/: present, valid, equal to what static/make_icons.py draws
from the gait table, and shown by the dashboard (real viser server, no browser)."""

from __future__ import annotations

import base64
import importlib.util
import re
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from scipy import ndimage

from cpg.paper.constants import GAIT_NAMES, GAIT_SYMMETRIES, LEG_OF_PAIR

ROOT = Path(__file__).resolve().parent.parent
ICON_DIR = ROOT / "static" / "icons"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _load_make_icons():
    spec = importlib.util.spec_from_file_location("make_icons", ROOT / "static" / "make_icons.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


mk = _load_make_icons()
EXPECTED = {"logo.png": mk.LOGO_SIZE_PX, **{f"gait_{g}.png": mk.GAIT_SIZE_PX for g in GAIT_NAMES}}


def _read(path: Path) -> np.ndarray:
    return np.asarray(iio.imread(path))


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_icon_is_a_png_of_its_size(name):
    path = ICON_DIR / name
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = _read(path)
    assert image.dtype == np.uint8 and image.shape == (*EXPECTED[name], 4)
    assert 0 < (image[..., 3] > 0).mean() < 1  # something drawn, transparent background


def test_regenerated_icons_equal_the_committed_ones(tmp_path):
    """The committed PNGs are what the script draws now (they cannot drift from the tables)."""
    run = subprocess.run([sys.executable, str(ROOT / "static" / "make_icons.py"), "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(EXPECTED)
    for name in EXPECTED:
        fresh, committed = _read(tmp_path / name), _read(ICON_DIR / name)
        assert np.array_equal(fresh, committed), f"{name}: rerun python static/make_icons.py"


def test_make_icons_bad_out_is_one_line_exit_2(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "static" / "make_icons.py"), "--out", str(tmp_path / "no")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0 and "not a directory" in run.stderr


def _stance_rows(gait: str) -> np.ndarray:
    """Opaque (stance) columns of each footfall row, read at the middle line of each row."""
    image = _read(ICON_DIR / f"gait_{gait}.png")
    rows = []
    for row in range(len(mk.GAIT_ROWS)):
        top, bottom = mk.row_band_px(row)
        rows.append(image[int(0.5 * (top + bottom)), :, 3] == 255)
    return np.array(rows)


def _expected_lag(leg: str, gait: str) -> float:
    """Lag of a leg's hip neuron behind neuron 1 from Table "subgroup": x_i(t) = x_1(t + phi_i)."""
    pair = LEG_OF_PAIR.index(leg)
    return 0.0 if pair == 0 else (-GAIT_SYMMETRIES[gait].shifts[pair - 1]) % 1.0


@pytest.mark.parametrize("gait", GAIT_NAMES)
def test_gait_icon_bars_start_at_the_table_lags(gait):
    stance = _stance_rows(gait)
    x0, x1 = mk.GAIT_MARGIN_PX, mk.GAIT_SIZE_PX[1] - mk.GAIT_MARGIN_PX
    centres = (np.arange(stance.shape[1]) + 0.5 - x0) / (x1 - x0)  # phase of each column
    inside = (centres > 0) & (centres < 1)
    for row, leg in enumerate(mk.GAIT_ROWS):
        lag = _expected_lag(leg, gait)
        into = (centres - lag) % 1.0  # phase since this leg's stance began
        want = into < mk.DRAWN_DUTY
        # Columns within a pixel of a bar's end (or of the cycle's) may be partly covered;
        # all others are exact.
        ends = np.array([lag, lag + mk.DRAWN_DUTY, 0.0]) % 1.0
        gap = np.abs((centres[:, None] - ends[None, :] + 0.5) % 1.0 - 0.5).min(axis=1)
        clear = inside & (gap * (x1 - x0) > 1.0)
        assert clear.sum() > 0.8 * inside.sum()
        assert np.array_equal(stance[row][clear], want[clear]), (gait, leg, lag)
        assert not stance[row][~inside].any()  # margins stay free


def test_gait_icons_show_the_symmetry():
    """Pronk: all legs together (four equal rows); walk: four different rows; trot: the
    diagonal legs together, pace the lateral ones, bound front and hind pairs."""
    rows = {g: dict(zip(mk.GAIT_ROWS, _stance_rows(g))) for g in GAIT_NAMES}
    same = lambda g, a, b: np.array_equal(rows[g][a], rows[g][b])  # noqa: E731
    assert all(same("pronk", "LF", leg) for leg in ("RF", "LH", "RH"))
    walk = [rows["walk"][leg] for leg in mk.GAIT_ROWS]
    assert all(not np.array_equal(walk[i], walk[j]) for i in range(4) for j in range(i + 1, 4))
    for gait, (a, b), (c, d) in (("trot", ("LF", "RH"), ("RF", "LH")), ("pace", ("LF", "LH"), ("RF", "RH")),
                                 ("bound", ("LF", "RF"), ("LH", "RH"))):
        assert same(gait, a, b) and same(gait, c, d) and not same(gait, a, c), gait


def test_logo_shows_eight_neurons_and_the_four_couplings():
    from app.view.layout import COUPLING_COLOURS

    logo = _read(ICON_DIR / "logo.png")
    opaque = logo[..., 3] == 255
    node = opaque & np.all(np.abs(logo[..., :3].astype(int) - mk.NODE_RGB) <= 2, axis=-1)
    _, n_nodes = ndimage.label(node)
    assert n_nodes == 8
    for name in ("alpha", "beta", "gamma"):  # gamma and delta share the vertical lines
        colour = np.array(COUPLING_COLOURS[name])
        assert (opaque & np.all(logo[..., :3] == colour, axis=-1)).sum() > 20, name


def test_icon_names_are_checked():
    from app.page.assets import icon_data_url

    with pytest.raises(ValueError, match="icon '../help/gait': allowed are logo, walk"):
        icon_data_url("../help/gait")


def _data_url_pixels(url: str) -> np.ndarray:
    assert url.startswith("data:image/png;base64,")
    return np.asarray(iio.imread(base64.b64decode(url.split(",", 1)[1]), extension=".png"))


def test_dashboard_shows_logo_and_gait_icons():
    """A DashboardView on a real viser server: the titlebar carries the logo and the Gait
    tab one row of the five gait icons, in the order of the gait buttons."""
    import viser
    from viser import _messages

    from app.protocol import commands as cmd
    from app.protocol.settings import Settings
    from app.page.gui import DashboardView
    from app.view.meshes import cached_urdf, load_urdf
    from app.server import free_port

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        view = DashboardView(server, cmd.Commands(), Settings(), load_urdf(cached_urdf()))
        html = view.gait_tab.icons.content
        urls = re.findall(r'src="(data:image/png;base64,[^"]+)"', html)
        assert len(urls) == len(GAIT_NAMES)
        for gait, url in zip(GAIT_NAMES, urls):
            assert np.array_equal(_data_url_pixels(url), _read(ICON_DIR / f"gait_{gait}.png")), gait
        assert re.findall(r'alt="(\w+) footfalls"', html) == list(GAIT_NAMES)
        assert view.gait_tab.buttons.options == GAIT_NAMES

        # What a browser connecting now receives: the theme with the titlebar logo.
        buffer = server._websock_server.get_message_buffer()
        deadline = time.time() + 10
        themes = []
        while not themes and time.time() < deadline:
            themes = [m for m in list(buffer.message_from_id.values())
                      if isinstance(m, _messages.ThemeConfigurationMessage)]
            time.sleep(0.02)
        assert themes, "no theme message for new clients"
        theme = themes[-1]
        assert theme.control_width == "large" and theme.show_share_button is False
        image = theme.titlebar_content["image"]
        assert np.array_equal(_data_url_pixels(image["image_url_light"]), _read(ICON_DIR / "logo.png"))
        assert image["image_alt"] and image["href"] is None
    finally:
        server.stop()


@pytest.mark.parametrize("args, needle", [
    (["--gait", "gallop"], "--gait 'gallop': allowed are walk, trot, pace, bound, pronk"),
    (["--out", "/nonexistent-dir/shot.png"], "directory /nonexistent-dir does not exist"),
    (["--out", "shot.jpg"], "must end in .png"),
])
def test_screenshot_command_bad_input_is_one_line_exit_2(args, needle):
    """``python -m app.screenshot`` refuses bad input before it starts anything."""
    run = subprocess.run([sys.executable, "-m", "app.screenshot", *args], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.strip().count("\n") == 0 and needle in run.stderr, run.stderr
