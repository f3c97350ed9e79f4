# shellcheck shell=bash
# Shared by scripts/demo and scripts/test-docker (sourced, not run): the Docker engine, the
# debian:12 base image, the fjr image (from a host build or from source) and the compose
# command. Everything is bash; every function prints what it does on stderr and returns
# non-zero on failure. Every step that waits on something outside (apt, the mirror, the
# engine) is bounded by `timeout`.

FJR_IMAGE="${FJR_IMAGE:-fjr:latest}"
FJR_DOCKERD_PID=""   # set when fjr_engine_start started a daemon (fjr_engine_stop stops it)
export FJR_BASE_MADE=0   # 1 when fjr_base_image made or pulled debian:12 in this shell
# The debootstrap tarball of debian:12 is kept here (at most FJR_BASE_CACHE_DAYS days old) so
# that a second run imports it instead of bootstrapping again.
FJR_CACHE_DIR="${FJR_CACHE_DIR:-${XDG_CACHE_HOME:-${HOME:-/root}/.cache}/fjr}"
FJR_BASE_CACHE_DAYS="${FJR_BASE_CACHE_DAYS:-7}"

fjr_log() { echo "== $*" >&2; }

# fjr_retry N DELAY CMD...: runs CMD up to N times, DELAY s apart, until it succeeds. Only for
# infrastructure (apt, the mirror, the engine's start), never for a result.
fjr_retry() {
  local n="$1" delay="$2" i
  shift 2
  for i in $(seq 1 "$n"); do
    "$@" && return 0
    [ "$i" -lt "$n" ] && { fjr_log "attempt $i of $n failed: $1; again in $delay s"; sleep "$delay"; }
  done
  return 1
}

fjr_sudo() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

# Installs docker.io, docker-compose and debootstrap (Debian packages) when a tool is missing.
# `docker` alone may be a client without an engine: the daemon comes with docker.io.
fjr_docker_install() {
  local missing=()
  if ! command -v dockerd >/dev/null 2>&1 && ! timeout --foreground 20 docker info >/dev/null 2>&1; then
    missing+=(docker.io)
  elif ! command -v docker >/dev/null 2>&1; then
    missing+=(docker.io)
  fi
  command -v docker-compose >/dev/null 2>&1 || docker compose version >/dev/null 2>&1 ||
    missing+=(docker-compose)
  command -v debootstrap >/dev/null 2>&1 || missing+=(debootstrap)
  [ "${#missing[@]}" -eq 0 ] && return 0
  fjr_log "installing Debian packages: ${missing[*]}"
  fjr_retry 3 10 fjr_sudo timeout --foreground 300 apt-get update -qq || { echo "apt-get update failed" >&2; return 1; }
  fjr_retry 3 10 fjr_sudo env DEBIAN_FRONTEND=noninteractive timeout --foreground 600 \
    apt-get install -y -qq --no-install-recommends -o Acquire::Retries=3 "${missing[@]}" >/dev/null ||
    { echo "apt-get install ${missing[*]} failed" >&2; return 1; }
}

# The compose command: Compose v2 (`docker compose`) when present, else Debian's docker-compose.
fjr_compose() {
  if docker compose version >/dev/null 2>&1; then docker compose "$@"; else docker-compose "$@"; fi
}

# One attempt at starting dockerd (see fjr_engine_start).
fjr_engine_start_once() {
  local log="$1"
  # In a session of its own: a signal to the caller's process group (Ctrl-C, `timeout`) leaves
  # it running until fjr_engine_stop, so that the cleanup can still talk to it.
  setsid dockerd --iptables=false --ip-masq=false --ip-forward=false --bridge=none >>"$log" 2>&1 &
  FJR_DOCKERD_PID=$!
  for _ in $(seq 1 90); do
    timeout --foreground 5 docker info >/dev/null 2>&1 && return 0
    kill -0 "$FJR_DOCKERD_PID" 2>/dev/null || break
    sleep 0.5
  done
  echo "dockerd did not answer within 45 s (see $log)" >&2
  fjr_engine_stop
  return 1
}

