# The paper's example with R = 10: its gains, T = 7 s, x(0) = 0, x_d = 1 + sin(2t + pi/2) cos(3t).
# Continuous-time values to compare with: tests/data/paper_values.json (R10).
name: paper_r10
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
