#!/usr/bin/env python3
"""The .deb: build it with cpack, extract it, and check what it holds.

  check_deb.py build    --cpack CPACK --config CPackConfig.cmake --out DIR
        cpack -G DEB into DIR (ropetrack and ropetrack-dev), then `dpkg-deb -x` of both into DIR/root
        and `dpkg-deb -e` into DIR/root/DEBIAN (ropetrack) and DIR/root/DEBIAN-dev (ropetrack-dev)
  check_deb.py layout   --out DIR --source SRC --udev-name NAME
        the control fields, conffiles, ownership and the file layout of DIR/root; which package
        holds what; every doc the README links is packaged
  check_deb.py scripts  --out DIR
        postinst / prerm / postrm with stub udevadm and systemctl, and with neither installed; a
        purge after `systemctl enable` with the real deb-systemd-helper in a DPKG_ROOT
  check_deb.py consumer --out DIR --source SRC --cmake CMAKE
        a tiny C++ program built against DIR/root with pkg-config and with find_package
  check_deb.py python   --types DIR [--python PY]
        the Python types in DIR (a dist-packages folder): no top-level bot_core, the fallback works,
        and an installed (here: fake) libbot2 bot_core wins over ours

Each prints what it checked and exits 1 with "FAIL:" lines when something is wrong.
"""
import argparse
import glob
import gzip
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile
import zipfile

FAILURES = []


def check(ok, what):
    print(("ok: " if ok else "FAIL: ") + what)
    if not ok:
        FAILURES.append(what)
    return ok


def run(cmd, **kw):
    kw.setdefault("capture_output", True)
    kw.setdefault("text", True)
    return subprocess.run(cmd, **kw)


def the_deb(out, package="ropetrack"):
    debs = sorted(glob.glob(os.path.join(out, package + "_*.deb")))
    if len(debs) != 1:
        sys.exit(f"FAIL: expected one {package}_*.deb in {out}, found {debs} (run the packaging.deb_build test first)")
    return debs[0]


# --- build -----------------------------------------------------------------------------------------
def cmd_build(a):
    os.makedirs(a.out, exist_ok=True)
    for old in glob.glob(os.path.join(a.out, "ropetrack*.deb")):
        os.remove(old)
    shutil.rmtree(os.path.join(a.out, "root"), ignore_errors=True)
    proc = run([a.cpack, "-G", "DEB", "--config", a.config, "-B", a.out])
    print(proc.stdout[-3000:])
    if proc.returncode != 0:
        print(proc.stderr[-5000:], file=sys.stderr)
        sys.exit(f"FAIL: cpack exited {proc.returncode}")
    root = os.path.join(a.out, "root")
    for package, control in (("ropetrack", "DEBIAN"), ("ropetrack-dev", "DEBIAN-dev")):
        deb = the_deb(a.out, package)
        for args in (["-x", deb, root], ["-e", deb, os.path.join(root, control)]):
            p = run(["dpkg-deb", *args])
            if p.returncode != 0:
                sys.exit(f"FAIL: dpkg-deb {' '.join(args)}: {p.stderr}")
        print(run(["dpkg-deb", "-I", deb]).stdout)
        print(f"built and extracted {deb} into {root}")


# --- layout ----------------------------------------------------------------------------------------
def control_fields(text):
    fields, key = {}, None
    for line in text.split("\n"):
        if line.startswith((" ", "\t")) and key:
            fields[key] += "\n" + line
        elif ":" in line:
            key, value = line.split(":", 1)
            fields[key] = value.strip()
    return fields


def unit_values(path, key):
    with open(path) as f:
        return [line.split("=", 1)[1].strip() for line in f if line.startswith(key + "=")]


def is_elf(path):
    with open(path, "rb") as f:
        return f.read(4) == b"\x7fELF"


