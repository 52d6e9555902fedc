# Two simulation hosts and a gateway in one DDS domain, one image for all.
# DDS is the distributed engine; the gateway is a DDS participant like any
# other client, so the browser station sees and drives every instance on
# both hosts. Each sim host has its own server id.
#
#   sh scripts/docker-base.sh                       # no registry reachable
#   docker build -f docker/Dockerfile -t fieldsim .
#   sh scripts/make-tokens.sh docker/secrets/tokens.json admin:instructor operator:station-1
#   sh scripts/make-selfsigned.sh docker/secrets    # cert.pem, key.pem
#   chmod a+r docker/secrets/*     # the image runs as its own user "fieldsim"
#   docker-compose -f docker/compose.yaml up -d
#   open https://localhost:8080/                    (a token from tokens.json)
#
# Secrets are files mounted at /run/secrets/<name> (docker/fieldsimd.json
# reads them there); FIELDSIM_SECRETS names their directory. The network is
# on the benchmark range 198.19.0.0/16 (never a private range).
version: "3.8"
x-fieldsim: &fieldsim
  image: ${FIELDSIM_IMAGE:-fieldsim}
  networks: [dds]
  stop_grace_period: 5s
services:
  sim-a:
    <<: *fieldsim
    command: ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json", "--no-gateway",
              "--server-id", "1", "--metrics-port", "9100"]
  sim-b:
    <<: *fieldsim
    command: ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json", "--no-gateway",
              "--server-id", "2", "--metrics-port", "9100"]
  gateway:
    <<: *fieldsim
    command: ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json", "--gateway-only",
              "--metrics-port", "9100"]
    secrets: [fieldsim_tokens, fieldsim_tls_cert, fieldsim_tls_key]
    ports: ["${FIELDSIM_PORT:-127.0.0.1:8080}:8080"]
secrets:
  fieldsim_tokens:
    file: ${FIELDSIM_SECRETS:-./secrets}/tokens.json
  fieldsim_tls_cert:
    file: ${FIELDSIM_SECRETS:-./secrets}/cert.pem
  fieldsim_tls_key:
    file: ${FIELDSIM_SECRETS:-./secrets}/key.pem
networks:
  dds:
    ipam:
      config:
        - subnet: ${FIELDSIM_SUBNET:-198.19.200.0/24}
