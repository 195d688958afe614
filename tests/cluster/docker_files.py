#!/usr/bin/python3
"""Reads docker/Dockerfile, docker/compose.yaml and docker/k8s/*.yaml of the repository ROOT and
prints one JSON object for tests/cluster/docker_test.cpp:

  commands: every dptune command line the files run ({"where", "argv"}, argv without "dptune")
  copies:   Dockerfile COPY sources in the build context ({"where", "source"})
  image_paths: /etc/dptune/... paths the files use, mapped to repository paths ({"where", "path",
               "repo_path"}; repo_path "" when no COPY provides it)
  runtime_packages: the runtime stage's apt-get install packages
  images:   the images compose services and k8s containers run ({"where", "image"})
  errors:   what is wrong in the YAML itself (parse errors, peers that name no service, ...)

Exit 3 when PyYAML is missing (Debian: python3-yaml).
"""
import json
import os
import re
import shlex
import sys

try:
    import yaml
except ImportError:
    sys.exit(3)

root = sys.argv[1]
docker = os.path.join(root, "docker")
out = {"commands": [], "copies": [], "image_paths": [], "runtime_packages": [], "images": [],
       "errors": []}


def dockerfile():
    """Stages, COPY lines (joined continuation lines), runtime packages, exec-form commands."""
    text = open(os.path.join(docker, "Dockerfile")).read()
    lines, current = [], ""
    for raw in text.splitlines():
        line = raw.strip()
        if not current and (not line or line.startswith("#")):
            continue
        if line.startswith("#"):
            continue
        current += " " + line.rstrip("\\").strip()
        if not line.endswith("\\"):
            lines.append(current.strip())
            current = ""
    stage, image_map = "", {}
    for line in lines:
        word, _, rest = line.partition(" ")
        word = word.upper()
        if word == "FROM":
            stage = rest.split()[-1] if " AS " in rest.upper() else rest
        elif word == "COPY":
            args = shlex.split(rest)
            from_stage = next((a.split("=", 1)[1] for a in args if a.startswith("--from=")), None)
            paths = [a for a in args if not a.startswith("--")]
            sources, dest = paths[:-1], paths[-1]
            for s in sources:
                if from_stage is None:
                    out["copies"].append({"where": "Dockerfile COPY", "source": s})
                elif s.startswith("/src/"):
                    # The build stage copied the repository to /src (COPY . . in WORKDIR /src).
                    repo = s[len("/src/"):]
                    if dest.startswith("/etc/dptune/"):
                        image_map[dest.rstrip("/")] = repo.rstrip("/")
                    if not repo.startswith("build/"):
                        out["copies"].append({"where": "Dockerfile COPY --from=" + from_stage,
                                              "source": repo})
        elif word == "RUN" and stage == "runtime" and "apt-get install" in rest:
            install = rest.split("apt-get install", 1)[1].split("&&", 1)[0]
            out["runtime_packages"] += [p for p in install.split() if not p.startswith("-")]
        elif word in ("ENTRYPOINT", "CMD", "HEALTHCHECK"):
            m = re.search(r"(\[.*\])", rest)
            if m:
                argv = json.loads(m.group(1))
                if argv and argv[0] == "dptune":
                    out["commands"].append({"where": "Dockerfile " + word, "argv": argv[1:]})
                elif word == "CMD" and argv:  # arguments to ENTRYPOINT ["dptune"]
                    out["commands"].append({"where": "Dockerfile CMD", "argv": argv})
        elif word == "ENV":
            for m in re.finditer(r"(/etc/dptune/[\w./-]+)", rest):
                out["image_paths"].append({"where": "Dockerfile ENV", "path": m.group(1)})
    return image_map


def note_paths(where, values):
    for v in values:
        for m in re.finditer(r"(/etc/dptune/[\w./-]+)", str(v)):
            out["image_paths"].append({"where": where, "path": m.group(1)})


def env_of(container):
    env = container.get("env") or container.get("environment") or {}
    if isinstance(env, list):
        pairs = {}
        for e in env:
            if isinstance(e, dict):
                pairs[e.get("name")] = e.get("value")
            else:
                k, _, v = str(e).partition("=")
                pairs[k] = v
        return pairs
    return dict(env)


