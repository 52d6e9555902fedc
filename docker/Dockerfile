# fieldsimd on Debian 12. The build uses the same script as a developer
# machine (scripts/install-deps.sh), so what works outside Docker works here.
#
#   docker build -f docker/Dockerfile -t fieldsim .
#   docker run --rm -p 8080:8080 -v $PWD/my-fieldsimd.json:/etc/fieldsim/fieldsimd.json fieldsim
#
# Two stages: a build stage with the -dev packages, and a runtime stage with
# only the shared libraries fieldsimd links.
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates make \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN sh scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFS_WERROR=OFF \
    && cmake --build build -j"$(nproc)" \
    && mkdir -p /opt/fieldsim/bin /opt/fieldsim/share/fieldsim \
    && cp build/server/fieldsimd build/server/modeltool/fieldsim-model /opt/fieldsim/bin/ \
    && find build/clients -maxdepth 2 -type f -name 'fieldsim-*' -perm -u+x -exec cp {} /opt/fieldsim/bin/ \; \
    && mkdir -p /opt/fieldsim/share/fieldsim/clients /etc/fieldsim \
    && cp -r config /opt/fieldsim/share/fieldsim/ \
    && cp -r clients/web /opt/fieldsim/share/fieldsim/clients/ \
    && cp docker/fieldsimd.json /etc/fieldsim/fieldsimd.json

FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
        libddsc0debian libwebsockets17 libjansson4 libmujoco2.2.2 libsdl2-2.0-0 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/fieldsim /opt/fieldsim
COPY --from=build /etc/fieldsim /etc/fieldsim
ENV PATH=/opt/fieldsim/bin:$PATH \
    CYCLONEDDS_URI=file:///opt/fieldsim/share/fieldsim/config/cyclonedds-lan.xml
WORKDIR /opt/fieldsim/share/fieldsim
EXPOSE 8080
# In a container the gateway must listen beyond loopback to be reachable,
# which the gateway allows only with tokens: docker/fieldsimd.json carries
# example tokens — mount your own over /etc/fieldsim/fieldsimd.json.
CMD ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json"]
