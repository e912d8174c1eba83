#!/usr/bin/env bash
# The package installed as users install it, then imported by Debian's python3 with no
# PYTHONPATH: (1) cmake --install into a virtual environment's prefix, (2) pip install into
# another (offline, --no-build-isolation, reusing the configured build folder BUILD so that
# nothing compiles twice), (3) cmake --install to /usr/local under DESTDIR, checked to land on
# Debian's sys.path. Each runs predict and a small pack.
#   test_install.sh SOURCE BUILD
set -euo pipefail
source_dir=$1 build=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
unset PYTHONPATH

smoke() {  # smoke PYTHON: import, predict, pack, and where granmod came from
  (cd "$work" && "$1" - <<'PY'
import granmod, numpy as np
assert abs(granmod.predict(6.0, 0.64, 1e6)["bulk_fluctuation_Pa"] / 371.7e6 - 1) < 1e-3  # SPEC 6
p = granmod.pack(n=40, mu_prep=0.3, seed=1)
assert len(p) == 40 and p.provenance["result"]["converged"]
print(granmod.__file__)
PY
  )
}

version=$(sed -n 's/^version = "\([^"]*\)".*/\1/p' "$source_dir/pyproject.toml")
cmake_version=$(sed -n 's/^project(granmod VERSION \([^ ]*\) .*/\1/p' "$source_dir/CMakeLists.txt")
[ "$version" = "$cmake_version" ] || { echo "pyproject.toml says $version, CMakeLists.txt $cmake_version" >&2; exit 1; }

/usr/bin/python3 -m venv --system-site-packages "$work/cmake-env"
cmake --install "$build" --prefix "$work/cmake-env" >/dev/null
where=$(smoke "$work/cmake-env/bin/python")
case "$where" in "$work/cmake-env/lib/python3."*/site-packages/granmod/__init__.py) ;;
  *) echo "cmake --install: granmod imported from $where" >&2; exit 1 ;; esac
[ -f "$(dirname "$where")/py.typed" ] && [ -f "$(dirname "$where")/__init__.pyi" ]

/usr/bin/python3 -m venv --system-site-packages "$work/pip-env"
mkdir "$work/source"  # pip builds in the tree: a copy without the build folders, so the clone stays clean
tar -C "$source_dir" --exclude=./build -cf - . | tar -C "$work/source" -xf -
GRANMOD_CMAKE_BUILD_DIR=$build "$work/pip-env/bin/pip" install --quiet --no-build-isolation --no-index --no-deps \
  "$work/source" >"$work/pip.log" 2>&1 || { cat "$work/pip.log" >&2; exit 1; }
where=$(smoke "$work/pip-env/bin/python")
case "$where" in "$work/pip-env/lib/python3."*/site-packages/granmod/__init__.py) ;;
  *) echo "pip install: granmod imported from $where" >&2; exit 1 ;; esac
"$work/pip-env/bin/pip" show granmod >"$work/show.txt"
grep -q "^Version: $version$" "$work/show.txt"

DESTDIR=$work/root cmake --install "$build" --prefix /usr/local >/dev/null
site=$(/usr/bin/python3 -c 'import sys; print(next(p for p in sys.path if p.startswith("/usr/local/lib/python3")))')
[ -f "$work/root$site/granmod/__init__.py" ] || { echo "cmake --install /usr/local: no granmod in $site" >&2; exit 1; }
echo "installed and imported: cmake --install (venv), pip install (venv), /usr/local ($site)"
