# fjr from source in two stages, both Debian 12 (bookworm) with Debian's own packages
# (docker/Dockerfile.host makes the same runtime image from a Debian 12 host's own build).
#   build:   the project's scripts/setup installs the toolchain and every -dev package, builds
#            (no tests, no benchmarks) and `cmake --install`s into /opt/fjr;
#   runtime: only the shared libraries the installed programs link (found with ldd in the build
#            stage), Python with matplotlib for the plots, iproute2 and nftables for the demos
#            (docker/runtime-install.sh, shared with Dockerfile.host), and /opt/fjr: bin/ (fjr,
#            fjr-plant, fjr-reference, fjr-controller, fjr-optimizer, fjr-listen) and share/fjr/
#            (plot_run.py, paper_report.py, scenarios/, profiles/).
# Build from the repository root (the engine here runs without iptables, hence host network):
#   docker build --network host -t fjr:latest -f docker/Dockerfile .
FROM debian:12 AS build
# Every layer of fjr's images carries org.fjr.stage, so that scripts/test-docker can remove the
# untagged ones it leaves (the classic builder keeps the build stage and the layers of an
# interrupted build): docker image prune --filter label=org.fjr.stage.
LABEL org.fjr.stage=build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The package layer depends on scripts/setup only, so source changes do not repeat it.
COPY scripts/setup scripts/setup
RUN scripts/setup --deps-only && rm -rf /var/lib/apt/lists/*
COPY . /src
COPY docker/runtime-install.sh /opt/runtime-install.sh
RUN FJR_CMAKE_ARGS="-DFJR_BUILD_TESTS=OFF -DFJR_BUILD_BENCH=OFF" scripts/setup --no-install \
 && cmake --install build --prefix /opt/fjr --strip \
 && sh /opt/runtime-install.sh list /opt/fjr/bin > /opt/runtime-packages.txt \
 && echo "runtime packages: $(tr '\n' ' ' < /opt/runtime-packages.txt)"

FROM debian:12 AS runtime
LABEL org.fjr.stage=runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /opt/runtime-packages.txt /opt/runtime-install.sh /tmp/fjr-runtime/
RUN sh /tmp/fjr-runtime/runtime-install.sh install /tmp/fjr-runtime/runtime-packages.txt \
 && rm -rf /tmp/fjr-runtime
COPY --from=build /opt/fjr /opt/fjr
ENV PATH=/opt/fjr/bin:$PATH MPLBACKEND=Agg MPLCONFIGDIR=/tmp/matplotlib
WORKDIR /opt/fjr/share/fjr
CMD ["fjr", "--help"]
