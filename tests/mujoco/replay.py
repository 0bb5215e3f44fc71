#!/usr/bin/env python3
"""Replays a humanoidc program in MuJoCo: the independent check of the
project simulator (docs/runtime.md, "Replaying a program in MuJoCo").

Input: the MJCF and the replay file that `humanoidc export --mjcf PROGRAM
-o ROBOT.xml` writes (ROBOT.xml and ROBOT.replay.json). The replay file
holds the walker's setpoints at the control rate, the drives (PD gains,
DC motor and gear) and the run's bounds; `humanoid_runtime::mjcf` documents
both files.

The drive law is the project simulator's (runtime/src/sim/motor.rs): on
each board tick at the control rate, with setpoint q_d, position q and
speed dq, tau_d = kp (q_d - q) + kd (dq_d - dq), dq_d the setpoint's change
over the tick; the board sets U = R tau_d / (K G) + K G dq, clipped to the
supply, and holds it; on every physics step the current is
i = (U - K G dq) / R clipped to the current limit, and the joint torque
K G i goes to the joint's actuator. The run is judged as
runtime/src/sim/run.rs judges it: a fall is a torso tilt beyond the bound
or the origin of a link other than a foot's below the clearance, checked on
every control tick; steps and distance count from the program start (the
end of the activation ramp), tracking errors compare the setpoint of a
tick with the joint angle at that tick.

Prints a summary (and, with --compare run.json from `humanoidc run ... -o
DIR`, the project simulator's figures beside it); --json FILE writes the
figures; --viewer shows the run in MuJoCo's viewer. Exit 0 when every step
was walked, 1 on a fall, 2 on unusable input.
"""

import argparse
import json
import math
import os
import sys
import time

import mujoco
import numpy as np

REPLAY_FORMAT = "humanoid-mujoco-replay"


def load(xml_path, replay_path):
    model = mujoco.MjModel.from_xml_path(xml_path)
    with open(replay_path, encoding="utf-8") as f:
        replay = json.load(f)
    if replay.get("format") != REPLAY_FORMAT or replay.get("version") != 1:
        raise ValueError(f"{replay_path}: not a version 1 {REPLAY_FORMAT} file")
    return model, replay


class Drives:
    """The joints' board channels and motors, as arrays over the joints."""

    def __init__(self, model, joints):
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j["name"]) for j in joints]
        aid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, j["name"]) for j in joints]
        missing = [j["name"] for j, i, a in zip(joints, jid, aid) if i < 0 or a < 0]
        if missing:
            raise ValueError(f"the MJCF has no joint or actuator named {missing}")
        self.qadr = np.array([model.jnt_qposadr[i] for i in jid])
        self.dadr = np.array([model.jnt_dofadr[i] for i in jid])
        self.act = np.array(aid)
        self.kp = np.array([j["gains"]["kp"] for j in joints])
        self.kd = np.array([j["gains"]["kd"] for j in joints])
        # A joint without motor data is an ideal torque source: the PD torque
        # of the board tick, clipped to the torque bound, held to the next.
        self.ideal = np.array([j["motor"] is None for j in joints])
        unit = {"resistance": 1.0, "torque_constant": 1.0, "gear_ratio": 1.0,
                "supply_voltage": np.inf, "current_limit": np.inf}
        m = [j["motor"] or unit for j in joints]
        self.r = np.array([x["resistance"] for x in m])
        self.kg = np.array([x["torque_constant"] * x["gear_ratio"] for x in m])
        self.u_max = np.array([x["supply_voltage"] for x in m])
        self.i_max = np.array([x["current_limit"] for x in m])
        self.tau_max = np.array([j["tau_max"] for j in joints])
        self.voltage = np.zeros(len(joints))
        self.current = np.zeros(len(joints))
        self.torque = np.zeros(len(joints))
        self.prev_setpoint = None

    def board_tick(self, data, setpoint, period):
        q = data.qpos[self.qadr]
        dq = data.qvel[self.dadr]
        if self.prev_setpoint is None:
            dq_d = np.zeros_like(setpoint)
        else:
            dq_d = (setpoint - self.prev_setpoint) / period
        self.prev_setpoint = setpoint.copy()
        tau_d = self.kp * (setpoint - q) + self.kd * (dq_d - dq)
        u = self.r * tau_d / self.kg + self.kg * dq
        self.voltage = np.clip(u, -self.u_max, self.u_max)
        self.torque = np.clip(tau_d, -self.tau_max, self.tau_max)

    def apply(self, data):
        """Sets the joint torques of one physics step."""
        dq = data.qvel[self.dadr]
        current = np.clip((self.voltage - self.kg * dq) / self.r, -self.i_max, self.i_max)
        self.current = np.where(self.ideal, 0.0, current)
        data.ctrl[self.act] = np.where(self.ideal, self.torque, self.kg * current)


