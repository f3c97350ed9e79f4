# Nine members around the paper's R = 10 gains; one episode advances all of them.
# Member 0 is the paper's point; members 1..8 move one gain at a time: lambda_1 and lambda_4
# by -/+ 5 %, lambda_2 and lambda_3 by only -/+ 0.2 %, because the paper's point lies about
# 0.4 % from the stability boundary of the error matrix (8) along those two (at +0.5 % the
# error dynamics already have an eigenvalue with positive real part).
name: ensemble9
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
seed: 1                 # member m has seed 1 + m
members:
  - {gains: [3.28, -703.66, 1416.4, 25.2]}   # the paper's gains
  - {gains: [3.116, -703.66, 1416.4, 25.2]}   # lambda_1 -5 %
  - {gains: [3.444, -703.66, 1416.4, 25.2]}   # lambda_1 +5 %
  - {gains: [3.28, -702.25268, 1416.4, 25.2]}   # lambda_2 -0.2 %
  - {gains: [3.28, -705.06732, 1416.4, 25.2]}   # lambda_2 +0.2 %
  - {gains: [3.28, -703.66, 1413.5672, 25.2]}   # lambda_3 -0.2 %
  - {gains: [3.28, -703.66, 1419.2328, 25.2]}   # lambda_3 +0.2 %
  - {gains: [3.28, -703.66, 1416.4, 23.94]}   # lambda_4 -5 %
  - {gains: [3.28, -703.66, 1416.4, 26.46]}   # lambda_4 +5 %
