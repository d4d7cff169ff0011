"""The model: its parameters, the SymPy derivation of the paper's equations and the numeric source generated
from it, the CoM profile, the flight gap, and the quantities of a sample (kinematics, ZMP, angular
momentum).

No re-exports: import the module (``from biped.model import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
