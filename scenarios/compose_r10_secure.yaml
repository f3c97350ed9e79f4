# docker/secure.yaml's scenario: compose_r10.yaml (the paper's R = 10 case over the UDP profile
# of the compose network) with DDS-Security on. ../sec is the demo's volume, which
# `fjr security init` fills before the nodes start (on a host: `fjr security init sec` in the
# repository root). Secured discovery takes 1-3 s per pair of participants, hence the longer
# ready_timeout. Not for use on a bare host (the profile uses every interface).
name: compose_r10_secure
T: 7.0
h: 0.001
gains: [3.28, -703.66, 1416.4, 25.2]
cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}
dds: {domain: 42, profile: "../profiles/fastdds_compose.xml#fjr_compose", lanes: 1, security: "../sec", ready_timeout: 30}
