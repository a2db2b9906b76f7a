# The delay experiment with the kernel's netem: controlled and master in two containers on one bridge network,
# UDP only (qos/compose.xml), so every DDS packet crosses eth0 and its netem qdisc. netem shapes egress:
#   CONTROLLED_NETEM delays controlled -> master (poses, discovery), MASTER_NETEM master -> controlled.
# Run from the repository root:
#   CONTROLLED_NETEM="delay 200ms 10ms" DURATION=30 docker-compose -f docker/docker-compose.yml up --build
# Environment: CONTROLLED_NETEM, MASTER_NETEM (tc-netem specs), DURATION (controlled, s, default 30),
# MASTER_DURATION (master, s, default 32: a little longer, so it sees the whole stream), SCENARIO.
# Summaries land in docker/out/. The in-process equivalent is `--netem` on the receiving side (docs/network.md,
# "Delay experiments").
x-mmt: &mmt
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: mmt:latest
  networks: [mmt]
  volumes:
    - ./out:/out

services:
  controlled:
    <<: *mmt
    cap_add: [NET_ADMIN]  # tc qdisc
    environment:
      FASTRTPS_DEFAULT_PROFILES_FILE: /src/qos/compose.xml
      NETEM: ${CONTROLLED_NETEM:-}
    command: ["mmt-controlled", "--duration", "${DURATION:-30}", "--scenario", "${SCENARIO:-translate}",
              "--summary-json", "/out/controlled.json"]

  master:
    <<: *mmt
    cap_add: [NET_ADMIN, SYS_NICE, IPC_LOCK]  # tc qdisc; SCHED_FIFO and mlockall for the 1 kHz haptic thread
    environment:
      FASTRTPS_DEFAULT_PROFILES_FILE: /src/qos/compose.xml
      NETEM: ${MASTER_NETEM:-}
    # A little longer than controlled, so it sees the whole stream.
    command: ["mmt-master", "--duration", "${MASTER_DURATION:-32}", "--summary-json", "/out/master.json"]

networks:
  mmt:
    driver: bridge
