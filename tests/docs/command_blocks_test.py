#!/usr/bin/env python3
"""Every ```sh block of the README and the docs, tested as a reader would use it.

  command_blocks_test.py ROOT BUILD_DIR

The line before each block says how (a block without it fails the test):
  <!-- test: run (why) -->    run as written, from the repository's root, with the build's
                              binaries on PATH (`losae`, `losae-eval`, ...), and a stack a block
                              starts (tools/stack.sh) moved to its own ports and run folder:
                              LOSAE_STACK_PORT_OFFSET and LOSAE_RUN_DIR for stack.sh, LOSAE_CLI_*ADDR
                              for the CLI, so the commands run verbatim beside a developer's stack.
  <!-- test: check (why) -->  what cannot run here (Docker, kubectl, grpcurl, a real Spot, a
                              benchmark of minutes) is checked instead: the block parses as bash;
                              every repository path it runs exists; every `losae` subcommand is the
                              CLI's and every flag given to `losae` or a `losae-*` binary is in its
                              --help; every grpcurl method is a declared RPC and its -d JSON parses
                              and names fields of the request.
Prints each block's outcome; exits 1 if any failed.
"""
import glob
import json
import os
import re
import shlex
import subprocess
import sys
import tempfile

FENCE = re.compile(r"^```sh\s*$")
MARKER = re.compile(r"^<!-- test: (run|check) \((.+)\) -->\s*$")
PORT_OFFSET = 9300  # 50051 + 9300 and the rest: clear of the other tests' stacks

failures = []


def blocks(path):
    lines = open(path).read().split("\n")
    i = 0
    while i < len(lines):
        if FENCE.match(lines[i]):
            start = i + 1
            end = start
            while end < len(lines) and not lines[end].startswith("```"):
                end += 1
            marker = MARKER.match(lines[i - 1]) if i > 0 else None
            yield start, "\n".join(lines[start:end]), marker
            i = end
        i += 1


def commands(text):
    """Each simple command of a block as a token list (continuations joined, comments dropped)."""
    text = text.replace("\\\n", " ")
    lexer = shlex.shlex(text, posix=True, punctuation_chars=";&|()")
    lexer.whitespace_split = True
    lexer.commenters = "#"
    current = []
    for token in lexer:
        if token in (";", "&", "&&", "|", "||", "(", ")", ";;"):
            if current:
                yield current
            current = []
        else:
            current.append(token)
    if current:
        yield current


def split_lines(text):
    # shlex drops newlines between commands: split the block's lines first.
    out, pending = [], ""
    for line in text.split("\n"):
        pending += line
        if pending.endswith("\\"):
            pending = pending[:-1] + " "
            continue
        out.append(pending)
        pending = ""
    if pending:
        out.append(pending)
    return out


help_cache = {}


def help_of(argv):
    key = tuple(argv)
    if key not in help_cache:
        out = subprocess.run(argv + ["--help"], capture_output=True, text=True, timeout=30)
        help_cache[key] = out.stdout + out.stderr
    return help_cache[key]


def rpc_declarations(root):
    rpcs = {}
    for proto in glob.glob(os.path.join(root, "proto/**/*.proto"), recursive=True):
        text = open(proto).read()
        package = re.search(r"^package\s+([\w.]+);", text, re.M)
        for service, body in re.findall(r"^service\s+(\w+)\s*\{(.*?)^\}", text, re.M | re.S):
            for method, request in re.findall(r"rpc\s+(\w+)\s*\(\s*(?:stream\s+)?([\w.]+)\s*\)",
                                              body):
                rpcs[f"{package.group(1)}.{service}/{method}"] = (request, text)
        for service in re.findall(r"^service\s+(\w+)", text, re.M):
            rpcs.setdefault(f"{package.group(1)}.{service}", (None, text))
    rpcs.setdefault("grpc.health.v1.Health/Check", (None, ""))
    return rpcs


def message_fields(proto_text, message):
    body = re.search(r"^message\s+" + re.escape(message) + r"\s*\{(.*?)^\}", proto_text, re.M | re.S)
    if not body:
        return None
    return set(re.findall(r"^\s+(?:optional\s+|repeated\s+)?[\w.<>, ]+\s+(\w+)\s*=\s*\d+",
                          body.group(1), re.M))


def check_block(root, build, text):
    problems = []
    syntax = subprocess.run(["bash", "-n"], input=text, capture_output=True, text=True)
    if syntax.returncode != 0:
        problems.append(f"bash -n: {syntax.stderr.strip()}")
    binaries = {os.path.basename(p): p for p in glob.glob(os.path.join(build, "**/losae*"),
                                                         recursive=True)
                if os.path.isfile(p) and os.access(p, os.X_OK)}
    rpcs = rpc_declarations(root)
    cli = os.path.join(build, "tools/losae/losae")
    subcommands = set(re.findall(r"^  (\w+)\s", subprocess.run(
        [cli], capture_output=True, text=True).stderr, re.M))
    for line in split_lines(text):
        for argv in commands(line):
            while argv and re.match(r"^[A-Z_][A-Z0-9_]*=", argv[0]):
                argv = argv[1:]  # VAR=value before a command
            if not argv or argv[0] in ("export", "cd", "printf", "echo"):
                continue
            program = argv[0]
            if "/" in program and not program.startswith(("~", "/")):
                if not os.path.exists(os.path.join(root, program)):
                    problems.append(f"{program} does not exist")
                    continue
            name = os.path.basename(program)
            flags = [a.split("=")[0] for a in argv[1:] if a.startswith("--") and len(a) > 2]
            if name == "losae":
                if len(argv) < 2 or argv[1] not in subcommands:
                    problems.append(f"losae {argv[1:2]}: not a subcommand ({sorted(subcommands)})")
                    continue
                text_of_help = help_of([cli, argv[1]])
            elif name.startswith("losae-") and name in binaries:
                text_of_help = help_of([binaries[name]])
            elif name.startswith("losae-"):
                problems.append(f"{name}: the build has no such binary")
                continue
            elif name == "grpcurl":
                method = next((a for a in argv[1:] if re.match(r"^[\w]+(\.[\w]+)+(/\w+)?$", a)),
                              None)
                if method and method not in rpcs:
                    problems.append(f"grpcurl: {method} is not a declared service or RPC")
                if "-d" in argv:
                    payload = argv[argv.index("-d") + 1]
                    try:
                        fields = set(json.loads(payload))
                    except ValueError as e:
                        problems.append(f"grpcurl -d {payload}: not JSON ({e})")
                        continue
                    request, proto_text = rpcs.get(method, (None, ""))
                    known = message_fields(proto_text, request.split(".")[-1]) if request else None
                    if known is not None and not fields <= known:
                        problems.append(f"grpcurl {method}: {sorted(fields - known)} not in {request}")
                continue
            else:
                continue  # cmake, docker, kubectl, python3, tools/*.sh: their existence is enough
            for flag in flags:
                if not re.search(re.escape(flag) + r"\b", text_of_help):
                    problems.append(f"{' '.join(argv[:2])}: {flag} is not in its --help")
    return problems


def run_block(root, build, text, scratch):
    bin_dir = os.path.join(scratch, "bin")
    os.makedirs(bin_dir, exist_ok=True)
    for path in glob.glob(os.path.join(build, "**/losae*"), recursive=True):
        name = os.path.basename(path)
        target = os.path.join(bin_dir, name)
        if os.path.isfile(path) and os.access(path, os.X_OK) and not os.path.exists(target):
            os.symlink(path, target)
    env = dict(os.environ)
    env.update({
        "PATH": bin_dir + os.pathsep + env.get("PATH", ""),
        "LOSAE_BUILD_DIR": build,
        "LOSAE_STACK_PORT_OFFSET": str(PORT_OFFSET),
        "LOSAE_RUN_DIR": os.path.join(scratch, "stack"),
        "LOSAE_CLI_ADDR": f"127.0.0.1:{50051 + PORT_OFFSET}",
        "LOSAE_CLI_SIM_ADDR": f"127.0.0.1:{50060 + PORT_OFFSET}",
        "LOSAE_CLI_ROBOT_ADDR": f"127.0.0.1:{50060 + PORT_OFFSET}",
    })
    script = "set -euo pipefail\n" + text + "\n"
    try:
        out = subprocess.run(["bash", "-c", script], cwd=root, env=env, capture_output=True,
                             text=True, timeout=600)
    except subprocess.TimeoutExpired:
        return ["timed out after 600 s"]
    finally:
        # A block that started a stack and failed before stopping it: stop it.
        subprocess.run([os.path.join(root, "tools/stack.sh"), "down"], cwd=root, env=env,
                       capture_output=True)
    if out.returncode != 0:
        return [f"exit {out.returncode}:\n{out.stdout[-3000:]}{out.stderr[-3000:]}"]
    return []


def main():
    root, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    documents = [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs/*.md")))
    documents += [os.path.join(root, "deploy/README.md"), os.path.join(root, "deploy/k8s/README.md")]
    counts = {"run": 0, "check": 0}
    with tempfile.TemporaryDirectory() as scratch:
        for document in documents:
            for line, text, marker in blocks(document):
                where = f"{os.path.relpath(document, root)}:{line}"
                if marker is None:
                    failures.append(where)
                    print(f"FAIL {where}: no <!-- test: run|check (why) --> line before the block")
                    continue
                mode = marker.group(1)
                problems = (run_block(root, build, text, scratch) if mode == "run"
                            else check_block(root, build, text))
                counts[mode] += 1
                if problems:
                    failures.append(where)
                    for p in problems:
                        print(f"FAIL {where} ({mode}): {p}")
                else:
                    print(f"ok   {where} ({mode}: {marker.group(2)})")
    print(f"{counts['run']} blocks run, {counts['check']} checked, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
