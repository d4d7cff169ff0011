# the farthest jump and the least effort for 1.0 m by direct collocation within issue 17's h1 limits (since issue 27 named paper_scale),
# warm-started from the safe 0.50 m jump of the paper's method (docs/safe-jump.md)
config: config1
