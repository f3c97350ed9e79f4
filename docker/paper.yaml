# Demo `paper`: one episode of the paper's R = 10 case (gains [3.28, -703.66, 1416.4, 25.2],
# zero-order hold at h = 1 ms) with plant, reference and controller in three containers and
# the client (`fjr run --external plant,reference,controller`) in a fourth, on one internal
# bridge network, UDP only (profiles/fastdds_compose.xml). The client claims the free-standing
# nodes of lane 0, runs the episode, collects the result and the trace over DDS and writes
# $FJR_OUT/paper/ (summary.json, trace.csv, states.png, errors.png, input.png).
#   scripts/demo paper          # or: docker-compose -f docker/paper.yaml -p fjr-paper
#                               #       up --exit-code-from client
version: "3.8"
x-fjr: &fjr
  image: ${FJR_IMAGE:-fjr:latest}
  build: {context: .., dockerfile: docker/Dockerfile, network: host}
  user: "${FJR_UID:-0}:${FJR_GID:-0}"
  networks: [fjrnet]
  init: true
  stop_grace_period: 5s
x-node: &node [--lane, "0", --domain, "42", --profile, "profiles/fastdds_compose.xml#fjr_compose"]
# A node's container stays 30 s after its program ends, so that the driver, whose exit ends the
# demo, is always the first container to exit (were a node first, compose would stop the
# driver while it still tears down and writes its results); compose then stops the nodes.
services:
  plant: {<<: *fjr, entrypoint: [sh, -c, 'fjr-plant "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-plant], command: *node}
  reference: {<<: *fjr, entrypoint: [sh, -c, 'fjr-reference "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-reference], command: *node}
  controller: {<<: *fjr, entrypoint: [sh, -c, 'fjr-controller "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-controller], command: *node}
  client:
    <<: *fjr
    depends_on: [plant, reference, controller]
    volumes: ["${FJR_OUT:-../out/docker}:/out"]
    command: [fjr, run, scenarios/compose_r10.yaml, --external, "plant,reference,controller", --out, /out/paper]
networks:
  fjrnet:
    driver: bridge
    internal: true
