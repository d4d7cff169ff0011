"""Robots modelled by others (``robots/`` at the repository's top), lumped into the paper's four planar links.

:mod:`biped.robots.mapping` names which joints of a MuJoCo model form the planar joints and maps angles and
torques both ways; :mod:`biped.robots.tree` reads a compiled model through such a mapping;
:mod:`biped.robots.lump` computes the lumped links (:class:`biped.robots.body.LumpedBody`);
:mod:`biped.robots.h1` names the vendored Unitree H1 and its mapping; :mod:`biped.robots.presets` turns a
lumped robot's own ranges and torques into the limits the checks read. docs/robots.md explains it all.
"""
