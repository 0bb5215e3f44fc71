#!/usr/bin/env python3
"""Writes docs/diagnostics.md from the error-case snapshots: for every code,
its meaning and the rendered diagnostic of the first case that shows it."""
import pathlib, re

root = pathlib.Path(__file__).resolve().parents[3]
snaps = sorted((root / "compiler/tests/snapshots").glob("check_cases__error_cases@*.snap"))

MEANING = {
    "E0001": "Syntax error: the text is not a `.gait` file here. Every top-level item is parsed on its own, so each broken item is reported; checking stops after syntax errors.",
    "E0002": "Unknown block kind (at the top level or nested), with a did-you-mean.",
    "E0003": "Unknown setting in a block, with a did-you-mean.",
    "E0004": "Something required is missing: a setting (`urdf`, `link`, `mu_t`, `nodes`, …), a block (`robot`, `gait`), or a datum another item needs (the `hip` of a foot for `leg_reach`).",
    "E0005": "Given twice: a setting, a single block (`robot`, `gait`, …), or two constraints in one constraint block.",
    "E0006": "A value of the wrong form: a name where a string is expected, a missing or extra value, a malformed `hold`, `pair`, `sole`, …",
    "E0007": "Unknown choice for a keyword setting (`base`, `scheme`, `backend`, event options, …).",
    "E0008": "An `include` that cannot be read or that includes a file twice.",
    "E0009": "The spec file named on the command line cannot be read (exit 2).",
    "E0100": "The URDF named by `urdf` cannot be read; the message carries the path and the OS error.",
    "E0101": "The URDF is not valid; the message carries the URDF parser's message.",
    "E0102": "Unknown joint (not in the URDF), with a did-you-mean.",
    "E0103": "Unknown link (not in the URDF), with a did-you-mean.",
    "E0104": "Unknown foot (no `foot` block of that name).",
    "E0105": "Unknown phase (no `phase` of that name in `gait`).",
    "E0106": "Unknown cost term.",
    "E0107": "Unknown constraint kind.",
    "E0108": "Unknown name in a value or time profile.",
    "E0109": "Unknown function in a value.",
    "E0110": "A foot declared twice (or listed twice in `contact`).",
    "E0111": "A phase declared twice.",
    "E0112": "A constraint name declared twice.",
    "E0113": "A cost term given twice.",
    "E0114": "A joint held twice.",
    "E0115": "A name pattern that matches no movable joint.",
    "E0116": "Holding a joint that is fixed in the URDF.",
    "E0200": "A quantity of the wrong dimension (units), or an expression mixing dimensions.",
    "E0202": "Out of domain: a negative friction coefficient, or a mirror sign other than +-1.",
    "E0203": "Out of domain: a phase with fewer than 2 nodes (or a fractional count).",
    "E0204": "Out of domain: a phase fraction of the period not in (0 %, 100 %].",
    "E0205": "Out of domain: a negative cost weight.",
    "E0206": "Out of domain: a value that must be positive (step, sole size, rate, tolerance, motor data, gains, …).",
    "E0207": "A lower bound above its upper bound.",
    "E0208": "A held joint outside its URDF limits.",
    "E0209": "A count that is not a whole number.",
    "E0300": "A foot leaves contact between phases without a lift-off event.",
    "E0301": "A touchdown of a foot that is already in contact.",
    "E0302": "A lift-off of a foot that is not in contact.",
    "E0303": "A foot comes into contact between phases without a touchdown event.",
    "E0304": "The contact set at the end of the half-stride, mapped through the periodicity map, is not the first phase's.",
    "E0305": "The phases' fractions of the period cannot add up to 100 %.",
    "E0306": "An event before the first phase.",
    "E0400": "The mirror map is not an involution (a joint or foot mapped twice, or a one-way map).",
    "E0401": "Paired joints whose axes do not mirror (or of different types).",
    "E0402": "Paired joints whose limits do not mirror.",
    "E0403": "A movable, not held joint (or a foot) left out of the mirror map.",
    "E0404": "A pattern pair whose counterpart joint does not exist.",
    "E0405": "Periodicity through the mirror map without a `mirror` block.",
    "E0500": "A swing-foot constraint on a foot in contact during its phases.",
    "E0501": "`liftoff_force` on a foot without a lift-off after the phase.",
    "E0502": "`joule_loss` without motor data for every free joint.",
    "E0503": "`cop_in_sole` / `fri_in_sole` on a point foot.",
    "E0504": "A Jacobi gain matrix of the wrong size or not symmetric positive definite.",
    "E0505": "Compensation keyframes not in increasing time order.",
    "E0506": "A vector with the wrong number of components.",
    "W0001": "Warning: a foot that is never in contact and named by no event.",
    "W0002": "Warning: position bounds wider than the URDF limits.",
    "W0003": "Warning: something the URDF reader dropped or tolerated.",
    "W0005": "Warning: a `swing_height` profile rises with a positive slope at the start of a phase whose swing foot was in contact just before, with no impact in between, so the foot leaves the ground at rest. `z(t) >= profile(t)` then needs an unbounded acceleration as `t -> 0`: the collocation meets it only at the nodes, with an acceleration of about `2 slope / h` at the first one, which grows as the grid is refined (on tud17 the paper's `sin` profile defeated the adaptive mesh refinement). A profile with zero slope there, such as `A * sin(pi * t / T)^2`, has no such corner.",
    "W0004": "Warning: the `periodic` block applies `positions`, `velocities` and `torques` and also `forces`. The contact wrenches are a function of the state and the torques (the contact-constrained dynamics), so their periodicity rows would repeat the others and make the constraint Jacobian rank-deficient (IPOPT then stalls with a large dual infeasibility). The compiler leaves the `forces` rows out.",
    "E0901": '`humanoidc compile`: the solve ended without a feasible point and this constraint group (at its spec span) takes part in the conflict. The diagnosis (`compiler/src/diagnose.rs`) first solves the kinematic relaxation: the problem without the dynamics and every contact-force condition, with the stance feet held in place at position level (the group `contact`, at the phase). When that has no feasible point either, a deletion filter finds the conflict among the kinematic constraints, and E0901 marks each group the others are feasible without. Otherwise each group whose removal makes the full problem feasible is an E0901; when there is none, every violated group is. The relaxed solves share a budget of 240 s (`compile --diagnosis-seconds S` sets it); when it runs out, `compile` says so and a group whose relaxed solve did not run gets no verdict.',
    "E0902": "`humanoidc compile`: the solver stopped without an optimal point (iteration limit, numerical error), but the problem is not infeasible: solved for feasibility alone (zero objective) from the failed solve's final point or the initial point, every constraint holds to 1e-6. Also when the diagnosis ran out of its 240 s budget before it showed a conflict: the message says so, and the violated groups follow as W0901. Nothing is blamed on the spec; raise `max_iterations` (or `--max-iterations`), try the other backend or start from a previous solution. Also given, without that sentence, when the solve failed while no constraint is violated.",
    "E0903": '`humanoidc compile`: the problem is infeasible. Either its kinematic relaxation has no feasible point (then the full problem has none, and the message says "even without the dynamics and the contact-force conditions"), or, when the whole problem solved for feasibility alone has no feasible point either, re-solving without each violated group made it feasible for the groups named (the message then says "the problem looks infeasible": a local solver\'s failure to find a feasible point is evidence, not proof). Followed by an E0901 at each of them; a constraint through which the step length enters (foot placement, the periodicity\'s offset) also labels the gait\'s `step` entry.',
    "W0901": "`humanoidc compile`: a group that may take part in the conflict but was not shown to: the solve without it ended neither feasible nor with the verdict Infeasible (iteration limit, numerical error), so the deletion filter kept it; or, on the full problem, a group violated at the failed solve's final point whose removal did not give a feasible point either. Also a violated group the diagnosis did not test because its 240 s budget ran out (then with an E0902 first). The test is one-sided (a solver that stops is no proof of infeasibility).",
}

