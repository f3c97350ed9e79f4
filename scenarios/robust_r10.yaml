# Robust tuning of the R = 10 case: the robot's stiffness k is known to +-10 % (uniform) and the
# link inertia I to 5 % (normal), 16 sampled plants; the controller keeps the nominal model.
# `fjr run` runs the gains on every sampled plant; `fjr optimize` minimises the worst J over them
# and compares the nominal and the robust optimum on 64 held-out plants.
name: robust_r10
T: 7.0
h: 0.001
hold: zoh
nodes: 2
plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}
reference: {type: paper}
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
gains: [3.28, -703.66, 1416.4, 25.2]
uncertainty:
  k: {rel: 0.10, dist: uniform}
  I: {rel: 0.05, dist: normal}
  samples: 16
  seed: 1
  holdout_seed: 2
  holdout_samples: 64
optimizer: {objective: worst}
