#!/usr/bin/env python3
"""Bounded fuzzer of the RTPS ports of one DDS domain, on loopback only.

  tools/campaign/rtps_fuzz.py --domain N [--count 3000] [--seconds 3] [--capture 1] [--seed 1]
                              [--ports all|discovery|user] [--spare-ports P,Q,...]

1. Captures the project's own RTPS traffic on `lo` for --capture seconds (a raw packet socket:
   needs root; without it only random datagrams are sent): UDP datagrams to 127.0.0.1 whose
   payload starts with "RTPS", with their destination ports.
2. Sends --count datagrams, spread over --seconds, to 127.0.0.1 only: mutations of the captured
   ones (bits flipped, cut short, a submessage's id or length replaced, bytes inserted or
   repeated) and random ones (an RTPS header and random submessages, or random bytes), each to a
   captured destination port or to one of the domain's well-known ports (discovery 7400 + 250 N,
   7400 + 250 N + 1, and the unicast discovery and user ports of participant indices 0-40),
   except the --spare-ports (an observer's own, whose view of the run must stay its own).

Prints one line: what was captured and sent. Exit 0 when the datagrams were sent, 2 on usage.
"""

import argparse
import random
import socket
import struct
import sys
import time

PROG = "rtps_fuzz.py"
ETH_P_ALL = 0x0003
LOOPBACK = "127.0.0.1"


def well_known_ports(domain):
    pb, dg = 7400, 250
    ports = {pb + dg * domain, pb + dg * domain + 1}  # discovery and user multicast ports
    for p in range(41):
        ports.add(pb + dg * domain + 10 + 2 * p)  # discovery unicast of participant index p
        ports.add(pb + dg * domain + 11 + 2 * p)  # user unicast
    return sorted(x for x in ports if x < 65536)


def port_kind(port, domain):
    """'discovery' or 'user' for the domain's well-known ports, 'other' for the rest."""
    off = port - (7400 + 250 * domain)
    if off == 0 or (10 <= off <= 90 and off % 2 == 0):
        return "discovery"
    if off == 1 or (11 <= off <= 91 and off % 2 == 1):
        return "user"
    return "other"


def capture(seconds, domain):
    """RTPS datagrams seen on lo: [(destination port, payload)]; [] without a raw socket."""
    try:
        s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
        s.bind(("lo", 0))
    except (PermissionError, OSError) as e:
        print(f"{PROG}: no capture ({e.strerror or e}): random datagrams only", file=sys.stderr)
        return []
    s.settimeout(0.05)
    out, seen = [], set()
    lo, hi = 7400 + 250 * domain, 7400 + 250 * domain + 250
    end = time.monotonic() + seconds
    while time.monotonic() < end and len(out) < 2000:
        try:
            frame = s.recv(65535)
        except socket.timeout:
            continue
        if len(frame) < 14 + 20 + 8 or frame[12:14] != b"\x08\x00":
            continue
        ip = frame[14:]
        ihl = (ip[0] & 0x0F) * 4
        if ip[9] != 17 or socket.inet_ntoa(ip[16:20]) != LOOPBACK:
            continue
        udp = ip[ihl:]
        dport = struct.unpack("!H", udp[2:4])[0]
        payload = udp[8:]
        if not payload.startswith(b"RTPS") or not lo <= dport < hi:
            continue
        key = (dport, payload[:64])
        if key not in seen:  # one of each kind is enough
            seen.add(key)
            out.append((dport, payload))
    s.close()
    return out


