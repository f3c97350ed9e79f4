# Demo `optimize`: the R = 10 gain optimisation (LD_LBFGS, ensemble finite differences) driven by
# fjr-optimizer over two lanes, each lane three node containers (plant, reference, controller):
# seven containers on one internal bridge network, UDP only (profiles/fastdds_compose.xml).
# The optimiser discovers both lanes from their status announcements, runs one episode at a
# time and shuts the lanes down at the end. Results: $FJR_OUT/optimize/ (summary.json,
# history.csv, trace.csv of the best gains, convergence.png and the trace plots).
#   scripts/demo optimize       # or: docker-compose -f docker/optimize.yaml -p fjr-optimize
#                               #       up --exit-code-from optimizer
version: "3.8"
x-fjr: &fjr
  image: ${FJR_IMAGE:-fjr:latest}
  build: {context: .., dockerfile: docker/Dockerfile, network: host}
  user: "${FJR_UID:-0}:${FJR_GID:-0}"
  networks: [fjrnet]
  init: true
  stop_grace_period: 5s
x-lane0: &lane0 [--lane, "0", --domain, "42", --profile, "profiles/fastdds_compose.xml#fjr_compose"]
x-lane1: &lane1 [--lane, "1", --domain, "42", --profile, "profiles/fastdds_compose.xml#fjr_compose"]
# A node's container stays 30 s after its program ends, so that the driver, whose exit ends the
# demo, is always the first container to exit (were a node first, compose would stop the
# driver while it still tears down and writes its results); compose then stops the nodes.
services:
  plant0: {<<: *fjr, entrypoint: [sh, -c, 'fjr-plant "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-plant], command: *lane0}
  reference0: {<<: *fjr, entrypoint: [sh, -c, 'fjr-reference "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-reference], command: *lane0}
  controller0: {<<: *fjr, entrypoint: [sh, -c, 'fjr-controller "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-controller], command: *lane0}
  plant1: {<<: *fjr, entrypoint: [sh, -c, 'fjr-plant "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-plant], command: *lane1}
  reference1: {<<: *fjr, entrypoint: [sh, -c, 'fjr-reference "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-reference], command: *lane1}
  controller1: {<<: *fjr, entrypoint: [sh, -c, 'fjr-controller "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-controller], command: *lane1}
  optimizer:
    <<: *fjr
    depends_on: [plant0, reference0, controller0, plant1, reference1, controller1]
    volumes: ["${FJR_OUT:-../out/docker}:/out"]
    command: [fjr-optimizer, --scenario, scenarios/compose_r10.yaml, --out, /out/optimize, --lanes, "2"]
networks:
  fjrnet:
    driver: bridge
    internal: true
