# One coordinator and N workers on a bridge network, run here with Debian's docker-compose 1.29
# (Compose v2's `docker compose` should take the same arguments: not tried, Debian 12 has no
# package of it), from the repository root:
#   docker-compose -p dptune -f docker/compose.yaml up --scale worker=8 --exit-code-from coordinator
# Workers serve until they are stopped, so without --exit-code-from (which stops them when the
# coordinator exits, and exits with its status) `up` does not end. Results land in the named
# volume `dptune_results` (docker cp dptune_coordinator_1:/var/lib/dptune/results .); a
# coordinator that is restarted continues its run from the checkpoint there (--resume-existing).
# No top-level `name:`: Compose 1.29 refuses it; the project name is -p's. scripts/containers
# runs this deployment end to end (docs/cluster.md).

services:
  coordinator:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dptune:0.1.0
    command: ["coordinator", "-c", "/etc/dptune/configs/paper.textproto",
              "-o", "/var/lib/dptune/results/paper", "--resume-existing", "--min-workers", "1"]
    environment:
      CYCLONEDDS_URI: file:///etc/dptune/cyclonedds/unicast-peers.xml
      # The coordinator only needs to be reachable; the workers find it.
      DDS_PEER1: coordinator
    volumes:
      - results:/var/lib/dptune/results
    networks: [dds]

  worker:
    image: dptune:0.1.0
    depends_on: [coordinator]
    command: ["worker", "--threads", "1"]
    environment:
      CYCLONEDDS_URI: file:///etc/dptune/cyclonedds/unicast-peers.xml
      DDS_PEER1: coordinator
    networks: [dds]
    restart: on-failure
    deploy:
      replicas: 2

volumes:
  results:

networks:
  dds:
    driver: bridge
