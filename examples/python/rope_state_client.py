#!/usr/bin/env python3
"""A minimal ropetrack client: subscribes to PREFIX_ROPE_STATE and prints the rope's nodes
(or plots them live with --plot).

Needs the LCM Python bindings and the generated types. Debian has no package of the bindings and
its python3 refuses a system-wide `pip install` (PEP 668), so scripts/setup.sh puts PyPI's lcm in
a private venv, build/venv, that also sees Debian's own packages (python3-matplotlib for --plot).
The types are installed into /usr/lib/python3/dist-packages by `cmake --install`; from a build
tree: PYTHONPATH=build/release/lcmtypes/gen/python build/venv/bin/python3 rope_state_client.py

  python3 rope_state_client.py                               # the bus in $LCM_DEFAULT_URL or LCM's default
  python3 rope_state_client.py --url 'udpm://239.255.76.67:7667?ttl=0' --prefix ROPETRACK
  python3 rope_state_client.py --url 'file:///tmp/session.lcmlog?mode=r' --count 10
"""
import argparse
import struct
import sys

try:
    import lcm
except ImportError:
    sys.exit("rope_state_client: the LCM Python bindings are missing: run it with build/venv/bin/python3, "
             "which scripts/setup.sh makes (Debian has no python3-lcm, and its pip refuses system-wide installs)")
try:
    from ropetrack import rope_state_t
except ImportError:
    sys.exit("rope_state_client: the generated ropetrack LCM types are missing "
             "(cmake --install, or PYTHONPATH=<build>/lcmtypes/gen/python)")

STATUS_NAMES = {
    rope_state_t.STATUS_CAPTURING_BACKGROUND: "CAPTURING_BACKGROUND",
    rope_state_t.STATUS_INITIALIZING: "INITIALIZING",
    rope_state_t.STATUS_TRACKING: "TRACKING",
    rope_state_t.STATUS_OCCLUDED: "OCCLUDED",
    rope_state_t.STATUS_LOST: "LOST",
}


