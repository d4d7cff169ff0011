# the lumped Unitree H1 (robot h1) under its own limits (preset h1): its bound by collocation, the designer on it, the 3D replay
