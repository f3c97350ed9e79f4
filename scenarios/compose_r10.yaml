# The paper's R = 10 case for the Docker demos (docker/paper.yaml, docker/optimize.yaml,
# docker/secure.yaml): the nodes talk UDP over the compose network through an explicit profile
# (the default is loopback-only). Not for use on a bare host.
name: compose_r10
T: 7.0
h: 0.001
gains: [3.28, -703.66, 1416.4, 25.2]
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
dds: {domain: 42, profile: "../profiles/fastdds_compose.xml#fjr_compose", lanes: 1}   # the profile sets the transports
