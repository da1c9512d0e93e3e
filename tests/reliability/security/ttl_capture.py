#!/usr/bin/env python3
"""Counts the IPv4 UDP datagrams on the loopback of a private network namespace by (group, port, TTL).

Usage: ttl_capture.py OUT READY_FILE WANTED TIMEOUT_S

Binds an AF_PACKET socket to lo, touches READY_FILE, sends one control datagram with
IP_MULTICAST_TTL=1 to 239.255.76.67:7668 (so the output proves TTLs are read off the wire), then
counts until WANTED datagrams to port 7667 were seen or TIMEOUT_S passed, and writes one line
"GROUP PORT TTL COUNT" per kind to OUT (atomically, by rename). Run only inside `unshare -n`.
"""
import os
import socket
import struct
import sys
import time

out_path, ready_path, wanted, timeout_s = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
ETH_P_IP = 0x0800
capture = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_IP))
capture.bind(("lo", 0))
capture.settimeout(0.2)
open(ready_path, "w").close()

control = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
control.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
control.sendto(b"ttl-control", ("239.255.76.67", 7668))
control.close()

counts = {}
lcm_seen = 0
deadline = time.monotonic() + timeout_s
while lcm_seen < wanted and time.monotonic() < deadline:
    try:
        frame = capture.recv(65535)
    except socket.timeout:
        continue
    ip = frame[14:]  # loopback frames carry a (zero) Ethernet header
    if len(ip) < 28 or ip[0] >> 4 != 4 or ip[9] != socket.IPPROTO_UDP:
        continue
    header_len = (ip[0] & 0x0F) * 4
    key = (socket.inet_ntoa(ip[16:20]), struct.unpack("!H", ip[header_len + 2:header_len + 4])[0], ip[8])
    counts[key] = counts.get(key, 0) + 1
    if key[1] == 7667:
        lcm_seen += 1

with open(out_path + ".tmp", "w") as f:
    for (group, port, ttl), n in sorted(counts.items()):
        f.write(f"{group} {port} {ttl} {n}\n")
os.replace(out_path + ".tmp", out_path)
