# photonmapd image for Kubernetes (deploy/kubernetes). Two stages: build with
# only the compile dependencies (docker/build-packages.txt) and a ccache kept
# in a build cache mount, run on Debian 12 slim with only the runtime
# libraries (docker/runtime-packages.txt) and the installed binaries, which
# find libphotonmap.so through their RPATH ($ORIGIN/../lib). Docker (BuildKit)
# or Podman builds it; CI builds it with Podman and checks the result from the
# image's own root (scripts/image-build.sh, docs/deploy.md).

FROM debian:12 AS build
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
WORKDIR /src/photonmap
# The package list first, so that a source change does not reinstall the toolchain.
COPY docker/build-packages.txt /tmp/build-packages.txt
RUN apt-get update \
 && grep -v '^#' /tmp/build-packages.txt | DEBIAN_FRONTEND=noninteractive xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/build-packages.txt
COPY . .
# ccache's store survives between image builds in a cache mount, so a build
# after a source change recompiles only what changed (the project is C++ only).
ENV CCACHE_DIR=/root/.cache/ccache
RUN --mount=type=cache,target=/root/.cache/ccache \
    ccache --zero-stats >/dev/null \
 && cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/opt/photonmap \
      -DPHOTONMAP_BUILD_TESTS=OFF -DPHOTONMAP_BUILD_BENCH=OFF -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
 && cmake --build /build \
 && ccache --show-stats \
 && DESTDIR=/stage cmake --install /build

FROM debian:12-slim AS runtime
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
COPY docker/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && grep -v '^#' /tmp/runtime-packages.txt | xargs apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt
RUN groupadd --system --gid 10001 photonmap \
 && useradd --system --uid 10001 --gid photonmap --home-dir /var/lib/photonmap --shell /usr/sbin/nologin photonmap \
 && mkdir -p /var/lib/photonmap \
 && chown photonmap:photonmap /var/lib/photonmap
COPY --from=build /stage/opt/photonmap /opt/photonmap
# Numeric, so that Kubernetes' runAsNonRoot can verify it.
USER 10001:10001
VOLUME ["/var/lib/photonmap"]
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/healthz"]
ENTRYPOINT ["/opt/photonmap/bin/photonmapd"]
# Inside a container the service must listen beyond loopback.
CMD ["--host", "0.0.0.0", "--port", "8080", "--data-dir", "/var/lib/photonmap"]