def mutate(rng, data):
    b = bytearray(data)
    kind = rng.randrange(6)
    if kind == 0:  # bits flipped
        for _ in range(rng.randint(1, 8)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
    elif kind == 1:  # cut short
        b = b[: rng.randrange(len(b))]
    elif kind == 2 and len(b) > 24:  # the first submessage's id replaced
        b[20] = rng.randrange(256)
    elif kind == 3 and len(b) > 24:  # a submessage length (octetsToNextHeader) replaced
        i = 22 if rng.random() < 0.5 else rng.randrange(20, len(b) - 1)
        b[i:i + 2] = struct.pack("<H", rng.choice([0, 1, 3, 0xFFFF, rng.randrange(65536)]))
    elif kind == 4:  # bytes inserted
        i = rng.randrange(len(b) + 1)
        b[i:i] = rng.randbytes(rng.randint(1, 64))
    else:  # a part repeated
        i = rng.randrange(len(b))
        b += b[i:i + rng.randint(1, 256)]
    return bytes(b)


def random_datagram(rng):
    if rng.random() < 0.5:
        return rng.randbytes(rng.randint(0, 1400))
    head = b"RTPS" + bytes([2, rng.randrange(5), 1, rng.randrange(256)]) + rng.randbytes(12)
    body = b""
    for _ in range(rng.randint(1, 6)):
        sub = rng.randbytes(rng.randint(0, 200))
        body += bytes([rng.randrange(256), rng.randrange(256)]) + struct.pack(
            "<H", rng.choice([len(sub), rng.randrange(65536)])) + sub
    return head + body


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    p.add_argument("--domain", type=int, required=True)
    p.add_argument("--count", type=int, default=3000, help="datagrams to send (1..100000)")
    p.add_argument("--seconds", type=float, default=3.0, help="spread over this long (0.1..60)")
    p.add_argument("--capture", type=float, default=1.0, help="seconds of capture first (0..10)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--ports", choices=("all", "discovery", "user"), default="all",
                   help="send to these of the domain's ports only (discovery: the well-known "
                        "discovery ports; user: the well-known user-data ports)")
    p.add_argument("--spare-ports", default="",
                   help="comma-separated UDP ports to send nothing to (an observer's own)")
    try:
        a = p.parse_args(argv)
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    bad = ((not 0 <= a.domain <= 232, f"--domain: 0..232, got {a.domain}"),
           (not 1 <= a.count <= 100000, f"--count: 1..100000, got {a.count}"),
           (not 0.1 <= a.seconds <= 60, f"--seconds: 0.1..60, got {a.seconds}"),
           (not 0 <= a.capture <= 10, f"--capture: 0..10, got {a.capture}"))
    for is_bad, why in bad:
        if is_bad:
            print(f"{PROG}: error: {why}", file=sys.stderr)
            return 2
    try:
        spared = {int(x) for x in a.spare_ports.split(",") if x.strip()}
    except ValueError:
        print(f"{PROG}: error: --spare-ports: comma-separated port numbers, got "
              f"'{a.spare_ports}'", file=sys.stderr)
        return 2
    rng = random.Random(a.seed)
    captured = capture(a.capture, a.domain) if a.capture > 0 else []
    captured = [(port, payload) for port, payload in captured if port not in spared]
    if a.ports != "all":
        captured = [(q, d) for q, d in captured if port_kind(q, a.domain) == a.ports]
    ports = [q for q in well_known_ports(a.domain) + sorted({port for port, _ in captured})
             if q not in spared and (a.ports == "all" or port_kind(q, a.domain) == a.ports)]
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sent = mutated_sent = errors = 0
    start = time.monotonic()
    for i in range(a.count):
        if captured and rng.random() < 0.7:
            port, payload = rng.choice(captured)
            data, is_mutation = mutate(rng, payload), 1
            if rng.random() < 0.3:
                port = rng.choice(ports)
        else:
            data, port, is_mutation = random_datagram(rng), rng.choice(ports), 0
        try:
            out.sendto(data, (LOOPBACK, port))
            sent += 1
            mutated_sent += is_mutation
        except OSError:
            errors += 1  # e.g. a datagram too long after a repetition
        due = start + a.seconds * (i + 1) / a.count
        pause = due - time.monotonic()
        if pause > 0:
            time.sleep(pause)
    print(f"{PROG}: captured {len(captured)} RTPS datagrams to {len({q for q, _ in captured})} "
          f"ports; sent {sent} datagrams ({mutated_sent} mutated, {sent - mutated_sent} random) to "
          f"{len(ports)} ports of domain {a.domain} on {LOOPBACK} in "
          f"{time.monotonic() - start:.2f} s; {errors} not sent"
          + (f"; {len(spared)} ports spared" if spared else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
