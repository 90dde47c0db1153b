"""The Kubernetes manifests (deploy/kubernetes), checked as far as a machine without a cluster
can: no kubectl, API server or container runtime is used.

Static: every manifest parses (YAML); kustomization.yaml lists exactly the manifests; names,
namespaces, labels, selectors, volumes, mounts and Secret keys refer to each other
consistently; the ConfigMap holds deploy/cyclonedds/cluster.xml, secure.xml and the job config
byte for byte and is what make-configmap writes; the workers' --job is the job's job_id, the
Job's --min-workers the Deployment's replicas, the workers' peer the headless Service's DNS
name; the Secrets of make-secret (from make-certs --pool ramone-worker) hold what the pods read.

Run: the pods' own command lines and environments (the container's entry point, the
ConfigMap's files, the Secrets' certificates, pool identity and pod-name worker ids) are run
here as processes on loopback, with eth0 -> lo, the Service name -> 127.0.0.1, the test's own
domain id, the analytic job instead of the quick sweep and 2 replicas; the job completes with
the in-process run's results under DDS Security, and a second coordinator pod resumes the run
from its checkpoint instead of refusing the output directory."""
import base64
import os
import re
import subprocess
import sys

try:
    import yaml
except ImportError:  # Debian: python3-yaml (scripts/setup installs it)
    print(f"SKIP: {sys.executable} has no yaml module (Debian package python3-yaml)")
    sys.exit(77)

from cluster_util import SOURCE, start, stop
from harness import check, main

K8S = os.path.join(SOURCE, "deploy", "kubernetes")
NS = "ramone-tune"


def load(name):
    with open(os.path.join(K8S, name)) as f:
        return yaml.safe_load(f)


def container(obj, name):
    spec = obj["spec"]["template"]["spec"]
    for c in spec["containers"]:
        if c["name"] == name:
            return spec, c
    raise AssertionError(f"no container {name} in {obj['metadata']['name']}")


def env_of(c):
    return {e["name"]: e.get("value") for e in c.get("env", [])}


