"""The optimal jump: a multi-phase direct collocation of the planar model (issue 18), in parts.

:mod:`.dynamics` (Lagrange's equations in s and the quantities the constraints bound), :mod:`.problem`
(the phases, limits, margins and objectives: :class:`~.problem.Problem`), :mod:`.guess` (the warm start),
:mod:`.solution` (the answer at the nodes), :mod:`.transcription` (the nonlinear program CasADi builds),
:mod:`.solve` (IPOPT with its options, and the staged solve) and :mod:`.reading` (the answer sampled as a
jump, its defects, active constraints, energy and landing force); :mod:`.bound` computes notebook 9's
farthest jump and least effort (``python -m biped optimal``). docs/optimal.md states the formulation.

No re-exports: import the module that holds a name (``from biped.analysis.collocation.solve import
solve``), so that a notebook's rebuild set follows only what it uses.
"""
