# shellcheck shell=bash
# Shared by scripts/demo and scripts/test-docker (sourced, not run): the Docker engine, the
# debian:12 base image, the fjr image and the compose command. Everything is bash; every
# function prints what it does on stderr and returns non-zero on failure.

FJR_IMAGE="${FJR_IMAGE:-fjr:latest}"
FJR_DOCKERD_PID=""   # set when fjr_engine_start started a daemon (fjr_engine_stop stops it)

fjr_log() { echo "== $*" >&2; }

# Installs docker.io, docker-compose and debootstrap (Debian packages) when a tool is missing.
fjr_docker_install() {
  local missing=()
  # docker.io brings the client and the daemon; a daemon that already answers needs neither.
  if ! command -v docker >/dev/null 2>&1 || { ! docker info >/dev/null 2>&1 && ! command -v dockerd >/dev/null 2>&1; }; then
    missing+=(docker.io)
  fi
  command -v docker-compose >/dev/null 2>&1 || docker compose version >/dev/null 2>&1 ||
    missing+=(docker-compose)
  command -v debootstrap >/dev/null 2>&1 || missing+=(debootstrap)
  [ "${#missing[@]}" -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  fjr_log "installing Debian packages: ${missing[*]}"
  $sudo apt-get update -qq &&
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
}

# The compose command: Compose v2 (`docker compose`) when present, else Debian's docker-compose.
fjr_compose() {
  if docker compose version >/dev/null 2>&1; then docker compose "$@"; else docker-compose "$@"; fi
}

# Starts dockerd when no engine answers, without iptables, NAT or IP forwarding (no route out of
# the machine for containers, internal networks or not); its log goes to $1. Sets FJR_DOCKERD_PID.
fjr_engine_start() {
  local log="$1"
  docker info >/dev/null 2>&1 && return 0
  command -v dockerd >/dev/null 2>&1 || { echo "no dockerd: install docker.io" >&2; return 1; }
  fjr_log "starting dockerd --iptables=false --ip-masq=false --ip-forward=false (log: $log)"
  dockerd --iptables=false --ip-masq=false --ip-forward=false >"$log" 2>&1 &
  FJR_DOCKERD_PID=$!
  for _ in $(seq 1 60); do
    docker info >/dev/null 2>&1 && return 0
    kill -0 "$FJR_DOCKERD_PID" 2>/dev/null || break
    sleep 0.5
  done
  echo "dockerd did not answer within 30 s (see $log)" >&2
  return 1
}

# Stops the daemon fjr_engine_start started (by its pid), waiting at most 20 s.
fjr_engine_stop() {
  [ -n "$FJR_DOCKERD_PID" ] || return 0
  fjr_log "stopping dockerd (pid $FJR_DOCKERD_PID)"
  kill -TERM "$FJR_DOCKERD_PID" 2>/dev/null || true
  for _ in $(seq 1 40); do
    kill -0 "$FJR_DOCKERD_PID" 2>/dev/null || { FJR_DOCKERD_PID=""; return 0; }
    sleep 0.5
  done
  kill -KILL "$FJR_DOCKERD_PID" 2>/dev/null || true
  FJR_DOCKERD_PID=""
}

# debian:12 for the Dockerfile's FROM: present, or pulled, or (only when the pull fails, e.g. no
# Docker Hub) made here with debootstrap from the Debian mirror apt already uses.
fjr_base_image() {
  docker image inspect debian:12 >/dev/null 2>&1 && return 0
  fjr_log "docker pull debian:12"
  docker pull -q debian:12 >/dev/null 2>&1 && return 0
  local mirror
  mirror=$(grep -hoE '^(URIs:|deb) +[a-z]+://[^ ]+/debian/?( |$)' /etc/apt/sources.list \
    /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list 2>/dev/null |
    awk '{print $2}' | head -n1)
  mirror="${mirror:-http://deb.debian.org/debian}"
  local root
  root=$(mktemp -d /tmp/fjr-debian12.XXXXXX)
  fjr_log "the pull failed: making debian:12 with debootstrap --variant=minbase from $mirror"
  if ! debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1; then
    echo "debootstrap failed (see $root.log)" >&2
    rm -rf "$root"
    return 1
  fi
  # apt inside the image uses the same Debian sources as this machine (bookworm and its
  # updates and security suites), without the downloaded packages and lists.
  local f
  for f in /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] && grep -qE 'debian(-security)?/?( |$)' "$f" && cp "$f" "$root/etc/apt/sources.list.d/"
  done
  [ -n "$(ls "$root/etc/apt/sources.list.d/" 2>/dev/null)" ] && rm -f "$root/etc/apt/sources.list"
  # As in Docker Hub's debian image: dpkg without fsync (a layer is written once) and apt
  # without translations.
  echo force-unsafe-io >"$root/etc/dpkg/dpkg.cfg.d/docker-apt-speedup"
  echo 'Acquire::Languages "none";' >"$root/etc/apt/apt.conf.d/docker-no-languages"
  rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/cache/apt/*.bin "$root"/var/lib/apt/lists/*
  tar -C "$root" -c . | docker import - debian:12 >/dev/null
  local rc=$?
  rm -rf "$root" "$root.log"
  return $rc
}

# Builds $FJR_IMAGE from docker/Dockerfile (host network: the build's apt reaches the mirror
# even where the engine runs without iptables). $1 = the repository root.
fjr_image_build() {
  local root="$1"
  fjr_base_image || return 1
  fjr_log "docker build -t $FJR_IMAGE -f docker/Dockerfile (network host)"
  DOCKER_BUILDKIT=0 docker build --network host -t "$FJR_IMAGE" -f "$root/docker/Dockerfile" "$root"
}
