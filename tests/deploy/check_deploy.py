#!/usr/bin/env python3
"""Checks of deploy/ and docker/ that need no container runtime.

  check_deploy.py static ROOT BUILD_DIR      the Dockerfile, compose file, k8s manifests, Prometheus
  check_deploy.py metrics ROOT URL...        every metric the alert rules and dashboards query is
                                             exported by the /metrics endpoints at URL...
Prints each problem and exits 1 if there is any.
"""
import glob
import json
import os
import re
import subprocess
import sys
import tempfile
import urllib.request

import yaml

problems = []


def problem(text):
    problems.append(text)
    print("FAIL", text)


def check_dockerfile(root, build):
    text = open(os.path.join(root, "docker/Dockerfile")).read()
    stages = re.findall(r"^FROM\s+(\S+)(?:\s+AS\s+(\S+))?", text, re.M)
    if [s[0] for s in stages] != ["debian:bookworm", "debian:bookworm"]:
        problem(f"Dockerfile: expected two debian:bookworm stages, found {stages}")
    build_stage, runtime_stage = text.split("\nFROM ")[1], text.split("\nFROM ")[2]
    if "tools/setup-deps.sh" not in build_stage or "CMAKE_BUILD_TYPE=Release" not in build_stage:
        problem("Dockerfile: the build stage must run tools/setup-deps.sh and build Release")
    users = re.findall(r"^USER\s+(\S+)", runtime_stage, re.M)
    if not users or users[-1] in ("root", "0"):
        problem(f"Dockerfile: the runtime stage must run as a non-root user (USER {users})")
    if "HEALTHCHECK" not in runtime_stage:
        problem("Dockerfile: no HEALTHCHECK")
    for compiler in ("build-essential", "cmake", "g++", "-dev "):
        if re.search(r"apt-get install[^\n]*" + re.escape(compiler), runtime_stage):
            problem(f"Dockerfile: the runtime stage installs {compiler}")
    entrypoint = open(os.path.join(root, "docker/entrypoint.sh")).read()
    if "losae-health-probe" not in entrypoint:
        problem("docker/entrypoint.sh: the health check must use losae-health-probe")
    # Every binary the build stage copies is one the CMake build produces, at that path.
    for path in re.findall(r"/build/(\S+/losae[\w-]*)", build_stage):
        if not os.path.isfile(os.path.join(build, path)):
            problem(f"Dockerfile copies /build/{path}, which the build does not produce")
    for binary in re.findall(r"^\s+\w[\w-]*\)\s+binary=(losae-[\w-]+)", entrypoint, re.M):
        if f"/{binary} " not in build_stage and not build_stage.count(f"/{binary}"):
            problem(f"entrypoint.sh runs {binary}, which the image does not carry")
    # The runtime libraries are real Debian 12 packages (apt's lists on this machine).
    packages = re.search(r"--no-install-recommends(.*?)&&", runtime_stage, re.S).group(1)
    names = [p for p in re.split(r"[\s\\]+", packages) if p]
    shown = subprocess.run(["apt-cache", "show", "--no-all-versions"] + names,
                           capture_output=True, text=True)
    found = set(re.findall(r"^Package: (\S+)", shown.stdout, re.M))
    for name in names:
        if name not in found:
            problem(f"Dockerfile: runtime package {name} is not a Debian package here")


