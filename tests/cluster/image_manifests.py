#!/usr/bin/python3
"""Checks docker/compose.yaml and docker/k8s/*.yaml against the image they run, not only against
the repository (tests/cluster/docker_test.cpp does that without an engine). scripts/containers
runs it after building the image:

  image_manifests.py ROOT IMAGE DOCKER_COMMAND...

For every compose service and Kubernetes container: it runs IMAGE (its version tag); its
command line is one the image's dptune accepts (the same arguments with --help appended, run in
the image as the workload's user, exit 0); the user it runs as is the image's non-root user (a
Kubernetes runAsUser/fsGroup equal to the image's uid/gid); every volume it mounts is a directory
of the image that user may write, and the coordinator's results directory (-o) lies on one; every
/etc/dptune path of its arguments and environment exists in the image; a DDS_PEER1 it sets is
read by the Cyclone config its CYCLONEDDS_URI names. Prints one line per workload; exits 1 with
the list of what is wrong. Needs PyYAML (Debian: python3-yaml, which docker-compose depends on).
"""
import json
import os
import re
import subprocess
import sys

import yaml

root, image, docker = sys.argv[1], sys.argv[2], sys.argv[3:]
problems = []


def run(args, user=None, entrypoint=None):
    cmd = docker + ["run", "--rm"]
    if user is not None:
        cmd += ["--user", str(user)]
    if entrypoint is not None:
        cmd += ["--entrypoint", entrypoint]
    cmd += [image] + args
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return p.returncode, p.stdout


config = json.loads(subprocess.run(docker + ["image", "inspect", image], check=True,
                                   stdout=subprocess.PIPE, text=True).stdout)[0]["Config"]
image_env = dict(e.split("=", 1) for e in config.get("Env") or [])
image_volumes = set((config.get("Volumes") or {}).keys())
if config.get("Entrypoint") != ["dptune"]:
    problems.append("image: entrypoint %s, not [dptune]" % config.get("Entrypoint"))
_, ids = run(["-c", "id -u; id -g"], entrypoint="sh")
uid, gid = (int(x) for x in ids.split())
if uid == 0:
    problems.append("image: runs as root")


def missing_paths(paths, user):
    """The paths that do not exist in the image (as seen by user)."""
    if not paths:
        return []
    _, out = run(["-c", 'for p; do test -e "$p" || echo "$p"; done', "sh"] + sorted(paths),
                 user=user, entrypoint="sh")
    return out.split()


def unwritable_dirs(paths, user):
    if not paths:
        return []
    _, out = run(["-c", 'for p; do test -d "$p" -a -w "$p" || echo "$p"; done', "sh"] +
                 sorted(paths), user=user, entrypoint="sh")
    return out.split()


def check(where, argv, env, user, group, mounts):
    """argv: the arguments of the image's entrypoint (dptune); mounts: container paths."""
    if user != uid:
        problems.append("%s: runs as uid %s, the image's user is %d" % (where, user, uid))
    if group is not None and group != gid:
        problems.append("%s: fsGroup %s, the image's group is %d" % (where, group, gid))
    code, out = run(argv + ["--help"], user=user)
    if code != 0:
        problems.append("%s: `dptune %s --help` in the image exits %d: %s" %
                        (where, " ".join(argv), code, out.strip()[-300:]))
    full_env = dict(image_env)
    full_env.update(env)
    paths = set()
    for value in list(argv) + list(full_env.values()):
        for m in re.finditer(r"(/etc/dptune/[\w./-]+)", str(value)):
            paths.add(m.group(1))
    for p in missing_paths(paths, user):
        problems.append("%s: %s does not exist in the image" % (where, p))
    for p in unwritable_dirs(mounts, user):
        problems.append("%s: the volume's mount point %s is not a directory uid %s may write" %
                        (where, p, user))
    for m in mounts:
        if m not in image_volumes:
            problems.append("%s: mounts %s, which is not a VOLUME of the image (%s)" %
                            (where, m, ", ".join(sorted(image_volumes))))
    if argv and argv[0] == "coordinator" and "-o" in argv:
        out_dir = argv[argv.index("-o") + 1]
        if not any(out_dir == m or out_dir.startswith(m.rstrip("/") + "/") for m in mounts):
            problems.append("%s: the results directory %s is on no volume: a replaced container "
                            "would lose the run" % (where, out_dir))
    if "DDS_PEER1" in env:
        uri = full_env.get("CYCLONEDDS_URI", "")
        path = uri[len("file://"):] if uri.startswith("file://") else ""
        code, text = run([path], user=user, entrypoint="cat") if path else (1, "")
        if code != 0 or "DDS_PEER1" not in text:
            problems.append("%s: sets DDS_PEER1, which its Cyclone config %s does not read" %
                            (where, uri or "(none)"))
    print("image_manifests: %s: dptune %s (uid %s, volumes %s)" %
          (where, " ".join(argv), user, ", ".join(mounts) or "none"))


def env_of(container):
    env = container.get("env") or container.get("environment") or {}
    if isinstance(env, dict):
        return {str(k): str(v) for k, v in env.items()}
    pairs = {}
    for e in env:
        if isinstance(e, dict):
            pairs[e["name"]] = str(e.get("value", ""))
        else:
            k, _, v = str(e).partition("=")
            pairs[k] = v
    return pairs


compose = yaml.safe_load(open(os.path.join(root, "docker", "compose.yaml")))
for name, svc in (compose.get("services") or {}).items():
    where = "compose.yaml service " + name
    if svc.get("image") != image:
        problems.append("%s: image %s, not %s" % (where, svc.get("image"), image))
    argv = svc.get("command") or config.get("Cmd") or []
    user = svc.get("user", uid)
    mounts = [str(v).split(":")[1] for v in svc.get("volumes") or [] if ":" in str(v)]
    check(where, [str(a) for a in argv], env_of(svc), int(user), None, mounts)

kdir = os.path.join(root, "docker", "k8s")
for f in sorted(os.listdir(kdir)):
    if not f.endswith((".yaml", ".yml")):
        continue
    for doc in yaml.safe_load_all(open(os.path.join(kdir, f))):
        if not doc or doc.get("kind") not in ("Job", "Deployment", "StatefulSet"):
            continue
        pod = doc["spec"]["template"]["spec"]
        pod_security = pod.get("securityContext") or {}
        for c in pod.get("containers") or []:
            where = "k8s/%s container %s" % (f, c.get("name", "?"))
            if c.get("image") != image:
                problems.append("%s: image %s, not %s" % (where, c.get("image"), image))
            security = dict(pod_security)
            security.update(c.get("securityContext") or {})
            command = c.get("command")
            if command and command[0] != "dptune":
                problems.append("%s: command %s does not run dptune" % (where, command))
            argv = (command or [])[1:] + (c.get("args") or ([] if command else config["Cmd"]))
            # $(VAR) is Kubernetes' substitution: the value a pod would see is not known here.
            env = {k: v for k, v in env_of(c).items() if "$(" not in v or k == "DDS_PEER1"}
            mounts = [m["mountPath"] for m in c.get("volumeMounts") or []]
            check(where, [str(a) for a in argv], env, int(security.get("runAsUser", uid)),
                  security.get("fsGroup"), mounts)

if problems:
    print("image_manifests: %d problem(s):\n  %s" % (len(problems), "\n  ".join(problems)))
    sys.exit(1)
print("image_manifests: every workload agrees with %s" % image)
