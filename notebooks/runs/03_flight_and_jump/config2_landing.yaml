# configuration 2 with a landing phase after touchdown (biped.engine.landing): the robot comes to rest over its foot
config: config2
kappa_y: 0.5  # a deeper tuck at the apex than the paper's 0.8: the leg then reaches ahead of the CoM without straightening
kappa_x: 1.0
landing: true
touchdown_height: 0.5
drop: 0.25
rise: 0.4
rise_time: 0.8
inline_viewer: false  # make reports writes the .rrd; the inline viewer is for Jupyter (make lab)
