#!/usr/bin/env python3
"""Checks ropetrack's udev rules against the rule files installed on this machine.

udev reads the files of /usr/lib/udev/rules.d, /etc/udev/rules.d and /run/udev/rules.d in the
order of their names, and a final assignment (MODE:=, GROUP:=) made by an earlier rule cannot be
changed by a later one. Debian's 60-libopenni2-0.rules gives PrimeSense and Kinect v1 ids
MODE:="0666" (world-writable); so our rules keep 0660 only when

  1. every rule of ours assigns MODE and GROUP with := (0660-style mode, no write bit for others,
     the expected group), and
  2. our file's installed name sorts before every installed rule file with a rule that matches any
     of our vendor:product ids.

usage: check_udev_rules.py RULES_FILE --installed-name NAME [--group G] [--rules-dir DIR]...
                           [--dpkg-package PKG]... [--expect-order-violation]

--dpkg-package PKG: PKG's rule files (from `dpkg -L PKG`) must be installed and match our ids, so
the check cannot pass vacuously on a machine without them.
--expect-order-violation: succeed only if check 1 passes and check 2 fails (the self-test: with our
file named 70-..., the check must fail).
Exit 0 on success, 1 with one line per problem on stderr.
"""
import argparse
import fnmatch
import os
import re
import subprocess
import sys

RULE_ID = re.compile(r'ATTRS?\{(idVendor|idProduct)\}\s*==\s*"([^"]*)"')
ASSIGN = re.compile(r'\b(MODE|GROUP|OWNER)\s*(:=|=|\+=)\s*"([^"]*)"')


def rule_lines(path):
    """(line number, text) of each rule, with backslash continuations joined."""
    with open(path, encoding="utf-8", errors="replace") as f:
        raw = f.read().split("\n")
    out, buf, start = [], "", 0
    for number, line in enumerate(raw, 1):
        if not buf:
            start = number
        if line.endswith("\\"):
            buf += line[:-1]
            continue
        buf += line
        text = buf.strip()
        buf = ""
        if text and not text.startswith("#"):
            out.append((start, text))
    return out


def ids_of(rule):
    """{'idVendor': [patterns], 'idProduct': [patterns]} of one rule ('|' separates alternatives)."""
    ids = {}
    for key, value in RULE_ID.findall(rule):
        ids.setdefault(key, []).extend(value.split("|"))
    return ids


def matches(rule_ids, vendor, product):
    vendors = rule_ids.get("idVendor")
    products = rule_ids.get("idProduct")
    if not vendors or not products:
        return False
    return any(fnmatch.fnmatchcase(vendor, p) for p in vendors) and any(fnmatch.fnmatchcase(product, p) for p in products)


def check_ours(path, group):
    """Our (vendor, product) ids, and the problems with our own rules."""
    problems, ours = [], []
    for number, rule in rule_lines(path):
        ids = ids_of(rule)
        if len(ids.get("idVendor", [])) != 1 or len(ids.get("idProduct", [])) != 1:
            problems.append(f"{path}:{number}: a rule of ours must name exactly one idVendor and one idProduct")
            continue
        vendor, product = ids["idVendor"][0], ids["idProduct"][0]
        ours.append((vendor, product))
        assigned = {}
        for key, op, value in ASSIGN.findall(rule):
            assigned.setdefault(key, []).append((op, value))
        for key in ("MODE", "GROUP"):
            got = assigned.get(key, [])
            if len(got) != 1 or got[0][0] != ":=":
                problems.append(f"{path}:{number}: {vendor}:{product} must assign {key} exactly once, with := "
                                f"(final), got {[op + repr(v) for op, v in got] or 'none'}")
        for op, value in assigned.get("MODE", []):
            if not re.fullmatch(r"0?[0-7]{3}", value) or int(value[-1]) & 2 or int(value[-1]) & 4:
                problems.append(f"{path}:{number}: {vendor}:{product} MODE {value!r} gives others access "
                                "(expected e.g. 0660)")
        for op, value in assigned.get("GROUP", []):
            if value != group:
                problems.append(f"{path}:{number}: {vendor}:{product} GROUP {value!r}, expected {group!r}")
    if not ours:
        problems.append(f"{path}: no rules")
    return ours, problems


def installed_rule_files(dirs, own_name):
    """name -> path, /etc overriding /run overriding /usr/lib as udev does; our own name left out."""
    files = {}
    for directory in reversed(dirs):  # later dirs in the list have lower priority; overwrite in order
        if not os.path.isdir(directory):
            continue
        for name in os.listdir(directory):
            if name.endswith(".rules") and name != own_name:
                files[name] = os.path.join(directory, name)
    return files


def dpkg_rule_files(package):
    try:
        listing = subprocess.run(["dpkg", "-L", package], check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        return None, f"dpkg -L {package} failed ({e}); is it installed (scripts/setup.sh)?"
    return [os.path.basename(p) for p in listing.split("\n") if p.endswith(".rules")], None


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("rules_file")
    parser.add_argument("--installed-name", required=True)
    parser.add_argument("--group", default="plugdev")
    parser.add_argument("--rules-dir", action="append",
                        help="highest priority first (default: /etc/udev/rules.d /run/udev/rules.d /usr/lib/udev/rules.d)")
    parser.add_argument("--dpkg-package", action="append", default=[])
    parser.add_argument("--expect-order-violation", action="store_true")
    args = parser.parse_args()
    dirs = args.rules_dir or ["/etc/udev/rules.d", "/run/udev/rules.d", "/usr/lib/udev/rules.d"]

    ours, own_problems = check_ours(args.rules_file, args.group)
    order_problems = []
    files = installed_rule_files(dirs, args.installed_name)
    matching = {}
    for name, path in sorted(files.items()):
        for number, rule in rule_lines(path):
            rule_ids = ids_of(rule)
            hit = [f"{v}:{p}" for v, p in ours if matches(rule_ids, v, p)]
            if hit:
                matching.setdefault(name, (path, number, hit))
    for package in args.dpkg_package:
        names, error = dpkg_rule_files(package)
        if error:
            own_problems.append(error)
        elif not names:
            own_problems.append(f"dpkg -L {package} lists no .rules file")
        for name in names or []:
            if name not in matching:
                own_problems.append(f"{package}'s {name} is not installed in {dirs} or matches none of our ids "
                                    "(the ordering check would be vacuous)")
    for name, (path, number, hit) in sorted(matching.items()):
        if not args.installed_name.encode() < name.encode():
            order_problems.append(f"{args.installed_name} does not sort before {path} (line {number} matches "
                                  f"{', '.join(hit)}): udev would apply that file's rules first")
        else:
            print(f"ok: {args.installed_name} sorts before {path} (matches {', '.join(hit)})")
    print(f"checked {len(ours)} rules of ours against {len(files)} installed rule files in {dirs}; "
          f"{len(matching)} match our ids")

    for p in own_problems:
        print("error: " + p, file=sys.stderr)
    if args.expect_order_violation:
        for p in order_problems:
            print("expected: " + p)
        if not order_problems:
            print(f"error: --expect-order-violation: {args.installed_name} sorts before every matching file; "
                  "the ordering check would not catch a misnamed file", file=sys.stderr)
        return 0 if order_problems and not own_problems else 1
    for p in order_problems:
        print("error: " + p, file=sys.stderr)
    return 1 if own_problems or order_problems else 0


if __name__ == "__main__":
    sys.exit(main())
