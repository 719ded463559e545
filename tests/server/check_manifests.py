#!/usr/bin/env python3
"""Checks the deployment files parse and carry what the README promises.

Usage: check_manifests.py REPO_ROOT. Exits 1 naming every problem found. Needs python3-yaml
(deploy/install-deps.sh installs it).
"""
import pathlib
import sys

import yaml


def main(root: pathlib.Path) -> int:
    problems = []

    def check(condition, message):
        if not condition:
            problems.append(message)

    docs = {}
    for path in [root / "deploy/compose.yaml", *sorted((root / "deploy/k8s").glob("*.yaml"))]:
        try:
            docs[path.name] = [d for d in yaml.safe_load_all(path.read_text()) if d is not None]
        except yaml.YAMLError as error:
            problems.append(f"{path}: not YAML: {error}")
    k8s = {d["kind"]: d for name, ds in docs.items() if name != "compose.yaml" for d in ds}

    compose = docs.get("compose.yaml", [{}])[0]
    service = compose.get("services", {}).get("pcm", {})
    check("healthcheck" in service, "compose: pcm has no healthcheck")
    check("pcm" in " ".join(service.get("healthcheck", {}).get("test", [])),
          "compose: the healthcheck does not run pcm health")
    check("limits" in service.get("deploy", {}).get("resources", {}),
          "compose: no memory limit")

    for kind in ("Deployment", "Service", "PodDisruptionBudget"):
        check(kind in k8s, f"k8s: no {kind}")
    if "Deployment" in k8s:
        pod = k8s["Deployment"]["spec"]["template"]["spec"]
        container = pod["containers"][0]
        for probe in ("readinessProbe", "livenessProbe"):
            check("grpc" in container.get(probe, {}), f"k8s: {probe} is not a native gRPC probe")
        resources = container.get("resources", {})
        check("memory" in resources.get("requests", {}), "k8s: no memory request")
        check("memory" in resources.get("limits", {}), "k8s: no memory limit")
        args = " ".join(container.get("args", []))
        for flag in ("--max-jobs", "--max-points-per-job", "--drain-timeout"):
            check(flag in args, f"k8s: the Deployment does not set {flag}")
        check(pod.get("terminationGracePeriodSeconds", 30) > 30,
              "k8s: the grace period must exceed the 30 s drain timeout")
    if "Service" in k8s:
        check(k8s["Service"]["spec"].get("clusterIP") == "None", "k8s: the Service is not headless")

    dockerfile = (root / "Dockerfile").read_text()
    for needle in ("FROM debian:bookworm AS build", "deploy/install-deps.sh", "ctest",
                   "USER ", "EXPOSE 50051", "HEALTHCHECK", 'ENTRYPOINT ["pcm", "serve"]'):
        check(needle in dockerfile, f"Dockerfile: missing {needle!r}")

    for problem in problems:
        print(f"check_manifests: {problem}")
    print(f"check_manifests: {len(docs)} YAML files, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1])))
