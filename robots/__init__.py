"""The Go1 in PyBullet driven by the eight neurons of :mod:`cpg` (paper section "Physical simulation")."""
