#!/usr/bin/env bash
# ropetrack-spy (the build-tree copy): its class path (the bot_core jar chosen: ours without
# libbot2's, libbot2's when it is there, $CLASSPATH before that choice), then lcm.spy.Spy itself
# started through it on Java 17 under Xvfb, reading an LCM log of rope states and clouds from a
# file:// URL (no network): it must start (Debian's lcm-spy script does not: -Xincgc), find
# ropetrack's two plugins, and decode the log without errors.
# usage: check_spy_wrapper.sh WRAPPER HARNESS_CLASSPATH SCRATCH_DIR
set -uo pipefail
wrapper=$1 harness_cp=$2 scratch=$3
failures=0
ok() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
rm -rf "$scratch" && mkdir -p "$scratch"

libbot2=""
for jar in /usr/share/java/lcmtypes_bot2-core.jar /usr/local/share/java/lcmtypes_bot2-core.jar; do
  [ -r "$jar" ] && libbot2=$jar && break
done
cp=$(env -u CLASSPATH -u ROPETRACK_BOT_CORE_JAR "$wrapper" --print-classpath)
echo "class path: $cp"
if [ -z "$libbot2" ]; then
  case "$cp" in *ropetrack_lcmtypes.jar:*ropetrack_bot_core_compat.jar) ok "no libbot2 here: ours, bot_core compat jar last" ;;
    *) fail "without libbot2 the class path should end with ropetrack_bot_core_compat.jar: $cp" ;; esac
else
  case "$cp" in *"$libbot2"*compat*|*compat*"$libbot2"*) fail "both bot_core jars: $cp" ;;
    *"$libbot2") ok "libbot2's $libbot2 is used" ;; *) fail "libbot2's jar is not used: $cp" ;; esac
fi
: > "$scratch/lcmtypes_bot2-core.jar"
cp=$(env -u CLASSPATH ROPETRACK_BOT_CORE_JAR="$scratch/lcmtypes_bot2-core.jar" "$wrapper" --print-classpath)
case "$cp" in *compat*) fail "with libbot2's jar the compat jar must stay off the class path: $cp" ;;
  *":$scratch/lcmtypes_bot2-core.jar") ok "with libbot2's jar (ROPETRACK_BOT_CORE_JAR) it is used instead of ours" ;;
  *) fail "ROPETRACK_BOT_CORE_JAR not used: $cp" ;; esac
if ROPETRACK_BOT_CORE_JAR=/nonexistent/x.jar "$wrapper" --print-classpath > /dev/null 2> "$scratch/err"; then
  fail "a missing ROPETRACK_BOT_CORE_JAR is accepted"
else
  grep -q "ROPETRACK_BOT_CORE_JAR=/nonexistent/x.jar is not a readable file" "$scratch/err" && ok "a missing ROPETRACK_BOT_CORE_JAR is refused by name" || fail "unclear error: $(cat "$scratch/err")"
fi
cp=$(env -u ROPETRACK_BOT_CORE_JAR CLASSPATH=/opt/other/types.jar "$wrapper" --print-classpath)
case "$cp" in *ropetrack_lcmtypes.jar:/opt/other/types.jar:*) ok "\$CLASSPATH goes before the bot_core choice" ;;
  *) fail "\$CLASSPATH misplaced: $cp" ;; esac

java -cp "$harness_cp" SpyPluginTest --write-log "$scratch/session.lcmlog" || fail "writing the test log"
# Spy never exits by itself: start it inside the X session, wait for its plugin count, give it a
# moment to decode the log, stop it.
timeout 120 xvfb-run -a -s "-screen 0 1280x1024x24" bash -c '
  env -u CLASSPATH -u ROPETRACK_BOT_CORE_JAR "$1" --lcm-url="file://$2/session.lcmlog?mode=r" > "$2/spy.out" 2> "$2/spy.err" &
  pid=$!
  for _ in $(seq 1 300); do
    grep -q "Found [0-9]* plugins" "$2/spy.out" && break
    kill -0 $pid 2>/dev/null || break
    sleep 0.2
  done
  sleep 3
  kill $pid 2>/dev/null
  wait $pid 2>/dev/null
  exit 0' _ "$wrapper" "$scratch"
echo "--- lcm-spy stdout"; cat "$scratch/spy.out"; echo "--- lcm-spy stderr"; cat "$scratch/spy.err"; echo "---"
found=$(sed -n 's/.*Found \([0-9]*\) plugins.*/\1/p' "$scratch/spy.out" | head -n 1)
if [ -n "$found" ] && [ "$found" -ge 2 ]; then ok "lcm.spy.Spy starts on $(java -version 2>&1 | head -n 1) and finds $found plugins"; else fail "lcm.spy.Spy did not report our plugins"; fi
# LCM's Java LogFileProvider prints an EOFException trace when it reaches the end of the log: that one
# says Spy read the whole log; anything else is an error.
if grep -q "^java.io.EOFException" "$scratch/spy.err" && grep -q "LogFileProvider" "$scratch/spy.err"; then
  ok "lcm-spy read the log to its end"
else
  fail "lcm-spy did not reach the end of the log"
fi
if grep -v -E "^java.io.EOFException: EOF$|^[[:space:]]+at (lcm|java)\." "$scratch/spy.err" "$scratch/spy.out" | grep -Eq "Exception|Error|Unrecognized"; then
  fail "lcm-spy reported errors"
else
  ok "no other errors from lcm-spy"
fi
[ "$failures" -eq 0 ] && echo "all checks passed" || echo "$failures checks failed"
exit $((failures > 0))
