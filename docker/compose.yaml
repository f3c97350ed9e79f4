# One lane (plant, reference, controller) and the optimiser as four containers on a private
# bridge network, the way a plant would run on another machine. Validate without an engine:
#   docker-compose -f docker/compose.yaml config
# Run (needs a Docker engine):  docker-compose -f docker/compose.yaml up --build
# The nodes use docker/fastdds_compose.xml (UDP on the compose network), passed explicitly: the
# project's default participants are loopback-only and would not reach the other containers.
version: "3.8"
x-fjr: &fjr
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: fjr:latest
  networks: [fjrnet]
  volumes:
    - ../out:/opt/fjr/out
  init: true
  stop_signal: SIGTERM
  stop_grace_period: 5s
services:
  plant:
    <<: *fjr
    command: ["fjr-plant", "--lane", "0", "--domain", "42", "--profile", "/opt/fjr/docker/fastdds_compose.xml"]
  reference:
    <<: *fjr
    command: ["fjr-reference", "--lane", "0", "--domain", "42", "--profile", "/opt/fjr/docker/fastdds_compose.xml"]
  controller:
    <<: *fjr
    command: ["fjr-controller", "--lane", "0", "--domain", "42", "--profile", "/opt/fjr/docker/fastdds_compose.xml"]
  optimizer:
    <<: *fjr
    depends_on: [plant, reference, controller]
    command: ["fjr-optimizer", "--scenario", "/opt/fjr/scenarios/compose_r10.yaml", "--out", "/opt/fjr/out/compose_optimize", "--domain", "42", "--lanes", "1", "--no-plot"]
networks:
  fjrnet:
    driver: bridge
    internal: true
