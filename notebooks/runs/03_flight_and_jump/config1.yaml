run: config1
config: config1
phi1: 0.9471975511965976
phi2: 3.141592653589793
phi3: 0.0
inline_viewer: false  # make reports writes the .rrd; the inline viewer needs app.rerun.io
