#!/usr/bin/env python3
"""Helper of deploy/launch.sh: reads a deployment file, and judges the health topic.

  deployment.py parse FILE          prints the deployment as bash assignments (for eval)
  deployment.py health ID[,ID...]   reads `amsys-topic echo health --json` lines from stdin;
                                    exit 0 once every listed service id was reported ok (state 0)

The deployment format is a small, fixed subset of YAML (deploy/deployments/README.md), read by
the hand parser below so that the launcher needs nothing beyond python3 itself. Errors name the
file and line; exit 2 for a bad file, 1 for unhealthy.
"""

import json
import os
import re
import shlex
import subprocess
import sys

PROG = "launch.sh"

# What the launcher knows per service. `host`: local, netns:NAME or ssh:USER@ADDRESS;
# `interface`: the DDS interface there (name or IPv4 address); the ssh_* keys for ssh hosts.
HOST_KEYS = {"host", "interface", "ssh_port", "ssh_key", "ssh_known_hosts", "remote_bin"}
SERVICE_KEYS = {"name", "executable", "dds", "core", "args"} | HOST_KEYS
RECORDER_KEYS = {"dds", "core", "args"} | HOST_KEYS
TOP_KEYS = {"name", "description", "domain", "dds", "recorder", "services", "ends_with",
            "discovery", "security"}
SECURITY_KEYS = {"keystore"}
VENDORS = {"fastdds", "cyclonedds"}
SERVICE_IDS = {"plant": 0, "estimator": 1, "planner": 2, "controller": 3, "supervisor": 4}


class DeploymentError(Exception):
    pass


def scalar(text, where):
    text = text.strip()
    if text.startswith('"') or text.startswith("'"):
        q = text[0]
        if len(text) < 2 or text[-1] != q:
            raise DeploymentError(f"{where}: unterminated string {text}")
        return text[1:-1]
    if text.startswith("[") or text.startswith("{"):
        if text.startswith("{"):
            raise DeploymentError(f"{where}: flow mappings {{...}} are not supported; use one key per line")
        if not text.endswith("]"):
            raise DeploymentError(f"{where}: a list must close on the same line: {text}")
        inner = text[1:-1].strip()
        if not inner:
            return []
        items, cur, quote = [], "", None
        for ch in inner:
            if quote:
                cur += ch
                if ch == quote:
                    quote = None
            elif ch in "\"'":
                quote = ch
                cur += ch
            elif ch == ",":
                items.append(scalar(cur, where))
                cur = ""
            else:
                cur += ch
        if quote:
            raise DeploymentError(f"{where}: unterminated string in list")
        items.append(scalar(cur, where))
        return items
    return text


def strip_comment(line):
    out, quote = "", None
    for ch in line:
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            break
        out += ch
    return out.rstrip()


def parse_yaml_subset(path):
    """Top-level `key: value` and `key:` blocks; a block is a mapping (`  key: value`) or a list
    of mappings (`  - key: value` then `    key: value`). Values are scalars or [a, b] lists."""
    try:
        with open(path, "r", encoding="utf-8") as f:
            raw = f.read().splitlines()
    except OSError as e:
        raise DeploymentError(f"{path}: {e.strerror}")
    root, block, block_key, item = {}, None, None, None
    key_re = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*):(.*)$")
    for n, line in enumerate(raw, 1):
        where = f"{path}:{n}"
        text = strip_comment(line)
        if not text.strip():
            continue
        if "\t" in line[: len(line) - len(line.lstrip())]:
            raise DeploymentError(f"{where}: indent with spaces, not tabs")
        indent = len(text) - len(text.lstrip())
        body = text.strip()
        if indent == 0:
            m = key_re.match(body)
            if not m:
                raise DeploymentError(f"{where}: expected 'key: value'")
            k, v = m.group(1), m.group(2).strip()
            if k in root:
                raise DeploymentError(f"{where}: key '{k}' given twice")
            if v:
                root[k] = scalar(v, where)
                block = None
            else:
                block, block_key, item = None, k, None
                root[k] = None
            continue
        if block_key is None:
            raise DeploymentError(f"{where}: indented line outside a block")
        if body.startswith("- ") or body == "-":
            if block is None:
                block = []
                root[block_key] = block
            if not isinstance(block, list):
                raise DeploymentError(f"{where}: list item inside the mapping '{block_key}'")
            item = {}
            block.append(item)
            body = body[1:].strip()
            if not body:
                continue
        else:
            if block is None:
                block = {}
                root[block_key] = block
        m = key_re.match(body)
        if not m:
            raise DeploymentError(f"{where}: expected 'key: value'")
        k, v = m.group(1), m.group(2).strip()
        target = item if isinstance(block, list) else block
        if target is None:
            raise DeploymentError(f"{where}: expected '- ' to start a list item")
        if k in target:
            raise DeploymentError(f"{where}: key '{k}' given twice")
        if not v:
            raise DeploymentError(f"{where}: '{k}' needs a value (nesting stops at this level)")
        target[k] = scalar(v, where)
    return root


