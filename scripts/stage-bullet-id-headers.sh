#!/usr/bin/env bash
# Stages the headers of Bullet's inverse-dynamics libraries (BulletInverseDynamics and
# Extras/InverseDynamics) into <dest-dir>, matching the installed libbullet-dev version.
#
# Why: Debian's libbullet-extras-dev ships libBulletInverseDynamics[Utils][-float64].so but none of
# their .hpp headers (Bullet's install rule copies only *.h). The same version's headers are in the
# Debian `bullet` source package, which `apt-get source` fetches from the Debian archive with a
# private sources list and private state/cache directories: the system's apt configuration and
# lists are never touched. Beside the staged folders we put symlinks to the installed
# /usr/include/bullet/{LinearMath,BulletDynamics,BulletCollision,Bullet3Common}, because the staged
# headers include those by relative path ("../../LinearMath/...", "Bullet3Common/...").
#
# Usage: stage-bullet-id-headers.sh <dest-dir>
# Idempotent: when <dest-dir>/.staged-<version> exists nothing is downloaded.
# Needs: apt-get, dpkg-source (dpkg-dev), network access to the Debian archive, libbullet-dev.
set -euo pipefail

die() { echo "stage-bullet-id-headers: error: $*" >&2; exit 1; }

[ $# -eq 1 ] || die "usage: $0 <dest-dir>"
dest=$1
bullet_include=/usr/include/bullet

version=$(dpkg-query -W -f='${Version}' libbullet-dev 2>/dev/null) ||
  die "libbullet-dev is not installed (run scripts/setup.sh)"
[ -n "$version" ] || die "cannot read the version of libbullet-dev"
stamp="$dest/.staged-$version"
if [ -f "$stamp" ]; then
  exit 0
fi
command -v apt-get >/dev/null || die "apt-get not found"
command -v dpkg-source >/dev/null || die "dpkg-source not found (install dpkg-dev: scripts/setup.sh)"
for dir in LinearMath BulletDynamics BulletCollision Bullet3Common; do
  [ -d "$bullet_include/$dir" ] || die "$bullet_include/$dir missing (libbullet-dev incomplete?)"
done

# The archive URI the machine already uses (deb822 or one-line format), else Debian's default.
uri=""
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  uri=$(awk '/^URIs:/ {print $2; exit}' "$f")
  [ -n "$uri" ] && break
done
if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
  uri=$(awk '$1 == "deb" { for (i = 2; i <= NF; i++) if ($i ~ /^https?:/) { print $i; exit } }' \
        /etc/apt/sources.list)
fi
[ -n "$uri" ] || uri=http://deb.debian.org/debian
suite=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
[ -f "$keyring" ] || die "$keyring missing (package debian-archive-keyring)"

work=$(mktemp -d "${TMPDIR:-/tmp}/ropetrack-bullet-src.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/lists/partial" "$work/cache/archives/partial" "$work/src"
echo "deb-src [signed-by=$keyring] $uri $suite main" >"$work/sources.list"
apt_opts=(
  -o "Dir::Etc::SourceList=$work/sources.list"
  -o "Dir::Etc::SourceParts=/dev/null"
  -o "Dir::State::Lists=$work/lists"
  -o "Dir::Cache=$work/cache"
  -o "Debug::NoLocking=1"
  -o "APT::Sandbox::User=$(id -un)"
)
echo "stage-bullet-id-headers: fetching Debian source package bullet=$version from $uri $suite"
apt-get -q "${apt_opts[@]}" update >"$work/update.log" 2>&1 ||
  { cat "$work/update.log" >&2; die "apt-get update with the private source list failed"; }
(cd "$work/src" && apt-get -q "${apt_opts[@]}" source "bullet=$version") >"$work/source.log" 2>&1 ||
  { cat "$work/source.log" >&2; die "apt-get source bullet=$version failed"; }

tree=$(find "$work/src" -mindepth 1 -maxdepth 1 -type d -name 'bullet*' | head -n1)
[ -n "$tree" ] || die "apt-get source produced no source tree"
id_src="$tree/src/BulletInverseDynamics"
utils_src="$tree/Extras/InverseDynamics"
[ -f "$id_src/MultiBodyTree.hpp" ] || die "$id_src/MultiBodyTree.hpp not in the source package"
[ -f "$utils_src/btMultiBodyTreeCreator.hpp" ] || die "btMultiBodyTreeCreator.hpp not in the source package"

# Stage into a fresh folder, then move it in place, so that an interrupted run leaves no half tree.
staging="$work/stage"
mkdir -p "$staging/BulletInverseDynamics/details" "$staging/InverseDynamics"
cp "$id_src"/*.hpp "$staging/BulletInverseDynamics/"
cp "$id_src"/details/*.hpp "$staging/BulletInverseDynamics/details/"
cp "$utils_src"/*.hpp "$utils_src"/*.h "$staging/InverseDynamics/"
for dir in LinearMath BulletDynamics BulletCollision Bullet3Common; do
  ln -s "$bullet_include/$dir" "$staging/$dir"
done
mkdir -p "$dest"
for entry in BulletInverseDynamics InverseDynamics LinearMath BulletDynamics BulletCollision Bullet3Common; do
  rm -rf "${dest:?}/$entry"
  mv "$staging/$entry" "$dest/$entry"
done
rm -f "$dest"/.staged-*
touch "$stamp"
echo "stage-bullet-id-headers: staged Bullet $version inverse-dynamics headers in $dest"
