#!/usr/bin/env python3
"""Prints, as JSON, what MuJoCo computes for an MJCF at one configuration:
the total mass, the joint-space mass matrix (armature included) and the
world position of every site (the exporter puts one at each link frame).
runtime/tests/mujoco.rs compares them with the dynamics model.

Usage: model_check.py MODEL.xml QPOS_JSON (a JSON list of nq numbers).
"""

import json
import sys

import mujoco
import numpy as np


def figures(model, qpos):
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, m)
    return {
        "total_mass": float(np.sum(model.body_mass)),
        "mass_matrix": m.tolist(),
        "sites": {model.site(i).name: data.site_xpos[i].tolist() for i in range(model.nsite)},
    }


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    model = mujoco.MjModel.from_xml_path(sys.argv[1])
    qpos = np.array(json.loads(sys.argv[2]), dtype=float)
    if qpos.shape != (model.nq,):
        print(f"error: qpos has {qpos.size} values, the model nq = {model.nq}", file=sys.stderr)
        return 2
    json.dump(figures(model, qpos), sys.stdout)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