def check_keys(d, allowed, where):
    for k in d:
        if k not in allowed:
            raise DeploymentError(f"{where}: unknown key '{k}' (known: {', '.join(sorted(allowed))})")


def as_core(v, where):
    if v is None or v == "":
        return ""
    if not re.fullmatch(r"\d+", str(v)):
        raise DeploymentError(f"{where}: core must be a CPU number, got '{v}'")
    return str(int(v))


def as_args(v, where):
    if v is None:
        return []
    if not isinstance(v, list):
        raise DeploymentError(f"{where}: args must be a list, e.g. [--profile, tuned]")
    return [str(a) for a in v]


def load(path):
    d = parse_yaml_subset(path)
    check_keys(d, TOP_KEYS, path)
    for k in ("name", "services"):
        if k not in d or d[k] in (None, ""):
            raise DeploymentError(f"{path}: key '{k}' missing")
    default_dds = d.get("dds", "fastdds")
    if default_dds not in VENDORS:
        raise DeploymentError(f"{path}: key 'dds': unknown vendor '{default_dds}' (fastdds, cyclonedds)")
    domain = str(d.get("domain", "0"))
    if not re.fullmatch(r"\d+", domain) or int(domain) > 232:
        raise DeploymentError(f"{path}: key 'domain': must be 0..232, got '{domain}'")
    if not isinstance(d["services"], list):
        raise DeploymentError(f"{path}: key 'services': must be a list of '- name: ...' items")
    services, names = [], set()
    for i, s in enumerate(d["services"]):
        where = f"{path}: key 'services[{i}]'"
        check_keys(s, SERVICE_KEYS, where)
        name = s.get("name")
        if not name or not re.fullmatch(r"[A-Za-z0-9_-]+", name):
            raise DeploymentError(f"{where}: 'name' missing or not a plain word")
        if name in names:
            raise DeploymentError(f"{where}: service '{name}' given twice")
        names.add(name)
        dds = s.get("dds", default_dds)
        if dds not in VENDORS:
            raise DeploymentError(f"{where}: unknown vendor '{dds}' (fastdds, cyclonedds)")
        svc = {"name": name, "executable": s.get("executable", f"amsys-{name}"), "dds": dds,
               "core": as_core(s.get("core"), where), "args": as_args(s.get("args"), where)}
        svc.update(host_of(s, f"{path}: service '{name}'"))
        services.append(svc)
    rec = d.get("recorder") or {}
    if not isinstance(rec, dict):
        raise DeploymentError(f"{path}: key 'recorder': must be a mapping (dds, core, args)")
    check_keys(rec, RECORDER_KEYS, f"{path}: key 'recorder'")
    rec_dds = rec.get("dds", default_dds)
    if rec_dds not in VENDORS:
        raise DeploymentError(f"{path}: key 'recorder.dds': unknown vendor '{rec_dds}'")
    rec_host = host_of(rec, f"{path}: recorder")
    if rec_host["kind"] == "ssh":
        raise DeploymentError(f"{path}: recorder: key 'host': the recorder runs where the "
                              "launcher runs (local or netns:NAME), not over ssh")
    discovery = d.get("discovery", "multicast")
    if discovery not in ("multicast", "unicast"):
        raise DeploymentError(f"{path}: key 'discovery': multicast or unicast, got '{discovery}'")
    peers = []
    if discovery == "unicast":
        for h in [x for x in services] + [rec_host]:
            if h["address"] not in peers:
                peers.append(h["address"])
    ends_with = d.get("ends_with", "supervisor")
    if ends_with not in names:
        raise DeploymentError(f"{path}: key 'ends_with': no service '{ends_with}' (the run ends "
                              "when it exits)")
    recorder = {"dds": rec_dds, "core": as_core(rec.get("core"), f"{path}: recorder"),
                "args": as_args(rec.get("args"), f"{path}: recorder")}
    recorder.update(rec_host)
    sec = d.get("security") or {}
    if not isinstance(sec, dict):
        raise DeploymentError(f"{path}: key 'security': must be a mapping (keystore)")
    check_keys(sec, SECURITY_KEYS, f"{path}: key 'security'")
    keystore = str(sec.get("keystore", ""))
    return {"name": d["name"], "domain": domain, "services": services, "ends_with": ends_with,
            "discovery": discovery, "peers": peers, "recorder": recorder, "keystore": keystore}


