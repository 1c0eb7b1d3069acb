# The LOSAE stack next to the robot: the five services, Prometheus and Grafana.
#   cp deploy/env.example deploy/.env   # set LOSAE_ROBOT_PASSWORD (and OPENAI_API_KEY for the LLM)
#   docker-compose -f deploy/docker-compose.yml up -d
# The simulator is the default robot; for a real Spot set LOSAE_ROBOT_ADDR=ROBOT_IP:443 (and its
# user/password) and, if you like, leave spot-sim running unused or scale it to 0.
# Secrets come from the environment only (never baked into the image or this file).
version: "3.8"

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

services:
  spot-sim:
    <<: *losae
    command: ["spot-sim"]
    environment:
      LOSAE_WORLD: /opt/losae/worlds/${LOSAE_WORLD_FILE:-campus_farm.json}
      LOSAE_USERNAME: ${LOSAE_ROBOT_USERNAME:-losae}
      LOSAE_PASSWORD: ${LOSAE_ROBOT_PASSWORD:?set LOSAE_ROBOT_PASSWORD (see deploy/env.example)}
      LOSAE_TIME_SCALE: ${LOSAE_SIM_TIME_SCALE:-1}
      # A simulated farm: `losae sim` stages trials and faults through SimControl (loopback only).
      LOSAE_SIM_CONTROL: "true"
      LOSAE_AUTH_TOKENS_FILE: ${LOSAE_AUTH_TOKENS_FILE:-}
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
    ports: ["127.0.0.1:50060:50060"]
    volumes: ["${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro"]

  planning:
    <<: *losae
    command: ["planning"]
    environment:
      LOSAE_LOG_LEVEL: ${LOSAE_LOG_LEVEL:-info}
      LOSAE_TLS_CERT: ${LOSAE_TLS_CERT:-}
      LOSAE_TLS_KEY: ${LOSAE_TLS_KEY:-}
      LOSAE_TLS_CLIENT_CA: ${LOSAE_TLS_CLIENT_CA:-}
      LOSAE_TLS_CA: ${LOSAE_TLS_CA:-}
      LOSAE_AUTH_TOKENS_FILE: ${LOSAE_AUTH_TOKENS_FILE:-}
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
      LOSAE_AUTH_TOKENS_FILE: ${LOSAE_AUTH_TOKENS_FILE:-}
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
      LOSAE_AUTH_TOKENS_FILE: ${LOSAE_AUTH_TOKENS_FILE:-}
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
      LOSAE_ROBOT_PASSWORD: ${LOSAE_ROBOT_PASSWORD:?set LOSAE_ROBOT_PASSWORD (see deploy/env.example)}
      LOSAE_ROBOT_TLS: ${LOSAE_ROBOT_TLS:-false}
      LOSAE_ROBOT_CA: ${LOSAE_ROBOT_CA:-}
      LOSAE_REASONING_ADDR: reasoning:50053
      LOSAE_PLANNING_ADDR: planning:50054
      LOSAE_PERCEPTION_ADDR: perception:50052
      LOSAE_DB: /var/lib/losae/orchestrator.db
      LOSAE_AUTH_TOKENS_FILE: ${LOSAE_AUTH_TOKENS_FILE:-}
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
      # With LOSAE_AUTH_TOKENS_FILE: the token it presents to planning, reasoning and perception.
      LOSAE_SERVICE_TOKEN_FILE: ${LOSAE_SERVICE_TOKEN_FILE:-}
    ports: ["${LOSAE_API_BIND:-0.0.0.0}:50051:50051"]
    volumes:
      - orchestrator-data:/var/lib/losae
      - ${LOSAE_CERTS_DIR:-./certs}:/etc/losae/certs:ro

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
      GF_SECURITY_ADMIN_PASSWORD: ${GRAFANA_ADMIN_PASSWORD:?set GRAFANA_ADMIN_PASSWORD (see deploy/env.example)}
      GF_USERS_ALLOW_SIGN_UP: "false"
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
