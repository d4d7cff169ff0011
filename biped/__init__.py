"""Forward jump of a planar 4-link biped (Janardhan & Kumar): derivation, simulation, reports."""
