# Fig. 4: configuration 1 with MODEL.md's defaults
config: config1
inline_viewer: false  # make reports writes the .rrd; the inline viewer is for Jupyter (make lab)
