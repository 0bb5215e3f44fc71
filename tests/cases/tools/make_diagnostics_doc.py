#!/usr/bin/env python3
"""Writes docs/diagnostics.md: for every code of the compiler's `Code` enum,
its meaning and help (from `humanoidc explain --json`) and the rendered
diagnostic of the first error or warning case that shows it."""
import json, pathlib, re, subprocess

root = pathlib.Path(__file__).resolve().parents[3]
# The error cases first, then the warning cases (tests/cases/warnings/).
snaps = [(kind, s) for kind in ["errors", "warnings"]
         for s in sorted((root / "compiler/tests/snapshots").glob(f"check_cases__{kind[:-1]}_cases@*.snap"))]

# The codes, their meanings and help texts come from the compiler's `Code`
# enum (`compiler/src/diagnostic/code.rs`), through `humanoidc explain --json`.
explained = subprocess.run(
    ["cargo", "run", "-q", "-p", "humanoidc", "--", "explain", "--json"],
    cwd=root, check=True, capture_output=True, text=True,
).stdout
CODES = [json.loads(line) for line in explained.splitlines() if line.strip()]
MEANING = {c["code"]: c["meaning"] for c in CODES}
HELP = {c["code"]: c["help"] for c in CODES}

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
PREFERRED = {
    "E0118": "errors/urdf_dangling_link.gait",
    "E0119": "errors/urdf_nan_mass.gait",
    "E0121": "errors/urdf_nan_limit.gait",
}

examples = {}
for kind, s in snaps:
    text = s.read_text()
    rendered = text.split("---- humanoidc check ----\n", 1)[1]
    for block in re.split(r"\n(?=(?:error|warning)\[)", rendered):
        m = re.match(r"(?:error|warning)\[(\w+)\]", block)
        case = kind + "/" + s.name.split("@")[1].replace(".snap", "")
        if m and (m.group(1) not in examples or PREFERRED.get(m.group(1)) == case):
            examples[m.group(1)] = (case, block.rstrip() + "\n")

out = ["# Diagnostics", "",
       "Every diagnostic has a code, a message, a primary label at the place it is",
       "about, and where one exists a hint or a did-you-mean. Errors (`E`) make",
       "`humanoidc check` exit 1 (2 for E0009); warnings (`W`) do not.",
       "`--message-format json` prints one JSON object per diagnostic with the same",
       "fields (severity, code, message, primary and secondary labels with file,",
       "line, column and byte range, hint, suggestions), plus the `reason` and",
       "`schema_version` of the message stream ([messages.md](messages.md)).", "",
       "The examples below are the rendered output of the cases in",
       "`tests/cases/errors/` and `tests/cases/warnings/` (regenerate with",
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
       "`humanoidc explain CODE` prints a code's meaning and help.",
       "`compiler/tests/verify_diagnostics_doc.rs` checks that this page has",
       "exactly the codes of the compiler's `Code` enum, with their meanings",
       "and help, and that each case example is its case's snapshot.", ""]
for code in MEANING:
    out.append(f"## {code}")
    out.append("")
    out.append(MEANING[code])
    out.append("")
    out.append(f"Help: {HELP[code]}")
    out.append("")
    if code in examples:
        case, block = examples[code]
        example = (f"Example (`tests/cases/{case}`):", block)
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