# Codes of `humanoidc compile` (E09xx/W09xx): the command and the rendered
# output of a real run, pasted (solver figures change with the solver, so
# no snapshot; rerun the command and paste again when they change).
COMPILE_RUNS = {
    "E0901": (
        'humanoidc compile -q tests/cases/infeasible/unreachable_step.gait',
        """error[E0903]: the problem is infeasible (numerical error): even without the dynamics and the contact-force conditions, the constraints `reach`, `foot_placement`, `contact` cannot hold together; without any one of them they can

error[E0901]: constraint `reach` (leg reach |p_hip - p_contact| <= l) is violated by 1.387e-1 at the kinematic relaxation's final point; without it the kinematic relaxation is feasible (largest violation 1.0e-11 after 8 iterations)
  --> tests/cases/infeasible/unreachable_step.gait:63:1
    ╭─[tests/cases/infeasible/unreachable_step.gait:63:1]
 62 │
 63 │ ╭─▶ constraint reach {
 64 │ │       phases all
 65 │ │       leg_reach <= 65 cm
 66 │ ├─▶ }
    · ╰──── 15 cone rows
 67 │
    ╰────
  help: relax this constraint or another one of the conflict
""",
    ),
    "E0902": (
        'humanoidc compile -q specs/five_link_walker.gait --backend ipopt --max-iterations 3',
        """error[E0902]: the solver stopped without an optimal point: maximum iterations; the problem is feasible (solved for feasibility alone, every constraint holds to 2.0e-15 after 29 iterations)
  = help: raise `max_iterations`, try the other backend or start from a previous solution
""",
    ),
    "E0903": (
        'humanoidc compile -q tests/cases/infeasible/unreachable_step.gait',
        """error[E0903]: the problem is infeasible (numerical error): even without the dynamics and the contact-force conditions, the constraints `reach`, `foot_placement`, `contact` cannot hold together; without any one of them they can

error[E0901]: constraint `contact` (feet in contact stay put, kinematic form) is violated by 1.480e-3 at the kinematic relaxation's final point; without it the kinematic relaxation is feasible (largest violation 3.0e-14 after 5 iterations)
  --> tests/cases/infeasible/unreachable_step.gait:49:5
    ╭─[tests/cases/infeasible/unreachable_step.gait:49:5]
 48 │         period 0.7 s
 49 │ ╭─▶     phase single_support {
 50 │ │           contact right
 51 │ │           nodes 5
 52 │ │           duration 0.7 s
 53 │ ├─▶     }
    · ╰──── 8 equality rows
 54 │         event touchdown left impact inelastic
    ╰────
  help: relax this constraint or another one of the conflict
""",
    ),
    "W0901": (
        'humanoidc compile -q tests/cases/infeasible/unreachable_step.gait --backend ipopt',
        """warning[W0901]: constraint `limits` (q v tau) holds at the kinematic relaxation's final point (to 0.0e0); it may belong to the conflict: without it the solver ended neither feasible nor infeasible (largest violation 9.6e-2 after 900 iterations)
  --> tests/cases/infeasible/unreachable_step.gait:58:1
    ╭─[tests/cases/infeasible/unreachable_step.gait:58:1]
 57 │
 58 │ ╭─▶ constraint limits {
 59 │ │       phases all
 60 │ │       bounds position velocity torque
 61 │ ├─▶ }
    · ╰──── variable bounds
 62 │
    ╰────
  help: if the conflict above does not explain the failure, look at this constraint too
""",
    ),
}

