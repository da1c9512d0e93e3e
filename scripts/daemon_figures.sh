#!/usr/bin/env bash
# The daemon's figures of issue 7: ropetrackd (Release) tracking the virtual Kinect (scene
# slow_motion, looping, 30 Hz) into a file:// LCM log for SECONDS (default 600), with
#   - CPU (user + sys over wall) and max RSS from /usr/bin/time, VmRSS every 30 s,
#   - the per-thread CPU split over the middle of the run (the daemon names its threads),
#   - latency and drops from the daemon's exit line.
# Run it on a quiet machine; nothing leaves the host (file:// provider).
# Usage: scripts/daemon_figures.sh [SECONDS]   (after scripts/test.sh or a Release build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}
[ "$seconds" -ge 60 ] || { echo "daemon_figures.sh: SECONDS must be at least 60" >&2; exit 2; }
build=$root/build/release
daemon=$build/tools/ropetrackd
[ -x "$daemon" ] || { echo "daemon_figures.sh: $daemon missing (build the release preset first)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/ropetrack-figures.XXXXXX")
trap 'rm -rf "$work"' EXIT
: > "$work/empty.yaml"
export LD_LIBRARY_PATH=$build/openni2_private ROPETRACK_VKINECT_SCENE=slow_motion
/usr/bin/time -f "cpu_user_s=%U cpu_sys_s=%S wall_s=%e max_rss_kb=%M" -o "$work/time" \
  timeout -s TERM "$seconds" "$daemon" -c "$work/empty.yaml" --source openni \
  --lcm-url "file://$work/out.lcmlog?mode=w" 2> "$work/daemon.err" &
runner=$!
pid=""
for _ in $(seq 100); do
  pid=$(pgrep -n -f "$daemon -c $work/empty.yaml" || true)
  [ -n "$pid" ] && break
  sleep 0.1
done
[ -n "$pid" ] || { echo "daemon_figures.sh: the daemon did not start:" >&2; cat "$work/daemon.err" >&2; exit 1; }
snapshot() { for t in /proc/"$pid"/task/*; do printf '%s %s %s\n' "$(basename "$t")" "$(cat "$t/comm")" "$(awk '{print $14 + $15}' "$t/stat")"; done 2>/dev/null | sort; }
rss_max=0
window=$(( seconds / 2 ))
elapsed=0
t1=""
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/ {print $2}' /proc/"$pid"/status 2>/dev/null || echo 0)
  [ "${rss:-0}" -gt "$rss_max" ] && rss_max=$rss
  if [ "$elapsed" -eq $(( seconds / 4 )) ]; then snapshot > "$work/t1"; t1=$elapsed; fi
  if [ -n "$t1" ] && [ "$elapsed" -eq $(( seconds / 4 + window )) ]; then snapshot > "$work/t2"; fi
  sleep 1
  elapsed=$(( elapsed + 1 ))
done
wait "$runner" || true
hz=$(getconf CLK_TCK)
echo "== $seconds s, virtual Kinect slow_motion at 30 Hz"
grep cpu_user_s "$work/time" | awk -F'[= ]' '{printf "CPU %.1f %% of one core (user %s s + sys %s s over %s s), max RSS %.1f MB\n", 100 * ($2 + $4) / $6, $2, $4, $6, $8 / 1000}'
echo "VmRSS max while running: $(( rss_max / 1000 )) MB"
if [ -s "$work/t2" ]; then
  echo "per thread, over $window s from $(( seconds / 4 )) s:"
  join "$work/t1" "$work/t2" | awk -v d="$window" -v hz="$hz" '{c[$2] += 100 * ($5 - $3) / hz / d; tot += 100 * ($5 - $3) / hz / d}
    END {for (n in c) printf "  %-16s %5.1f %%\n", n, c[n]; printf "  %-16s %5.1f %%\n", "total", tot}' | sort -k2 -n -r
fi
grep "stopped:" "$work/daemon.err" | sed 's/.*stopped: /exit line: /'
