# The paper's example (R = 10, its gains) with the optimiser set to tune the sampled loop itself
# (docs/studies.md, "A study: delay and lost commands"): zero-order hold on the scenario's own
# 1 ms grid and no polish, so that a command delay costs the optimiser what it costs the run.
# (By default the optimiser searches on a 10 ms grid with an affine hold, which models the
# continuous law well and a delay less harshly.) Start it from stable gains (--gains): the
# paper's gains diverge from a 2 ms delay on.
name: study_delay_tuning
T: 7.0
h: 0.001
hold: zoh
nodes: 2
max_substep: 2.5e-4
x0: [0, 0, 0, 0]
plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}
reference: {type: paper}
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
metrics: {tube_radius: 0.01, settle_time: 3.0}
gains: [3.28, -703.66, 1416.4, 25.2]
seed: 1
optimizer: {hold: zoh, h: 0.001, finish: none}
