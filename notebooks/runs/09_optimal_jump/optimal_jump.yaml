# the farthest jump and the least effort for 1.0 m by direct collocation within issue 17's h1 limits,
# warm-started from the landing-aware run config1_landing (notebooks/runs/03_flight_and_jump/config1_landing.yaml)
config: config1
