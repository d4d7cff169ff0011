# the farthest distance of the ladder with a safe jump under h1 (the ladder stops at the first without one)
farthest: true
limits: h1
explore_budget: 0
