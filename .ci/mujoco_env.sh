# Sourced by .ci/run and .ci/compare_engines.sh: PyPI's mujoco==3.17.0 (pinned) in a venv under target/pyenv-mujoco,
# whose libmujoco.so.3.17.0 the cargo feature `mujoco` links dynamically. Exports MUJOCO_PY (the venv's python),
# MUJOCO_DYNAMIC_LINK_DIR (read by mujoco-rs's build script) and LD_LIBRARY_PATH (a featured binary needs it to
# start). Needs network access to PyPI the first time.
MUJOCO_VENV=target/pyenv-mujoco
MUJOCO_PY=$MUJOCO_VENV/bin/python
[ -x "$MUJOCO_PY" ] || python3 -m venv "$MUJOCO_VENV"
if ! "$MUJOCO_PY" -c 'import mujoco, sys; sys.exit(mujoco.__version__ != "3.17.0")' 2>/dev/null; then
    "$MUJOCO_PY" -m pip install --quiet --disable-pip-version-check mujoco==3.17.0
fi
MUJOCO_DYNAMIC_LINK_DIR=$("$MUJOCO_PY" -c 'import mujoco, os; print(os.path.dirname(os.path.abspath(mujoco.__file__)))')
ln -sf libmujoco.so.3.17.0 "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so"
LD_LIBRARY_PATH="$MUJOCO_DYNAMIC_LINK_DIR${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export MUJOCO_PY MUJOCO_DYNAMIC_LINK_DIR LD_LIBRARY_PATH