def compose():
    path = os.path.join(docker, "compose.yaml")
    try:
        doc = yaml.safe_load(open(path))
    except yaml.YAMLError as e:
        out["errors"].append("compose.yaml: " + str(e))
        return
    # Debian's docker-compose 1.29 refuses Compose v2's top-level keys ("'name' does not match
    # any of the regexes: '^x-'"); the project name is given with -p instead.
    for key in doc:
        if key not in ("services", "volumes", "networks", "configs", "secrets") and \
                not str(key).startswith("x-"):
            out["errors"].append("compose.yaml: top-level key '%s' (docker-compose 1.29 refuses "
                                 "it)" % key)
    services = doc.get("services") or {}
    if not services:
        out["errors"].append("compose.yaml: no services")
    for name, svc in services.items():
        cmd = svc.get("command")
        if isinstance(cmd, str):
            cmd = shlex.split(cmd)
        where = "compose.yaml service " + name
        if svc.get("image"):
            out["images"].append({"where": where, "image": str(svc["image"])})
        if cmd:
            out["commands"].append({"where": where, "argv": [str(c) for c in cmd]})
            note_paths(where, cmd)
        env = env_of(svc)
        note_paths(where, env.values())
        peer = env.get("DDS_PEER1")
        if peer and peer not in services:
            out["errors"].append(where + ": DDS_PEER1=" + str(peer) + " is not a service")
        for vol in svc.get("volumes") or []:
            vname = str(vol).split(":", 1)[0]
            if not vname.startswith(("/", ".")) and vname not in (doc.get("volumes") or {}):
                out["errors"].append(where + ": volume " + vname + " is not declared")
        for net in svc.get("networks") or []:
            if net not in (doc.get("networks") or {}):
                out["errors"].append(where + ": network " + str(net) + " is not declared")


def k8s():
    kdir = os.path.join(docker, "k8s")
    docs = []
    for f in sorted(os.listdir(kdir)):
        if not f.endswith((".yaml", ".yml")):
            continue
        try:
            for d in yaml.safe_load_all(open(os.path.join(kdir, f))):
                if d:
                    docs.append((f, d))
        except yaml.YAMLError as e:
            out["errors"].append("k8s/" + f + ": " + str(e))
    services = {}
    claims = {d["metadata"]["name"] for _, d in docs if d.get("kind") == "PersistentVolumeClaim"}
    pods = []  # (file, labels, containers)
    for f, d in docs:
        for key in ("apiVersion", "kind", "metadata"):
            if key not in d:
                out["errors"].append("k8s/" + f + ": no " + key)
        kind = d.get("kind")
        if kind == "Service":
            services[d["metadata"]["name"]] = d
        elif kind in ("Job", "Deployment", "StatefulSet"):
            tpl = d["spec"]["template"]
            labels = tpl.get("metadata", {}).get("labels", {})
            sel = d["spec"].get("selector", {}).get("matchLabels")
            if sel and any(labels.get(k) != v for k, v in sel.items()):
                out["errors"].append("k8s/" + f + ": selector does not match the pod labels")
            pods.append((f, labels, tpl["spec"].get("containers", [])))
            for v in tpl["spec"].get("volumes") or []:
                claim = (v.get("persistentVolumeClaim") or {}).get("claimName")
                if claim is not None and claim not in claims:
                    out["errors"].append("k8s/" + f + ": volume " + v.get("name", "?") +
                                         " claims " + claim + ", which no manifest declares")
                if kind == "Job" and "emptyDir" in v:
                    out["errors"].append("k8s/" + f + ": volume " + v.get("name", "?") +
                                         " is an emptyDir: a retried pod would lose the run")
    for f, labels, containers in pods:
        for c in containers:
            where = "k8s/" + f + " container " + c.get("name", "?")
            if c.get("image"):
                out["images"].append({"where": where, "image": str(c["image"])})
            argv = (c.get("command") or [])[1:] if (c.get("command") or [""])[0] == "dptune" else []
            argv = argv + [str(a) for a in (c.get("args") or [])]
            if argv:
                out["commands"].append({"where": where, "argv": argv})
                note_paths(where, argv)
            env = env_of(c)
            note_paths(where, env.values())
            peer = env.get("DDS_PEER1")
            if peer and ".default." in str(peer):
                out["errors"].append(where + ": DDS_PEER1=" + peer + " hard-codes the namespace "
                                     "default (use $(POD_NAMESPACE) from the downward API)")
            if peer:
                svc_name = str(peer).split(".", 1)[0]
                svc = services.get(svc_name)
                if svc is None:
                    out["errors"].append(where + ": DDS_PEER1=" + peer + " names no Service")
                    continue
                if svc["spec"].get("clusterIP") != "None":
                    out["errors"].append(where + ": Service " + svc_name + " is not headless")
                sel = svc["spec"].get("selector", {})
                targets = [pf for pf, pl, _ in pods if all(pl.get(k) == v for k, v in sel.items())]
                if len(targets) != 1:
                    # Cyclone 0.10 uses one address of a peer name: it must be one pod's.
                    out["errors"].append(where + ": Service " + svc_name + " selects " +
                                         str(len(targets)) + " workloads (" + ", ".join(targets) +
                                         "), want exactly the coordinator's")


image_map = dockerfile()
compose()
k8s()
for p in out["image_paths"]:
    p["repo_path"] = ""
    for dest, repo in image_map.items():
        if p["path"] == dest or p["path"].startswith(dest + "/"):
            p["repo_path"] = repo + p["path"][len(dest):]
print(json.dumps(out, indent=1))
