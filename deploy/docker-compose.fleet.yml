# The fleet on one farm: two robots (the simulator's two, or two Spots), an orchestrator each, and
# one memory for both on PostgreSQL — what one robot saw, the other searches with. On top of the
# single-robot stack:
#   deploy/init-secrets.sh        # makes deploy/secrets/postgres-password too
#   docker compose -f deploy/docker-compose.yml -f deploy/docker-compose.fleet.yml up -d
# Robot 1's API is on 127.0.0.1:50051 (LOSAE_API_BIND), robot 2's on :50081, and the fleet's
# (losae-fleet: one search split between both robots, docs/fleet.md) on :50055. For real Spots set
# LOSAE_ROBOT_ADDR and LOSAE_ROBOT_2_ADDR (ROBOT_IP:443). orchestrator-2 repeats the base file's
# orchestrator but for its robot, store, volume and port: Debian's docker-compose 1.29 has no
# `!override`, and `extends` would publish port 50051 twice.
services:
  postgres:
    image: postgres:15-bookworm
    restart: unless-stopped
    networks: [losae]
    environment:
      POSTGRES_USER: losae
      POSTGRES_DB: losae
      POSTGRES_PASSWORD_FILE: /run/secrets/postgres-password
    secrets: [postgres-password]
    volumes: [postgres-data:/var/lib/postgresql/data]
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "losae", "-d", "losae"]
      interval: 5s
      timeout: 3s
      retries: 10

  spot-sim:
    environment:
      LOSAE_ROBOTS: "2"

  orchestrator:
    depends_on:
      postgres: {condition: service_healthy}
    environment:
      LOSAE_STORE: postgresql://losae@postgres:5432/losae
      LOSAE_STORE_PASSWORD_FILE: /run/secrets/postgres-password
    secrets: [losae-tokens, robot-password, service-token, postgres-password]

  orchestrator-2:
    image: ${LOSAE_IMAGE:-losae:dev}
    restart: unless-stopped
    networks: [losae]
    healthcheck:
      test: ["CMD", "/usr/local/bin/losae-entrypoint", "health"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 20s
    command: ["orchestrator"]
    depends_on:
      postgres: {condition: service_healthy}
      spot-sim: {condition: service_healthy}
      planning: {condition: service_healthy}
      reasoning: {condition: service_healthy}
      perception: {condition: service_healthy}
    environment:
      LOSAE_ROBOT_ADDR: ${LOSAE_ROBOT_2_ADDR:-spot-sim:50061}
      LOSAE_ROBOT_USERNAME: ${LOSAE_ROBOT_USERNAME:-losae}
      LOSAE_ROBOT_PASSWORD_FILE: /run/secrets/robot-password
      LOSAE_ROBOT_TLS: ${LOSAE_ROBOT_TLS:-false}
      LOSAE_ROBOT_CA: ${LOSAE_ROBOT_CA:-}
      LOSAE_REASONING_ADDR: reasoning:50053
      LOSAE_PLANNING_ADDR: planning:50054
      LOSAE_PERCEPTION_ADDR: perception:50052
      LOSAE_STORE: postgresql://losae@postgres:5432/losae
      LOSAE_STORE_PASSWORD_FILE: /run/secrets/postgres-password
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
      LOSAE_RATE_LIMIT_RPS: ${LOSAE_RATE_LIMIT_RPS:-20}
      LOSAE_RATE_LIMIT_BURST: ${LOSAE_RATE_LIMIT_BURST:-40}
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      # Mutual TLS to the other services: the same CA and the service certificate as client.
      LOSAE_SERVICE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_SERVICE_TLS_CERT: ${LOSAE_SERVICE_TLS_CERT:-}
      LOSAE_SERVICE_TLS_KEY: ${LOSAE_SERVICE_TLS_KEY:-}
      # The token it presents to planning, reasoning and perception (its line of the tokens file).
      LOSAE_SERVICE_TOKEN_FILE: /run/secrets/service-token
    ports: ["${LOSAE_API_BIND:-127.0.0.1}:50081:50051"]
    volumes:
      - orchestrator-2-data:/var/lib/losae
      - ${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro
    secrets: [losae-tokens, robot-password, service-token, postgres-password]

  # Each robot's orchestrator and the fleet scraped, the robots told apart by a label.
  prometheus:
    command:
      - --config.file=/etc/prometheus/prometheus-fleet.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=${LOSAE_METRICS_RETENTION:-30d}

  fleet:
    image: ${LOSAE_IMAGE:-losae:dev}
    restart: unless-stopped
    networks: [losae]
    healthcheck:
      test: ["CMD", "/usr/local/bin/losae-entrypoint", "health"]
      interval: 10s
      timeout: 3s
      retries: 3
      start_period: 10s
    command: ["fleet"]
    depends_on:
      orchestrator: {condition: service_healthy}
      orchestrator-2: {condition: service_healthy}
      reasoning: {condition: service_healthy}
    environment:
      LOSAE_ROBOTS: robot-1=orchestrator:50051,robot-2=orchestrator-2:50051
      LOSAE_REASONING_ADDR: reasoning:50053
      # Its own episodes, apart from the robots' (theirs are in PostgreSQL).
      LOSAE_STORE: sqlite:/var/lib/losae/fleet.db
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
      LOSAE_RATE_LIMIT_RPS: ${LOSAE_RATE_LIMIT_RPS:-20}
      LOSAE_RATE_LIMIT_BURST: ${LOSAE_RATE_LIMIT_BURST:-40}
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_SERVICE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_SERVICE_TLS_CERT: ${LOSAE_SERVICE_TLS_CERT:-}
      LOSAE_SERVICE_TLS_KEY: ${LOSAE_SERVICE_TLS_KEY:-}
      # The token it presents to the orchestrators and reasoning (the service's line of the tokens
      # file).
      LOSAE_SERVICE_TOKEN_FILE: /run/secrets/service-token
    ports: ["${LOSAE_API_BIND:-127.0.0.1}:50055:50055"]
    volumes:
      - fleet-data:/var/lib/losae
      - ${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro
    secrets: [losae-tokens, service-token]

volumes:
  postgres-data:
  orchestrator-2-data:
  fleet-data:

secrets:
  postgres-password: {file: ./secrets/postgres-password}
