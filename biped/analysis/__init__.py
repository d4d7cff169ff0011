"""What is computed from jumps: joint torques (inverse dynamics), the physical checks, batches and sweeps of
many jumps, the inverse problem, the stance system's conditioning, and a jump's record.

No re-exports: import the module (``from biped.analysis import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
