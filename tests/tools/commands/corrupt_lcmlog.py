#!/usr/bin/env python3
"""Copies an LCM log with one event's data length set to 0x7fffffff (a corrupt event that claims
2 GB, as issue 23 found): corrupt_lcmlog.py IN OUT [EVENT_INDEX, default 5]."""
import struct
import sys

data = bytearray(open(sys.argv[1], "rb").read())
target = int(sys.argv[3]) if len(sys.argv) > 3 else 5
pos = 0
for index in range(target + 1):
    magic, _, _, channel_length, data_length = struct.unpack(">IqqII", data[pos:pos + 28])
    if magic != 0xEDA1DA01:
        sys.exit("corrupt_lcmlog.py: %s: no event %d" % (sys.argv[1], target))
    if index == target:
        data[pos + 24:pos + 28] = struct.pack(">I", 0x7FFFFFFF)
        break
    pos += 28 + channel_length + data_length
open(sys.argv[2], "wb").write(data)