def check_compose(root):
    compose_file = os.path.join(root, "deploy/docker-compose.yml")
    env = dict(os.environ)
    for name in ("OPENAI_API_KEY", "LOSAE_API_BIND", "LOSAE_ROBOT_PASSWORD", "GRAFANA_ADMIN_PASSWORD"):
        env.pop(name, None)
    out = subprocess.run(["docker-compose", "-f", compose_file, "config"], capture_output=True,
                         text=True, env=env)
    if out.returncode != 0:
        problem(f"docker-compose config: {out.stderr.strip()}")
        return
    config = yaml.safe_load(out.stdout)
    raw = open(compose_file).read()
    raw_config = yaml.safe_load(raw)
    if "version" in raw_config:
        problem("compose: the Compose Specification has no top-level version: (v1 syntax)")
    services = config["services"]
    losae = ["spot-sim", "planning", "reasoning", "perception", "orchestrator"]
    for name in losae + ["prometheus", "grafana"]:
        if name not in services:
            problem(f"compose: no service {name}")
            return
    for name in losae:
        test = services[name].get("healthcheck", {}).get("test", [])
        if "losae-entrypoint" not in " ".join(test) or "health" not in test:
            problem(f"compose: {name}'s healthcheck must run the health probe, not {test}")
    depends = services["orchestrator"].get("depends_on", {})
    for name in ["spot-sim", "planning", "reasoning", "perception"]:
        if depends.get(name, {}).get("condition") != "service_healthy":
            problem(f"compose: the orchestrator must wait for {name} to be healthy")
    volumes = {v.split(":")[0] if isinstance(v, str) else v.get("source")
               for s in ("orchestrator", "reasoning") for v in services[s].get("volumes", [])}
    for name in ("orchestrator-data", "reasoning-data"):
        if name not in volumes or name not in config.get("volumes", {}):
            problem(f"compose: named volume {name} missing")
    if services["reasoning"]["environment"].get("OPENAI_API_KEY") not in ("", None):
        problem("compose: OPENAI_API_KEY must come from the environment, not the file")
    if "${OPENAI_API_KEY" not in raw:
        problem("compose: OPENAI_API_KEY is not passed through")
    if services["orchestrator"]["environment"].get("LOSAE_ROBOT_ADDR") != "spot-sim:50060":
        problem("compose: the simulator must be the default robot")

    # Secure defaults: every service requires tokens, from a compose secret; no password in the
    # environment; nothing published beyond loopback unless the operator says so.
    declared = config.get("secrets", {})
    for name, secret in declared.items():
        if not secret.get("file", "").startswith(os.path.join(root, "deploy/secrets/")):
            problem(f"compose: secret {name} must be a file in deploy/secrets/ (init-secrets.sh)")
    def mounted(service):
        return {s["source"] if isinstance(s, dict) else s
                for s in services[service].get("secrets", [])}
    for name in losae:
        environment = services[name].get("environment", {})
        if environment.get("LOSAE_AUTH_TOKENS_FILE") != "/run/secrets/losae-tokens" or \
                "losae-tokens" not in mounted(name):
            problem(f"compose: {name} must require tokens from the losae-tokens secret")
    wanted_files = {("spot-sim", "LOSAE_PASSWORD_FILE"): "robot-password",
                    ("orchestrator", "LOSAE_ROBOT_PASSWORD_FILE"): "robot-password",
                    ("orchestrator", "LOSAE_SERVICE_TOKEN_FILE"): "service-token",
                    ("grafana", "GF_SECURITY_ADMIN_PASSWORD__FILE"): "grafana-admin-password"}
    for (service, variable), secret in wanted_files.items():
        value = services[service].get("environment", {}).get(variable)
        if value != f"/run/secrets/{secret}" or secret not in mounted(service):
            problem(f"compose: {service} must read {variable} from the {secret} secret, not {value}")
        if secret not in declared:
            problem(f"compose: secret {secret} is not declared")
    for service in services.values():
        for variable, value in service.get("environment", {}).items():
            if re.search(r"PASSWORD$|TOKEN$|_KEY$", variable) and variable != "OPENAI_API_KEY" \
                    and value:
                problem(f"compose: {variable} carries a secret in the environment")
    for name, service in services.items():
        for port in service.get("ports", []):
            host = port.get("host_ip") if isinstance(port, dict) else port.split(":")[0]
            if host != "127.0.0.1":
                problem(f"compose: {name} publishes {port} beyond loopback by default")
        if name in ("planning", "reasoning", "perception") and service.get("ports"):
            problem(f"compose: {name} must stay on the compose network (no ports)")
    example = open(os.path.join(root, "deploy/env.example")).read()
    for line in example.splitlines():
        if re.match(r"\s*[A-Z_]*(PASSWORD|TOKEN)[A-Z_]*=\S", line):
            problem(f"env.example sets a secret: {line}")

    # deploy/init-secrets.sh makes every declared secret, once, and a second run keeps them.
    with tempfile.TemporaryDirectory() as scratch:
        made = os.path.join(scratch, "secrets")
        script = os.path.join(root, "deploy/init-secrets.sh")
        for run in (1, 2):
            out = subprocess.run([script, made], capture_output=True, text=True)
            if out.returncode != 0:
                problem(f"init-secrets.sh (run {run}): {out.stderr.strip()}")
                return
            if run == 1:
                first = {f: open(os.path.join(made, f)).read() for f in os.listdir(made)}
        for name, secret in declared.items():
            file_name = os.path.basename(secret["file"])
            if not first.get(file_name, "").strip():
                problem(f"init-secrets.sh does not make {file_name} (secret {name})")
        second = {f: open(os.path.join(made, f)).read() for f in os.listdir(made)}
        if first != second:
            problem("init-secrets.sh changed secrets on its second run")
        if os.stat(made).st_mode & 0o077:
            problem("init-secrets.sh: deploy/secrets/ must be private to its owner (0700)")
        tokens = first.get("tokens", "")
        for client in ("service", "tablet", "ops"):
            if f":{first.get(client + '-token', '').strip()}\n" not in tokens:
                problem(f"init-secrets.sh: {client}-token is not a line of tokens")


def check_compose_fleet(root):
    """deploy/docker-compose.fleet.yml on top of the base file: PostgreSQL with its password from a
    secret, the simulator's two robots, two orchestrators on the one database, each its own robot
    and API port on loopback."""
    files = [os.path.join(root, "deploy/docker-compose.yml"),
             os.path.join(root, "deploy/docker-compose.fleet.yml")]
    env = {k: v for k, v in os.environ.items() if not k.startswith("LOSAE_")}
    out = subprocess.run(["docker-compose"] + [a for f in files for a in ("-f", f)] + ["config"],
                         capture_output=True, text=True, env=env)
    if out.returncode != 0:
        problem(f"docker-compose config (fleet): {out.stderr.strip()}")
        return
    services = yaml.safe_load(out.stdout)["services"]
    for name in ("postgres", "orchestrator", "orchestrator-2"):
        if name not in services:
            problem(f"compose fleet: no service {name}")
            return
    postgres = services["postgres"]
    if postgres.get("environment", {}).get("POSTGRES_PASSWORD_FILE") != "/run/secrets/postgres-password":
        problem("compose fleet: PostgreSQL must read its password from the postgres-password secret")
    if "pg_isready" not in " ".join(postgres.get("healthcheck", {}).get("test", [])):
        problem("compose fleet: PostgreSQL needs a pg_isready health check")
    if postgres.get("ports"):
        problem("compose fleet: PostgreSQL must stay on the compose network (no ports)")
    if str(services["spot-sim"].get("environment", {}).get("LOSAE_ROBOTS")) != "2":
        problem("compose fleet: the simulator must serve two robots (LOSAE_ROBOTS=2)")
    robots, published = set(), set()
    for name in ("orchestrator", "orchestrator-2"):
        service = services[name]
        environment = service.get("environment", {})
        if environment.get("LOSAE_STORE") != "postgresql://losae@postgres:5432/losae":
            problem(f"compose fleet: {name} must keep its data in the fleet's database")
        if environment.get("LOSAE_STORE_PASSWORD_FILE") != "/run/secrets/postgres-password" or \
                "postgres-password" not in {s["source"] if isinstance(s, dict) else s
                                            for s in service.get("secrets", [])}:
            problem(f"compose fleet: {name} must read the database password from its secret")
        if service.get("depends_on", {}).get("postgres", {}).get("condition") != "service_healthy":
            problem(f"compose fleet: {name} must wait for PostgreSQL to be healthy")
        robots.add(environment.get("LOSAE_ROBOT_ADDR"))
        for port in service.get("ports", []):
            host = port.get("host_ip") if isinstance(port, dict) else port.split(":")[0]
            published.add(str(port.get("published") if isinstance(port, dict) else port.split(":")[1]))
            if host != "127.0.0.1":
                problem(f"compose fleet: {name} publishes {port} beyond loopback by default")
    if robots != {"spot-sim:50060", "spot-sim:50061"}:
        problem(f"compose fleet: the orchestrators must drive the two simulated robots, not {robots}")
    if len(published) != 2:
        problem(f"compose fleet: the two orchestrators must publish two ports, not {published}")
    # losae-fleet over both orchestrators, on loopback; Prometheus scraping each robot and it.
    fleet = services.get("fleet")
    if fleet is None:
        problem("compose fleet: no fleet service (losae-fleet)")
        return
    members = {m.split("=", 1)[-1] for m in str(fleet.get("environment", {}).get("LOSAE_ROBOTS", "")).split(",")}
    if members != {"orchestrator:50051", "orchestrator-2:50051"}:
        problem(f"compose fleet: the fleet must know both orchestrators, not {members}")
    for port in fleet.get("ports", []):
        host = port.get("host_ip") if isinstance(port, dict) else port.split(":")[0]
        if host != "127.0.0.1":
            problem(f"compose fleet: the fleet publishes {port} beyond loopback by default")
    command = " ".join(services.get("prometheus", {}).get("command", []))
    if "prometheus-fleet.yml" not in command:
        problem("compose fleet: Prometheus must use prometheus-fleet.yml (each robot, the fleet)")
    scraped = yaml.safe_load(open(os.path.join(root, "deploy/prometheus/prometheus-fleet.yml")))
    targets = {t for job in scraped["scrape_configs"] for c in job.get("static_configs", [])
               for t in c.get("targets", [])}
    for target in ("orchestrator:9101", "orchestrator-2:9101", "fleet:9105"):
        if target not in targets:
            problem(f"prometheus-fleet.yml: no scrape target {target}")


def check_prometheus(root):
    config = yaml.safe_load(open(os.path.join(root, "deploy/prometheus/prometheus.yml")))
    targets = {t for job in config["scrape_configs"] for sc in job.get("static_configs", [])
               for t in sc["targets"]}
    for target in ["orchestrator:9101", "perception:9102", "reasoning:9103", "planning:9104",
                   "spot-sim:9110"]:
        if target not in targets:
            problem(f"prometheus: no scrape target {target}")


def check_k8s(root):
    base = os.path.join(root, "deploy/k8s")
    kustomization = yaml.safe_load(open(os.path.join(base, "kustomization.yaml")))
    docs = []
    for resource in kustomization["resources"]:
        path = os.path.join(base, resource)
        if not os.path.isfile(path):
            problem(f"k8s: kustomization lists {resource}, which does not exist")
            continue
        docs += [d for d in yaml.safe_load_all(open(path)) if d]
    image_names = {i["name"] for i in kustomization.get("images", [])}
    secrets = {}
    for d in yaml.safe_load_all(open(os.path.join(base, "secrets.example.yaml"))):
        secrets[d["metadata"]["name"]] = set(d.get("stringData", {}))
    by_kind = {}
    for d in docs:
        by_kind.setdefault(d["kind"], {})[d["metadata"]["name"]] = d
    workloads = {**by_kind.get("Deployment", {}), **by_kind.get("StatefulSet", {})}
    for name, w in workloads.items():
        spec = w["spec"]
        labels = spec["template"]["metadata"]["labels"]
        if any(labels.get(k) != v for k, v in spec["selector"]["matchLabels"].items()):
            problem(f"k8s: {name}'s selector does not match its pod labels")
        pod = spec["template"]["spec"]
        for c in pod["containers"]:
            if c["image"].split(":")[0] not in image_names:
                problem(f"k8s: {name} uses image {c['image']}, not one kustomization sets")
            if w["kind"] == "Deployment" and not c.get("resources", {}).get("requests"):
                problem(f"k8s: {name} has no resource requests")
            for probe in ("readinessProbe", "livenessProbe"):
                if c["image"].split(":")[0] == "losae" and "health" not in json.dumps(c.get(probe, {})):
                    problem(f"k8s: {name} has no {probe} through the health check")
            for env in c.get("env", []):
                ref = env.get("valueFrom", {}).get("secretKeyRef")
                if ref and ref["key"] not in secrets.get(ref["name"], set()):
                    problem(f"k8s: {name} reads secret {ref['name']}/{ref['key']}, not in secrets.example.yaml")
        for v in pod.get("volumes", []):
            if "secret" in v and v["secret"]["secretName"] not in secrets:
                problem(f"k8s: {name} mounts secret {v['secret']['secretName']}, not in secrets.example.yaml")
        if w["kind"] == "StatefulSet":
            if spec.get("replicas") != 1:
                problem(f"k8s: {name} must have exactly one replica (one lease holder per robot)")
            if not spec.get("volumeClaimTemplates"):
                problem(f"k8s: {name} has no PersistentVolumeClaim for its SQLite file")
        w["_ports"] = {p["name"]: p["containerPort"] for c in pod["containers"] for p in c.get("ports", [])}
    for name, svc in by_kind.get("Service", {}).items():
        matching = [w for w in workloads.values()
                    if all(w["spec"]["template"]["metadata"]["labels"].get(k) == v
                           for k, v in svc["spec"]["selector"].items())]
        if not matching:
            problem(f"k8s: Service {name} selects no workload")
        for p in svc["spec"]["ports"]:
            for w in matching:
                if p["targetPort"] not in w["_ports"]:
                    problem(f"k8s: Service {name} targets port {p['targetPort']}, which {w['metadata']['name']} lacks")
    for name, hpa in by_kind.get("HorizontalPodAutoscaler", {}).items():
        if hpa["spec"]["scaleTargetRef"]["name"] not in by_kind.get("Deployment", {}):
            problem(f"k8s: HPA {name} scales a Deployment that does not exist")
    for required in ("losae-planning", "losae-reasoning", "losae-perception"):
        if required not in by_kind.get("HorizontalPodAutoscaler", {}):
            problem(f"k8s: no HorizontalPodAutoscaler for {required}")
    # Addresses the orchestrator dials are Services that exist, on their ports.
    services = by_kind.get("Service", {})
    for w in by_kind.get("StatefulSet", {}).values():
        for c in w["spec"]["template"]["spec"]["containers"]:
            for env in c.get("env", []):
                if env["name"] in ("LOSAE_REASONING_ADDR", "LOSAE_PLANNING_ADDR", "LOSAE_PERCEPTION_ADDR"):
                    host, port = env["value"].split(":")
                    if host not in services or int(port) not in [p["port"] for p in services[host]["spec"]["ports"]]:
                        problem(f"k8s: {env['name']}={env['value']} is no Service port")
                if env["name"] == "LOSAE_STORE" and env["value"].startswith("postgresql://"):
                    host, port = re.match(r"postgresql://[^@]*@([^:/]+):(\d+)/", env["value"]).groups()
                    if host not in services or int(port) not in [p["port"] for p in services[host]["spec"]["ports"]]:
                        problem(f"k8s: LOSAE_STORE={env['value']} is no Service port")
                    if "@" in env["value"] and ":" in env["value"].split("@")[0].split("//")[1]:
                        problem("k8s: LOSAE_STORE carries a password (use LOSAE_STORE_PASSWORD_FILE)")


