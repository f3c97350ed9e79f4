# fjr in two stages, both Debian 12 (bookworm) with Debian's own packages.
#   build:   the project's scripts/setup installs the toolchain and every -dev package, builds
#            (no tests, no benchmarks) and `cmake --install`s into /opt/fjr;
#   runtime: only the shared libraries the installed programs link (found with ldd in the build
#            stage), Python with matplotlib for the plots, iproute2 and nftables for the demos
#            (python3-munkres and python3-ufolib2 are named so that apt takes them for the
#            alternatives of python3-fonttools instead of SciPy, whose Pythran would bring a
#            compiler and Boost; SymPy, mpmath and unicode-data, which fonttools depends on but
#            matplotlib's PNG output never loads, are removed after the install: 160 MB),
#            and /opt/fjr: bin/ (fjr, fjr-plant, fjr-reference, fjr-controller, fjr-optimizer)
#            and share/fjr/ (plot_run.py, paper_report.py, scenarios/, profiles/).
# Build from the repository root (the engine here runs without iptables, hence host network):
#   docker build --network host -t fjr:latest -f docker/Dockerfile .
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The package layer depends on scripts/setup only, so source changes do not repeat it.
COPY scripts/setup scripts/setup
RUN scripts/setup --deps-only && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN FJR_CMAKE_ARGS="-DFJR_BUILD_TESTS=OFF -DFJR_BUILD_BENCH=OFF" scripts/setup --no-install \
 && cmake --install build --prefix /opt/fjr --strip \
 && for f in /opt/fjr/bin/*; do ldd "$f"; done | awk '/=> \//{print $3}' | sort -u \
    | while read -r lib; do dpkg -S "$(readlink -f "$lib")" 2>/dev/null || dpkg -S "$lib"; done \
    | cut -d: -f1 | sort -u > /opt/runtime-packages.txt \
 && echo "runtime packages: $(tr '\n' ' ' < /opt/runtime-packages.txt)"

FROM debian:12 AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /opt/runtime-packages.txt /opt/runtime-packages.txt
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends $(cat /opt/runtime-packages.txt) \
      python3 python3-matplotlib python3-munkres python3-ufolib2 iproute2 nftables \
 && dpkg --remove --force-depends python3-sympy python3-mpmath unicode-data \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /usr/share/doc/* /usr/share/man/* /usr/share/locale/*
COPY --from=build /opt/fjr /opt/fjr
ENV PATH=/opt/fjr/bin:$PATH MPLBACKEND=Agg MPLCONFIGDIR=/tmp/matplotlib
WORKDIR /opt/fjr/share/fjr
CMD ["fjr", "--help"]
