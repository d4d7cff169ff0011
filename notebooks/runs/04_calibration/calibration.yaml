# calibration of Ts and kappa_y against the paper, sensitivities around configuration 1
config: config1
