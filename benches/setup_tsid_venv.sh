#!/usr/bin/env bash
# Creates the TSID venv used by benches/compare_tsid.py (idempotent: does nothing when it is
# already complete and working). Not part of scripts/test: libtsid compiles from source for about
# 6 minutes.
#
#   benches/setup_tsid_venv.sh            # creates <repo>/.venv-tsid
#   TSID_VENV=/some/dir benches/setup_tsid_venv.sh
#
# It installs tsid 1.10.0, pin==4.0.0, libpinocchio==4.0.0 and example-robot-data, with a
# constraints file (PIP_CONSTRAINT) pinning pin and libpinocchio to 4.0.0. pin 4.1 breaks the tsid
# 1.10 bindings wheel (MemoryError or "free(): invalid pointer"), and so does a libtsid compiled
# against libpinocchio 4.1. libtsid has no wheel: it compiles from source. Here (pip 26.3) a plain
# `pip install tsid` with PIP_CONSTRAINT set built it in an isolated environment that did not
# get the pin (newer pips take build constraints apart, --build-constraint): it compiled against
# libpinocchio 4.1 and RobotWrapper crashed. So libtsid is built without build isolation,
# against the venv's own libpinocchio 4.0.0 (its build tools: cmeel[build], cmeel-eigen and the
# [build] extras of libpinocchio and eiquadprog go into the venv first), then the tsid wheel.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${TSID_VENV:-$root/.venv-tsid}"
py="$venv/bin/python"

# Imports, versions, the model file, and a RobotWrapper built from it plus one computeProblemData:
# a libtsid compiled against another pinocchio than the bindings fails there.
check_py='
import os, sys
import numpy as np
import pinocchio, tsid
assert pinocchio.__version__ == "4.0.0", pinocchio.__version__
site = [p for p in sys.path if p.endswith("site-packages")][0]
robots = os.path.join(site, "cmeel.prefix/share/example-robot-data/robots")
urdf = os.path.join(robots, "talos_data/robots/talos_reduced.urdf")
assert os.path.isfile(urdf), urdf
assert hasattr(tsid, "SolverHQuadProgFast") and hasattr(tsid, "TaskJointPosVelAccBounds")
robot = tsid.RobotWrapper(urdf, [robots], pinocchio.JointModelFreeFlyer(), False)
assert robot.nv == 38, robot.nv
form = tsid.InverseDynamicsFormulationAccForce("tsid", robot, False)
form.computeProblemData(0.0, pinocchio.neutral(robot.model()), np.zeros(robot.nv))
'
check() {
    [ -x "$py" ] && OMP_NUM_THREADS=1 "$py" -c "$check_py" >/dev/null 2>&1
}

if check; then
    echo "TSID venv ready: $venv"
    exit 0
fi

[ -x "$py" ] || python3 -m venv "$venv"
constraints="$venv/tsid-constraints.txt"
printf 'pin==4.0.0\nlibpinocchio==4.0.0\n' > "$constraints"
export PIP_CONSTRAINT="$constraints"
# libtsid's cmeel build: 2 compile jobs (the machine has 2 cores; cmeel's default is 4) and no
# ctest run after the build (override either through the environment). cmake comes from the venv.
export CMEEL_JOBS="${CMEEL_JOBS:-2}" CMEEL_RUN_TESTS="${CMEEL_RUN_TESTS:-OFF}" PATH="$venv/bin:$PATH"
"$py" -m pip install --upgrade pip
"$py" -m pip install pin==4.0.0 "libpinocchio[build]==4.0.0" "eiquadprog[build]" "cmeel[build]" cmeel-eigen example-robot-data
# --no-cache-dir: a libtsid wheel cached from a build against another pinocchio would be reused;
# --force-reinstall: we only get here when the venv does not work, e.g. such a libtsid installed.
"$py" -m pip install --no-build-isolation --no-cache-dir --force-reinstall --no-deps libtsid==1.10.0
"$py" -m pip install tsid==1.10.0
if ! check; then
    echo "TSID venv $venv is incomplete or broken after the install (see the pip output above)" >&2
    exit 1
fi
echo "TSID venv ready: $venv"
