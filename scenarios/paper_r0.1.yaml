# The paper's example with R = 0.1: its gains, T = 7 s, x(0) = 0.
name: paper_r0.1
T: 7.0
h: 0.001
hold: zoh
nodes: 2
max_substep: 2.5e-4
x0: [0, 0, 0, 0]
plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}
reference: {type: paper}
cost: {Q: [1, 0.01, 0.01, 0.01], R: 0.1}
metrics: {tube_radius: 0.01, settle_time: 3.0}
gains: [4.16, -979.04, 1020.5, 146.99]
seed: 1
