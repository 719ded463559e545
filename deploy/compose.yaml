# One pcm server on port 50051:  docker compose -f deploy/compose.yaml up --build
# Memory: pcm-net serve --memory-limit (default 2G) is shared by its --max-jobs jobs, each of
# which cuts a cloud larger than its share into tiles on disk; the container's limit below is
# that plus headroom for the process (2.5 GiB).
services:
  pcm:
    build:
      context: ..
      dockerfile: Dockerfile
    image: pcm:latest
    command:
      - --listen=0.0.0.0:50051
      - --max-jobs=2
      - --max-points-per-job=20000000
      - --drain-timeout=30
    ports:
      - "50051:50051"
    stop_signal: SIGTERM
    stop_grace_period: 40s  # longer than --drain-timeout
    healthcheck:
      test: ["CMD", "pcm", "health", "--server", "127.0.0.1:50051"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 5s
    volumes:
      - pcm-work:/var/lib/pcm/work
    deploy:
      resources:
        reservations:
          cpus: "2"
          memory: 2g
        limits:
          memory: 2560m
    restart: unless-stopped

volumes:
  pcm-work:
