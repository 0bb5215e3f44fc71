#!/usr/bin/env python3
"""Writes tests/cases/errors/*.gait: one mutation of tests/cases/ok/mini.gait
per error class, and tests/cases/warnings/*.gait for warnings. Each case starts with `// expect: CODE @ line N` (N counts
the header lines; `only` after it for a case that must give that one
diagnostic, as every warning case does) and a line saying what is wrong. Re-run after editing the
base spec; the snapshots then need `cargo insta review`."""
import pathlib

here = pathlib.Path(__file__).resolve().parent.parent
base = (here / "ok" / "mini.gait").read_text()

# name, code, what, [(old, new)], marker of the expected line (default: new text)
C = []
def case(name, code, what, edits, at=None, only=False):
    C.append((name, code + (" only" if only else ""), what, edits, at))

case("syntax_missing_brace", "E0001", "a block header without `{`", [("foot left {\n", "foot left\n")], "foot left")
case("syntax_stray_character", "E0001", "a stray character after a value", [("nodes 10\n", "nodes 10 @\n")])
case("syntax_unclosed_string", "E0001", "a string without its closing quote", [('urdf "../robots/mini.urdf"', 'urdf "../robots/mini.urdf')])
case("syntax_two_broken_items", "E0001", "two broken blocks, both reported", [("step 8 cm", "step 8 cm )"), ("rate 250 Hz", "rate 250 Hz ]")], "step 8 cm )")
case("unknown_block", "E0002", "a misspelt block kind", [("solver {", "solvr {")])
case("unknown_setting", "E0003", "a misspelt setting", [("    mu_t 0.7\n    mu_d 0.1\n}\n\nfoot right", "    mu_tt 0.7\n    mu_d 0.1\n}\n\nfoot right")], "mu_tt")
case("missing_urdf", "E0004", "a robot without `urdf`", [('    urdf "../robots/mini.urdf"\n', "")], "robot mini")
case("leg_reach_without_hip", "E0023", "leg reach on a foot without `hip`", [("    link l_foot\n    hip pelvis\n", "    link l_foot\n")], "leg_reach")
case("duplicate_setting", "E0005", "`step` given twice", [("step 8 cm\n", "step 8 cm\n    step 9 cm\n")], "step 9 cm")
case("duplicate_robot", "E0005", "two robot blocks", [("foot left {", 'robot other {\n    urdf "../robots/mini.urdf"\n}\n\nfoot left {')], "robot other")
case("wrong_value_form", "E0006", "a link given as a string", [("link l_foot", 'link "l_foot"')])
case("unknown_option", "E0007", "an unknown base kind", [("base floating", "base flying")])
case("include_missing", "E0008", "an include that does not exist", [("robot mini {", 'include "nothere.gait"\n\nrobot mini {')], "include")
case("urdf_missing", "E0100", "a URDF path that does not exist", [('"../robots/mini.urdf"', '"../robots/nothere.urdf"')])
case("urdf_invalid", "E0101", "a malformed URDF", [('"../robots/mini.urdf"', '"../robots/broken.urdf"')], only=True)
case("unknown_joint", "E0102", "a misspelt joint name", [("hold waist_z", "hold wasit_z")])
case("unknown_link", "E0103", "a misspelt link name", [("link l_foot", "link l_fot")])
case("unknown_foot", "E0104", "a misspelt foot name", [("contact right\n", "contact rigth\n")])
case("unknown_phase", "E0105", "a misspelt phase name", [("phases dls", "phases dsl")])
case("unknown_cost_term", "E0106", "a misspelt cost term", [("fri_deviation", "fri_deviaton")])
case("unknown_constraint", "E0107", "a misspelt constraint kind", [("friction_cone", "friction_con")])
case("unknown_name_in_profile", "E0108", "an unknown name in a profile", [("t / T)", "t / Tsls)")])
case("unknown_function", "E0109", "an unknown function", [("sin(", "sine(")])
case("duplicate_foot", "E0110", "two feet of the same name", [("foot right {", "foot left {")], "foot left {\n    link r_foot")
case("duplicate_phase", "E0111", "two phases of the same name", [("phase dls {", "phase sls {")], "phase sls {\n        contact left right")
case("duplicate_constraint", "E0112", "two constraints of the same name", [("constraint reach {", "constraint friction {")], "constraint friction {\n    phases all\n    leg_reach")
case("duplicate_cost_term", "E0113", "a cost term given twice", [("0.1 * fri_deviation", "0.1 * joule_loss")])
case("joint_held_twice", "E0114", "a joint held twice", [("hold waist_z = 0 deg\n", "hold waist_z = 0 deg\n    hold waist_z = 5 deg\n")], "hold waist_z = 5 deg")
case("pattern_matches_nothing", "E0115", "a pattern matching no joint", [("joint *_knee", "joint *_elbow")])
case("hold_fixed_joint", "E0116", "holding a fixed joint", [("hold waist_z = 0 deg\n", "hold waist_z = 0 deg\n    hold l_ankle = 0 deg\n")], "hold l_ankle")
case("wrong_dimension", "E0200", "a step length in seconds", [("step 8 cm", "step 8 s")])
case("wrong_dimension_profile", "E0200", "a swing height profile in seconds", [("1 cm * sin", "1 s * sin")])
case("wrong_dimension_sum", "E0200", "adding a length and a plain number", [("1 cm * sin(pi * t / T)", "1 cm * sin(pi * t / T) + 2")])
case("wrong_dimension_torque", "E0200", "a torque constant in ohm", [("torque_constant 0.04 Nm/A", "torque_constant 0.04 ohm")])
case("negative_friction", "E0202", "a negative friction coefficient", [("    mu_t 0.7\n    mu_d 0.1\n}\n\nmirror", "    mu_t -0.7\n    mu_d 0.1\n}\n\nmirror")], "mu_t -0.7", only=True)
case("too_few_nodes", "E0203", "a phase with one node", [("nodes 5", "nodes 1")], "nodes 1\n")
case("fraction_over_100", "E0204", "a phase fraction over 100 %", [("80% .. 85%", "80% .. 120%")])
case("negative_weight", "E0205", "a negative cost weight", [("0.5 * joule_loss", "-0.5 * joule_loss")])
case("non_positive_step", "E0206", "a step length of zero", [("step 8 cm", "step 0 cm")])
case("lower_above_upper", "E0207", "position bounds in the wrong order", [("position 0 deg .. 100 deg", "position 100 deg .. 0 deg")])
case("held_outside_limits", "E0208", "a joint held outside its URDF limits", [("hold waist_z = 0 deg", "hold waist_z = 90 deg")])
case("not_a_whole_number", "E0209", "a fractional iteration limit", [("tolerance 1e-5\n", "tolerance 1e-5\n    max_iterations 10.5\n")], "max_iterations")
case("leaves_without_liftoff", "E0300", "a foot leaves contact without a lift-off", [("        contact left right\n", "        contact left\n")], "phase dls")
case("touchdown_in_contact", "E0301", "touchdown of the stance foot", [("event touchdown left", "event touchdown right")])
case("liftoff_not_in_contact", "E0302", "lift-off of the swing foot", [("    event touchdown left impact inelastic\n", "    event liftoff left\n    event touchdown left impact inelastic\n")], "event liftoff left")
case("contact_without_touchdown", "E0303", "a foot lands without a touchdown event", [("    event touchdown left impact inelastic\n", "")], "phase dls")
case("cycle_does_not_close", "E0304", "the end of the half-stride does not map to its start", [("event liftoff right force zero", "event liftoff left force zero")], "phase dls")
case("fractions_do_not_fit", "E0305", "phase fractions that cannot sum to 100 %", [("15% .. 20%", "25% .. 30%")])
case("event_before_phase", "E0306", "an event before the first phase", [("    phase sls {", "    event liftoff left\n    phase sls {")], "event liftoff left")
case("mirror_mapped_twice", "E0400", "a joint mapped to two images", [("pair left <-> right\n", "pair left <-> right\n    map l_knee -> r_hip_x\n")], "map l_knee")
case("mirror_one_way", "E0400", "a one-way mirror map", [("pair l_* <-> r_*", "map l_* -> r_*")])
case("mirror_axes_differ", "E0401", "paired joints with different axes", [('"../robots/mini.urdf"', '"../robots/mini_bad_axis.urdf"')], "pair l_*")
case("mirror_limits_differ", "E0402", "paired joints with limits that do not mirror", [('"../robots/mini.urdf"', '"../robots/mini_bad_limits.urdf"')], "pair l_*")
case("mirror_unmapped_joint", "E0403", "joints left out of the mirror map", [("    pair l_* <-> r_*\n", "")], "mirror {")
case("mirror_no_counterpart", "E0404", "a left joint without a right counterpart", [('"../robots/mini.urdf"', '"../robots/mini_toe.urdf"')], "pair l_*")
case("periodic_without_mirror", "E0405", "periodicity through a mirror map that is not there", [("mirror {\n    pair l_* <-> r_*\n    pair left <-> right\n}\n\n", "")], "map mirror")
case("swing_constraint_on_stance_foot", "E0500", "a swing height on the stance foot", [("swing_height left", "swing_height right")])
case("liftoff_force_wrong_foot", "E0501", "the lift-off force on a foot that stays down", [("liftoff_force right", "liftoff_force left")])
case("joule_loss_without_motors", "E0502", "the Joule-loss cost without motor data", [("    motor * {\n        resistance 4 ohm\n        gear_ratio 100\n        torque_constant 0.04 Nm/A\n    }\n", "")], "joule_loss")
case("cop_on_point_foot", "E0503", "a CoP constraint on a point foot", [("    link r_foot\n    hip pelvis\n    sole 10 cm x 6 cm\n", "    link r_foot\n    hip pelvis\n    point\n"), ("cost {", "constraint cop {\n    phases all\n    cop_in_sole\n}\n\ncost {")], "cop_in_sole")
case("gain_not_positive_definite", "E0504", "a Jacobi gain that is not positive definite", [("    rate 250 Hz\n", "    rate 250 Hz\n    task hip {\n        com\n        directions x y\n        gain [2 Hz, -1 Hz]\n    }\n")], "gain [")
case("keyframes_out_of_order", "E0505", "compensation keyframes out of time order", [("    rate 250 Hz\n", "    rate 250 Hz\n    task hip {\n        com\n        directions x\n        gain [2 Hz]\n    }\n    compensation hip {\n        keyframe 0 s [0 cm]\n        keyframe 0.3 s [1 cm]\n        keyframe 0.2 s [0 cm]\n    }\n")], "0.2 s")
case("vector_wrong_length", "E0506", "a sole offset with two components", [("    link l_foot\n", "    link l_foot\n    offset [0 cm, 1 cm]\n")], "offset")
case("urdf_missing_parent", "E0118", "a joint whose parent link the URDF does not have", [('"../robots/mini.urdf"', '"../robots/mini_missing_parent.urdf"')], only=True)
case("urdf_two_parents", "E0118", "a link that is the child of two joints", [('"../robots/mini.urdf"', '"../robots/mini_two_parents.urdf"')], only=True)
case("urdf_cycle", "E0118", "two links joined to each other and not to the root", [('"../robots/mini.urdf"', '"../robots/mini_cycle.urdf"')], only=True)
case("urdf_infinite_mass", "E0119", "a link with an infinite mass", [('"../robots/mini.urdf"', '"../robots/mini_inf_mass.urdf"')], only=True)
case("urdf_inverted_limit", "E0121", "a joint whose lower limit is above its upper one", [('"../robots/mini.urdf"', '"../robots/mini_inverted_limit.urdf"')], only=True)
case("urdf_zero_velocity", "E0122", "a zero velocity limit that the bounds use", [('"../robots/mini.urdf"', '"../robots/mini_zero_velocity.urdf"')], only=True)

