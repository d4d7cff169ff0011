"""Files: output folders checked before the work, files and sets written whole, stored results keyed by their
inputs.

No re-exports: import the module (``from biped.io import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