def run(model, replay, data, viewer=None):
    """Runs the replay on `data` (shown in `viewer`, a passive viewer of
    `data`, when given) and returns the figures."""
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, replay["start_key"])
    if key < 0:
        raise ValueError(f"the MJCF has no keyframe {replay['start_key']!r}")
    mujoco.mj_resetDataKeyframe(model, data, key)
    model.opt.timestep = replay["timestep"]
    mujoco.mj_forward(model, data)
    drives = Drives(model, replay["joints"])
    setpoints = np.array(replay["setpoints"], dtype=float)
    period = 1.0 / replay["control_rate_hz"]
    dt = model.opt.timestep
    every = max(1, round(period / dt))
    if abs(every * dt - period) > 1e-9 * period:
        raise ValueError(f"control period {period} s is not a whole number of {dt} s steps")
    # The root body carries the torso: the free or planar root's body.
    root = model.jnt_bodyid[0] if model.njnt > 0 and model.jnt_dofadr[0] == 0 else 1
    feet = set(replay["foot_links"])
    sites = [s for s in range(model.nsite) if model.site(s).name not in feet]
    half = replay["half_period"]
    t0 = replay["run_start"]
    t_end = replay["t_end"]
    n = len(replay["joints"])
    max_err = np.zeros(n)
    sq_err = np.zeros(n)
    peak_current = np.zeros(n)
    samples = 0
    max_tilt = 0.0
    sq_roll = 0.0
    x0 = None
    fall = None
    t_stop = 0.0
    k = 0
    wall = time.monotonic()
    while data.time < t_end:
        if k % every == 0:
            tick = min(k // every, len(setpoints) - 1)
            t = data.time
            sp = setpoints[tick]
            rot = data.xmat[root].reshape(3, 3)
            if t >= t0 - 1e-9:
                if x0 is None:
                    x0 = data.xpos[root].copy()
                e = np.abs(sp - data.qpos[drives.qadr])
                max_err = np.maximum(max_err, e)
                sq_err += e * e
                peak_current = np.maximum(peak_current, np.abs(drives.current))
                samples += 1
                roll = math.atan2(rot[2, 1], rot[2, 2])
                sq_roll += roll * roll
            tilt = math.acos(max(-1.0, min(1.0, rot[2, 2])))
            max_tilt = max(max_tilt, tilt)
            if tilt > replay["tilt_bound"]:
                fall = {"t": t, "reason": f"torso tilt {tilt:.3f} rad beyond {replay['tilt_bound']:.3f}"}
            elif sites:
                z = data.site_xpos[sites, 2]
                i = int(np.argmin(z))
                if z[i] < replay["ground_clearance"]:
                    name = model.site(sites[i]).name
                    fall = {"t": t, "reason": f"link {name} touched the ground (z = {z[i]:.4f} m)"}
            if fall is not None:
                t_stop = t
                break
            drives.board_tick(data, sp, period)
            if viewer is not None:
                if not viewer.is_running():
                    break
                viewer.sync()
                # Real time.
                lag = data.time - (time.monotonic() - wall)
                if lag > 0:
                    time.sleep(lag)
        drives.apply(data)
        mujoco.mj_step(model, data)
        k += 1
        t_stop = data.time
    steps = 0 if t_stop < t0 else min(replay["steps"], int(math.floor((t_stop - t0) / half + 1e-9)))
    p = data.xpos[root]
    if x0 is None:
        x0 = p.copy()
    joints = [
        {
            "name": j["name"],
            "max_error": float(max_err[i]),
            "rms_error": float(math.sqrt(sq_err[i] / max(samples, 1))),
            "peak_current": float(peak_current[i]),
        }
        for i, j in enumerate(replay["joints"])
    ]
    return {
        "simulator": f"mujoco {mujoco.__version__}",
        "steps_requested": replay["steps"],
        "steps_completed": steps,
        "duration": float(data.time),
        "distance": float(p[0] - x0[0]),
        "lateral": float(p[1] - x0[1]),
        "fall": fall,
        "max_tilt": max_tilt,
        "rms_roll": math.sqrt(sq_roll / max(samples, 1)),
        "joints": joints,
    }


def summary(report, compare=None):
    cols = [("MuJoCo", report)] + ([("project sim", compare)] if compare else [])
    lines = [f"{'':28}" + "".join(f"{c:>16}" for c, _ in cols)]

    def row(label, fn):
        lines.append(f"{label:<28}" + "".join(f"{fn(r):>16}" for _, r in cols))

    row("steps completed", lambda r: f"{r['steps_completed']}/{r['steps_requested']}")
    row("distance [m]", lambda r: f"{r['distance']:.4f}")
    row("lateral [m]", lambda r: f"{r['lateral']:.4f}")
    row("max tilt [rad]", lambda r: f"{r['max_tilt']:.4f}")
    row("RMS roll [rad]", lambda r: f"{r['rms_roll']:.4f}")
    for j in report["joints"]:
        name = j["name"]

        def rms(r, name=name):
            for x in r["joints"]:
                if x["name"] == name:
                    return f"{x['rms_error']:.5f}"
            return "-"

        row(f"{name} RMS err [rad]", rms)
    for label, r in cols:
        f = r.get("fall")
        lines.append(f"fall ({label}): " + ("none" if not f else f"at {f['t']:.3f} s: {f['reason']}"))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mjcf", help="MJCF written by `humanoidc export --mjcf`")
    ap.add_argument("--replay", help="replay file (default: the MJCF's name with .replay.json)")
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--compare", help="run.json of `humanoidc run ... -o DIR`, printed beside")
    ap.add_argument("--viewer", action="store_true", help="show the run in MuJoCo's viewer")
    args = ap.parse_args()
    replay_path = args.replay
    if replay_path is None:
        stem = args.mjcf[:-4] if args.mjcf.endswith(".xml") else args.mjcf
        replay_path = stem + ".replay.json"
    try:
        model, replay = load(args.mjcf, replay_path)
        compare = None
        if args.compare:
            with open(args.compare, encoding="utf-8") as f:
                compare = json.load(f)
        if args.viewer:
            from mujoco import viewer

            data = mujoco.MjData(model)
            with viewer.launch_passive(model, data) as v:
                report = run(model, replay, data, v)
                v.close()
                deadline = time.monotonic() + 5.0
                while v.is_running() and time.monotonic() < deadline:
                    time.sleep(0.05)
        else:
            report = run(model, replay, mujoco.MjData(model))
    except (OSError, ValueError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(summary(report, compare))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
    code = 0 if report["fall"] is None and report["steps_completed"] == report["steps_requested"] else 1
    if args.viewer:
        # The viewer's GL teardown at interpreter exit can crash (seen under
        # Xvfb: GLXBadDrawable, a segmentation fault); everything is
        # written, so end without it.
        sys.stdout.flush()
        os._exit(code)
    return code


if __name__ == "__main__":
    sys.exit(main())