def ipv4_of(interfaces, value):
    """(interface name, address) of `value` (a name or an address) among `interfaces`
    [(name, address)], else None."""
    for n, a in interfaces:
        if value in (n, a):
            return n, a
    return None


def interfaces_of_netns(ns):
    """[(name, IPv4 address)] of network namespace `ns`, from `ip -n NS -4 -o addr show`."""
    try:
        r = subprocess.run(["ip", "-n", ns, "-4", "-o", "addr", "show"], capture_output=True,
                           text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise DeploymentError(f"ip -n {ns}: {e}")
    out = []
    for line in r.stdout.splitlines():
        f = line.split()
        if len(f) >= 4 and f[2] == "inet":
            out.append((f[1], f[3].split("/")[0]))
    return out


def interfaces_local():
    r = subprocess.run(["ip", "-4", "-o", "addr", "show"], capture_output=True, text=True,
                       timeout=10)
    out = []
    for line in r.stdout.splitlines():
        f = line.split()
        if len(f) >= 4 and f[2] == "inet":
            out.append((f[1], f[3].split("/")[0]))
    return out


def host_of(s, where):
    """Where a service (or the recorder) runs, and its DDS interface there:
    {kind, host, ns, ssh, ssh_port, ssh_key, remote_bin, interface, address}. Checks what can be
    checked from here (the namespace exists, the interface is one of its own); an ssh host is
    checked for reach by the launcher."""
    host = str(s.get("host", "local"))
    itf = str(s.get("interface", ""))
    h = {"kind": "", "host": host, "ns": "", "ssh": "", "ssh_port": "", "ssh_key": "",
         "ssh_known_hosts": "", "remote_bin": "", "interface": "", "address": ""}
    for k in ("ssh_port", "ssh_key", "ssh_known_hosts", "remote_bin"):
        if k in s and not host.startswith("ssh:"):
            raise DeploymentError(f"{where}: key '{k}': only for host: ssh:USER@ADDRESS")
    if host == "local":
        h["kind"] = "local"
        if itf:
            found = ipv4_of(interfaces_local(), itf)
            if not found:
                raise DeploymentError(f"{where}: key 'interface': this machine has no interface "
                                      f"or IPv4 address '{itf}'")
            h["interface"], h["address"] = itf, found[1]
        else:
            h["address"] = "127.0.0.1"  # loopback only, the default
    elif host.startswith("netns:"):
        ns = host[len("netns:"):]
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", ns):
            raise DeploymentError(f"{where}: key 'host': bad namespace name in '{host}'")
        if not os.path.exists(f"/run/netns/{ns}"):
            raise DeploymentError(f"{where}: key 'host': no network namespace '{ns}' on this "
                                  "machine (deploy/bench.sh up makes the bench's)")
        h["kind"], h["ns"] = "netns", ns
        found_all = [x for x in interfaces_of_netns(ns) if x[0] != "lo"]
        if itf:
            found = ipv4_of(interfaces_of_netns(ns), itf)
            if not found:
                raise DeploymentError(f"{where}: key 'interface': namespace '{ns}' has no "
                                      f"interface or IPv4 address '{itf}'")
        elif len(found_all) == 1:
            found = found_all[0]
        else:
            raise DeploymentError(f"{where}: key 'interface': namespace '{ns}' has "
                                  f"{len(found_all)} interfaces with an IPv4 address besides lo; "
                                  "name one")
        h["interface"], h["address"] = found[0], found[1]
    elif host.startswith("ssh:"):
        target = host[len("ssh:"):]
        m = re.fullmatch(r"([A-Za-z0-9_.-]+)@([A-Za-z0-9_.:-]+)", target)
        if not m:
            raise DeploymentError(f"{where}: key 'host': ssh:USER@ADDRESS, got '{host}'")
        if not itf:
            raise DeploymentError(f"{where}: key 'interface': needed for an ssh host (the "
                                  "interface name or IPv4 address DDS uses there)")
        port = str(s.get("ssh_port", "22"))
        if not re.fullmatch(r"\d+", port) or not 0 < int(port) < 65536:
            raise DeploymentError(f"{where}: key 'ssh_port': a TCP port, got '{port}'")
        key = str(s.get("ssh_key", ""))
        if key and not os.path.isfile(key):
            raise DeploymentError(f"{where}: key 'ssh_key': no such file: {key}")
        known = str(s.get("ssh_known_hosts", ""))
        if known and not os.path.isfile(known):
            raise DeploymentError(f"{where}: key 'ssh_known_hosts': no such file: {known}")
        h.update({"kind": "ssh", "ssh": target, "ssh_port": port, "ssh_key": key,
                  "ssh_known_hosts": known,
                  "remote_bin": str(s.get("remote_bin", "")), "interface": itf,
                  "address": itf if re.fullmatch(r"[0-9.]+", itf) else m.group(2)})
    else:
        raise DeploymentError(f"{where}: key 'host': unknown host kind '{host}' (local, "
                              "netns:NAME, ssh:USER@ADDRESS)")
    return h


def emit_bash(dep):
    q = shlex.quote
    out = [f"dep_name={q(dep['name'])}", f"dep_domain={q(dep['domain'])}",
           f"dep_ends_with={q(dep['ends_with'])}",
           f"dep_services=({' '.join(q(s['name']) for s in dep['services'])})",
           f"rec_dds={q(dep['recorder']['dds'])}", f"rec_core={q(dep['recorder']['core'])}",
           f"rec_args=({' '.join(q(a) for a in dep['recorder']['args'])})",
           f"dep_discovery={q(dep['discovery'])}", f"dep_peers={q(';'.join(dep['peers']))}",
           f"dep_keystore={q(dep['keystore'])}"]
    # For the supervisor: where each service runs (a namespace, an ssh address, or local).
    label = {"local": lambda s: "local", "netns": lambda s: s["ns"],
             "ssh": lambda s: s["ssh"].split("@", 1)[1]}
    hosts = [f"{s['name']}={label[s['kind']](s)}" for s in dep["services"]
             if s["name"] in SERVICE_IDS]
    out.append(f"dep_service_hosts={q(','.join(hosts))}")
    out += host_vars("rec", dep["recorder"])
    for s in dep["services"]:
        v = s["name"].replace("-", "_")
        out += [f"svc_exe_{v}={q(s['executable'])}",
                f"svc_dds_{v}={q(s['dds'])}", f"svc_core_{v}={q(s['core'])}",
                f"svc_args_{v}=({' '.join(q(a) for a in s['args'])})"]
        out += host_vars(f"svc_{v}", s)
        if s["name"] in SERVICE_IDS:
            out.append(f"svc_id_{v}={SERVICE_IDS[s['name']]}")
    return "\n".join(out)


def host_vars(prefix, h):
    q = shlex.quote
    return [f"{prefix}_{k}={q(h[k])}" for k in ("kind", "host", "ns", "ssh", "ssh_port",
                                                "ssh_key", "ssh_known_hosts", "remote_bin",
                                                "interface", "address")]


def health(ids):
    """Exit 0 when every wanted service id has been reported ok (state 0) at least once."""
    want = {int(i) for i in ids.split(",") if i != ""}
    ok, latest = set(), {}
    for line in sys.stdin:
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            h = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line still being written
        latest[h.get("service_id")] = (h.get("state"), h.get("last_error", ""))
        if h.get("state") == 0:
            ok.add(h.get("service_id"))
        if want <= ok:
            return 0
    names = {v: k for k, v in SERVICE_IDS.items()}
    states = {0: "ok", 1: "degraded", 2: "lost"}
    def said(i):  # "plant lost (not seen yet)": the supervisor's word, else "unseen"
        if i not in latest:
            return f"{names.get(i, i)} unseen"
        state, why = latest[i]
        return f"{names.get(i, i)} {states.get(state, state)}" + (f" ({why})" if why else "")

    bad = [said(i) for i in sorted(want - ok)]
    print("never ok: " + ", ".join(bad), file=sys.stderr)
    return 1


def main(argv):
    if len(argv) == 2 and argv[0] == "parse":
        print(emit_bash(load(argv[1])))
        return 0
    if len(argv) == 2 and argv[0] == "health":
        return health(argv[1])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except DeploymentError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        sys.exit(2)