def describe(msg, all_nodes):
    status = STATUS_NAMES.get(msg.status, str(msg.status))
    head = (f"t={msg.utime / 1e6:.3f} s seq={msg.sequence} {status} nodes={msg.num_nodes} "
            f"length={msg.rope_length:.3f} m latency={msg.latency_ms:.1f} ms")
    if msg.num_nodes == 0:
        return head
    visible = sum(1 for v in msg.visible if v)
    lines = [head + f" visible={visible}/{msg.num_nodes}"]
    indices = range(msg.num_nodes) if all_nodes else sorted({0, msg.num_nodes // 2, msg.num_nodes - 1})
    for i in indices:
        x, y, z = msg.positions[i]
        lines.append(f"  node {i:3d}: x={x:+.4f} y={y:+.4f} z={z:+.4f} m")
    return "\n".join(lines)


class Plot:
    """Top-down view of the rope in the camera frame (x right, z forward), redrawn per message."""

    def __init__(self):
        try:
            import matplotlib.pyplot as plt  # only with --plot
        except ImportError:
            sys.exit("rope_state_client: --plot needs matplotlib: sudo apt install python3-matplotlib "
                     "(build/venv sees Debian's packages), or leave out --plot")
        self.plt = plt
        plt.ion()
        self.fig, self.ax = plt.subplots()
        (self.line,) = self.ax.plot([], [], "o-", markersize=3)
        self.ax.set_xlabel("x (m, camera right)")
        self.ax.set_ylabel("z (m, camera forward)")
        self.ax.set_aspect("equal")

    def update(self, msg):
        xs = [p[0] for p in msg.positions]
        zs = [p[2] for p in msg.positions]
        self.line.set_data(xs, zs)
        if xs:
            self.ax.set_xlim(min(xs) - 0.1, max(xs) + 0.1)
            self.ax.set_ylim(min(zs) - 0.1, max(zs) + 0.1)
        self.ax.set_title(STATUS_NAMES.get(msg.status, "?"))
        self.plt.pause(0.001)


LOG_MAGIC = 0xEDA1DA01
LOG_HEADER = struct.Struct(">IqqII")  # magic, event number, timestamp (us), channel length, data length


def log_events(path, problems):
    """(channel, data) of each event of an LCM log, read with its lengths checked against the file:
    a corrupt event (a length field past the end, as issue 23 found: one claiming 2 GB crashed
    liblcm's own reader) is skipped to the next event's magic and counted in `problems`."""
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    while pos + LOG_HEADER.size <= len(data):
        magic, _, _, channel_length, data_length = LOG_HEADER.unpack_from(data, pos)
        end = pos + LOG_HEADER.size + channel_length + data_length
        if magic != LOG_MAGIC or not 0 < channel_length < 1000 or data_length > len(data) or end > len(data):
            problems.append("byte %d: %s" % (pos, "no event header" if magic != LOG_MAGIC else
                                            "event of %d bytes, %d left" % (channel_length + data_length,
                                                                            len(data) - pos - LOG_HEADER.size)))
            next_event = data.find(LOG_MAGIC.to_bytes(4, "big"), pos + 1)
            if next_event < 0:
                return
            pos = next_event
            continue
        channel = data[pos + LOG_HEADER.size:pos + LOG_HEADER.size + channel_length].decode("utf-8", "replace")
        yield channel, data[end - data_length:end]
        pos = end
    if pos < len(data):
        problems.append("byte %d: %d bytes at the end without a whole event" % (pos, len(data) - pos))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", default="", help="LCM URL (default: $LCM_DEFAULT_URL or LCM's default)")
    parser.add_argument("--prefix", default="ROPETRACK", help="channel prefix of the daemon (default ROPETRACK)")
    parser.add_argument("--count", type=int, default=0, help="exit after this many messages (0: run until Ctrl-C)")
    parser.add_argument("--all-nodes", action="store_true", help="print every node, not only the ends and the middle")
    parser.add_argument("--plot", action="store_true", help="plot the nodes live (needs matplotlib)")
    args = parser.parse_args()

    log_path = None
    if args.url.startswith("file://"):
        # A log is read here, not by liblcm's file provider (see log_events), as fast as it is read.
        log_path = args.url[len("file://"):].split("?", 1)[0]
    else:
        try:
            lc = lcm.LCM(args.url) if args.url else lcm.LCM()
        except (RuntimeError, ValueError) as e:
            sys.exit("rope_state_client: --url %r: LCM cannot open it (%s); e.g. "
                     "'udpm://239.255.76.67:7667?ttl=0' or 'file:///path/session.lcmlog?mode=r'" % (args.url, e))
    plot = Plot() if args.plot else None
    received = 0
    malformed = 0

    def on_rope_state(channel, data):
        # Anyone on the multicast group can send on this channel: a message that does not decode
        # (wrong type, truncated, inconsistent counts) is skipped and counted, never fatal.
        nonlocal received, malformed
        try:
            msg = rope_state_t.decode(data)
            text = describe(msg, args.all_nodes)
        except Exception as e:  # noqa: BLE001 - any decoding fault of outside input
            malformed += 1
            print("skipped a malformed message on %s (%d so far): %s" % (channel, malformed, e),
                  file=sys.stderr, flush=True)
            return
        received += 1
        print(text, flush=True)
        if plot:
            plot.update(msg)

    if log_path is not None:
        problems = []
        try:
            for channel, data in log_events(log_path, problems):
                if channel == args.prefix + "_ROPE_STATE":
                    on_rope_state(channel, data)
                if args.count and received >= args.count:
                    break
        except OSError as e:
            sys.exit("rope_state_client: --url %s: %s" % (args.url, e.strerror or e))
        except KeyboardInterrupt:
            pass
        for problem in problems[:5]:
            print("skipped a corrupt region of %s: %s" % (log_path, problem), file=sys.stderr)
        if len(problems) > 5:
            print("... and %d more corrupt regions" % (len(problems) - 5), file=sys.stderr)
        return 0 if received > 0 or args.count == 0 else 1

    lc.subscribe(args.prefix + "_ROPE_STATE", on_rope_state)
    try:
        while args.count == 0 or received < args.count:
            lc.handle_timeout(1000)
    except KeyboardInterrupt:
        pass
    return 0 if received > 0 or args.count == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
