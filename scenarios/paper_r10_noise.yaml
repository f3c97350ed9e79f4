# R = 10 with Gaussian motor-torque noise (sigma 0.1 N m, a new draw every 1 ms), seed 7.
name: paper_r10_noise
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
seed: 7
disturbances:
  motor_noise: {sigma: 0.1, hold: 0.001}
