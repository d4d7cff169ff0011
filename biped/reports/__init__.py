"""What a reader sees: figures, animations, Rerun recordings, the schematic and the front page.

No re-exports: import the module (``from biped.reports import ...``), so that a notebook's rebuild
set and Numba's cache key follow only what it uses.
"""
