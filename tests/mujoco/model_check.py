#!/usr/bin/env python3
"""Prints, as JSON, what MuJoCo computes for an MJCF at one configuration:
the total mass, the joint-space mass matrix (armature included), the
world position of every site (the exporter puts one at each link frame)
and of every sole geom (`sole:LINK`): a box's four bottom corners, in the
order (+x, +y), (+x, -y), (-x, +y), (-x, -y) of its own axes, or a
sphere's centre. runtime/tests/mujoco.rs compares them with the dynamics
model.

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
    soles = {}
    for g in range(model.ngeom):
        name = model.geom(g).name
        if not name.startswith("sole:"):
            continue
        p, r, size = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            corners = [(sx, sy) for sx in (1, -1) for sy in (1, -1)]
            soles[name[5:]] = [(p + r @ np.array([sx * size[0], sy * size[1], -size[2]])).tolist()
                               for sx, sy in corners]
        else:
            soles[name[5:]] = [p.tolist()]
    return {
        "total_mass": float(np.sum(model.body_mass)),
        "soles": soles,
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
