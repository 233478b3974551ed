"""The physics engine under the robot: what the robot code needs of one, and its implementations
(:mod:`.pybullet`). Only this subpackage calls a physics engine."""
