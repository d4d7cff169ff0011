# the designer's jump for a 1.0 m foot travel under the h1 preset, replayed in MuJoCo, 20 campaign trials
distance: 1.0
limits: h1
