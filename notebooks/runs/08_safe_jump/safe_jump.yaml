# the designer's jump for a 1.0 m foot travel under the paper_scale preset (two H1 legs' motors on this body), replayed in MuJoCo, 20 campaign trials
distance: 1.0
seed: 1
samples: 3000
limits: paper_scale
simulations: 250  # a count, not a time, so that the answer does not depend on the machine (53 s on the last build's, 150 s on a slower one); 70 simulations find margin -0.34 where 250 find -0.23
