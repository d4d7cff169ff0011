# the derivation has no parameters but its output folder
{}
