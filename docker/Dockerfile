# dptune images (Debian 12). scripts/containers builds them and runs the compose deployment end to
# end (docs/cluster.md); by hand, from the repository root, with Debian's client (docker.io):
#   /usr/bin/docker build -f docker/Dockerfile -t dptune:0.1.0 .
# Classic builder and BuildKit (DOCKER_BUILDKIT=1) both read the root .dockerignore. The build
# stage runs scripts/bootstrap --build-only (the dptune target and its build dependencies, no
# tests or test tools) into /build, outside the copied source; the runtime stage holds only the
# dptune binary, its shared libraries (libddsc0debian brings the DDS Security plugins) and the
# Cyclone DDS configs.

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
# The context has no .git: `dptune --version` names this commit (scripts/containers passes it).
ARG DPTUNE_GIT_HASH=unknown
WORKDIR /src
COPY . .
RUN BUILD_DIR=/build scripts/bootstrap --build-only

FROM debian:12-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libprotobuf32 libspdlog1.10 libfmt9 libddsc0debian ca-certificates procps \
 && rm -rf /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 dptune \
 && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/dptune --create-home dptune \
 && install -d -o dptune -g dptune /var/lib/dptune/results /etc/dptune/pki
COPY --from=build /build/bin/dptune /usr/local/bin/dptune
COPY --from=build /src/docker/cyclonedds/ /etc/dptune/cyclonedds/
COPY --from=build /src/configs/ /etc/dptune/configs/
USER dptune
WORKDIR /var/lib/dptune
# DDS Security: mount a scripts/make-pki directory (read-only, e.g. a Kubernetes secret) at
# /etc/dptune/pki and add `--security /etc/dptune/pki --identity NAME` to the command.
# Unicast peer discovery by default (bridge networks and Kubernetes have no multicast);
# DDS_PEER1 names the coordinator's host.
ENV CYCLONEDDS_URI=file:///etc/dptune/cyclonedds/unicast-peers.xml
VOLUME ["/var/lib/dptune/results"]
# A process that answers --help has its binary and libraries: the cheapest honest liveness check
# (a worker's DDS health shows in `dptune status` from any participant of the domain). Every 10 s
# so that a new container is "healthy" 10 s after it starts (Docker 20.10 has no --start-interval).
HEALTHCHECK --interval=10s --timeout=5s --retries=3 CMD ["dptune", "--help"]
ENTRYPOINT ["dptune"]
CMD ["--help"]
