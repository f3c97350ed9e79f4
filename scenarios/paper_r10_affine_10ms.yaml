# R = 10 with the affine hold at h = 10 ms: ten times fewer round trips than the 1 ms ZOH run,
# closer to the continuous J. 6 Gauss-Legendre nodes keep the in-step cost exact enough.
name: paper_r10_affine_10ms
T: 7.0
h: 0.01
hold: affine
nodes: 6
max_substep: 2.5e-4
x0: [0, 0, 0, 0]
plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}
reference: {type: paper}
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
metrics: {tube_radius: 0.01, settle_time: 3.0}
gains: [3.28, -703.66, 1416.4, 25.2]
seed: 1
