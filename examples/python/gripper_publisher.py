#!/usr/bin/env python3
"""Publishes the robot's gripper states to ropetrackd (PREFIX_GRIPPERS, ropetrack.gripper_state_t).

A robot's controller would publish its grippers' tool centre points and open/closed state at its
own rate; this example publishes either one fixed gripper state, or replays a grippers.txt of a
TUM-layout folder (`timestamp id closed x y z [qx qy qz qw]`, camera optical frame) in real time.
The daemon uses them with `daemon.grippers: true` (docs/design.md, "Grippers"). Times are the
host clock (µs since the epoch), the clock ropetrackd stamps live frames with.

  python3 gripper_publisher.py --gripper 0 1 0.10 0.05 0.90 --rate 30 --count 90
  python3 gripper_publisher.py --replay DIR/grippers.txt --url 'udpm://239.255.76.67:7667?ttl=0'
  python3 gripper_publisher.py --gripper 0 0 0.1 0 0.9 --frame base_link   # with daemon.robot_frame

Needs the LCM Python bindings and the generated types, as rope_state_client.py does.
"""
import argparse
import sys
import time

try:
    import lcm
except ImportError:
    sys.exit("gripper_publisher: the LCM Python bindings are missing (run it with build/venv/bin/python3, "
             "which scripts/setup.sh makes)")
try:
    from ropetrack import gripper_state_t
except ImportError:
    sys.exit("gripper_publisher: the generated ropetrack LCM types are missing "
             "(cmake --install, or PYTHONPATH=<build>/lcmtypes/gen/python)")


def message(utime, frame, grippers):
    """grippers: list of (id, closed, (x, y, z), (qx, qy, qz, qw))."""
    msg = gripper_state_t()
    msg.utime = utime
    msg.frame_name = frame
    msg.num_grippers = len(grippers)
    msg.id = [g[0] for g in grippers]
    msg.closed = [bool(g[1]) for g in grippers]
    msg.position = [list(g[2]) for g in grippers]
    msg.orientation = [list(g[3]) for g in grippers]
    return msg


def read_grippers_txt(path):
    """[(seconds, [(id, closed, position, orientation), ...]), ...] in time order."""
    by_time = {}
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            v = line.split()
            if len(v) not in (6, 10):
                sys.exit(f"gripper_publisher: {path}:{number}: expected 6 or 10 fields, got {len(v)}")
            try:
                t, gid, closed = float(v[0]), int(v[1]), int(v[2])
                pos = tuple(float(x) for x in v[3:6])
                quat = tuple(float(x) for x in v[6:10]) if len(v) == 10 else (0.0, 0.0, 0.0, 1.0)
            except ValueError as e:
                sys.exit(f"gripper_publisher: {path}:{number}: {e}")
            by_time.setdefault(t, []).append((gid, closed, pos, quat))
    return sorted(by_time.items())


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--url", default=None, help="LCM URL (default: $LCM_DEFAULT_URL or LCM's default)")
    p.add_argument("--prefix", default="ROPETRACK", help="the daemon's channel prefix (channel PREFIX_GRIPPERS)")
    p.add_argument("--frame", default="camera_optical", help="frame_name of the poses (camera_optical or daemon.robot_frame)")
    p.add_argument("--gripper", nargs=5, metavar=("ID", "CLOSED", "X", "Y", "Z"),
                   help="one gripper: id, closed (0 or 1), tool centre point in metres")
    p.add_argument("--replay", metavar="GRIPPERS_TXT", help="replay a grippers.txt in real time from now")
    p.add_argument("--rate", type=float, default=30.0, help="--gripper: messages per second")
    p.add_argument("--count", type=int, default=0, help="--gripper: messages to send (0: until interrupted)")
    args = p.parse_args()
    if (args.gripper is None) == (args.replay is None):
        p.error("give --gripper or --replay")
    if not args.rate > 0:
        p.error("--rate must be positive")
    try:
        bus = lcm.LCM(args.url) if args.url else lcm.LCM()
    except Exception as e:  # lcm raises RuntimeError (or IOError) for a URL it cannot open
        sys.exit(f"gripper_publisher: LCM URL {args.url!r}: {e}")
    channel = args.prefix + "_GRIPPERS"
    sent = 0
    try:
        if args.gripper:
            try:
                gid, closed = int(args.gripper[0]), int(args.gripper[1])
                pos = tuple(float(x) for x in args.gripper[2:5])
            except ValueError as e:
                p.error(f"--gripper: {e}")
            if closed not in (0, 1):
                p.error("--gripper: CLOSED must be 0 or 1")
            while args.count == 0 or sent < args.count:
                bus.publish(channel, message(int(time.time() * 1e6), args.frame,
                                             [(gid, closed, pos, (0.0, 0.0, 0.0, 1.0))]).encode())
                sent += 1
                time.sleep(1.0 / args.rate)  # the robot's publishing period
        else:
            samples = read_grippers_txt(args.replay)
            start_wall, start_file = time.time(), samples[0][0] if samples else 0.0
            for t, grippers in samples:
                delay = (t - start_file) - (time.time() - start_wall)
                if delay > 0:
                    time.sleep(delay)  # real time, as the robot moved
                bus.publish(channel, message(int(time.time() * 1e6), args.frame, grippers).encode())
                sent += 1
    except KeyboardInterrupt:
        pass
    print(f"gripper_publisher: {sent} messages on {channel}", file=sys.stderr)


if __name__ == "__main__":
    main()
