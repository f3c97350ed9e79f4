# docker/remote-plant.yaml's scenario: the paper's R = 10 case with the remote-plant profile
# (UDP on the containers' interfaces, unicast initial peers at the demo's fixed addresses) and a
# short optimisation: no restarts, at most 30 evaluations, no polish (about 30 episodes), enough for
# the router to drop some thousand datagrams that the loop's resends repair. Not for use on a
# bare host over DDS (the peers are the demo's); `fjr optimize --in-process` of it is the
# demo's reference.
name: remote_plant
T: 7.0
h: 0.001
gains: [3.28, -703.66, 1416.4, 25.2]
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
dds: {domain: 42, profile: "../profiles/fastdds_remote_plant.xml#fjr_remote_plant", lanes: 1}
optimizer: {max_evals: 30, restarts: 0, finish: none}
