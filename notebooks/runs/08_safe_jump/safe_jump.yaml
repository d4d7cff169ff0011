# the designer's jump for a 1.0 m foot travel under the h1 preset, replayed in MuJoCo, 20 campaign trials
distance: 1.0
limits: h1
simulations: 70  # about what 60 s allows on the 2-core machine; a count keeps the answer machine-independent