def static_checks(env):
    with open(os.path.join(K8S, "kustomization.yaml")) as f:
        kust = yaml.safe_load(f)
    listed = set(kust["resources"])
    present = {f for f in os.listdir(K8S) if f.endswith(".yaml") and f != "kustomization.yaml"}
    check(listed == present, f"kustomization lists {sorted(listed)}, directory has {sorted(present)}")
    objs = {}
    for name in sorted(present):
        with open(os.path.join(K8S, name)) as f:
            docs = [d for d in yaml.safe_load_all(f) if d]
        check(len(docs) == 1, f"{name}: one object per file")
        d = docs[0]
        for key in ("apiVersion", "kind", "metadata"):
            check(key in d, f"{name}: no {key}")
        if d["kind"] != "Namespace":
            check(d["metadata"].get("namespace") == NS, f"{name}: namespace is not {NS}")
        objs[d["kind"]] = d
    for kind in ("Namespace", "ConfigMap", "Service", "PersistentVolumeClaim", "Job", "Deployment"):
        check(kind in objs, f"no {kind} among the manifests")
    check(objs["Namespace"]["metadata"]["name"] == NS, "namespace name")

    # The ConfigMap is deploy/'s files, verbatim, and what make-configmap writes.
    cm = objs["ConfigMap"]
    files = {"cluster.xml": "deploy/cyclonedds/cluster.xml",
             "secure.xml": "deploy/cyclonedds/secure.xml",
             "job.textproto": "deploy/jobs/quick-sweep.textproto"}
    check(set(cm["data"]) == set(files), f"ConfigMap keys {sorted(cm['data'])}")
    for key, path in files.items():
        with open(os.path.join(SOURCE, path)) as f:
            check(cm["data"][key] == f.read(), f"ConfigMap {key} is not {path}")
    made = subprocess.run([os.path.join(K8S, "make-configmap")], capture_output=True, text=True)
    check(made.returncode == 0, made.stderr)
    with open(os.path.join(K8S, "configmap.yaml")) as f:
        check(made.stdout == f.read(), "configmap.yaml is not make-configmap's output; rerun it")

    job, dep, svc = objs["Job"], objs["Deployment"], objs["Service"]
    jspec, coord = container(job, "coordinator")
    dspec, worker = container(dep, "worker")
    # Service -> the Job's pod; Deployment selector -> its own pods.
    check(svc["spec"].get("clusterIP") == "None", "the Service is not headless")
    check(svc["spec"].get("publishNotReadyAddresses") is True, "Service must publish unready pods")
    labels = job["spec"]["template"]["metadata"]["labels"]
    for k, v in svc["spec"]["selector"].items():
        check(labels.get(k) == v, f"Service selector {k}={v} does not select the coordinator pod")
    wlabels = dep["spec"]["template"]["metadata"]["labels"]
    for k, v in dep["spec"]["selector"]["matchLabels"].items():
        check(wlabels.get(k) == v, f"Deployment selector {k}={v} does not select its pods")
    check(any(wlabels.get(k) != v for k, v in svc["spec"]["selector"].items()),
          "the coordinator's Service also selects the workers")
    service_dns = f"{svc['metadata']['name']}.{NS}.svc.cluster.local"
    wenv, cenv = env_of(worker), env_of(coord)
    check(wenv["RAMONE_DDS_PEER"] == service_dns, f"workers' peer {wenv['RAMONE_DDS_PEER']}")
    init = dspec["initContainers"][0]
    check(service_dns in " ".join(init["command"]), "the init container waits for another name")
    check("RAMONE_DDS_PEER" not in cenv, "the coordinator needs no peer")

    # Volumes: ConfigMap, Secrets and claim exist under the names the pods use.
    pvc = objs["PersistentVolumeClaim"]["metadata"]["name"]
    secrets = {}
    for spec, c, role in ((jspec, coord, "coordinator"), (dspec, worker, "worker")):
        vols = {v["name"]: v for v in spec["volumes"]}
        mounts = {m["name"]: m["mountPath"] for m in c["volumeMounts"]}
        check(set(mounts) <= set(vols), f"{role}: mounts of undeclared volumes")
        check(vols["config"]["configMap"]["name"] == cm["metadata"]["name"], f"{role}: ConfigMap")
        secrets[role] = (vols["certs"]["secret"]["secretName"], mounts["certs"])
        e = env_of(c)
        uri = e["CYCLONEDDS_URI"].split(",")
        check(uri == [f"file://{mounts['config']}/cluster.xml", f"file://{mounts['config']}/secure.xml"],
              f"{role}: CYCLONEDDS_URI {uri}")
        check(e["RAMONE_DDS_CERTS"] == mounts["certs"], f"{role}: RAMONE_DDS_CERTS")
        check(e.get("RAMONE_DDS_INTERFACE"), f"{role}: no RAMONE_DDS_INTERFACE (cluster.xml needs it)")
        check(c["image"] == coord["image"] and init["image"] == coord["image"], "one image for all")
        if role == "coordinator":
            check(vols["results"]["persistentVolumeClaim"]["claimName"] == pvc, "results claim")
            check(c["args"][c["args"].index("--out") + 1].startswith(mounts["results"] + "/"),
                  "--out is not on the results volume")
            check(c["args"][c["args"].index("--config") + 1] == f"{mounts['config']}/job.textproto",
                  "--config is not the ConfigMap's job")
    args = worker["args"]
    job_id = re.search(r'^job_id: "([^"]+)"', cm["data"]["job.textproto"], re.M).group(1)
    check(args[args.index("--job") + 1] == job_id, f"workers' --job is not {job_id}")
    check(args[args.index("--domain") + 1] == coord["args"][coord["args"].index("--domain") + 1],
          "workers and coordinator on different domains")
    check(int(coord["args"][coord["args"].index("--min-workers") + 1]) == dep["spec"]["replicas"],
          "--min-workers differs from the Deployment's replicas")
    check(args[args.index("--id") + 1] == "$(POD_NAME)", "worker id is not the pod name")
    pod_name_field = [e for e in worker["env"] if e["name"] == "POD_NAME"][0]
    check(pod_name_field["valueFrom"]["fieldRef"]["fieldPath"] == "metadata.name", "POD_NAME")
    # Pod names of a Deployment are <name>-<hash>-<suffix>: the pool identity's prefix.
    check(wenv["RAMONE_DDS_IDENTITY"] == dep["metadata"]["name"],
          "the workers' pool identity is not the Deployment's name (make-certs --pool)")
    check(cenv["RAMONE_DDS_IDENTITY"] == "coordinator", "coordinator identity")
    return objs, secrets, job_id


def make_secrets(env):
    certs = env.path("certs")
    p = subprocess.run([os.path.join(SOURCE, "scripts", "make-certs"), certs, "--pool",
                        "ramone-worker"], capture_output=True, text=True)
    check(p.returncode == 0, p.stderr)
    p = subprocess.run([os.path.join(K8S, "make-secret"), certs], capture_output=True, text=True)
    check(p.returncode == 0, p.stderr)
    docs = [d for d in yaml.safe_load_all(p.stdout) if d]
    return {d["metadata"]["name"]: d for d in docs}


