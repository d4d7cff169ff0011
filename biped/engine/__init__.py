"""The engine: RK4, the phases' linear systems, the compiled kernel with its error control, the support, flight
and landing phases, one whole jump and its trajectory.

No re-exports: import the module (``from biped.engine import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
