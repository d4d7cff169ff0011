# the farthest distance of the ladder with a safe jump under h1 (the ladder stops at the first without one);
# a longer search than the 60 s target (300 whole simulations per distance, about 160 s here)
farthest: true
limits: h1
ladder: [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
samples: 3000
seed: 1
simulations: 300
explore_budget: 0