def test(env):
    objs, secrets, job_id = static_checks(env)
    made = make_secrets(env)
    job, dep = objs["Job"], objs["Deployment"]
    _, coord = container(job, "coordinator")
    _, worker = container(dep, "worker")
    for role, (name, _) in secrets.items():
        check(name in made, f"make-secret writes no Secret {name}")
        check(made[name]["metadata"]["namespace"] == NS, f"Secret {name}: namespace")
        identity = env_of(coord if role == "coordinator" else worker)["RAMONE_DDS_IDENTITY"]
        need = {"ca.pem", "governance.p7s", "permissions.p7s", f"{identity}.pem",
                f"{identity}_key.pem"}
        check(set(made[name]["data"]) == need, f"Secret {name} holds {sorted(made[name]['data'])}")
        check("ca_key.pem" not in made[name]["data"], "the CA key went into a Secret")
    print("static checks: consistent")

    # The pods, as processes on loopback.
    root = env.path("pods")
    config = os.path.join(root, "config")
    os.makedirs(config)
    for key, text in objs["ConfigMap"]["data"].items():
        with open(os.path.join(config, key), "w") as f:
            f.write(text)
    with open(env.job) as f:  # the analytic job, not the quick sweep
        analytic = f.read()
    with open(os.path.join(config, "job.textproto"), "w") as f:
        f.write(analytic)
    analytic_id = re.search(r'^job_id: "([^"]+)"', analytic, re.M).group(1)
    cert_dirs = {}
    for role, (name, _) in secrets.items():
        d = os.path.join(root, f"certs-{role}")
        os.makedirs(d)
        for key, b64 in made[name]["data"].items():
            with open(os.path.join(d, key), "wb") as f:
                f.write(base64.b64decode(b64))
        cert_dirs[role] = d
    results = os.path.join(root, "results")
    os.makedirs(results)
    entry = os.path.join(SOURCE, "deploy", "container", "entrypoint")
    replicas = 2

    def localize(role, value, pod):
        mounts = {"/etc/ramone-tune/config": config, "/etc/ramone-tune/certs": cert_dirs[role],
                  "/results": results}
        for a, b in mounts.items():
            value = value.replace(a, b)
        return (value.replace("$(POD_NAME)", pod).replace(
            f"ramone-coordinator.{NS}.svc.cluster.local", "127.0.0.1"))

    def pod_env(role, c, pod):
        e = {k: v for k, v in os.environ.items() if not k.startswith(("RAMONE_", "CYCLONEDDS"))}
        for k, v in env_of(c).items():
            if v is not None:
                e[k] = localize(role, v, pod)
        e["POD_NAME"] = pod
        e["RAMONE_DDS_INTERFACE"] = "lo"
        e["RAMONE_BIN"] = os.path.dirname(env.coordinator)
        return e

    def pod_args(role, c, pod):
        a = [localize(role, x, pod) for x in c["args"]]
        a[a.index("--domain") + 1] = str(env.domain)
        if role == "worker":
            a[a.index("--job") + 1] = analytic_id
            a[a.index("--backend") + 1] = "analytic"
        else:
            a[a.index("--min-workers") + 1] = str(replicas)
            a += ["--task-timeout", "5"]
        return a

    pods = []
    for k in range(replicas):
        pod = f"{dep['metadata']['name']}-5d8f7c9b4-x{k}q2z"
        pods.append(start(env, [entry, *pod_args("worker", worker, pod)], f"{pod}.log",
                          pod_env("worker", worker, pod)))
    cpod = start(env, [entry, *pod_args("coordinator", coord, "coord")], "coordinator.log",
                 pod_env("coordinator", coord, "coordinator-pod"))
    check(cpod.wait(timeout=180) == 0, "coordinator pod failed:\n" + env.log("coordinator.log"))
    for p in pods:
        check(stop(p) == 0, "a worker pod did not shut down cleanly")
    ref_json, ref_csv = env.reference()
    out = coord["args"][coord["args"].index("--out") + 1].replace("/results", results)
    with open(os.path.join(out, "results.json"), "rb") as f:
        check(f.read() == ref_json, "results.json of the pods differs from the in-process run")
    with open(os.path.join(out, "evaluations.csv"), "rb") as f:
        check(f.read() == ref_csv, "evaluations.csv of the pods differs")
    # A second pod of the Job (the first one failed, say) resumes the run from its checkpoint.
    again = start(env, [entry, *pod_args("coordinator", coord, "coord")], "coordinator-2.log",
                  pod_env("coordinator", coord, "coordinator-pod-2"))
    check(again.wait(timeout=60) == 0, "second coordinator pod failed:\n" +
          env.log("coordinator-2.log"))
    check("holds a checkpoint, resuming it" in env.log("coordinator-2.log"), "no resume")
    with open(os.path.join(out, "results.json"), "rb") as f:
        check(f.read() == ref_json, "results.json changed when the run was resumed")
    log = env.log("coordinator.log")
    check("secure.xml" in log, "the coordinator pod ran without secure.xml")
    for k in range(replicas):
        check(f"worker ramone-worker-5d8f7c9b4-x{k}q2z joined" in log, "a worker pod did not join")
    print(f"the pods' command lines on loopback: identical results with DDS Security")


if __name__ == "__main__":
    main(test, sys.argv)
