# mmt on Debian 12: the same install script as the README, then a Release build of both executables.
# Built by docker-compose.yml (context: the repository root); the entrypoint applies tc netem, then runs mmt.
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive
# iproute2 gives `tc` for the netem qdisc; nothing else beyond install-deps.sh is needed at run time.
RUN apt-get update \
 && apt-get install -y --no-install-recommends iproute2 ca-certificates \
 && rm -rf /var/lib/apt/lists/*

# Dependencies first, so editing the sources does not reinstall them.
COPY docker/install-deps.sh /src/docker/install-deps.sh
RUN /src/docker/install-deps.sh && rm -rf /var/lib/apt/lists/*

COPY . /src
RUN rm -rf /src/build* \
 && cmake -S /src -B /src/build -G Ninja -DCMAKE_BUILD_TYPE=Release \
 && cmake --build /src/build --target mmt-controlled mmt-master mmt-track-eval

ENV PATH=/src/build/bin:$PATH
WORKDIR /src
ENTRYPOINT ["/src/docker/entrypoint.sh"]
