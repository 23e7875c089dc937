#!/usr/bin/env bash
# Sets up MuJoCo for egc's optional `mujoco` feature (README, "MuJoCo"):
#   - a Python virtual environment with the PyPI `mujoco` wheel of the version the
#     `mujoco-rs` crate binds (and `gymnasium` with `imageio` and `packaging`, which its MuJoCo envs
#     import, for the replay test against Hopper-v5);
#   - a link directory holding `libmujoco.so`, the wheel's library under the name the
#     crate's build links against.
# It prints the environment to build and run with, as shell `export` lines on standard
# output (messages go to standard error), so that
#
#   eval "$(scripts/mujoco-setup.sh)"
#   cargo build --release --features mujoco
#
# sets it up and builds egc with MuJoCo. The directory is the first argument, or
# $EGC_MUJOCO_DIR, or ~/.cache/egc-mujoco; running it again reuses what is there.
set -euo pipefail

# The MuJoCo version `mujoco-rs` 7.0.0 binds (its version's `+mj-3.17.0`): the library
# must be that version, or the crate refuses to load a model.
MUJOCO_VERSION=3.17.0
GYMNASIUM_VERSION=1.4.0

dir="${1:-${EGC_MUJOCO_DIR:-$HOME/.cache/egc-mujoco}}"
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
venv="$dir/venv"
lib="$dir/lib"

if [ ! -x "$venv/bin/python" ]; then
  echo "== making a virtual environment in $venv" >&2
  python3 -m venv "$venv" >&2
fi
if ! "$venv/bin/python" -c "import mujoco, gymnasium, imageio, packaging; assert mujoco.__version__ == '$MUJOCO_VERSION'" 2>/dev/null; then
  echo "== installing mujoco $MUJOCO_VERSION and gymnasium $GYMNASIUM_VERSION" >&2
  "$venv/bin/pip" install -q "mujoco==$MUJOCO_VERSION" "gymnasium==$GYMNASIUM_VERSION" imageio packaging >&2
fi
wheel="$("$venv/bin/python" -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))")"
so="$wheel/libmujoco.so.$MUJOCO_VERSION"
if [ ! -f "$so" ]; then
  echo "the mujoco wheel has no $so" >&2
  exit 1
fi
mkdir -p "$lib"
ln -sf "$so" "$lib/libmujoco.so"
ln -sf "$so" "$lib/libmujoco.so.$MUJOCO_VERSION"
echo "== MuJoCo $MUJOCO_VERSION is in $lib; build with --features mujoco" >&2

# The crate's build links against `libmujoco.so` there; the binary finds it there at run
# time; the replay test runs Gymnasium with that Python.
echo "export MUJOCO_DYNAMIC_LINK_DIR='$lib'"
echo "export LD_LIBRARY_PATH='$lib'\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
echo "export EGC_MUJOCO_PYTHON='$venv/bin/python'"
