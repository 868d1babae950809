#!/usr/bin/python3
"""Receives the poses `kcgmm pipeline|track --stream udp://HOST:PORT` sends: each
datagram is one frame's pose record, exactly its line of poses.jsonl (README,
Streaming). Prints one line per frame; stdlib only.

    /usr/bin/python3 scripts/receive-poses.py [--host 127.0.0.1] [--port 9763] [--count N]
"""
import argparse
import json
import socket

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--host", default="127.0.0.1", help="address to listen on (0.0.0.0: every interface)")
parser.add_argument("--port", type=int, default=9763)
parser.add_argument("--count", type=int, default=0, help="stop after this many records (0: never)")
args = parser.parse_args()
family = socket.AF_INET6 if ":" in args.host else socket.AF_INET
with socket.socket(family, socket.SOCK_DGRAM) as s:
    s.bind((args.host, args.port))
    received = 0
    while args.count == 0 or received < args.count:
        record = json.loads(s.recv(65535))  # one datagram = one whole record
        received += 1
        joints = record["joints"]  # name -> [x, y, z] in metres
        name, xyz = next(iter(joints.items()))
        lost = record.get("quality", {}).get("lost", False)
        print(f"frame {record['frame']}: {len(joints)} joints, {name} at "
              f"({xyz[0]:.3f}, {xyz[1]:.3f}, {xyz[2]:.3f}) m{', LOST' if lost else ''}", flush=True)
