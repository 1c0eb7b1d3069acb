# The LOSAE stack next to the robot: the five services, Prometheus and Grafana (Compose
# Specification: `docker compose` v2, or Debian's docker-compose 1.29).
#   deploy/init-secrets.sh                      # passwords and tokens, made once (deploy/secrets/)
#   cp deploy/env.example deploy/.env           # optional: the LLM, a real Spot, TLS, the API's bind
#   docker compose -f deploy/docker-compose.yml up -d
# Secure by default: every service requires a bearer token from deploy/secrets/tokens, no password
# has a default (each is a file in deploy/secrets/, mounted as a compose secret), and only the
# orchestrator's API is published — on 127.0.0.1 unless LOSAE_API_BIND names the address the tablet
# reaches (the robot LAN's). The simulator is the default robot; for a real Spot set
# LOSAE_ROBOT_ADDR=ROBOT_IP:443 and write its password into deploy/secrets/robot-password.
# Secrets never come from this file, the image or the environment of `ps`.
x-losae: &losae
  image: ${LOSAE_IMAGE:-losae:dev}
  build:
    context: ..
    dockerfile: docker/Dockerfile
  restart: unless-stopped
  networks: [losae]
  healthcheck:
    test: ["CMD", "/usr/local/bin/losae-entrypoint", "health"]
    interval: 10s
    timeout: 3s
    retries: 3
    start_period: 20s
  secrets: [losae-tokens]

services:
  spot-sim:
    <<: *losae
    command: ["spot-sim"]
    environment:
      LOSAE_WORLD: /opt/losae/worlds/${LOSAE_WORLD_FILE:-campus_farm.json}
      LOSAE_USERNAME: ${LOSAE_ROBOT_USERNAME:-losae}
      LOSAE_PASSWORD_FILE: /run/secrets/robot-password
      LOSAE_TIME_SCALE: ${LOSAE_SIM_TIME_SCALE:-1}
      # A simulated farm: `losae sim` stages trials and faults through SimControl (loopback only).
      LOSAE_SIM_CONTROL: "true"
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
    # On this machine only: `losae sim` and `losae robot` from the host.
    ports: ["127.0.0.1:50060:50060"]
    volumes: ["${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro"]
    secrets: [losae-tokens, robot-password]

  planning:
    <<: *losae
    command: ["planning"]
    environment:
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
    volumes: ["${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro"]

  reasoning:
    <<: *losae
    command: ["reasoning"]
    environment:
      # With an endpoint and key the LLM answers; without, the offline scorer (logged at start).
      OPENAI_API_KEY: ${OPENAI_API_KEY:-}
      # e.g. https://api.openai.com/v1; empty: the offline scorer
      LOSAE_LLM_BASE_URL: ${LOSAE_LLM_BASE_URL:-}
      LOSAE_LLM_MODEL: ${LOSAE_LLM_MODEL:-}
      LOSAE_BACKEND: ${LOSAE_REASONING_BACKEND:-}
      LOSAE_CACHE_PATH: /var/lib/losae/reasoning-cache.sqlite
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
    volumes:
      - reasoning-data:/var/lib/losae
      - ${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro

  perception:
    <<: *losae
    command: ["perception"]
    environment:
      LOSAE_DETECTOR: ${LOSAE_DETECTOR:-aruco}
      LOSAE_LABEL_MAP: /opt/losae/worlds/${LOSAE_WORLD_FILE:-campus_farm.json}
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_AUTH_TOKENS_FILE: /run/secrets/losae-tokens
    volumes: ["${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro"]

  orchestrator:
    <<: *losae
    command: ["orchestrator"]
    depends_on:
      spot-sim: {condition: service_healthy}
      planning: {condition: service_healthy}
      reasoning: {condition: service_healthy}
      perception: {condition: service_healthy}
    environment:
      LOSAE_ROBOT_ADDR: ${LOSAE_ROBOT_ADDR:-spot-sim:50060}
      LOSAE_ROBOT_USERNAME: ${LOSAE_ROBOT_USERNAME:-losae}
      LOSAE_ROBOT_PASSWORD_FILE: /run/secrets/robot-password
      LOSAE_ROBOT_TLS: ${LOSAE_ROBOT_TLS:-false}
      LOSAE_ROBOT_CA: ${LOSAE_ROBOT_CA:-}
      LOSAE_REASONING_ADDR: reasoning:50053
      LOSAE_PLANNING_ADDR: planning:50054
      LOSAE_PERCEPTION_ADDR: perception:50052
      LOSAE_DB: /var/lib/losae/orchestrator.db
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
    ports: ["${LOSAE_API_BIND:-127.0.0.1}:50051:50051"]
    volumes:
      - orchestrator-data:/var/lib/losae
      - ${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro
    secrets: [losae-tokens, robot-password, service-token]

  prometheus:
    image: prom/prometheus:v2.42.0
    restart: unless-stopped
    networks: [losae]
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=${LOSAE_METRICS_RETENTION:-30d}
    volumes:
      - ./prometheus:/etc/prometheus:ro
      - prometheus-data:/prometheus
    ports: ["127.0.0.1:9090:9090"]
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://localhost:9090/-/ready"]
      interval: 10s
      timeout: 3s
      retries: 3
    depends_on:
      orchestrator: {condition: service_healthy}

  grafana:
    image: grafana/grafana:9.5.2
    restart: unless-stopped
    networks: [losae]
    environment:
      GF_SECURITY_ADMIN_USER: ${GRAFANA_ADMIN_USER:-admin}
      GF_SECURITY_ADMIN_PASSWORD__FILE: /run/secrets/grafana-admin-password
      GF_USERS_ALLOW_SIGN_UP: "false"
    secrets: [grafana-admin-password]
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
      - grafana-data:/var/lib/grafana
    ports: ["127.0.0.1:3000:3000"]
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://localhost:3000/api/health"]
      interval: 10s
      timeout: 3s
      retries: 3
    depends_on:
      prometheus: {condition: service_healthy}

volumes:
  orchestrator-data:
  reasoning-data:
  prometheus-data:
  grafana-data:

networks:
  losae:

# Made by deploy/init-secrets.sh; a service whose file is missing stops at start, naming it.
secrets:
  losae-tokens: {file: ./secrets/tokens}
  service-token: {file: ./secrets/service-token}
  robot-password: {file: ./secrets/robot-password}
  grafana-admin-password: {file: ./secrets/grafana-admin-password}
