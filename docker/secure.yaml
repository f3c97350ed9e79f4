# Demo `secure`: the `paper` demo with DDS-Security on, plus a rogue container. The client
# first makes the security files (`fjr security init sec --lanes 1 --days 1`: two CAs, a
# certificate, key and signed grant per role) in the demo's volume `sec`, which only the
# plant, reference, controller and client mount; the nodes wait for them, then run with
# `--security sec`, and the client runs scenarios/compose_r10.yaml with dds.security set to that
# directory and a 30 s ready_timeout (secured discovery is slower): authenticated,
# access-controlled, encrypted lane 0 over UDP on one internal bridge network.
# The rogue has no certificate: fjr-listen joins domain 42 on the same network with readers on
# every fjr topic and partition, from before the nodes start until the client is done, and
# writes what it saw to rogue.txt ("discovered nothing: 0 writers matched, 0 samples
# received"). Results: $FJR_OUT/secure/ (summary.json, trace.csv, plots, rogue.txt).
# The secured containers run as root (the key files must belong to the user that reads them;
# the volume is root's); the client hands /out/secure to FJR_UID:FJR_GID at the end.
#   scripts/demo secure         # or: docker-compose -f docker/secure.yaml -p fjr-secure
#                               #       up --exit-code-from client
version: "3.8"
x-fjr: &fjr
  image: ${FJR_IMAGE:-fjr:latest}
  build: {context: .., dockerfile: docker/Dockerfile, network: host}
  networks: [fjrnet]
  init: true
  stop_grace_period: 5s
x-node: &node
  <<: *fjr
  volumes: ["sec:/opt/fjr/share/fjr/sec"]
  # The role's program once the client has made the files (sec/.ready), secured; the container
  # stays 30 s after it ends, so that the client is always the first to exit (were a node
  # first, compose would stop the client while it still writes its results).
  entrypoint:
    - sh
    - -c
    - 'until [ -f sec/.ready ]; do sleep 0.2; done; "$$@" --lane 0 --domain 42 --profile profiles/fastdds_compose.xml#fjr_compose --security sec; rc=$$?; sleep 30; exit $$rc'
    - node
services:
  rogue:
    <<: *fjr
    user: "${FJR_UID:-0}:${FJR_GID:-0}"
    volumes: ["${FJR_OUT:-../out/docker}:/out"]
    command: [fjr-listen, --domain, "42", --profile, "profiles/fastdds_compose.xml#fjr_compose",
              --seconds, "600", --out, /out/secure/rogue.txt]
  plant: {<<: *node, depends_on: [rogue], command: [fjr-plant]}
  reference: {<<: *node, depends_on: [rogue], command: [fjr-reference]}
  controller: {<<: *node, depends_on: [rogue], command: [fjr-controller]}
  client:
    <<: *fjr
    depends_on: [rogue, plant, reference, controller]
    volumes: ["sec:/opt/fjr/share/fjr/sec", "${FJR_OUT:-../out/docker}:/out"]
    environment: {OWNER: "${FJR_UID:-0}:${FJR_GID:-0}"}
    entrypoint: [sh, -c]
    command:
      - |
        rm -f sec/.ready
        fjr security init sec --lanes 1 --days 1 --force > /out/secure/security-init.txt || exit 2
        touch sec/.ready
        fjr validate scenarios/compose_r10.yaml |
          sed 's#^  ready_timeout: 10$$#  ready_timeout: 30\n  security: "/opt/fjr/share/fjr/sec"#' > /tmp/secure.yaml
        fjr run /tmp/secure.yaml --external plant,reference,controller --out /out/secure
        rc=$$?
        chown -R "$$OWNER" /out/secure
        exit $$rc
volumes:
  sec: {}
networks:
  fjrnet:
    driver: bridge
    internal: true
