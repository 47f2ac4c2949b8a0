# The shear wave with the paper's Cleary viscous term (eq 5b): it measures that term's
# lattice error at h = dx (see shear-wave.yaml). Expected to miss the 2 % tolerance.
extends: shear-wave.yaml
name: shear-wave-cleary
physics:
  viscosity_model: cleary
