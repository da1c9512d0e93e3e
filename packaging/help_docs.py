#!/usr/bin/env python3
"""Build-time generator of ropetrack's command documentation from the tool itself.

Runs `ropetrack --help` (the subcommands, as registered) and `ropetrack <command> --help` (each
command's flags), then writes

  --h2m FILE         a help2man include file: a COMMANDS section with every subcommand's usage,
                     description, positionals and flags, plus FILES / SEE ALSO;
  --completion FILE  the bash completion of `ropetrack`: subcommands, and each one's flags.

The help text is CLI11's: sections "Subcommands:", "Positionals:", "Options:", one entry per line,
the name in the first column and the description from a fixed column on (wrapped descriptions and
long names continue on lines indented to that column).
"""
import argparse
import os
import re
import subprocess
import sys


def run_help(tool, args):
    env = dict(os.environ, COLUMNS="200")
    # argv[0] "ropetrack": CLI11 prints it in "Usage:" lines.
    proc = subprocess.run(["ropetrack", *args, "--help"], executable=tool, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"help_docs: `ropetrack {' '.join(args)} --help` failed ({proc.returncode}): {proc.stderr.strip()}")
    return proc.stdout


def parse_help(text):
    """{'description': str, 'usage': str, 'sections': {name: [(entry, description)]}}"""
    lines = text.rstrip("\n").split("\n")
    result = {"description": [], "usage": "", "sections": {}}
    column = None
    for line in lines:  # the description column: where "-h,--help"'s description starts
        m = re.match(r"^(  -h,--help +)\S", line)
        if m:
            column = len(m.group(1))
            break
    if column is None:
        sys.exit("help_docs: no '-h,--help' line in the help text, cannot find CLI11's description column")
    section = None
    for line in lines:
        if line.startswith("Usage: "):
            result["usage"] = line[len("Usage: "):].strip()
            continue
        m = re.match(r"^([A-Z][A-Za-z ]*):$", line)
        if m:
            section = m.group(1)
            result["sections"].setdefault(section, [])
            continue
        if section is None:
            if line.strip():
                result["description"].append(line.strip())
            continue
        if not line.strip():
            continue
        entries = result["sections"][section]
        if line.startswith(" " * column) and entries:
            name, desc = entries[-1]
            entries[-1] = (name, (desc + " " + line.strip()).strip())
        elif line.startswith("  ") and not line.startswith("   "):
            if len(line) > column and line[column - 1] == " ":
                entries.append((line[:column].strip(), line[column:].strip()))
            else:  # a name too long for the column: the description follows on the next line
                entries.append((line.strip(), ""))
        else:
            sys.exit(f"help_docs: unexpected help line in section {section!r}: {line!r}")
    result["description"] = " ".join(result["description"])
    return result


def flags_of(entry):
    """'-c,--config TEXT=/etc/x' -> ['-c', '--config']"""
    first = entry.split(" ", 1)[0].split("=", 1)[0]
    return [f for f in first.split(",") if f.startswith("-")]


def roff(text):
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return ("\\&" + text) if text.startswith((".", "'")) else text


def write_h2m(path, top, commands):
    out = ["[COMMANDS]",
           "Each command takes \\fB\\-\\-help\\fR for this text. Exit status: 0 on success, 1 on any error."]
    for name, info in commands:
        out.append(f'.SS "{roff(info["usage"] or "ropetrack " + name)}"')
        out.append(roff(info["description"]))
        for section, entries in info["sections"].items():
            entries = [e for e in entries if e[0] != "-h,--help"]
            if not entries:
                continue
            out.append(f".PP\n{roff(section)}:")
            for entry, desc in entries:
                tokens = entry.split(" ", 1)
                head = ",".join(f"\\fB{roff(f)}\\fR" for f in tokens[0].split(",")) if entry.startswith("-") \
                    else f"\\fI{roff(tokens[0])}\\fR"
                tail = f" \\fI{roff(tokens[1])}\\fR" if len(tokens) > 1 else ""
                out.append(f".TP\n{head}{tail}\n{roff(desc)}")
    out += ["[FILES]",
            ".TP\n.I /etc/ropetrack/ropetrack.yaml\nthe default config (keys: \\fBropetrack config \\-\\-defaults\\fR)",
            "[SEE ALSO]",
            ".BR ropetrackd (8),\n.BR ropetrack\\-spy (1)\n.PP\n/usr/share/doc/ropetrack/README.md and docs/design.md"]
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def write_completion(path, top, commands):
    global_flags = sorted({f for e, _ in top["sections"].get("Options", []) for f in flags_of(e)})
    cases = []
    for name, info in commands:
        flags = sorted({f for e, _ in info["sections"].get("Options", []) for f in flags_of(e)})
        cases.append(f"    {name}) flags=\"{' '.join(flags)}\" ;;")
    names = " ".join(name for name, _ in commands)
    script = f"""# bash completion for ropetrack: its subcommands and each one's flags.
# Generated at build time from `ropetrack --help` and `ropetrack <command> --help` (packaging/help_docs.py).
_ropetrack() {{
  local cur="${{COMP_WORDS[COMP_CWORD]}}" prev="${{COMP_WORDS[COMP_CWORD-1]}}"
  local commands="{names}"
  local command="" i
  for ((i = 1; i < COMP_CWORD; i++)); do
    case "${{COMP_WORDS[i]}}" in
      -*) ;;
      *) command="${{COMP_WORDS[i]}}"; break ;;
    esac
  done
  COMPREPLY=()
  if [[ -z "$command" ]]; then
    if [[ "$cur" == -* ]]; then
      mapfile -t COMPREPLY < <(compgen -W "{' '.join(global_flags)}" -- "$cur")
    else
      mapfile -t COMPREPLY < <(compgen -W "$commands" -- "$cur")
    fi
    return 0
  fi
  local flags=""
  case "$command" in
{chr(10).join(cases)}
    *) return 0 ;;
  esac
  if [[ "$cur" == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$flags" -- "$cur")
    return 0
  fi
  if [[ "$prev" == --source && "$cur" != *:* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "openni openni: oni: freenect freenect: lcmlog: tum: synthetic:" -- "$cur")
    [[ ${{#COMPREPLY[@]}} -gt 0 ]] && compopt -o nospace 2>/dev/null
    return 0
  fi
  # flag values and positionals: file names
  mapfile -t COMPREPLY < <(compgen -f -- "$cur")
  compopt -o filenames 2>/dev/null
  return 0
}}
complete -F _ropetrack ropetrack
"""
    with open(path, "w") as f:
        f.write(script)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tool", required=True, help="the ropetrack executable")
    parser.add_argument("--h2m")
    parser.add_argument("--completion")
    args = parser.parse_args()
    top = parse_help(run_help(args.tool, []))
    subcommands = top["sections"].get("Subcommands")
    if not subcommands:
        sys.exit("help_docs: `ropetrack --help` lists no subcommands")
    commands = [(name, parse_help(run_help(args.tool, [name]))) for name, _ in subcommands]
    if args.h2m:
        write_h2m(args.h2m, top, commands)
    if args.completion:
        write_completion(args.completion, top, commands)


if __name__ == "__main__":
    main()
