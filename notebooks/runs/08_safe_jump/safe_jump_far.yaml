# the farthest distance of the ladder with a safe jump under paper_scale (the ladder stops at the first without one);
# 300 whole simulations per distance: a count, not a time, so that the answer does not depend on the machine (about 67 s on the last build's, 160 s on a slower one)
farthest: true
limits: paper_scale
ladder: [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
samples: 3000
seed: 1
simulations: 300
explore_simulations: 0
