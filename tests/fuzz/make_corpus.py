#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz (corpus/<target>/). Deterministic; rerun after a change
of a message type or format:  python3 tests/fuzz/make_corpus.py <build>/lcmtypes/gen/python
(the generated Python LCM types; needs the PyPI `lcm` package that scripts/setup.sh installs)."""
import os
import random
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, sys.argv[1])
import lcm  # noqa: E402
from ropetrack import rgbd_frame_t, rope_state_t, point_cloud_t  # noqa: E402
# bot_core after ropetrack: libbot2's if installed, else ropetrack's private copies (put on the path
# by `import ropetrack`; there is no top-level bot_core in the generated tree).
from bot_core import image_t, image_metadata_t  # noqa: E402

RGB, BGR, MJPEG, GRAY16 = 859981650, 861030210, 1196444237, 909199180


def put(target, name, data):
    d = os.path.join(here, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def image(w, h, fmt, bpp, fill, meta=0):
    img = image_t()
    img.utime = 1000
    img.width, img.height = w, h
    img.row_stride = w * bpp
    img.pixelformat = fmt
    img.data = bytes((fill + i) % 256 for i in range(w * h * bpp))
    img.size = len(img.data)
    img.metadata = []
    for k in range(meta):
        m = image_metadata_t()
        m.key = "key%d" % k
        m.value = b"abc"
        m.n = len(m.value)
        img.metadata.append(m)
    img.nmetadata = len(img.metadata)
    return img


def frame(w, h, color_fmt=RGB, color=None):
    f = rgbd_frame_t()
    f.utime, f.sequence = 1000, 7
    c = f.camera
    c.utime, c.frame_name = 1000, "camera_optical"
    c.width, c.height = w, h
    c.fx = c.fy = 525.0 * w / 640
    c.cx, c.cy = (w - 1) / 2, (h - 1) / 2
    c.distortion = [0.0] * 5
    f.color = color or image(w, h, color_fmt, 3, 10)
    f.depth = image(w, h, GRAY16, 2, 3)
    return f


def body(msg):
    return msg.encode()[8:]  # without the fingerprint (the target puts it back)


# lcm_frame: first byte 0 rgbd body, 1 image_t body, 2 rope_state body, 3 point_cloud body, 4 raw.
put("lcm_frame", "rgbd_rgb_8x6", b"\x00" + body(frame(8, 6)))
put("lcm_frame", "rgbd_bgr_4x3", b"\x00" + body(frame(4, 3, BGR)))
fake_jpeg = bytes([0xFF, 0xD8, 0xFF, 0xC0, 0, 17, 8, 0, 6, 0, 8, 3, 1, 0x22, 0, 2, 0x11, 1, 3, 0x11, 1,
                   0xFF, 0xDA, 0, 2, 0xFF, 0xD9])
jpeg = image(8, 6, MJPEG, 3, 0)
jpeg.data, jpeg.size, jpeg.row_stride = fake_jpeg, len(fake_jpeg), 0
put("lcm_frame", "rgbd_mjpeg_header_8x6", b"\x00" + body(frame(8, 6, color=jpeg)))
put("lcm_frame", "image_meta", b"\x01" + body(image(3, 2, RGB, 3, 5, meta=2)))
rs = rope_state_t()
rs.utime, rs.publish_utime, rs.sequence, rs.frame_name, rs.status, rs.rope_length = 1, 2, 3, "camera_optical", 2, 0.5
rs.num_nodes = 3
rs.positions = [[0.1 * i, 0.0, 0.8] for i in range(3)]
rs.velocities = [[0.0, 0.0, 0.0] for _ in range(3)]
rs.registered_positions = [[0.1 * i, 0.0, 0.8] for i in range(3)]
rs.visible = [True, False, True]
rs.latency_ms = 3.5
put("lcm_frame", "rope_state", b"\x02" + body(rs))
pc = point_cloud_t()
pc.utime, pc.frame_name, pc.num_points = 1, "camera_optical", 4
pc.points = [[0.01 * i, 0.0, 0.8] for i in range(4)]
pc.source = [0, 1, 0, 1]
put("lcm_frame", "point_cloud", b"\x03" + body(pc))
put("lcm_frame", "raw_rgbd_2x2", b"\x04" + frame(2, 2).encode())


# lcmlog: real LCM logs written by the lcm package's EventLog.
def log(name, events, cut=0):
    path = os.path.join("/tmp", "ropetrack-corpus-%d.lcmlog" % os.getpid())
    el = lcm.EventLog(path, "w", overwrite=True)
    for t, ch, data in events:
        el.write_event(t, ch, data)
    el.close()
    data = open(path, "rb").read()
    os.remove(path)
    put("lcmlog", name, data[:len(data) - cut] if cut else data)


log("two_frames", [(1000, "ROPETRACK_FRAME", frame(4, 3).encode()), (2000, "OTHER", b"xyz"),
                   (3000, "ROPETRACK_FRAME", frame(4, 3, BGR).encode())])
log("truncated_last", [(1000, "ROPETRACK_FRAME", frame(2, 2).encode()), (2000, "ROPETRACK_FRAME", frame(2, 2).encode())], cut=9)
log("one_state", [(5, "ROPETRACK_ROPE_STATE", rs.encode())])

# tum: first byte 0 index file, 1 camera.yaml, 2 rgb.txt NUL depth.txt NUL camera.yaml.
rgb = "# colour images\n# timestamp filename\n1305031102.175304 rgb/1305031102.175304.png\n1305031102.211214 rgb/1305031102.211214.png\n"
depth = "1305031102.160407 depth/1305031102.160407.png\n1305031102.226738 depth/1305031102.226738.png\n"
camera = """image_width: 64
image_height: 48
camera_matrix:
  rows: 3
  cols: 3
  data: [52.5, 0, 31.5, 0, 52.5, 23.5, 0, 0, 1]
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0, 0, 0.01]
depth_scale: 5000
"""
put("tum", "index_rgb", b"\x00" + rgb.encode())
put("tum", "index_depth_crlf", b"\x00" + depth.replace("\n", "\r\n").encode())
put("tum", "camera_yaml", b"\x01" + camera.encode())
put("tum", "folder", b"\x02" + rgb.encode() + b"\x00" + depth.encode() + b"\x00" + camera.encode())
# 3: the first bytes of an image file (PNG signature + IHDR; JPEG SOI, APP0, SOF0).
png_ihdr = b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + struct.pack(">IIBBBBB", 64, 48, 16, 0, 0, 0, 0) + b"\0\0\0\0"
put("tum", "image_png16", b"\x03" + png_ihdr)
put("tum", "image_jpeg", b"\x03" + b"\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00"
    + b"\xff\xc0\x00\x11\x08\x00\x30\x00\x40\x03\x01\x22\x00\x02\x11\x01\x03\x11\x01")

# gripper_file
put("gripper_file", "two_grippers", "# timestamp id closed x y z [qx qy qz qw]\n1000.000000 0 0 0.1 0.2 1.0\n"
    "1000.000000 1 1 -0.1 0.2 1.1 0 0 0.7071068 0.7071068\n1000.033333 0 1 0.1 0.2 1.0\n")
put("gripper_file", "crlf_comments", "# c\r\n\r\n2.5 3 1 0 0 0.9\r\n2.6 3 0 0 0 0.95 0 0 0 1\r\n")
put("gripper_file", "bad_closed", "1 0 2 0 0 1\n")

# text_track
put("text_track", "two_nodes", "# ropetrack track\n1.000000 0 0 0.8 0.1 0 0.8\n1.033333 0.01 0 0.8 0.11 0 0.8\n")
put("text_track", "crlf_comments", "# c\r\n\r\n2.5 -0.2 0.1 1.2\r\n2.6 -0.2 0.1 1.25\r\n")

# point_file
put("point_file", "xyz", "# x y z\n0 0 0.8\n0.1,0.0,0.8\n0.2\t0.01\t0.79\nnan 0 1\n")
put("point_file", "ply", "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty float x\n"
    "property float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
    "end_header\n0 0 0.8 255\n0.1 0 0.8 0\n0.2 0 0.8 0\n3 0 1 2\n")
put("point_file", "pcd", "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
    "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
    "0 0 0.8 0\n0.1 0 0.8 0\n0.2 0.01 0.8 0\n")

# config: first byte 0 --set lines, 1..3 YAML.
put("config", "overrides", b"\x00" + b"tracking.num_nodes=40\nregistration.spr.beta=0.08\ndaemon.source=tum:/data\n")
defaults = open(os.path.join(here, "..", "..", "etc", "ropetrack.yaml"), "rb").read()
put("config", "etc_ropetrack_yaml", b"\x01" + defaults)
put("config", "small", b"\x01" + b"daemon:\n  source: \"synthetic:straight\"\n  realtime: true\ntracking:\n"
    b"  num_nodes: 40\n  gate_distance: 0.1\nperception:\n  background:\n    frames: 5\n")
put("config", "empty_sections", b"\x02" + b"perception:\nregistration: ~\n")

# tracker: fixed pseudo-random byte strings (the target derives everything from them).
rnd = random.Random(1)
for i, n in enumerate([64, 256, 1024, 3000]):
    put("tracker", "random_%d" % i, bytes(rnd.randrange(256) for _ in range(n)))
# all zero: one background frame then rope frames of 64 x 48 (zero bytes are the ordinary choices)
put("tracker", "zeros", bytes(64))
put("tracker", "three_backgrounds_slope", bytes([2, 1, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0]) + bytes(15) +
    bytes([0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0]) * 5)