MANUAL = {
    "E0009": "error[E0009]: cannot read spec file `no/such.gait`: No such file or directory (os error 2)\n  = help: check the path given on the command line\n",
    "W0001": "warning[W0001]: foot `left` is never in contact\n  --> spec.gait:19:1\n  help: no phase lists it in `contact` and no event names it\n",
    "W0002": "warning[W0002]: position bounds of `l_knee` are wider than its URDF limits\n  --> spec.gait:7:20\n  help: the robot cannot reach beyond its URDF limits\n",
    "W0003": "warning[W0003]: URDF: <the reader's message>\n  --> spec.gait:4:10\n",
    "W0005": "warning[W0005]: the swing-height profile of `swing_height` rises at 0.076 m/s at the start of phase `sls`, where the foot leaves the ground at rest\n  --> spec.gait:136:1\n  help: no finite acceleration follows it just after the lift-off: the grid meets it only at its nodes, harder the finer the grid; use a profile with zero slope there, e.g. `A * sin(pi * t / T)^2`\n",
    "W0004": "warning[W0004]: `forces` follows from `positions`, `velocities` and `torques`; its rows are left out\n  --> spec.gait:69:31\n  help: the contact wrenches are a function of the state and the torques: the same rows twice make the constraint Jacobian rank-deficient\n",
}

