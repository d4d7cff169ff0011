"""MuJoCo, the peer engine: the robot as an MJCF model and the replays of every jump in it.

No re-exports: import the module (``from biped.mujoco import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
