#!/usr/bin/env python3
"""Each library folder may include headers only from itself and from the libraries below it
(docs/design.md, "Layout"); CMake files hold no globs and no existence guards. Exit 1 naming
every violation."""
import pathlib
import re
import sys

ROOT = pathlib.Path(sys.argv[1])
# library folder -> the include prefixes (ropetrack/<part>/) it owns
LIBRARIES = {
    "estimator": ["estimator"],
    "lcmtypes": ["wire"],
    "driver/formats": ["formats"],
    "driver/synthetic": ["synthetic"],
    "driver": ["driver"],
    "driver/virtual_kinect": [],
    "driver/synthetic_camera": [],
    "tools/config": ["config"],
    "tools/service": ["service"],
    "tools/offline": ["offline"],
    "tools/commands": [],
}
# what each library may use, besides its own headers (generated LCM types: ropetrack/*_t.hpp)
ALLOWED = {
    "estimator": set(),
    "lcmtypes": {"estimator"},
    "driver/formats": {"estimator"},
    "driver/synthetic": {"estimator", "formats"},
    "driver": {"estimator", "wire", "formats"},
    "driver/synthetic_camera": {"estimator", "synthetic", "driver"},
    "driver/virtual_kinect": {"estimator", "synthetic"},
    "tools/config": {"estimator"},
    "tools/service": {"estimator", "wire", "formats", "driver", "config"},
    "tools/offline": {"estimator", "wire", "formats", "driver", "synthetic", "config"},
    "tools/commands": {"estimator", "wire", "formats", "driver", "synthetic", "config", "service", "offline"},
}
INCLUDE = re.compile(r'#include\s+"ropetrack/([a-z_]+)/')

def owner(path):
    rel = path.relative_to(ROOT).as_posix()
    best = None
    for lib in LIBRARIES:
        if rel.startswith(lib + "/") and (best is None or len(lib) > len(best)):
            best = lib
    return best

problems = []
for path in sorted(ROOT.glob("*/**/*.?pp")):
    rel = path.relative_to(ROOT).as_posix()
    if rel.startswith(("build/", "tests/", ".git/")):
        continue
    lib = owner(path)
    if lib is None:
        continue
    own = set(LIBRARIES[lib])
    for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        m = INCLUDE.search(line)
        if m and m.group(1) not in own and m.group(1) not in ALLOWED[lib]:
            problems.append(f"{rel}:{n}: {lib} includes ropetrack/{m.group(1)}/ (not below it)")
for cmake in sorted(ROOT.glob("**/CMakeLists.txt")):
    rel = cmake.relative_to(ROOT).as_posix()
    if rel.startswith("build/"):
        continue
    for n, line in enumerate(cmake.read_text().splitlines(), 1):
        code = line.split("#", 1)[0]
        if re.search(r"file\s*\(\s*GLOB|if\s*\(\s*(NOT\s+)?(EXISTS|TARGET)\b", code):
            problems.append(f"{rel}:{n}: glob or existence guard: {line.strip()}")
for p in problems:
    print(p)
print(f"layout: {len(problems)} problems")
sys.exit(1 if problems else 0)