# The case shown for a code that several cases give (otherwise the first
# case in name order).
PREFERRED = {"E0004": "leg_reach_without_hip.gait"}

examples = {}
for s in snaps:
    text = s.read_text()
    rendered = text.split("---- humanoidc check ----\n", 1)[1]
    for block in re.split(r"\n(?=(?:error|warning)\[)", rendered):
        m = re.match(r"(?:error|warning)\[(\w+)\]", block)
        case = s.name.split("@")[1].replace(".snap", "")
        if m and (m.group(1) not in examples or PREFERRED.get(m.group(1)) == case):
            examples[m.group(1)] = (case, block.rstrip() + "\n")

out = ["# Diagnostics", "",
       "Every diagnostic has a code, a message, a primary label at the place it is",
       "about, and where one exists a hint or a did-you-mean. Errors (`E`) make",
       "`humanoidc check` exit 1 (2 for E0009); warnings (`W`) do not.",
       "`--message-format json` prints one JSON object per diagnostic with the same",
       "fields (severity, code, message, primary and secondary labels with file,",
       "line, column and byte range, hint, suggestions).", "",
       "The examples below are the rendered output of the cases in",
       "`tests/cases/errors/` (regenerate with",
       "`python3 tests/cases/tools/make_diagnostics_doc.py`).", "",
       "The `E09xx`/`W09xx` codes come from `humanoidc compile` when a solve",
       "ends without an optimal point (exit 1). Their examples are the output",
       "of the command each names (solver figures change with the solver).",
       "How the conflict is found (`compiler/src/diagnose.rs`): the kinematic",
       "relaxation (no dynamics, no contact-force conditions, stance feet held",
       "at position level) is solved for feasibility first; when it has no",
       "feasible point, a deletion filter finds the conflict among the",
       "kinematic constraints. Otherwise the whole problem is solved for",
       "feasibility alone: a feasible point there blames nothing (E0902);",
       "when there is none, every group violated at the failed solve's final",
       "point is removed in turn and the rest solved again, and a group whose",
       "removal makes it feasible (every remaining row and bound within 1e-6)",
       "is part of the conflict. Conflict groups are listed first, then the",
       "undecided ones (W0901). The relaxed solves share one wall-time budget",
       "(240 s, `compile --diagnosis-seconds S`).", "",
       "`compiler/tests/verify_diagnostics_doc.rs` checks that every code in",
       "the compiler's source has a section here.", ""]
for code in sorted(MEANING):
    out.append(f"## {code}")
    out.append("")
    out.append(MEANING[code])
    out.append("")
    if code in examples:
        case, block = examples[code]
        example = (f"Example (`tests/cases/errors/{case}`):", block)
    elif code in COMPILE_RUNS:
        command, text = COMPILE_RUNS[code]
        example = (f"Example (`{command}`):", text)
    elif code in MANUAL:
        example = ("Example:", MANUAL[code])
    else:
        example = None
    if example:
        out += [example[0], "", "```text", example[1].rstrip(), "```"]
    out.append("")
(root / "docs/diagnostics.md").write_text("\n".join(out))
missing = [c for c in MEANING if c not in examples and c not in COMPILE_RUNS and c not in MANUAL]
print(len(MEANING), "codes;", "without example:", missing)
