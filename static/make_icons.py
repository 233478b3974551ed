"""Draw the dashboard's icons into static/icons/ (PNG): ``python static/make_icons.py [--out DIR]``.

- ``logo.png``: the network cube of Fig. "8neuron"(b), hip neurons 1-4 on the top
  layer, knee neurons 5-8 below, the couplings alpha, beta (rings) and gamma, delta
  (vertical pairs) as edges; shown in the titlebar.
- ``gait_<name>.png``: a footfall diagram of each gait of Table "gait parameter":
  rows LF, RF, LH, RH, one cycle wide, each leg's stance bar starting at the phase lag
  of its hip neuron behind neuron 1 (Table "subgroup", ``GAIT_SYMMETRIES``).

Everything is drawn with numpy (supersampled coverage, no fonts), so the same inputs
give the same pixels on any machine; tests/test_icons.py regenerates the icons and
compares them with the committed files. The geometry, colours and lags are imported
from their one home (cpg.paper.constants, app.view.scene, app.page.gui); edit those, then rerun this.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from cpg.paper import BOTTOM_RING, GAIT_NAMES, GAIT_SYMMETRIES, LEG_OF_PAIR, TOP_RING, VERTICAL_PAIRS  # noqa: E402

ICON_DIR = Path(__file__).resolve().parent / "icons"
SUPERSAMPLE = 4
"""Samples per pixel along each axis (coverage antialiasing)."""
LOGO_SIZE_PX = (64, 64)
"""(height, width) of logo.png; viser shows it 1.8em high in the titlebar."""
GAIT_SIZE_PX = (64, 96)
"""(height, width) of each gait icon."""
from app.view import FOOTFALL_ROWS as GAIT_ROWS  # noqa: E402  legs top to bottom, as the dashboard's plot
GAIT_MARGIN_PX = 4
"""Free columns left and right of the cycle in a gait icon."""
DRAWN_DUTY = 0.5
"""Stance fraction drawn for every gait: a drawing choice, not a value of the paper
(the network fixes the phases, the mapping and the ground the duty factor)."""
TRACK_RGBA = (128, 128, 128, 0.22)
NODE_RGB = (45, 55, 80)
RIM_RGB = (255, 255, 255)


def hex_rgb(colour: str) -> tuple[int, int, int]:
    """'#rrggbb' -> (r, g, b)."""
    colour = colour.lstrip("#")
    return tuple(int(colour[i:i + 2], 16) for i in (0, 2, 4))  # type: ignore[return-value]


class Canvas:
    """An RGBA image painted with antialiased shapes ("over" compositing, premultiplied)."""

    def __init__(self, height_px: int, width_px: int):
        self.h, self.w = height_px, width_px
        self.rgb = np.zeros((height_px, width_px, 3))  # premultiplied by alpha
        self.alpha = np.zeros((height_px, width_px))
        s = SUPERSAMPLE
        self.ys = (np.arange(height_px * s) + 0.5) / s  # sample centres, in pixels
        self.xs = (np.arange(width_px * s) + 0.5) / s

    def _paint(self, mask: np.ndarray, rgb, opacity: float = 1.0) -> None:
        s = SUPERSAMPLE
        coverage = mask.reshape(self.h, s, self.w, s).mean(axis=(1, 3)) * opacity
        colour = np.asarray(rgb, dtype=float)[None, None, :] / 255.0
        self.rgb = colour * coverage[..., None] + self.rgb * (1.0 - coverage[..., None])
        self.alpha = coverage + self.alpha * (1.0 - coverage)

    def disc(self, cx: float, cy: float, r: float, rgb, opacity: float = 1.0) -> None:
        y, x = self.ys[:, None], self.xs[None, :]
        self._paint((x - cx) ** 2 + (y - cy) ** 2 <= r * r, rgb, opacity)

    def segment(self, p, q, width: float, rgb, opacity: float = 1.0) -> None:
        """A line from p to q (x, y in pixels) with round caps."""
        (px, py), (qx, qy) = p, q
        dx, dy = qx - px, qy - py
        y, x = self.ys[:, None], self.xs[None, :]
        t = np.clip(((x - px) * dx + (y - py) * dy) / max(dx * dx + dy * dy, 1e-12), 0.0, 1.0)
        dist2 = (x - px - t * dx) ** 2 + (y - py - t * dy) ** 2
        self._paint(dist2 <= (0.5 * width) ** 2, rgb, opacity)

    def rect(self, x0: float, y0: float, x1: float, y1: float, rgb, opacity: float = 1.0) -> None:
        y, x = self.ys[:, None], self.xs[None, :]
        self._paint((x >= x0) & (x < x1) & (y >= y0) & (y < y1), rgb, opacity)

    def rgba8(self) -> np.ndarray:
        """The image as (h, w, 4) uint8, straight (not premultiplied) alpha."""
        safe = np.where(self.alpha > 0.0, self.alpha, 1.0)[..., None]
        rgb = np.where(self.alpha[..., None] > 0.0, self.rgb / safe, 0.0)
        out = np.concatenate([rgb, self.alpha[..., None]], axis=2)
        return np.round(np.clip(out, 0.0, 1.0) * 255.0).astype(np.uint8)


# ------------------------------------------------------------------- logo

def cube_positions() -> np.ndarray:
    """Neurons 1..8 on the unit cube of Fig. "8neuron"(b), as the 3D view places them
    (app.view.layout.neuron_positions: the top ring 1 -> 3 -> 2 -> 4 along the top face's edges,
    each knee neuron under its hip neuron)."""
    from app.view import neuron_positions

    return neuron_positions(1.0)


def _project(points: np.ndarray) -> np.ndarray:
    """Oblique view: x to the right, y away from the viewer (up and to the right), z up.
    Returns (n, 2) u, v."""
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    return np.stack([x + 0.55 * y, z + 0.4 * y], axis=1)


def draw_logo() -> np.ndarray:
    """The eight-neuron cube of Fig. "8neuron"(b) as (h, w, 4) uint8: alpha ring on top,
    beta ring below, the vertical gamma/delta pairs, in the 3D view's coupling colours."""
    from app.view import COUPLING_COLOURS

    h, w = LOGO_SIZE_PX
    node_r = 0.08 * h
    points = cube_positions()
    uv = _project(points)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    pad = node_r + 0.03 * h + 1.0
    scale = min((w - 2 * pad) / (hi[0] - lo[0]), (h - 2 * pad) / (hi[1] - lo[1]))
    centre = 0.5 * (lo + hi)
    px = np.stack([0.5 * w + scale * (uv[:, 0] - centre[0]), 0.5 * h - scale * (uv[:, 1] - centre[1])], axis=1)
    depth = points[:, 1]  # larger y: further from the viewer

    canvas = Canvas(h, w)
    edges = [("alpha", TOP_RING[i], TOP_RING[(i + 1) % 4]) for i in range(4)]
    edges += [("beta", BOTTOM_RING[i], BOTTOM_RING[(i + 1) % 4]) for i in range(4)]
    # gamma (hip -> knee) and delta (knee -> hip) share one line at this size.
    edges += [("gamma", hip, knee) for hip, knee in VERTICAL_PAIRS]
    # Back edges first, so the front of the cube is drawn over the back.
    edges.sort(key=lambda e: -(depth[e[1] - 1] + depth[e[2] - 1]))
    width = 0.055 * h
    for name, a, b in edges:
        canvas.segment(px[a - 1], px[b - 1], width, COUPLING_COLOURS[name])
    for i in np.argsort(-depth, kind="stable"):
        canvas.disc(*px[i], node_r + 0.03 * h, RIM_RGB)
        canvas.disc(*px[i], node_r, NODE_RGB)
    return canvas.rgba8()


