run: config2
config: config2
phi1: 1.0671975511965976
phi2: 3.141592653589793
phi3: 0.0
inline_viewer: false  # make reports writes the .rrd; the inline viewer needs app.rerun.io
