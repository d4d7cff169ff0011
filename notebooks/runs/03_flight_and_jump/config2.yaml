# Fig. 5: configuration 2 with MODEL.md's defaults
config: config2
inline_viewer: false  # make reports writes the .rrd; the inline viewer is for Jupyter (make lab)