PROMQL_WORDS = {
    "sum", "by", "without", "rate", "irate", "increase", "histogram_quantile", "clamp_min",
    "clamp_max", "and", "or", "unless", "on", "ignoring", "group_left", "group_right", "avg",
    "max", "min", "count", "topk", "bottomk", "abs", "bool", "offset", "le", "humanizePercentage",
}


def queried_metrics(root):
    exprs = []
    rules = yaml.safe_load(open(os.path.join(root, "deploy/prometheus/rules/losae.yml")))
    recorded = set()
    for group in rules["groups"]:
        for rule in group["rules"]:
            exprs.append(rule["expr"])
            if "record" in rule:
                recorded.add(rule["record"])
    for path in glob.glob(os.path.join(root, "deploy/grafana/dashboards/*.json")):
        for panel in json.load(open(path))["panels"]:
            exprs += [t["expr"] for t in panel.get("targets", [])]  # rows have none
    names = set()
    for expr in exprs:
        stripped = re.sub(r"\{[^}]*\}", "", expr)        # label matchers
        stripped = re.sub(r"\[[^\]]*\]", "", stripped)   # ranges
        stripped = re.sub(r"\bby\s*\([^)]*\)", "", stripped)
        stripped = re.sub(r'"[^"]*"', "", stripped)
        stripped = re.sub(r"\b\d+(\.\d+)?([eE][-+]?\d+)?\b", "", stripped)  # numbers, 1e-9
        for word in re.findall(r"[a-zA-Z_:][a-zA-Z0-9_:]*", stripped):
            if word not in PROMQL_WORDS:
                names.add(word)
    return names - recorded - {"up"}, len(exprs)


def check_metrics(root, urls):
    exported = set()
    for url in urls:
        try:
            text = urllib.request.urlopen(url, timeout=5).read().decode()
        except OSError as e:
            problem(f"cannot scrape {url}: {e}")
            continue
        for kind_line in re.findall(r"^# TYPE (\S+) (\S+)", text, re.M):
            name, kind = kind_line
            exported.add(name)
            if kind == "histogram":
                exported |= {name + "_bucket", name + "_sum", name + "_count"}
            if kind == "summary":
                exported |= {name + "_sum", name + "_count"}
    names, count = queried_metrics(root)
    for name in sorted(names):
        if name not in exported:
            problem(f"metric {name} is queried by the rules or dashboards but exported by no service")
    print(f"checked {len(names)} metric names from {count} expressions against {len(urls)} endpoints "
          f"({len(exported)} names exported)")


def main():
    mode, root = sys.argv[1], sys.argv[2]
    if mode == "static":
        build = sys.argv[3]
        check_dockerfile(root, build)
        check_compose(root)
        check_compose_fleet(root)
        check_prometheus(root)
        check_k8s(root)
    elif mode == "metrics":
        check_metrics(root, sys.argv[3:])
    else:
        sys.exit(f"unknown mode {mode}")
    if problems:
        print(f"{len(problems)} problem(s)")
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
