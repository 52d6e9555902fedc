# fieldsim in a container: one image for every role (a sim host, a
# gateway, a host with both), built from this tree.
#
#   sh scripts/docker-base.sh            # only where no registry is reachable
#   docker build -f docker/Dockerfile -t fieldsim .
#   docker run --rm -p 8080:8080 \
#       -v $PWD/tokens.json:/run/secrets/fieldsim_tokens:ro \
#       -v $PWD/server.pem:/run/secrets/fieldsim_tls_cert:ro \
#       -v $PWD/server.key:/run/secrets/fieldsim_tls_key:ro fieldsim
# (scripts/make-tokens.sh and scripts/make-selfsigned.sh make those files.)
#
# Two stages: the build stage has the compilers and -dev packages of
# `install-deps.sh run` (never the test tools: no Chromium, clang, gnuplot);
# the runtime stage has the shared libraries the server programs link, the
# installed tree (cmake --install, component "runtime") and nothing else.
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN apt-get update -qq && sh scripts/install-deps.sh run && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt ./
COPY cmake cmake
COPY packaging packaging
COPY server server
COPY clients clients
COPY config config
COPY idl idl
COPY docs docs
COPY README.md ./
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFS_TESTS=OFF -DFS_WERROR=OFF \
        -DCMAKE_INSTALL_PREFIX=/usr/local >/dev/null \
    && cmake --build build -j"$(nproc)" \
    && DESTDIR=/stage cmake --install build --component runtime >/dev/null

FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        libddsc0debian libwebsockets17 libjansson4 libzstd1 zlib1g \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin fieldsim
COPY --from=build /stage/usr/local /usr/local
COPY docker/fieldsimd.json /etc/fieldsim/fieldsimd.json
RUN ldconfig
# The LAN Cyclone config as shipped: multicast discovery on the container
# network.
ENV CYCLONEDDS_URI=file:///usr/local/share/fieldsim/config/cyclonedds-lan.xml \
    FIELDSIM_HEALTH_PORT=9100
USER fieldsim
EXPOSE 8080
# GET /healthz on the metrics port (plain HTTP on loopback, whatever the
# gateway's TLS and tokens; every role runs it) with bash's /dev/tcp: no
# curl in the image. "ok" means the process serves HTTP: its engine, DDS
# participant and (when configured) gateway started.
HEALTHCHECK --interval=5s --timeout=3s --start-period=5s --retries=3 \
    CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/${FIELDSIM_HEALTH_PORT} && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && grep -q '^ok' <&3"]
CMD ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json", "--metrics-port", "9100"]
