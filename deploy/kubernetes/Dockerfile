# vitrum with Mesa's lavapipe (the GPU path on any CPU), for the render
# farm Job in this folder. Build from the repository root:
#   docker build -f deploy/kubernetes/Dockerfile -t vitrum .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked && strip target/release/vitrum

FROM debian:bookworm-slim
# Mesa 25 from bookworm-backports runs the shader 3x faster than 22.3.
RUN echo "deb http://deb.debian.org/debian bookworm-backports main" \
      > /etc/apt/sources.list.d/backports.list \
 && apt-get update \
 && apt-get install -y --no-install-recommends -t bookworm-backports mesa-vulkan-drivers \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/target/release/vitrum /usr/local/bin/vitrum
ENV XDG_RUNTIME_DIR=/tmp
WORKDIR /work
ENTRYPOINT ["vitrum"]
