# pcm server image. Build from the repository root:  docker build -t pcm .
#   docker run --rm -p 50051:50051 pcm        (then: pcm simplify IN OUT --server HOST:50051)
#
# Stage 1 installs the dependencies with the same script CI uses, builds with warnings as errors
# and runs the whole test suite: an image only exists if the tests pass.
FROM debian:bookworm AS build
WORKDIR /src
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN ./deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPCM_WERROR=ON \
 && cmake --build build \
 && ctest --test-dir build --output-on-failure

# Stage 2: the runtime libraries only, a non-root user, the server as the entry point.
FROM debian:bookworm-slim AS runtime
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libtbb12 libspdlog1.10 libfmt9 libpng16-16 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --create-home --home-dir /var/lib/pcm pcm \
 && install -d -o pcm -g pcm /var/lib/pcm/work
COPY --from=build /src/build/client/pcm /src/build/client/pcm-net /usr/local/bin/
USER 10001:10001
# `pcm serve` reads these (flags override them); per-job files go under the work dir.
ENV PCM_LISTEN=0.0.0.0:50051 \
    PCM_WORK_DIR=/var/lib/pcm/work \
    PCM_DRAIN_TIMEOUT=30
EXPOSE 50051
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["pcm", "health", "--server", "127.0.0.1:50051"]
ENTRYPOINT ["pcm", "serve"]
