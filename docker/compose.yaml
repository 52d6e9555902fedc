# A multi-node deployment: two simulation hosts and one gateway in one DDS
# domain. DDS is the distributed engine; the gateway is a DDS participant like
# any other client, so the browser station sees and drives every instance on
# both hosts.
#
#   docker compose -f docker/compose.yaml up --build
#   open http://localhost:8080/
services:
  sim-a:
    build: { context: .., dockerfile: docker/Dockerfile }
    command: ["fieldsimd", "--server-id", "1", "--no-gateway"]
    environment:
      CYCLONEDDS_URI: file:///opt/fieldsim/share/fieldsim/config/cyclonedds-lan.xml
    networks: [dds]
  sim-b:
    build: { context: .., dockerfile: docker/Dockerfile }
    command: ["fieldsimd", "--server-id", "2", "--no-gateway"]
    environment:
      CYCLONEDDS_URI: file:///opt/fieldsim/share/fieldsim/config/cyclonedds-lan.xml
    networks: [dds]
  gateway:
    build: { context: .., dockerfile: docker/Dockerfile }
    command: ["fieldsimd", "--config", "/etc/fieldsim/fieldsimd.json", "--gateway-only", "--server-id", "3"]
    volumes: ["./fieldsimd.json:/etc/fieldsim/fieldsimd.json:ro"]  # replace its example tokens
    environment:
      CYCLONEDDS_URI: file:///opt/fieldsim/share/fieldsim/config/cyclonedds-lan.xml
    ports: ["8080:8080"]
    depends_on: [sim-a, sim-b]
    networks: [dds]
networks:
  dds: {}