# Starts dockerd when no engine answers, without iptables, NAT, IP forwarding or the default
# bridge (no route out of the machine for containers; the demos' own networks are internal and
# builds use the host network); its log goes to $1. Sets FJR_DOCKERD_PID. Two attempts.
fjr_engine_start() {
  local log="$1"
  timeout --foreground 20 docker info >/dev/null 2>&1 && return 0
  command -v dockerd >/dev/null 2>&1 || { echo "no dockerd: install docker.io" >&2; return 1; }
  fjr_log "starting dockerd --iptables=false --ip-masq=false --ip-forward=false --bridge=none (log: $log)"
  fjr_retry 2 5 fjr_engine_start_once "$log"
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

# The Debian mirror apt uses on this machine (for debootstrap).
fjr_debian_mirror() {
  local m
  m=$(grep -hoE '^(URIs:|deb) +[a-z]+://[^ ]+/debian/?( |$)' /etc/apt/sources.list \
    /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list 2>/dev/null |
    awk '{print $2}' | head -n1)
  echo "${m:-http://deb.debian.org/debian}"
}

# Makes the debootstrap tarball $1 (minbase bookworm from this machine's mirror, with apt's
# sources of this machine, as Docker Hub's image: dpkg without fsync, no translations).
fjr_debootstrap_tar() {
  local tar="$1" root mirror f
  mirror=$(fjr_debian_mirror)
  root=$(mktemp -d /tmp/fjr-debian12.XXXXXX)
  fjr_log "debootstrap --variant=minbase bookworm from $mirror (log: $root.log)"
  if ! timeout --foreground 900 debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1; then
    tail -n 5 "$root.log" >&2
    echo "debootstrap failed (see $root.log)" >&2
    rm -rf "$root"
    return 1
  fi
  for f in /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] && grep -qE 'debian(-security)?/?( |$)' "$f" && cp "$f" "$root/etc/apt/sources.list.d/"
  done
  [ -n "$(ls "$root/etc/apt/sources.list.d/" 2>/dev/null)" ] && rm -f "$root/etc/apt/sources.list"
  echo force-unsafe-io >"$root/etc/dpkg/dpkg.cfg.d/docker-apt-speedup"
  echo 'Acquire::Languages "none";' >"$root/etc/apt/apt.conf.d/docker-no-languages"
  rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/cache/apt/*.bin "$root"/var/lib/apt/lists/*
  mkdir -p "$(dirname "$tar")"
  local rc=0
  tar -C "$root" -cf "$tar.part" . && mv "$tar.part" "$tar" || rc=1
  rm -rf "$root" "$root.log"
  return $rc
}

# debian:12 for the Dockerfiles' FROM: present, or pulled, or (only when the pull fails, e.g. no
# Docker Hub) imported from a debootstrap tarball: the cached one when it is recent, else a new
# one (FJR_CACHE_DIR). Sets FJR_BASE_MADE=1 when it pulled or imported the image.
fjr_base_image() {
  docker image inspect debian:12 >/dev/null 2>&1 && return 0
  fjr_log "docker pull debian:12"
  if timeout --foreground 90 docker pull -q debian:12 >/dev/null 2>&1; then FJR_BASE_MADE=1; return 0; fi
  local tar="$FJR_CACHE_DIR/debian12-minbase.tar"
  if [ -f "$tar" ] && [ -n "$(find "$tar" -mtime -"$FJR_BASE_CACHE_DAYS" 2>/dev/null)" ]; then
    fjr_log "the pull failed: importing debian:12 from the cached debootstrap tarball $tar"
  else
    fjr_log "the pull failed: making debian:12 with debootstrap"
    fjr_retry 2 10 fjr_debootstrap_tar "$tar" || return 1
  fi
  timeout --foreground 300 docker import "$tar" debian:12 >/dev/null || { echo "docker import $tar failed" >&2; return 1; }
  FJR_BASE_MADE=1
}

# Checks that $1/build is a Release build of fjr on Debian 12 (the image is Debian 12 with the
# same packages) and brings the installed programs up to date (ninja: a no-op when they are).
fjr_host_build_check() {
  local root="$1" id="" ver=""
  # shellcheck disable=SC1091
  [ -r /etc/os-release ] && { id=$(. /etc/os-release && echo "$ID"); ver=$(. /etc/os-release && echo "$VERSION_ID"); }
  if [ "$id" != debian ] || [ "$ver" != 12 ]; then
    echo "the host build path needs Debian 12 (this is ${id:-?} ${ver:-?}): build from source instead (--from-source)" >&2
    return 2
  fi
  local type
  type=$(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$root/build/CMakeCache.txt" 2>/dev/null)
  if [ "$type" != Release ]; then
    echo "$root/build is a '${type:-?}' build, the image needs Release: scripts/setup makes one, or use --from-source" >&2
    return 2
  fi
  cmake --build "$root/build" -j"${FJR_JOBS:-2}" --target fjr fjr-plant fjr-reference fjr-controller \
    fjr-optimizer fjr-listen >/dev/null ||
    { echo "cmake --build $root/build failed" >&2; return 1; }
}

# Stages $1/build for docker/Dockerfile.host in $2 (made anew): the stripped install in $2/fjr,
# the runtime packages (docker/runtime-install.sh list, on this host), the install script and
# the Dockerfile. Nothing else goes into that context.
fjr_stage_host_build() {
  local root="$1" stage="$2"
  rm -rf "$stage" && mkdir -p "$stage" || return 1
  cmake --install "$root/build" --prefix "$stage/fjr" --strip >"$stage.install.log" 2>&1 ||
    { cat "$stage.install.log" >&2; echo "cmake --install $root/build failed" >&2; return 1; }
  if ! sh "$root/docker/runtime-install.sh" list "$stage/fjr/bin" >"$stage/runtime-packages.txt" ||
    [ ! -s "$stage/runtime-packages.txt" ]; then
    echo "could not find the packages of the libraries of $stage/fjr/bin (ldd, dpkg -S)" >&2
    return 1
  fi
  cp "$root/docker/runtime-install.sh" "$stage/" && cp "$root/docker/Dockerfile.host" "$stage/Dockerfile"
}

# Builds $FJR_IMAGE from a staging folder $1 that fjr_stage_host_build made (docker/Dockerfile.host;
# host network: the build's apt reaches the mirror even where the engine runs without iptables).
# Two attempts (the mirror); the classic builder keeps finished layers, so the second resumes.
fjr_image_build_staged() {
  local stage="$1"
  fjr_base_image || return 1
  fjr_log "docker build -t $FJR_IMAGE -f docker/Dockerfile.host $stage (network host)"
  fjr_retry 2 10 env DOCKER_BUILDKIT=0 timeout --foreground "${FJR_BUILD_TIMEOUT:-1200}" \
    docker build --network host -t "$FJR_IMAGE" "$stage"
}

# Builds $FJR_IMAGE. $1 = the repository root, $2 = host | source:
#   host    docker/Dockerfile.host from $1/build, staged in $1/build/docker-stage ($1/build must
#           be a Release build on Debian 12: fjr_host_build_check)
#   source  docker/Dockerfile: the multi-stage build from source, context $1 (two attempts)
fjr_image_build() {
  local root="$1" how="${2:-source}"
  case "$how" in
    host)
      local stage="$root/build/docker-stage"
      fjr_host_build_check "$root" && fjr_stage_host_build "$root" "$stage" &&
        fjr_image_build_staged "$stage"
      ;;
    source)
      fjr_base_image || return 1
      fjr_log "docker build -t $FJR_IMAGE -f docker/Dockerfile (from source, network host)"
      fjr_retry 2 10 env DOCKER_BUILDKIT=0 timeout --foreground "${FJR_BUILD_TIMEOUT:-3600}" \
        docker build --network host -t "$FJR_IMAGE" -f "$root/docker/Dockerfile" "$root"
      ;;
    *) echo "fjr_image_build: host or source, not '$how'" >&2; return 2 ;;
  esac
}
