"""The Go1 driven by the eight neurons of :mod:`cpg` in a physics engine (paper section
"Physical simulation").

Subpackages, bottom up (each one's ``__init__`` is its face): :mod:`robots.model` (the Go1 and
the ground, apart from any engine), :mod:`robots.engine` (the one physics-engine seam:
PyBullet, MuJoCo) and :mod:`robots.mapping` (neurons to joints), :mod:`robots.sim` (the Go1 and
the network stepped together), :mod:`robots.features` (reflex, track, camera) and
:mod:`robots.experiments` (runs, batches, ``python -m robots``).
"""
