#!/usr/bin/env python3
"""The generated man pages and bash completion against the tools' own --help.

usage: check_docs.py --ropetrack EXE --ropetrackd EXE --man-dir DIR --completion FILE

- ropetrack.1 has a section for every subcommand `ropetrack --help` lists, with every flag of its
  `--help`; ropetrackd.8 every flag of `ropetrackd --help`; both render with groff without warnings.
- the completion, sourced in bash: `ropetrack pl<TAB>` gives exactly `play`, `ropetrack <TAB>`
  every subcommand, `ropetrack CMD --<TAB>` every flag of CMD, `ropetrack play --so<TAB>` `--source`.
Exit 1 with FAIL lines.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

FAILURES = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        FAILURES.append(what)


def help_of(exe, *args):
    p = subprocess.run([exe, *args, "--help"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"FAIL: {exe} {' '.join(args)} --help exited {p.returncode}: {p.stderr}")
    return p.stdout


def section(text, name):
    """The first words of the entries of a CLI11 help section ("Subcommands", "Options")."""
    out, inside = [], False
    for line in text.split("\n"):
        if re.match(r"^[A-Z][A-Za-z ]*:$", line):
            inside = line == name + ":"
            continue
        if inside and re.match(r"^  \S", line):
            out.append(line.split()[0])
    return out


def flags(text):
    return sorted({f for entry in section(text, "Options") for f in entry.split("=")[0].split(",") if f.startswith("-")})


def roff_flag(flag):
    return flag.replace("-", "\\-")


def groff_warnings(path):
    if not shutil.which("groff"):
        return None
    p = subprocess.run(["groff", "-man", "-Tutf8", "-ww", "-z", path], capture_output=True, text=True)
    return p.stderr.strip()


def complete(completion, words, cword):
    """COMPREPLY of _ropetrack for COMP_WORDS=words, COMP_CWORD=cword, one per line."""
    quoted = " ".join("'" + w.replace("'", "'\\''") + "'" for w in words)
    script = (f"source '{completion}'\n"
              f"COMP_WORDS=({quoted}); COMP_CWORD={cword}; COMP_LINE=\"${{COMP_WORDS[*]}}\"; COMP_POINT=${{#COMP_LINE}}\n"
              "_ropetrack ropetrack \"${COMP_WORDS[COMP_CWORD]}\" \"${COMP_WORDS[COMP_CWORD-1]}\"\n"
              "printf '%s\\n' \"${COMPREPLY[@]}\"\n"
              "complete -p ropetrack >&2\n")
    p = subprocess.run(["bash", "--norc", "--noprofile", "-c", script], capture_output=True, text=True, cwd="/")
    if p.returncode != 0:
        check(False, f"bash completion for {words}: {p.stderr}")
        return [], p.stderr
    return [w for w in p.stdout.split("\n") if w], p.stderr


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--ropetrack", required=True)
    parser.add_argument("--ropetrackd", required=True)
    parser.add_argument("--man-dir", required=True)
    parser.add_argument("--completion", required=True)
    a = parser.parse_args()

    top = help_of(a.ropetrack)
    commands = section(top, "Subcommands")
    check(len(commands) >= 10, f"ropetrack --help lists {len(commands)} subcommands: {commands}")
    command_flags = {c: flags(help_of(a.ropetrack, c)) for c in commands}

    man1 = open(os.path.join(a.man_dir, "ropetrack.1")).read()
    # In roff a hyphen is written \- (tune-colour is tune\-colour in the page).
    def roff_name(c):
        return c.replace("-", "\\-")
    for c in commands:
        check(re.search(rf'^\.SS "ropetrack {re.escape(roff_name(c))}\b', man1, re.M) is not None, f"ropetrack.1 has a section for `ropetrack {c}`")
        check(re.search(rf"^{re.escape(roff_name(c))}$", man1, re.M) is not None, f"ropetrack.1 lists `{c}` among the subcommands")
    missing = []
    for c, fl in command_flags.items():
        block = man1.split(f'.SS "ropetrack {roff_name(c)}', 1)[-1].split(".SS ", 1)[0]
        missing += [f"{c} {f}" for f in fl if f not in ("-h", "--help") and roff_flag(f) not in block]
    check(not missing, f"every subcommand's flags are in its section of ropetrack.1 {missing}")
    man8 = open(os.path.join(a.man_dir, "ropetrackd.8")).read()
    daemon_flags = flags(help_of(a.ropetrackd))
    check(re.search(r'^\.TH ROPETRACKD "8"', man8, re.M) is not None, "ropetrackd.8 is in section 8")
    missing = [f for f in daemon_flags if roff_flag(f) not in man8]
    check(not missing and len(daemon_flags) > 5, f"ropetrackd.8 has every flag of ropetrackd --help ({len(daemon_flags)}) {missing}")
    for page in ("ropetrack.1", "ropetrackd.8", "ropetrack-spy.1"):
        warnings = groff_warnings(os.path.join(a.man_dir, page))
        if warnings is not None:
            check(warnings == "", f"{page} renders with groff -man -ww without warnings {warnings[:500]}")

    got, registered = complete(a.completion, ["ropetrack", "pl"], 1)
    check(got == ["play"], f"`ropetrack pl<TAB>` completes to play: {got}")
    check("-F _ropetrack" in registered and registered.strip().endswith(" ropetrack"), f"complete -p ropetrack: {registered.strip()}")
    got, _ = complete(a.completion, ["ropetrack", ""], 1)
    check(sorted(got) == sorted(commands), f"`ropetrack <TAB>` offers every subcommand: {got}")
    got, _ = complete(a.completion, ["ropetrack", "--ver"], 1)
    check(got == ["--version"], f"`ropetrack --ver<TAB>`: {got}")
    got, _ = complete(a.completion, ["ropetrack", "play", "--so"], 2)
    check(got == ["--source"], f"`ropetrack play --so<TAB>` completes to --source: {got}")
    got, _ = complete(a.completion, ["ropetrack", "devices", "--u"], 2)
    check(got == ["--udev-rules"], f"`ropetrack devices --u<TAB>`: {got}")
    wrong = []
    for c, fl in command_flags.items():
        got, _ = complete(a.completion, ["ropetrack", c, "-"], 2)
        if sorted(got) != fl:
            wrong.append(f"{c}: {sorted(got)} != {fl}")
    check(not wrong, f"`ropetrack CMD -<TAB>` offers exactly CMD's flags, for every command {wrong}")
    got, _ = complete(a.completion, ["ropetrack", "play", "--source", "synth"], 3)
    check(got == ["synthetic:"], f"`ropetrack play --source synth<TAB>`: {got}")

    if FAILURES:
        print(f"{len(FAILURES)} checks failed", file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
