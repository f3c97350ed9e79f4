# Demo `remote-plant`: the plant on a network of its own (plantnet, 10.77.12.0/24) reached only
# through a router container; reference, controller and the optimiser on the controller side
# (control, 10.77.11.0/24). The router forwards between the two and drops a share of the UDP
# datagrams it forwards (nftables, FJR_LOSS_PERCENT, default 5 %); multicast discovery does not
# cross it, so every participant announces itself to the fixed addresses of
# profiles/fastdds_remote_plant.xml (unicast initial peers). fjr-optimizer on the controller
# side runs a short R = 10 gain optimisation (scenarios/remote_plant.yaml: no restarts, at most
# 30 evaluations, about 30 episodes) over that one lane; the loop's resends keep every J
# bit-identical to the in-process run. Results: $FJR_OUT/remote-plant/ (summary.json,
# history.csv, trace.csv, plots, router.txt: the router's counters).
# Both networks are internal; the containers that set routes or firewall rules have NET_ADMIN.
#   scripts/demo remote-plant   # or: docker-compose -f docker/remote-plant.yaml
#                               #       -p fjr-remote-plant up --exit-code-from optimizer
version: "3.8"
x-fjr: &fjr
  image: ${FJR_IMAGE:-fjr:latest}
  build: {context: .., dockerfile: docker/Dockerfile, network: host}
  init: true
  stop_grace_period: 5s
x-node: &node [--lane, "0", --domain, "42", --profile, "profiles/fastdds_remote_plant.xml#fjr_remote_plant"]
# A node's container stays 30 s after its program ends, so that the driver, whose exit ends the
# demo, is always the first container to exit (were a node first, compose would stop the
# driver while it still tears down and writes its results); compose then stops the nodes.
services:
  router:
    <<: *fjr
    cap_add: [NET_ADMIN]
    sysctls: {net.ipv4.ip_forward: "1"}
    networks:
      control: {ipv4_address: 10.77.11.254}
      plantnet: {ipv4_address: 10.77.12.254}
    volumes: ["${FJR_OUT:-../out/docker}:/out"]
    environment: {LOSS: "${FJR_LOSS_PERCENT:-5}", OWNER: "${FJR_UID:-0}:${FJR_GID:-0}"}
    entrypoint: [sh, -c]
    command:
      - |
        set -e
        nft add table ip fjr
        nft add chain ip fjr forward '{ type filter hook forward priority 0; policy accept; }'
        nft add counter ip fjr udp_forwarded
        nft add counter ip fjr udp_dropped
        nft add rule ip fjr forward meta l4proto udp counter name udp_forwarded
        nft add rule ip fjr forward meta l4proto udp numgen random mod 100 '<' "$$LOSS" counter name udp_dropped drop
        echo "router: forwarding 10.77.11.0/24 <-> 10.77.12.0/24, dropping $$LOSS % of UDP"
        report() {
          { echo "router: dropping $$LOSS % of the UDP datagrams it forwards";
            nft list counters table ip fjr | grep -E 'counter|packets'; } > /out/remote-plant/router.txt
          chown "$$OWNER" /out/remote-plant/router.txt
          exit 0
        }
        trap report TERM INT
        sleep infinity &
        wait
  plant:
    <<: *fjr
    cap_add: [NET_ADMIN]
    depends_on: [router]
    networks:
      plantnet: {ipv4_address: 10.77.12.10}
    entrypoint: [sh, -c, 'ip route add 10.77.11.0/24 via 10.77.12.254 || exit 2; fjr-plant "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-plant]
    command: *node
  reference:
    <<: *fjr
    cap_add: [NET_ADMIN]
    depends_on: [router]
    networks:
      control: {ipv4_address: 10.77.11.11}
    entrypoint: [sh, -c, 'ip route add 10.77.12.0/24 via 10.77.11.254 || exit 2; fjr-reference "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-reference]
    command: *node
  controller:
    <<: *fjr
    cap_add: [NET_ADMIN]
    depends_on: [router]
    networks:
      control: {ipv4_address: 10.77.11.12}
    entrypoint: [sh, -c, 'ip route add 10.77.12.0/24 via 10.77.11.254 || exit 2; fjr-controller "$$@"; rc=$$?; sleep 30; exit $$rc', fjr-controller]
    command: *node
  optimizer:
    <<: *fjr
    cap_add: [NET_ADMIN]
    depends_on: [router, plant, reference, controller]
    networks:
      control: {ipv4_address: 10.77.11.13}
    volumes: ["${FJR_OUT:-../out/docker}:/out"]
    environment: {OWNER: "${FJR_UID:-0}:${FJR_GID:-0}"}
    entrypoint: [sh, -c]
    command:
      - |
        ip route add 10.77.12.0/24 via 10.77.11.254 || exit 2
        fjr-optimizer --scenario scenarios/remote_plant.yaml --lanes 1 --out /out/remote-plant
        rc=$$?
        chown -R "$$OWNER" /out/remote-plant
        exit $$rc
networks:
  control:
    driver: bridge
    internal: true
    ipam: {config: [{subnet: 10.77.11.0/24}]}
  plantnet:
    driver: bridge
    internal: true
    ipam: {config: [{subnet: 10.77.12.0/24}]}
