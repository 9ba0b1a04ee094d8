# Sourced by .ci/import_robots.sh and .ci/robot_table.sh: the venv with the real humanoids from PyPI
# (example-robot-data 6.0.0, icub-models 3.2.0, and pin for the Pinocchio checks) under $VENV (default
# target/pyenv-import, reused); sets PY, ERD (example-robot-data's robots folder) and ICUB (iCubGazeboV2_5's URDF).
VENV=${VENV:-target/pyenv-import}
PY=$VENV/bin/python
if [ ! -x "$PY" ]; then
    python3 -m venv "$VENV"
fi
"$PY" -m pip install --quiet --disable-pip-version-check pin==4.1.0 example-robot-data==6.0.0 icub-models==3.2.0
ERD=$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots | head -1)
ICUB=$("$PY" -c "import icub_models; print(icub_models.get_model_file('iCubGazeboV2_5'))")