# Warning cases (tests/cases/warnings/): the spec checks (exit 0) with the
# one warning the header names.
W = []
def warn(name, code, what, edits, at=None):
    W.append((name, code, what, edits, at))

warn("urdf_mimic", "W0102", "a URDF mimic tag on a joint that moves", [('"../robots/mini.urdf"', '"../robots/mini_mimic.urdf"')])
warn("urdf_point_mass", "W0103", "a URDF link whose inertia is a point mass's", [('"../robots/mini.urdf"', '"../robots/mini_point_mass.urdf"')])
warn("urdf_zero_effort_unused", "W0104", "a zero effort limit that the spec replaces", [('"../robots/mini.urdf"', '"../robots/mini_zero_effort.urdf"'), ("joint *_knee { position 0 deg .. 100 deg }", "joint *_knee {\n        position 0 deg .. 100 deg\n        torque -10 Nm .. 10 Nm\n    }")])

for out, cases in [(here / "errors", C), (here / "warnings", W)]:
  out.mkdir(exist_ok=True)
  for name, code, what, edits, at in cases:
      s = base
      for old, new in edits:
          assert old in s, (name, old)
          s = s.replace(old, new, 1)
      marker = at if at is not None else edits[0][1].strip().splitlines()[0]
      body = s
      idx = body.find(marker)
      assert idx >= 0, (name, marker)
      line = body[:idx].count("\n") + 1 + 2
      code, _, only = code.partition(" ")
      if out.name == "warnings":
          only = "only"
      text = f"// expect: {code} @ line {line}{' ' + only if only else ''}\n// {what}\n" + body
      (out / f"{name}.gait").write_text(text)
print(len(C), "error cases,", len(W), "warning cases")
