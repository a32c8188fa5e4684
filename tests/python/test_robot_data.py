"""Every example-robot-data URDF that Pinocchio loads with a free flyer, osid loads with the same
nq, nv and total mass (1e-9 relative), with a loader allowance only where the URDF needs one
(recorded below, so that a change of either side shows). Then the by-name loader
`osid.load_robot_data`.
"""
import glob
import os

import pinocchio as pin
import pytest

import osid

MASS_TOL = 1e-9
# URDFs (below robots/) that need an allowance of the loader, and which.
NEEDS = {
    "romeo_description/urdf/romeo.urdf": {"allow_massless"},
    "romeo_description/urdf/romeo_laas_small.urdf": {"allow_massless", "allow_invalid_inertias"},
    "tiago_description/robots/tiago.urdf": {"allow_invalid_inertias"},
    "tiago_description/robots/tiago_dual.urdf": {"allow_invalid_inertias"},
    "tiago_description/robots/tiago_no_hand.urdf": {"allow_invalid_inertias"},
}


def load_osid(path, package_dirs):
    """Loads with no allowance, then with the ones the errors ask for; returns (model, allowances)."""
    used = set()
    for _ in range(3):
        try:
            kw = {k: True for k in used}
            return osid.Model.from_urdf(path, free_flyer=True, package_dirs=package_dirs, **kw), used
        except osid.OsidError as e:
            msg = str(e)
            if "semidefinite" in msg and "allow_invalid_inertias" not in used:
                used.add("allow_invalid_inertias")
            elif "zero mass" in msg and "allow_massless" not in used:
                used.add("allow_massless")
            else:
                raise
    raise AssertionError(f"{path}: still refused with {used}")


def test_every_urdf_pinocchio_loads(erd_dir):
    share = os.path.dirname(os.path.dirname(erd_dir))
    checked, needs = 0, {}
    for path in sorted(glob.glob(os.path.join(erd_dir, "**", "*.urdf"), recursive=True)):
        rel = os.path.relpath(path, erd_dir)
        try:
            pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        except Exception:  # noqa: BLE001 - Pinocchio refuses it (ur3.urdf: a missing include)
            continue
        om, used = load_osid(path, [share])
        assert (om.nq, om.nv) == (pm.nq, pm.nv), rel
        pin_mass = sum(y.mass for y in pm.inertias)
        assert abs(om.mass - pin_mass) <= MASS_TOL * pin_mass, f"{rel}: mass {om.mass} vs {pin_mass}"
        if used:
            needs[rel] = used
        checked += 1
    assert needs == NEEDS
    assert checked >= 68, f"only {checked} URDFs compared"


def test_load_robot_data_by_name(erd_dir):
    romeo = osid.load_robot_data("romeo")
    assert (romeo.nq, romeo.nv, romeo.has_free_flyer) == (62, 61, True)
    ur5 = osid.load_robot_data("ur5", robots_dir=erd_dir)
    assert (ur5.nv, ur5.has_free_flyer) == (6, False)
    names = osid.robot_data_names()
    assert {"talos", "romeo", "icub", "tiago", "go1", "solo12", "ur5", "panda"} <= set(names)
    e = osid.robot_data_entry("tiago", robots_dir=erd_dir)
    assert e["allow_invalid_inertias"] and os.path.isfile(e["urdf"])
    with pytest.raises(osid.OsidError, match="unknown example-robot-data robot"):
        osid.load_robot_data("hrp7")


def test_invalid_inertia_needs_the_option(erd_dir):
    path = os.path.join(erd_dir, "tiago_description", "robots", "tiago.urdf")
    with pytest.raises(osid.OsidError, match="base_antenna_left_link"):
        osid.Model.from_urdf(path)
    assert osid.Model.from_urdf(path, allow_invalid_inertias=True).nv == 54
