#!/usr/bin/env bash
# Create .venv and install the project with pinned versions. Idempotent: a
# second call only checks that everything is installed.
#
# Python: 3.11, 3.12 or 3.13. PYTHON=python3.13 (a command or a path) chooses
# one; otherwise the operating system's own interpreters (/usr/bin/pythonX.Y,
# the newest supported version first) come before those on PATH (newest
# first): a distribution's build (Debian's here) is made with profile-guided
# optimisation and a statically linked interpreter, pyenv's default build with
# neither, and Debian's 3.11 runs the paper experiment's planners about 6 %
# faster than pyenv's 3.11 and 11 % faster than pyenv's 3.13, with the same
# results (docs/speed.md, "The interpreter"). An existing .venv of another
# Python is kept unless PYTHON names a different one.
# `bash scripts/setup.sh --which` prints the interpreter it would make .venv
# with, and does nothing else (RP2B_OS_BIN stands for /usr/bin in its tests).
#
# torch is pinned as 2.13.0, which a CPU-only build (2.13.0+cpu) also
# satisfies; README.md says how to get one (PIP_EXTRA_INDEX_URL).
# RP2B_NO_TORCH=1 installs everything but torch (a download of several GB
# where no CPU build is at hand): only DQSMODE-literal needs it, and its tests
# are then skipped, saying why.
set -euo pipefail
cd "$(dirname "$0")/.."
SUPPORTED="3.11 3.12 3.13"

version_of() { "$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null; }
# a venv can be made with it (a distribution may ship venv and ensurepip separately)
makes_venvs() { "$1" -c 'import venv, ensurepip' >/dev/null 2>&1; }
supported() { case " $SUPPORTED " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }

if [ -n "${PYTHON:-}" ]; then
  command -v "$PYTHON" >/dev/null 2>&1 || { echo "setup: PYTHON=$PYTHON: no such command; install Python 3.11, 3.12 or 3.13" >&2; exit 2; }
  PY=$PYTHON
else
  PY=
  OS_BIN=${RP2B_OS_BIN:-/usr/bin}
  newest_first=$(printf '%s\n' $SUPPORTED | sort -r -V)
  for c in $(for v in $newest_first; do echo "$OS_BIN/python$v"; done) $(for v in $newest_first; do echo "python$v"; done); do
    v=${c##*python}
    if command -v "$c" >/dev/null 2>&1 && [ "$(version_of "$c")" = "$v" ] && makes_venvs "$c"; then PY=$c; break; fi
  done
  [ -n "$PY" ] || PY=python3
fi
ver=$(version_of "$PY" || true)
if [ -z "$ver" ]; then
  hint=""
  command -v pyenv >/dev/null 2>&1 && hint=" (a pyenv shim runs only for an active version: PYENV_VERSION=3.13.0, or give the interpreter's path)"
  echo "setup: $PY does not run$hint; install Python 3.11, 3.12 or 3.13" >&2
  exit 2
fi
if ! supported "$ver"; then
  echo "setup: $PY is Python ${ver:-?}, which rp2b does not support: install Python 3.11, 3.12 or 3.13 (or set PYTHON=...)" >&2
  exit 2
fi

if [ "${1:-}" = "--which" ]; then
  echo "$PY"
  exit 0
fi

if [ -x .venv/bin/python ]; then
  have=$(version_of .venv/bin/python || true)
  if [ -n "${PYTHON:-}" ] && [ "$have" != "$ver" ]; then
    echo "setup: .venv has Python $have; PYTHON=$PYTHON is $ver: making .venv anew"
    rm -rf .venv
  else
    ver=$have
  fi
fi
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $PY (Python $ver)"
  "$PY" -m venv .venv
fi
# the torch choice is the venv's: a later call without RP2B_NO_TORCH (scripts/test.sh's, say) keeps it
if [ -z "${RP2B_NO_TORCH:-}" ] && [ -f .venv/.rp2b-no-torch ]; then RP2B_NO_TORCH=$(cat .venv/.rp2b-no-torch); fi
RP2B_NO_TORCH=${RP2B_NO_TORCH:-0}
stamp=.venv/.rp2b-installed
want=$( (cat pyproject.toml constraints.txt; echo "no_torch=${RP2B_NO_TORCH:-0}") | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing the pinned packages into .venv (Python $ver)"
  .venv/bin/python -m pip install --quiet --upgrade pip
  if [ "${RP2B_NO_TORCH:-0}" = 1 ]; then
    # every pin but torch (and the CUDA libraries it would pull), then the project itself without
    # its dependencies
    grep -v -i -E '^(torch|nvidia-|triton)' constraints.txt > .venv/constraints-no-torch.txt
    .venv/bin/python - <<'EOF' > .venv/requirements-no-torch.txt
import tomllib
p = tomllib.load(open("pyproject.toml", "rb"))["project"]
deps = p["dependencies"] + p["optional-dependencies"]["test"]
print("\n".join(d for d in deps if not d.lower().startswith("torch")))
EOF
    .venv/bin/python -m pip install --quiet -c .venv/constraints-no-torch.txt -r .venv/requirements-no-torch.txt
    .venv/bin/python -m pip install --quiet --no-deps -e .
  else
    .venv/bin/python -m pip install --quiet -c constraints.txt -e ".[test]"
  fi
  echo "$want" > "$stamp"
  echo "$RP2B_NO_TORCH" > .venv/.rp2b-no-torch
fi
echo "setup: .venv ready (Python $ver$([ "${RP2B_NO_TORCH:-0}" = 1 ] && echo ', without torch'))"
