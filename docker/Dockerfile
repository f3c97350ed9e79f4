# fjr on Debian 12: every dependency from Debian's packages, built by the project's own script.
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /opt/fjr
COPY . /opt/fjr
RUN scripts/setup && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/fjr/build/apps:$PATH
CMD ["fjr", "--help"]