def cmd_layout(a):
    deb = the_deb(a.out)
    root = os.path.join(a.out, "root")
    rel = lambda p: os.path.join(root, p.lstrip("/"))  # noqa: E731

    # control
    with open(rel("DEBIAN/control")) as f:
        control = control_fields(f.read())
    arch = run(["dpkg", "--print-architecture"]).stdout.strip()
    check(control.get("Package") == "ropetrack", f"Package: {control.get('Package')}")
    check(control.get("Version") == a.version, f"Version: {control.get('Version')} (project {a.version})")
    check(control.get("Architecture") == arch, f"Architecture: {control.get('Architecture')}")
    check(bool(re.match(r".+ <[^>]+@[^>]+>$", control.get("Maintainer", ""))), f"Maintainer: {control.get('Maintainer')}")
    description = control.get("Description", "")
    check("rope" in description.split("\n")[0] and len(description.split("\n")) > 3,
          "Description: a synopsis and an extended description")
    depends = control.get("Depends", "")
    print("Depends: " + depends)
    names = {d.strip().split(" ")[0] for alt in depends.split(",") for d in alt.split("|")}
    # (Ceres is not among them: Debian's Ceres CMake package links libceres.a; nor libsystemd0: the
    # daemon speaks the sd_notify protocol itself.)
    for pattern in [r"liblcm1$", r"libopencv-core\d", r"libopencv-imgproc\d", r"libbullet3\.", r"libyaml-cpp0\.7$",
                    r"libopenni2-0$", r"libusb-1\.0-0$", r"libfreenect0\.5$", r"libc6$", r"libstdc\+\+6$"]:
        check(any(re.match(pattern, n) for n in names), f"Depends has {pattern} (dpkg-shlibdeps)")
    # Every shared library the packaged binaries need comes from a package in Depends.
    unmet = []
    for binary in ("usr/bin/ropetrack", "usr/sbin/ropetrackd"):
        for lib in re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", run(["readelf", "-d", rel(binary)]).stdout):
            owners = []
            for path in (f"/lib/x86_64-linux-gnu/{lib}", f"/usr/lib/x86_64-linux-gnu/{lib}"):  # merged /usr: dpkg knows one
                found = run(["dpkg", "-S", path]).stdout
                if found:
                    owners = found.split(":")[0].split(", ")
                    break
            if not any(o.strip() in names for o in owners) and not lib.startswith(("liblapack", "libf77blas", "libblas")):
                unmet.append(f"{binary}: {lib} ({owners})")
            elif lib.startswith(("liblapack", "libf77blas", "libblas")) and not any(n.startswith(("liblapack", "libatlas", "libblas")) for n in names):
                unmet.append(f"{binary}: {lib}")
    check(not unmet, f"every NEEDED library of the binaries is provided by Depends {unmet}")
    check("Recommends" in control and "liblcm-java" in control["Recommends"], f"Recommends: {control.get('Recommends')}")

    # conffiles: the config, and every file the package puts in /etc
    with open(rel("DEBIAN/conffiles")) as f:
        conffiles = [line.strip() for line in f if line.strip()]
    etc_files = sorted("/" + os.path.relpath(os.path.join(d, n), root)
                       for d, _, files in os.walk(rel("etc")) for n in files)
    check(conffiles == ["/etc/ropetrack/ropetrack.yaml"], f"conffiles lists /etc/ropetrack/ropetrack.yaml: {conffiles}")
    check(etc_files == conffiles, f"every file in /etc is a conffile: {etc_files}")
    with open(rel("etc/ropetrack/ropetrack.yaml")) as f, open(os.path.join(a.source, "etc/ropetrack.yaml")) as g:
        check(f.read() == g.read(), "the conffile is etc/ropetrack.yaml")
    for script in ("postinst", "prerm", "postrm"):
        mode = os.stat(rel("DEBIAN/" + script)).st_mode
        check(bool(mode & stat.S_IXUSR) and (mode & 0o777) == 0o755, f"DEBIAN/{script} is there, mode 0755")

    # ownership in the data archive: root, as dpkg expects
    listing = run(["dpkg-deb", "-c", deb]).stdout.strip().split("\n")
    not_root = [line for line in listing if line.split()[1] != "root/root"]
    check(not not_root, f"every file in the archive is root/root ({len(listing)} entries) {not_root[:3]}")
    everything = ["/" + os.path.relpath(os.path.join(d, n), root) for d, _, files in os.walk(root) for n in files
                  if not os.path.relpath(d, root).startswith("DEBIAN")]
    check(not [p for p in everything if p.startswith("/usr/local")], "nothing under /usr/local")

    # binaries
    for path in ("/usr/bin/ropetrack", "/usr/sbin/ropetrackd"):
        full = rel(path)
        check(os.path.isfile(full) and os.access(full, os.X_OK) and is_elf(full), f"{path}: an ELF executable")
    spy = rel("/usr/bin/ropetrack-spy")
    check(os.path.isfile(spy) and os.access(spy, os.X_OK), "/usr/bin/ropetrack-spy: executable")
    with open(spy) as f:
        spy_text = f.read()
    for jar in ("/usr/share/java/ropetrack_lcmtypes.jar", "/usr/share/java/ropetrack_bot_core_compat.jar",
                "/usr/share/java/lcm.jar", "/usr/share/java/jchart2d.jar"):
        check(f'"{jar}"' in spy_text, f"ropetrack-spy names {jar}")
    check("lcm.spy.Spy" in spy_text and "-Xincgc" not in spy_text.replace("passes -Xincgc", ""),
          "ropetrack-spy runs lcm.spy.Spy without -Xincgc")

    # units: ExecStart and Documentation= point into the package
    for unit in ("ropetrackd.service", "ropetrackd@.service"):
        path = rel("/usr/lib/systemd/system/" + unit)
        if not check(os.path.isfile(path), f"/usr/lib/systemd/system/{unit}"):
            continue
        for value in unit_values(path, "ExecStart"):
            binary = value.split()[0]
            check(binary == "/usr/sbin/ropetrackd" and os.path.isfile(rel(binary)), f"{unit}: ExecStart={binary} is in the package")
        docs = unit_values(path, "Documentation")
        check(len(docs) == 1 and docs[0].startswith("file://"), f"{unit}: Documentation={docs}")
        for doc in docs:
            target = doc[len("file://"):]
            check(os.path.isfile(rel(target)), f"{unit}: Documentation= {target} is in the package")
            if os.path.isfile(rel(target)):
                with open(rel(target)) as f, open(os.path.join(a.source, "README.md")) as g:
                    check(f.read() == g.read(), f"{target} is the README")
    for doc in ("copyright", "docs/design.md", "examples/python/rope_state_client.py"):
        check(os.path.isfile(rel("/usr/share/doc/ropetrack/" + doc)), f"/usr/share/doc/ropetrack/{doc}")
    # Every doc the README links is beside it, where the links lead (issue 26: cameras.md and
    # packaging.md were not).
    with open(os.path.join(a.source, "README.md")) as f:
        linked = sorted(set(re.findall(r"\]\((docs/[^)#\s]+\.md)", f.read())))
    missing = [d for d in linked if not os.path.isfile(rel("/usr/share/doc/ropetrack/" + d))]
    check(linked and not missing, f"every doc the README links is in /usr/share/doc/ropetrack ({len(linked)}; missing {missing})")
    with open(rel("/usr/share/doc/ropetrack/copyright")) as f:
        check("MIT License" in f.read(), "copyright: the MIT licence")

    # udev: our rule file only, under its sorting name
    rules = sorted(os.listdir(rel("/usr/lib/udev/rules.d")))
    check(rules == [a.udev_name], f"/usr/lib/udev/rules.d holds {rules}, expected [{a.udev_name}]")
    with open(rel("/usr/lib/udev/rules.d/" + a.udev_name)) as f, open(os.path.join(a.source, "systemd/udev", a.udev_name)) as g:
        check(f.read() == g.read(), f"{a.udev_name} is systemd/udev/{a.udev_name}")

    # man pages, bash completion
    for page, section in (("ropetrack", 1), ("ropetrack-spy", 1), ("ropetrackd", 8)):
        path = rel(f"/usr/share/man/man{section}/{page}.{section}.gz")
        if check(os.path.isfile(path), f"man page {page}({section})"):
            with gzip.open(path, "rt") as f:
                text = f.read()
            title = re.escape(page.upper()).replace("\\-", "-").replace("-", r"\\?-")
            check(re.search(r'^\.TH ' + title + r' "?' + str(section) + r'"?', text, re.M) is not None,
                  f"{page}.{section}.gz is a man page of section {section}")
    completion = rel("/usr/share/bash-completion/completions/ropetrack")
    if check(os.path.isfile(completion), "/usr/share/bash-completion/completions/ropetrack"):
        with open(completion) as f:
            check("complete -F _ropetrack ropetrack" in f.read(), "the completion registers _ropetrack")

    # Which package holds what: the C++ headers, .pc and CMake files are ropetrack-dev's alone.
    dev_deb = the_deb(a.out, "ropetrack-dev")
    runtime_files = {line.split()[-1].lstrip(".") for line in listing}
    dev_files = {line.split()[-1].lstrip(".") for line in run(["dpkg-deb", "-c", dev_deb]).stdout.strip().split("\n")}
    dev_only = ("/usr/include/", "/usr/share/pkgconfig/", "/usr/share/cmake/")
    check(not [p for p in runtime_files if p.startswith(dev_only) and not p.endswith("/")],
          "ropetrack holds no header, .pc or CMake file")
    check(not [p for p in dev_files if not p.endswith("/") and not p.startswith(dev_only) and p != "/usr/share/doc/ropetrack-dev/copyright"],
          f"ropetrack-dev holds the headers, .pc, CMake files and its copyright only")
    with open(rel("DEBIAN-dev/control")) as f:
        dev = control_fields(f.read())
    check(dev.get("Package") == "ropetrack-dev" and dev.get("Version") == a.version and dev.get("Architecture") == "all",
          f"ropetrack-dev: Package, Version {dev.get('Version')}, Architecture {dev.get('Architecture')}")
    check("liblcm-dev" in dev.get("Depends", ""), f"ropetrack-dev Depends on liblcm-dev (the .pc requires lcm): {dev.get('Depends')}")
    check(dev.get("Section") == "libdevel" and len(dev.get("Description", "").split("\n")) > 2
          and "C++" in dev.get("Description", "").split("\n")[0], "ropetrack-dev: Section libdevel, its own Description")
    check(not os.path.exists(rel("DEBIAN-dev/postinst")) and not os.path.exists(rel("DEBIAN-dev/conffiles")),
          "ropetrack-dev has no maintainer scripts or conffiles")
    check("ropetrack-dev" in control.get("Suggests", ""), f"ropetrack Suggests ropetrack-dev: {control.get('Suggests')}")

    # C++ headers, pkg-config, CMake package
    for path in ("/usr/include/ropetrack/lcmtypes/ropetrack/rope_state_t.hpp",
                 "/usr/include/ropetrack/lcmtypes/bot_core/image_t.hpp",
                 "/usr/share/pkgconfig/ropetrack-lcmtypes.pc",
                 "/usr/share/cmake/ropetrack-lcmtypes/ropetrack-lcmtypesConfig.cmake",
                 "/usr/share/cmake/ropetrack-lcmtypes/ropetrack-lcmtypesConfigVersion.cmake"):
        check(os.path.isfile(rel(path)), path)
    with open(rel("/usr/share/pkgconfig/ropetrack-lcmtypes.pc")) as f:
        pc = f.read()
    check(re.search(r"^Version: " + re.escape(a.version) + "$", pc, re.M) is not None and "Requires: lcm" in pc
          and "Cflags: -I${includedir}" in pc, "ropetrack-lcmtypes.pc: Version, Requires: lcm, Cflags")
    with open(rel("/usr/share/cmake/ropetrack-lcmtypes/ropetrack-lcmtypesConfig.cmake")) as f:
        config = f.read()
    check("add_library(ropetrack::lcmtypes INTERFACE IMPORTED)" in config, "the CMake package defines ropetrack::lcmtypes")

    # jars: ropetrack classes and the plugins in one, bot_core only in the compat jar
    with zipfile.ZipFile(rel("/usr/share/java/ropetrack_lcmtypes.jar")) as z:
        names = z.namelist()
    for cls in ("ropetrack/rope_state_t.class", "ropetrack/rgbd_frame_t.class", "ropetrack/point_cloud_t.class",
                "ropetrack/tracker_status_t.class", "ropetrack/camera_info_t.class",
                "ropetrack/lcmspy/RopeStatePlugin.class", "ropetrack/lcmspy/PointCloudPlugin.class"):
        check(cls in names, f"ropetrack_lcmtypes.jar has {cls}")
    check(not [n for n in names if n.startswith("bot_core/")], "ropetrack_lcmtypes.jar has no bot_core classes")
    with zipfile.ZipFile(rel("/usr/share/java/ropetrack_bot_core_compat.jar")) as z:
        compat = [n for n in z.namelist() if n.endswith(".class")]
    check(sorted(compat) == ["bot_core/image_metadata_t.class", "bot_core/image_t.class"],
          f"ropetrack_bot_core_compat.jar holds bot_core.image_t and image_metadata_t only: {compat}")

    # Python: package ropetrack only
    dist = rel("/usr/lib/python3/dist-packages")
    top = sorted(os.listdir(dist)) if os.path.isdir(dist) else []
    check(top == ["ropetrack"], f"/usr/lib/python3/dist-packages holds {top}, expected ['ropetrack'] (no top-level bot_core)")
    check(os.path.isfile(os.path.join(dist, "ropetrack/_bot_core_compat/bot_core/image_t.py")),
          "bot_core copies private in ropetrack/_bot_core_compat/")


