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
    "E0901": "`humanoidc compile`: the solve ended without a feasible point and this constraint group (at its spec span) is violated there. When the relaxation test (below) finds the conflict, E0901 marks each group whose removal makes the problem feasible; when it finds none, every violated group is an E0901.",
    "E0902": "`humanoidc compile`: the solver stopped without an optimal point (iteration or time limit, numerical error) while every constraint holds to the tolerance: nothing to blame on the spec; raise `max_iterations`, change the initial guess or the backend.",
    "E0903": "`humanoidc compile`: the problem is infeasible: re-solving the feasibility problem without each violated group (see `compiler/src/diagnose.rs`) made it feasible for the groups named, so they cannot hold together. Followed by an E0901 at each of them.",
    "W0901": "`humanoidc compile`: a group violated at the failed solve's final point that is not in the conflict found: the re-solve without it ended without a feasible point too. The test is one-sided (a solver that stops is no proof of infeasibility), so it may still take part in the conflict.",
}

# Codes of `humanoidc compile` (E09xx/W09xx): the rendered output of a real
# run, pasted (solver figures change with the solver, so no snapshot):
#   humanoidc compile -q tests/cases/infeasible/unreachable_step.gait
INFEASIBLE_RUN = """error[E0903]: the problem is infeasible (numerical error at the solver's final point): the constraints `periodic`, `dynamics` cannot hold together; without any one of them it is feasible

error[E0901]: constraint `periodic` (mirrored start = end (+ step)) is violated by 2.147e0 at the solver's final point; without it the problem is feasible (largest violation 1.2e-10 after 18 iterations)
  --> tests/cases/infeasible/unreachable_step.gait:40:1
    ╭─[tests/cases/infeasible/unreachable_step.gait:40:1]
 39 │
 40 │ ╭─▶ periodic {
 41 │ │       map mirror
 42 │ │       offset x += step
 43 │ │       apply positions velocities
 44 │ ├─▶ }
    · ╰──── 12 equality rows
 45 │
    ╰────
  help: relax this constraint or another one of the conflict
"""
W0901_RUN = """warning[W0901]: constraint `reach` (leg reach |p_hip - p_contact| <= l) is violated by 1.500e-1 at the solver's final point; without it the solver found no feasible point either (largest violation 1.2e-1 after 60 iterations)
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
  help: violated with the conflict above; relaxing it alone did not help the solver
"""

MANUAL = {
    "E0009": "error[E0009]: cannot read spec file `no/such.gait`: No such file or directory (os error 2)\n  = help: check the path given on the command line\n",
    "W0001": "warning[W0001]: foot `left` is never in contact\n  --> spec.gait:19:1\n  help: no phase lists it in `contact` and no event names it\n",
    "W0002": "warning[W0002]: position bounds of `l_knee` are wider than its URDF limits\n  --> spec.gait:7:20\n  help: the robot cannot reach beyond its URDF limits\n",
    "W0003": "warning[W0003]: URDF: <the reader's message>\n  --> spec.gait:4:10\n",
    "W0005": "warning[W0005]: the swing-height profile of `swing_height` rises at 0.076 m/s at the start of phase `sls`, where the foot leaves the ground at rest\n  --> spec.gait:136:1\n  help: no finite acceleration follows it just after the lift-off: the grid meets it only at its nodes, harder the finer the grid; use a profile with zero slope there, e.g. `A * sin(pi * t / T)^2`\n",
    "W0004": "warning[W0004]: `forces` follows from `positions`, `velocities` and `torques`; its rows are left out\n  --> spec.gait:69:31\n  help: the contact wrenches are a function of the state and the torques: the same rows twice make the constraint Jacobian rank-deficient\n",
    "E0901": INFEASIBLE_RUN,
    "E0902": "error[E0902]: the solver stopped without an optimal point: maximum iterations\n",
    "E0903": INFEASIBLE_RUN,
    "W0901": W0901_RUN,
}

examples = {}
for s in snaps:
    text = s.read_text()
    rendered = text.split("---- humanoidc check ----\n", 1)[1]
    for block in re.split(r"\n(?=(?:error|warning)\[)", rendered):
        m = re.match(r"(?:error|warning)\[(\w+)\]", block)
        if m and m.group(1) not in examples:
            examples[m.group(1)] = (s.name.split("@")[1].replace(".snap", ""), block.rstrip() + "\n")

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
       "of `humanoidc compile -q tests/cases/infeasible/unreachable_step.gait`",
       "(solver figures change with the solver). How the conflict is found:",
       "after the failed solve, every constraint group violated at its final",
       "point is removed in turn and the remaining feasibility problem (zero",
       "objective, same backend and options, same initial point) solved again;",
       "a group whose removal makes it feasible (every remaining row and bound",
       "within 1e-6) is part of the conflict. Conflict groups are listed",
       "first, then the other violated groups, each by its violation at the",
       "failed solve's final point.", "",
       "`compiler/tests/verify_diagnostics_doc.rs` checks that every code in",
       "the compiler's source has a section here.", ""]
for code in sorted(MEANING):
    out.append(f"## {code}")
    out.append("")
    out.append(MEANING[code])
    out.append("")
    if code in examples:
        case, block = examples[code]
        out.append(f"Example (`tests/cases/errors/{case}`):")
        out.append("")
        out.append("```text")
        out.append(block.rstrip())
        out.append("```")
    elif code in MANUAL:
        out.append("Example (`humanoidc compile -q tests/cases/infeasible/unreachable_step.gait`):" if code[1:3] == "09" else "Example:")
        out.append("")
        out.append("```text")
        out.append(MANUAL[code].rstrip())
        out.append("```")
    out.append("")
(root / "docs/diagnostics.md").write_text("\n".join(out))
missing = [c for c in MEANING if c not in examples and c not in MANUAL]
print(len(MEANING), "codes;", "without example:", missing)