# ------------------------------------------------------------------ gaits

def leg_lags(gait: str) -> dict[str, float]:
    """Phase lag of each leg's hip neuron behind neuron 1 (LH), in cycles in [0, 1)."""
    lags = (0.0,) + tuple(GAIT_SYMMETRIES[gait].lags)  # neurons 1..4 (pairs 0..3)
    return {LEG_OF_PAIR[pair]: float(lags[pair]) for pair in range(4)}


def stance_intervals(lag: float, duty: float = DRAWN_DUTY) -> list[tuple[float, float]]:
    """Stance of one leg within one cycle [0, 1): from its lag for ``duty`` of a cycle, wrapped."""
    start, end = lag % 1.0, lag % 1.0 + duty
    if end <= 1.0:
        return [(start, end)]
    return [(start, 1.0), (0.0, end - 1.0)]


def row_band_px(row: int) -> tuple[float, float]:
    """(top, bottom) pixel rows of footfall row ``row`` (0 = LF) in a gait icon."""
    h, _ = GAIT_SIZE_PX
    pitch = h / len(GAIT_ROWS)
    return row * pitch + 0.2 * pitch, row * pitch + 0.8 * pitch


def draw_gait(gait: str) -> np.ndarray:
    """Footfall diagram of ``gait`` as (h, w, 4) uint8: one row a leg, stance bars in the
    leg's colour of the dashboard's footfall plot, shifted by the leg's phase lag."""
    from app.view import LEG_COLOURS as COLOURS  # leg colours of the footfall plot, indexed by pair

    h, w = GAIT_SIZE_PX
    x0, x1 = GAIT_MARGIN_PX, w - GAIT_MARGIN_PX
    canvas = Canvas(h, w)
    lags = leg_lags(gait)
    for row, leg in enumerate(GAIT_ROWS):
        top, bottom = row_band_px(row)
        canvas.rect(x0, top, x1, bottom, TRACK_RGBA[:3], TRACK_RGBA[3])
        colour = hex_rgb(COLOURS[LEG_OF_PAIR.index(leg)])
        for a, b in stance_intervals(lags[leg]):
            canvas.rect(x0 + a * (x1 - x0), top, x0 + b * (x1 - x0), bottom, colour)
    return canvas.rgba8()


def icons() -> dict[str, np.ndarray]:
    """Every icon by file name."""
    out = {"logo.png": draw_logo()}
    out.update({f"gait_{name}.png": draw_gait(name) for name in GAIT_NAMES})
    return out


def write_icons(out_dir: Path) -> list[Path]:
    import imageio.v3 as iio

    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise ValueError(f"--out {out_dir}: not a directory")
    paths = []
    for name, image in icons().items():
        path = out_dir / name
        iio.imwrite(path, image, extension=".png")
        paths.append(path)
    return paths


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="make_icons", description="Draw the dashboard's icons (PNG).")
    parser.add_argument("--out", type=Path, default=ICON_DIR, help=f"directory to write into (default {ICON_DIR})")
    args = parser.parse_args(argv)
    if args.out == ICON_DIR:
        ICON_DIR.mkdir(exist_ok=True)
    try:
        paths = write_icons(args.out)
    except ValueError as exc:
        print(f"make_icons: error: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
