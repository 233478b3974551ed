"""Any thread: where things sit and what colour they are on the page: the network cube of Fig. "8neuron"(b),
the footfall rows, the palettes. Pure numpy (no viser), so static/make_icons.py draws the
icons from the same layout the dashboard shows."""

from __future__ import annotations

import numpy as np

from cpg.paper import BOTTOM_RING, LEG_OF_PAIR, TOP_RING, VERTICAL_PAIRS

LEG_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#ff7f0e")
"""Colour of each leg's traces (pair order (1,5), (2,6), (3,7), (4,8): LH, RH, RF, LF)."""

FOOTFALL_ROWS = ("LF", "RF", "LH", "RH")
"""Legs of a footfall diagram, top to bottom (front legs above hind legs): the dashboard's
plot and the gait icons (static/make_icons.py) draw them in this order."""

CUBE_CORNERS = ((-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5), (0.5, 0.5))
"""Unit (x forward, y left) corners of the top face for the hip neurons of TOP_RING in
ring order (1, 3, 2, 4): the ring runs along the face's edges as in Fig. "8neuron"(b).
Neurons 1 (LH) and 4 (LF) sit at their legs; 3 (RF) and 2 (RH) trade places, since no
placement at the legs lets the ring 1 -> 3 -> 2 -> 4 follow the cube's edges."""


def neuron_positions(size_m: float = 0.25) -> np.ndarray:
    """Positions (8, 3) of neurons 1..8 (0-based rows) on the cube of Fig. "8neuron"(b).

    Top layer: hip neurons 1-4 on CUBE_CORNERS in ring order; bottom layer: knee neurons
    5-8, each under its hip neuron (the knee ring 5 -> 8 -> 6 -> 7 then runs along the
    bottom face's edges the other way round).
    """
    knee_of = dict(VERTICAL_PAIRS)
    out = np.zeros((8, 3))
    for (x, y), hip in zip(CUBE_CORNERS, TOP_RING):
        out[hip - 1] = (size_m * x, size_m * y, size_m)
        out[knee_of[hip] - 1] = (size_m * x, size_m * y, 0.0)
    return out


def neuron_label(neuron: int) -> str:
    """Label of neuron 1..8 in the 3D view: its number and the leg it drives, e.g. "5 LH"."""
    for pair, (hip, knee) in enumerate(VERTICAL_PAIRS):
        if neuron in (hip, knee):
            return f"{neuron} {LEG_OF_PAIR[pair]}"
    raise ValueError(f"neuron = {neuron!r}: allowed are 1-8")


def coupling_arrows(size_m: float = 0.25) -> dict[str, np.ndarray]:
    """Arrow segments (n, 2, 3) of each coupling, shortened to leave room for the spheres."""
    pos = neuron_positions(size_m)
    edges = {
        "alpha": [(TOP_RING[i], TOP_RING[(i + 1) % 4]) for i in range(4)],
        "beta": [(BOTTOM_RING[i], BOTTOM_RING[(i + 1) % 4]) for i in range(4)],
        "gamma": [(h, k) for h, k in VERTICAL_PAIRS],
        "delta": [(k, h) for h, k in VERTICAL_PAIRS],
    }
    out = {}
    for name, pairs in edges.items():
        segs = []
        for a, b in pairs:
            p, q = pos[a - 1].copy(), pos[b - 1].copy()
            if name in ("gamma", "delta"):  # the two vertical arrows side by side
                side = np.array([0.015, 0.0, 0.0]) * (1 if name == "gamma" else -1)
                p, q = p + side, q + side
            d = q - p
            segs.append([p + 0.18 * d, q - 0.18 * d])
        out[name] = np.array(segs)
    return out


COUPLING_COLOURS = {
    "alpha": (220, 80, 60),
    "beta": (60, 120, 220),
    "gamma": (60, 170, 80),
    "delta": (200, 150, 30),
}


def potential_colour(x: float, low: float = 0.0, high: float = 1.6) -> tuple[int, int, int]:
    """Colour of a neuron for membrane potential x: dark blue at low, bright yellow at high."""
    u = float(np.clip((x - low) / (high - low), 0.0, 1.0)) if np.isfinite(x) else 0.0
    return (int(40 + 215 * u), int(40 + 190 * u), int(120 - 90 * u))


MAPPING_COLOUR = (150, 60, 200)
"""The arrows i -> sigma(i) of a chosen symmetry element on the cube."""


def mapping_arrows(images, size_m: float = 0.25, lift_m: float = 0.02) -> np.ndarray:
    """Arrow segments (n, 2, 3) from neuron i to sigma(i) on the cube, for the neurons that move
    (``images[i - 1]`` = sigma(i), 1-based), lifted a little off the coupling arrows and each to
    its right, so the two arrows of a swap (i j) lie side by side."""
    pos = neuron_positions(size_m)
    segs = []
    for i, j in enumerate(images, start=1):
        if i != j:
            p, q = pos[i - 1], pos[j - 1]
            d = q - p
            right = np.cross(d, (0.0, 0.0, 1.0))
            shift = 0.012 * right / max(np.linalg.norm(right), 1e-9) + (0.0, 0.0, lift_m)
            segs.append([p + 0.2 * d + shift, q - 0.2 * d + shift])
    return np.array(segs, dtype=float).reshape(-1, 2, 3)


READOUT_HEIGHT_PX = 160
"""Height of the readout block at the top of the control panel: eight lines of its 14 px text
(19 px each: its five lines, the RTF line wrapped, a transition's status over two more). Fixed,
so no readout change moves the buttons below it; a longer readout scrolls inside the block."""
MESSAGE_HEIGHT_PX = 40
"""Height of the message line: two lines; a longer message scrolls inside it."""


def fixed_height(markdown: str, height_px: int) -> str:
    """``markdown`` in a block of ``height_px`` (scrolling when longer): text that changes
    never moves what sits below it on the page (viser renders HTML in markdown)."""
    return (f'<div style="height:{int(height_px)}px;overflow-y:auto;overflow-x:hidden">\n\n'
            f"{markdown}\n\n</div>")
