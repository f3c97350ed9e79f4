# The paper's example (R = 10, its gains) with every modelled effect on (docs/studies.md): a
# 2 ms command delay, jitter of up to 2 more steps on 10 % of the commands, 5 % lost commands,
# a +-4 N m actuator with a 2000 N m/s rate limit and a 0.01 N m deadzone, and a 4096-count
# encoder on both angles with a one-step sensor delay. Seed 3.
name: studies_effects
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
seed: 3
disturbances:
  delay: {steps: 2}
  jitter: {max_steps: 2, p: 0.1}
  command_loss: {p: 0.05}
actuator: {saturation: 4.0, rate_limit: 2000.0, deadzone: 0.01}
sensor: {quantization: [0.0015339807878856412, 0, 0.0015339807878856412, 0], delay_steps: 1}