# --- maintainer scripts ----------------------------------------------------------------------------
STUB = """#!/bin/sh
echo "${0##*/} $*" >> "$STUB_LOG"
exit ${STUB_STATUS:-0}
"""


def cmd_scripts(a):
    control = os.path.join(a.out, "root", "DEBIAN")
    scratch = tempfile.mkdtemp(prefix="ropetrack-scripts-")
    try:
        stubs = os.path.join(scratch, "stubs")
        empty = os.path.join(scratch, "empty-path")
        os.makedirs(stubs)
        os.makedirs(empty)
        for tool in ("udevadm", "systemctl"):
            with open(os.path.join(stubs, tool), "w") as f:
                f.write(STUB)
            os.chmod(os.path.join(stubs, tool), 0o755)
        log = os.path.join(scratch, "calls.log")
        systemd_running = os.path.isdir("/run/systemd/system")
        dpkg_root = os.path.join(scratch, "dpkg-root")

        # A running systemd, emulated: /run/systemd/system in a private mount namespace (unshare -m;
        # the scripts look for that directory, as debhelper's do).
        emulate = ["unshare", "-m", "/bin/sh", "-c",
                   'mount -t tmpfs ropetrack-test /run/systemd && mkdir /run/systemd/system && exec "$@"', "_"]
        can_emulate = not systemd_running and run([*emulate, "/bin/true"]).returncode == 0
        if not systemd_running and not can_emulate:
            print("note: systemd does not run here and unshare -m is not permitted: the systemctl calls are not exercised")

        def script(name, *args, path, status=0, systemd=False):
            if os.path.exists(log):
                os.remove(log)
            # DPKG_ROOT always points into the scratch folder: the purge removes $DPKG_ROOT/var/lib/...
            env = {"PATH": path, "STUB_LOG": log, "STUB_STATUS": str(status), "DPKG_ROOT": dpkg_root}
            prefix = emulate if systemd and can_emulate else []
            p = run([*prefix, "/bin/sh", os.path.join(control, name), *args],
                    env=dict(env, PATH=path + ":/usr/bin:/bin") if prefix else env)
            calls = open(log).read().strip().split("\n") if os.path.exists(log) else []
            return p.returncode, calls, p.stderr

        for name in ("postinst", "prerm", "postrm"):
            check(run(["/bin/sh", "-n", os.path.join(control, name)]).returncode == 0, f"{name}: /bin/sh syntax")

        rc, calls, _ = script("postinst", "configure", "", path=stubs)
        check(rc == 0, "postinst configure (fresh install) exits 0")
        check("udevadm control --reload-rules" in calls and any(c.startswith("udevadm trigger") for c in calls),
              f"postinst reloads the udev rules and triggers: {calls}")
        check(("systemctl daemon-reload" in calls) == systemd_running,
              f"postinst runs systemctl daemon-reload {'(systemd runs here)' if systemd_running else 'only when systemd runs (not here)'}: {calls}")
        rc, calls, _ = script("postinst", "configure", "0.0.9", path=stubs)
        check(rc == 0 and (any("try-restart" in c for c in calls) == systemd_running),
              f"postinst configure after an upgrade: try-restart of running instances iff systemd runs: {calls}")
        rc, calls, _ = script("postinst", "configure", "", path=stubs, status=1)
        check(rc == 0, "postinst succeeds when udevadm and systemctl fail (no udev daemon, e.g. in a container)")
        rc, calls, _ = script("postinst", "configure", "", path=empty)
        check(rc == 0 and not calls, "postinst succeeds without udevadm and systemctl installed")
        rc, _, err = script("postinst", "bogus", path=empty)
        check(rc == 1 and "unknown argument" in err, "postinst refuses an unknown argument")

        # Bytecode Python wrote beside the installed types (issue 23: left after a purge).
        cache = os.path.join(dpkg_root, "usr/lib/python3/dist-packages/ropetrack/__pycache__")
        nested = os.path.join(dpkg_root, "usr/lib/python3/dist-packages/ropetrack/bot_core/__pycache__")
        for d in (cache, nested):
            os.makedirs(d, exist_ok=True)
            open(os.path.join(d, "rope_state_t.cpython-311.pyc"), "wb").close()
        rc, calls, _ = script("prerm", "remove", path=stubs)
        check(rc == 0 and (any(c.startswith("systemctl stop") for c in calls) == systemd_running),
              f"prerm remove stops the daemons iff systemd runs: {calls}")
        # dpkg runs the scripts with findutils (Essential) on its PATH.
        rc, _, _ = script("prerm", "remove", path=stubs + ":/usr/bin:/bin")
        check(rc == 0 and not os.path.exists(cache) and not os.path.exists(nested),
              "prerm remove deletes the __pycache__ folders Python wrote beside the installed types")
        if can_emulate:
            rc, calls, _ = script("postinst", "configure", "", path=stubs, systemd=True)
            check(rc == 0 and "systemctl daemon-reload" in calls and not any("try-restart" in c for c in calls),
                  f"with systemd running: postinst configure reloads systemd, restarts nothing: {calls}")
            rc, calls, _ = script("postinst", "configure", "0.0.9", path=stubs, systemd=True)
            check(rc == 0 and "systemctl try-restart ropetrackd.service ropetrackd@*.service" in calls,
                  f"with systemd running: an upgrade try-restarts the running instances: {calls}")
            rc, calls, _ = script("postinst", "configure", "", path=stubs, systemd=True, status=1)
            check(rc == 0, "with systemd running: postinst succeeds when systemctl fails")
            rc, calls, _ = script("prerm", "remove", path=stubs, systemd=True)
            check(rc == 0 and "systemctl stop ropetrackd.service ropetrackd@*.service" in calls,
                  f"with systemd running: prerm remove stops every instance: {calls}")
            rc, calls, _ = script("postrm", "remove", path=stubs, systemd=True)
            check(rc == 0 and "systemctl daemon-reload" in calls, f"with systemd running: postrm reloads systemd: {calls}")
        rc, calls, _ = script("prerm", "upgrade", "0.1.1", path=stubs)
        check(rc == 0 and not calls, "prerm upgrade leaves the daemons running")

        rc, calls, _ = script("postrm", "remove", path=stubs)
        check(rc == 0 and "udevadm control --reload-rules" in calls, f"postrm remove reloads the udev rules: {calls}")
        rc, calls, _ = script("postrm", "remove", path=empty)
        check(rc == 0, "postrm remove succeeds without udevadm and systemctl")
        for d in ("var/lib/private/ropetrack", "var/lib/ropetrack"):
            os.makedirs(os.path.join(dpkg_root, d), exist_ok=True)
            open(os.path.join(dpkg_root, d, "ropetrack-x.lcmlog"), "w").close()
        os.makedirs(os.path.join(dpkg_root, "var/lib/other"))
        rc, calls, _ = script("postrm", "purge", path=stubs + ":/usr/bin:/bin")
        check(rc == 0 and not os.path.exists(os.path.join(dpkg_root, "var/lib/ropetrack"))
              and not os.path.exists(os.path.join(dpkg_root, "var/lib/private/ropetrack"))
              and os.path.isdir(os.path.join(dpkg_root, "var/lib/other")),
              "postrm purge removes the daemons' state (and nothing else)")
        rc, calls, _ = script("postrm", "upgrade", "0.1.1", path=stubs)
        check(rc == 0 and not calls, "postrm upgrade does nothing")

        # A purge after `systemctl enable` (issue 26: it left a dangling
        # multi-user.target.wants/ropetrackd.service): postinst records the unit's links with the
        # real deb-systemd-helper, the admin enables the unit and an instance of the template by
        # hand (the links systemctl makes), dpkg deletes the unit files, postrm remove then purge.
        # All in a DPKG_ROOT, which deb-systemd-helper honours; udevadm and systemctl stay stubs.
        helper = shutil.which("deb-systemd-helper")
        if check(helper is not None, "deb-systemd-helper (init-system-helpers) is installed"):
            target = os.path.join(scratch, "enable-root")
            units = os.path.join(target, "usr/lib/systemd/system")
            os.makedirs(units)
            for unit in ("ropetrackd.service", "ropetrackd@.service"):
                shutil.copy(os.path.join(a.out, "root/usr/lib/systemd/system", unit), units)
            helper_dir = os.path.join(scratch, "helper")
            os.makedirs(helper_dir)
            os.symlink(helper, os.path.join(helper_dir, "deb-systemd-helper"))

            def maintscript(name, *args):
                env = {"PATH": f"{stubs}:{helper_dir}:/usr/bin:/bin", "STUB_LOG": log, "DPKG_ROOT": target,
                       "DPKG_MAINTSCRIPT_PACKAGE": "ropetrack", "DPKG_MAINTSCRIPT_NAME": name}
                return run(["/bin/sh", os.path.join(control, name), *args], env=env).returncode

            check(maintscript("postinst", "configure", "") == 0, "postinst configure with deb-systemd-helper")
            wants = os.path.join(target, "etc/systemd/system/multi-user.target.wants")
            os.makedirs(wants)
            os.symlink("/lib/systemd/system/ropetrackd.service", os.path.join(wants, "ropetrackd.service"))
            os.symlink("/lib/systemd/system/ropetrackd@.service", os.path.join(wants, "ropetrackd@cam1.service"))
            os.symlink("/lib/systemd/system/other.service", os.path.join(wants, "other.service"))
            for unit in os.listdir(units):
                os.remove(os.path.join(units, unit))
            check(maintscript("postrm", "remove") == 0, "postrm remove with deb-systemd-helper")
            links = lambda: sorted(os.path.relpath(os.path.join(d, n), target)  # noqa: E731
                                   for d, dirs, files in os.walk(os.path.join(target, "etc")) for n in dirs + files
                                   if os.path.islink(os.path.join(d, n)))
            check("etc/systemd/system/ropetrackd.service" in links(), f"postrm remove masks the unit: {links()}")
            check(maintscript("postrm", "purge") == 0, "postrm purge with deb-systemd-helper")
            check(links() == ["etc/systemd/system/multi-user.target.wants/other.service"],
                  f"after the purge no link to ropetrackd is left (another unit's is): {links()}")
            state = os.path.join(target, "var/lib/systemd")
            left = [os.path.join(d, n) for d, _, files in os.walk(state) for n in files if "ropetrackd" in n]
            check(not left, f"deb-systemd-helper keeps no state of ropetrackd after the purge: {left}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


# --- consumer --------------------------------------------------------------------------------------
def cmd_consumer(a):
    root = os.path.join(a.out, "root")
    usr = os.path.join(root, "usr")
    scratch = os.path.join(a.out, "consumer")
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    src = os.path.join(a.source, "tests/packaging/consumer")

    # pkg-config, with the .pc found in the extracted tree; its prefix follows from where it lies
    env = dict(os.environ, PKG_CONFIG_PATH=os.path.join(usr, "share/pkgconfig"))
    p = run(["pkg-config", "--cflags", "ropetrack-lcmtypes"], env=env)
    cflags = p.stdout.split()
    include = os.path.join(usr, "include/ropetrack/lcmtypes")
    check(p.returncode == 0 and any(os.path.realpath(f[2:]) == os.path.realpath(include) for f in cflags if f.startswith("-I")),
          f"pkg-config --cflags ropetrack-lcmtypes gives -I{include}: {p.stdout.strip()} {p.stderr.strip()}")
    version = run(["pkg-config", "--modversion", "ropetrack-lcmtypes"], env=env).stdout.strip()
    check(version == a.version, f"pkg-config --modversion: {version}")
    exe = os.path.join(scratch, "consumer-pkgconfig")
    p = run(["c++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-Wno-maybe-uninitialized", *cflags,
             os.path.join(src, "consumer.cpp"), "-o", exe])
    if check(p.returncode == 0, "consumer.cpp compiles with pkg-config's flags" + (": " + p.stderr[-2000:] if p.returncode else "")):
        r = run([exe])
        check(r.returncode == 0 and "consumer ok" in r.stdout, f"the pkg-config build runs: {r.stdout.strip()}")

    # CMake: find_package(ropetrack-lcmtypes) -> ropetrack::lcmtypes
    build = os.path.join(scratch, "cmake-build")
    p = run([a.cmake, "-S", src, "-B", build, "-G", "Ninja", f"-DCMAKE_PREFIX_PATH={usr}", "-DCMAKE_BUILD_TYPE=Release"])
    if check(p.returncode == 0, "find_package(ropetrack-lcmtypes) from the extracted tree" + (": " + (p.stdout + p.stderr)[-2000:] if p.returncode else "")):
        cache = open(os.path.join(build, "CMakeCache.txt")).read()
        m = re.search(r"^ropetrack-lcmtypes_DIR:PATH=(.*)$", cache, re.M)
        check(m is not None and os.path.realpath(m.group(1)) == os.path.realpath(os.path.join(usr, "share/cmake/ropetrack-lcmtypes")),
              f"found in the extracted tree: {m.group(1) if m else None}")
        p = run([a.cmake, "--build", build])
        if check(p.returncode == 0, "the consumer builds against ropetrack::lcmtypes" + (": " + p.stdout[-2000:] if p.returncode else "")):
            r = run([os.path.join(build, "consumer")])
            check(r.returncode == 0 and "consumer ok" in r.stdout, f"the CMake build runs: {r.stdout.strip()}")
    # A version the package does not satisfy is refused.
    bad = os.path.join(scratch, "bad-version")
    os.makedirs(bad)
    with open(os.path.join(bad, "CMakeLists.txt"), "w") as f:
        f.write("cmake_minimum_required(VERSION 3.22)\nproject(v NONE)\nfind_package(ropetrack-lcmtypes 9.0 REQUIRED)\n")
    p = run([a.cmake, "-S", bad, "-B", os.path.join(bad, "b"), f"-DCMAKE_PREFIX_PATH={usr}"])
    check(p.returncode != 0 and "ropetrack-lcmtypes" in p.stderr, "find_package(ropetrack-lcmtypes 9.0) is refused")


# --- python ----------------------------------------------------------------------------------------
PY_CHECK = r"""
import os, sys
import ropetrack
frame = ropetrack.rgbd_frame_t()
frame.camera.frame_name = "camera_optical"
frame.color.size = 3
frame.color.data = b"\x01\x02\x03"
frame.depth.data = b""  # lcm-gen 1.3's default for a byte array is "" (a str), which Python 3 cannot encode
back = ropetrack.rgbd_frame_t.decode(frame.encode())
assert back.color.data == b"\x01\x02\x03", back.color.data
import bot_core
print("bot_core:", os.path.realpath(bot_core.__file__))
print("fake:", getattr(bot_core, "FAKE_LIBBOT2", False))
print("last sys.path:", sys.path[-1])
"""


def cmd_python(a):
    types = os.path.realpath(a.types)
    top = sorted(n for n in os.listdir(types) if not n.startswith("__"))
    check(top == ["ropetrack"], f"{types} holds {top}: package ropetrack only, no top-level bot_core")
    compat = os.path.join(types, "ropetrack", "_bot_core_compat")
    env = dict(os.environ, PYTHONPATH=types)
    env.pop("PYTHONHOME", None)
    p = run([a.python, "-c", PY_CHECK], env=env, cwd="/")
    out = p.stdout
    if check(p.returncode == 0, "without libbot2: ropetrack.rgbd_frame_t round-trips with the nested bot_core.image_t" + (": " + p.stderr[-1500:] if p.returncode else "")):
        check(f"bot_core: {os.path.join(compat, 'bot_core', '__init__.py')}" in out, f"bot_core comes from ropetrack/_bot_core_compat: {out.strip()}")
        check(f"last sys.path: {compat}" in out, "the fallback is appended at the end of sys.path")
    # A libbot2 bot_core on the path (a fake: our copies with a marker) is used, ours stays out.
    scratch = tempfile.mkdtemp(prefix="ropetrack-py-")
    try:
        fake = os.path.join(scratch, "bot_core")
        shutil.copytree(os.path.join(compat, "bot_core"), fake)
        with open(os.path.join(fake, "__init__.py"), "a") as f:
            f.write("\nFAKE_LIBBOT2 = True\n")
        env = dict(os.environ, PYTHONPATH=types + ":" + scratch)  # ours first on the path, libbot2's after
        env.pop("PYTHONHOME", None)
        p = run([a.python, "-c", PY_CHECK], env=env, cwd="/")
        out = p.stdout
        if check(p.returncode == 0, "with libbot2's bot_core on the path: the types work" + (": " + p.stderr[-1500:] if p.returncode else "")):
            check("fake: True" in out, f"libbot2's bot_core is used even though ropetrack comes first on the path: {out.strip()}")
            check(compat not in out.split("last sys.path:")[-1], "the fallback is not added when libbot2's is there")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build")
    b.add_argument("--cpack", required=True)
    b.add_argument("--config", required=True)
    b.add_argument("--out", required=True)
    lay = sub.add_parser("layout")
    lay.add_argument("--out", required=True)
    lay.add_argument("--source", required=True)
    lay.add_argument("--udev-name", required=True)
    lay.add_argument("--version", required=True)
    s = sub.add_parser("scripts")
    s.add_argument("--out", required=True)
    c = sub.add_parser("consumer")
    c.add_argument("--out", required=True)
    c.add_argument("--source", required=True)
    c.add_argument("--cmake", required=True)
    c.add_argument("--version", required=True)
    py = sub.add_parser("python")
    py.add_argument("--types", required=True)
    py.add_argument("--python", default="/usr/bin/python3")
    a = parser.parse_args()
    {"build": cmd_build, "layout": cmd_layout, "scripts": cmd_scripts, "consumer": cmd_consumer, "python": cmd_python}[a.command](a)
    if FAILURES:
        print(f"{len(FAILURES)} checks failed", file=sys.stderr)
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
