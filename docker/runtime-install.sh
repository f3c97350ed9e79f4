#!/bin/sh
# The runtime packages of the fjr image, shared by both ways of building it (docker/Dockerfile's
# runtime stage, docker/Dockerfile.host from a host build).
#   runtime-install.sh list BINDIR   prints the Debian packages that own the shared libraries the
#                                    programs in BINDIR link (ldd, dpkg -S), one a line; run
#                                    where those programs were built (the build stage, or the
#                                    Debian 12 host whose build/ is staged)
#   runtime-install.sh install FILE  (in the image) installs FILE's packages and Python with
#                                    matplotlib for the plots, iproute2 and nftables for the
#                                    demos, then removes apt's lists, docs, man pages, locales
# python3-munkres and python3-ufolib2 are named so that apt takes them for the alternatives of
# python3-fonttools instead of SciPy (whose Pythran brings a compiler and Boost); SymPy, mpmath
# and unicode-data, which fonttools depends on but matplotlib's PNG output never loads, are
# removed after the install (160 MB).
set -eu
case "${1:-}" in
  list)
    for f in "$2"/*; do ldd "$f"; done | awk '/=> \//{print $3}' | sort -u |
      while read -r lib; do dpkg -S "$(readlink -f "$lib")" 2>/dev/null || dpkg -S "$lib"; done |
      cut -d: -f1 | sort -u
    ;;
  install)
    export DEBIAN_FRONTEND=noninteractive
    # Retries are for the mirror only (a dropped connection); a missing package still fails.
    apt="apt-get -o Acquire::Retries=3 -o Acquire::Languages=none -qq"
    $apt update
    # shellcheck disable=SC2046  # one package a word
    $apt install -y --no-install-recommends $(cat "$2") \
      python3 python3-matplotlib python3-munkres python3-ufolib2 iproute2 nftables
    dpkg --remove --force-depends python3-sympy python3-mpmath unicode-data >/dev/null
    apt-get clean
    rm -rf /var/lib/apt/lists/* /usr/share/doc/* /usr/share/man/* /usr/share/locale/*
    ;;
  *)
    echo "usage: runtime-install.sh list BINDIR | install FILE" >&2
    exit 2
    ;;
esac
