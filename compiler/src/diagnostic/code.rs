//! The diagnostic codes: one enum, each code with its meaning (its doc
//! comment) and its generic help, in one place. `docs/diagnostics.md` is
//! generated from here (`humanoidc explain --json` feeds
//! `tests/cases/tools/make_diagnostics_doc.py`), and a test holds the doc
//! to it. One code stands for one class of problem; a code's number never
//! changes while its meaning stays.

use std::fmt;

/// Declares [`Code`] with its number, meaning (the doc comment, which
/// rustdoc also shows) and help text.
macro_rules! codes {
    ($( $(#[doc = $doc:literal])+ $name:ident = $id:literal => $help:literal; )+) => {
        /// A diagnostic code. `E…` codes are errors, `W…` warnings.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code {
            $( $(#[doc = $doc])+ $name, )+
        }

        impl Code {
            /// Every code, by catalogue section.
            pub const ALL: &'static [Code] = &[$(Code::$name),+];

            /// The code as written in diagnostics, e.g. `"E0102"`.
            pub fn id(self) -> &'static str {
                match self { $(Code::$name => $id,)+ }
            }

            /// What the code means, in one paragraph.
            pub fn meaning(self) -> String {
                let lines: &[&str] = match self { $(Code::$name => &[$($doc),+],)+ };
                lines.iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ")
            }

            /// What to do about it, in general (a diagnostic's own hint is
            /// more specific).
            pub fn help(self) -> &'static str {
                match self { $(Code::$name => $help,)+ }
            }
        }
    };
}

codes! {
    /// Syntax error: the text is not a `.gait` file here. Every top-level item
    /// is parsed on its own, so each broken item is reported; checking stops
    /// after syntax errors.
    Syntax = "E0001" => "fix the syntax at the place shown; the other items are still checked";
    /// Unknown block kind (at the top level or nested), with a did-you-mean.
    UnknownBlock = "E0002" => "use one of the block kinds the hint lists";
    /// Unknown setting in a block, with a did-you-mean.
    UnknownSetting = "E0003" => "use one of the settings of this block (docs/language.md)";
    /// A required setting is missing from its block (`urdf`, `link`, `mu_t`,
    /// `nodes`, a foot's `sole` or `point`, a constraint's `phases` or its
    /// relation).
    MissingSetting = "E0004" => "add the setting the message names";
    /// Given twice: a setting, a single block (`robot`, `gait`, …), or two
    /// constraints in one constraint block.
    GivenTwice = "E0005" => "keep one of the two";
    /// A setting's values have the wrong shape: the wrong number of values, a
    /// single value where a range `lower .. upper` or a vector `[…]` is
    /// expected, or the other way round.
    WrongForm = "E0006" => "write the value in the form the hint gives";
    /// Unknown choice for a keyword setting (`base`, `scheme`, `formulation`,
    /// `backend`, event options, …).
    UnknownChoice = "E0007" => "use one of the choices the hint lists";
    /// An `include` that cannot be read or that includes a file twice.
    BadInclude = "E0008" => "check the path, and include each file once";
    /// The spec file named on the command line cannot be read (exit 2).
    SpecUnreadable = "E0009" => "check the path given on the command line";
    /// A block keyword (`phase`, `foot`, `motor`, …) without its `{ … }` body.
    BlockWithoutBody = "E0010" => "write the block as `KIND NAME { … }`";
    /// A line in a block that does not start with the name of a setting (in a
    /// `constraint` block: with a name).
    NotASettingName = "E0011" => "start the line with a setting name (or, in a constraint, a constraint kind)";
    /// A joint name or pattern is expected (after `pd`, a joint block's
    /// keyword, in a joint list) and something else is written.
    NameExpected = "E0012" => "write a joint name or a pattern such as `l_*`";
    /// A quoted string is expected (the URDF path).
    StringExpected = "E0013" => "quote the path: `urdf \"robot.urdf\"`";
    /// A `hold` that is not `hold JOINT = VALUE`.
    MalformedHold = "E0014" => "write `hold JOINT = VALUE`, e.g. `hold waist_z = 0 deg`";
    /// A `sole` that is not `sole LENGTH x WIDTH`.
    MalformedSole = "E0015" => "write `sole LENGTH x WIDTH`, e.g. `sole 16 cm x 9 cm`";
    /// A mirror `pair` or `map` that is not `pair A <-> B` or `map A -> B`.
    MalformedMirrorPair = "E0016" => "write `pair A <-> B` or `map A -> B`, e.g. `pair l_* <-> r_*`";
    /// A periodicity `offset` that is not `offset x|y|z += LENGTH`.
    MalformedOffset = "E0017" => "write `offset x|y|z += LENGTH`, e.g. `offset x += step`";
    /// A constraint whose relation does not have its kind's form (`leg_reach <=
    /// LENGTH`, `swing_height >= PROFILE`, …; the message gives the form).
    MalformedConstraint = "E0018" => "write the constraint in the form the hint gives (docs/language.md lists every kind)";
    /// A cost term that is not `WEIGHT * TERM` or `TERM`.
    MalformedCostTerm = "E0019" => "write `WEIGHT * TERM` or `TERM`, e.g. `1.0 * joule_loss per step`";
    /// A name pattern (`l_*`) where a value is expected.
    PatternInValue = "E0020" => "write a number or a quantity's name here; patterns name joints only";
    /// A function called with the wrong number of arguments.
    WrongArgumentCount = "E0021" => "give the function the number of arguments it takes";
    /// A block the spec needs is missing: `robot`, `gait`, or a `phase` in
    /// `gait`.
    MissingBlock = "E0022" => "add the block the message names, or include a file that has it";
    /// `leg_reach` on a foot that has no `hip` link.
    LegReachWithoutHip = "E0023" => "give the foot a `hip LINK` setting";
    /// `base_orientation` on a robot whose base is fixed.
    BaseOrientationFixedBase = "E0024" => "drop the constraint, or give the robot a floating or planar base";
    /// The URDF named by `urdf` cannot be read; the message carries the path
    /// and the OS error.
    UrdfUnreadable = "E0100" => "check the `urdf` path; it is relative to the spec file";
    /// The URDF is not valid; the message carries the URDF parser's message.
    UrdfInvalid = "E0101" => "fix the URDF; the message carries the parser's reason";
    /// Unknown joint (not in the URDF), with a did-you-mean.
    UnknownJoint = "E0102" => "use a joint name of the URDF";
    /// Unknown link (not in the URDF), with a did-you-mean.
    UnknownLink = "E0103" => "use a link name of the URDF";
    /// Unknown foot (no `foot` block of that name).
    UnknownFoot = "E0104" => "declare the foot with a `foot NAME { … }` block, or fix the name";
    /// Unknown phase (no `phase` of that name in `gait`).
    UnknownPhase = "E0105" => "use a phase name of the `gait` block";
    /// Unknown cost term.
    UnknownCostTerm = "E0106" => "use one of the cost terms docs/language.md lists";
    /// Unknown constraint kind.
    UnknownConstraint = "E0107" => "use one of the constraint kinds docs/language.md lists";
    /// Unknown name in a value or time profile.
    UnknownName = "E0108" => "use a quantity the value may name (docs/language.md)";
    /// Unknown function in a value.
    UnknownFunction = "E0109" => "use one of the functions docs/language.md lists";
    /// A foot declared twice (or listed twice in `contact`).
    FootTwice = "E0110" => "keep one declaration";
    /// A phase declared twice.
    PhaseTwice = "E0111" => "give each phase its own name";
    /// A constraint name declared twice.
    ConstraintTwice = "E0112" => "give each constraint block its own name";
    /// A cost term given twice.
    CostTermTwice = "E0113" => "give each cost term once, with one weight";
    /// A joint held twice.
    JointHeldTwice = "E0114" => "hold each joint once";
    /// A name pattern that matches no movable joint.
    PatternMatchesNothing = "E0115" => "check the pattern against the URDF's joint names";
    /// Holding a joint that is fixed in the URDF.
    HoldFixedJoint = "E0116" => "drop the hold: a fixed joint does not move";
    /// Runtime compensation keyframes for a task the `runtime` block does not
    /// declare.
    UnknownTask = "E0117" => "name a task of the `runtime` block's `jacobi` settings";
    /// The URDF's links and joints do not form one tree: a joint names a
    /// link the URDF does not have, a link has two parent joints, or there
    /// is not exactly one root. Placed at the URDF's line.
    UrdfNotATree = "E0118" => "fix the URDF so that every link but the root has one parent joint";
    /// A URDF link whose mass is negative, infinite or not a number
    /// (mass 0 is a massless frame and fine). Placed at the link's line.
    UrdfBadMass = "E0119" => "give the link its real mass in kg";
    /// A URDF link whose inertia has a non-finite entry or is not positive
    /// semi-definite. Placed at the link's line.
    UrdfBadInertia = "E0120" => "give the link a physical inertia tensor (kg m², about its centre of mass)";
    /// A URDF joint whose position limit is not a number, or whose lower
    /// limit is above its upper one. Placed at the joint's line.
    UrdfBadPositionLimit = "E0121" => "give the joint finite limits with lower <= upper";
    /// A URDF joint whose effort or velocity limit is infinite or not a
    /// number, or zero or negative where the spec uses it: a `bounds`
    /// constraint on torques or velocities, on a free joint whose bound the
    /// spec does not give (elsewhere a zero or negative limit is W0104).
    /// Placed at the joint's line, with the constraint as a second label.
    UrdfBadDriveLimit = "E0122" => "give the joint its drive's real effort and velocity limits";
    /// A quantity of the wrong dimension (units), or an expression mixing
    /// dimensions.
    WrongDimension = "E0200" => "give the quantity in units of its dimension";
    /// A negative friction coefficient.
    NegativeFriction = "E0202" => "give a friction coefficient >= 0 (typically 0.3 to 1)";
    /// Out of domain: a phase with fewer than 2 nodes (or a fractional count).
    TooFewNodes = "E0203" => "give the phase at least 2 nodes";
    /// Out of domain: a phase fraction of the period not in (0 %, 100 %].
    FractionOutOfRange = "E0204" => "give a fraction in (0 %, 100 %]";
    /// Out of domain: a negative cost weight.
    NegativeWeight = "E0205" => "give a weight >= 0";
    /// Out of domain: a value that must be positive (step, sole size, rate,
    /// tolerance, motor data, gains, …).
    NotPositive = "E0206" => "give a value > 0";
    /// A lower bound above its upper bound.
    LowerAboveUpper = "E0207" => "swap the bounds, or fix one of them";
    /// A held joint outside its URDF limits.
    HeldOutsideLimits = "E0208" => "hold the joint inside its URDF limits";
    /// A count that is not a whole number.
    NotWholeNumber = "E0209" => "give a whole number";
    /// A mirror sign other than 1 or -1.
    MirrorSignNotUnit = "E0210" => "give each sign as 1 or -1";
    /// A value that is not a finite number: infinite, or not a number (the
    /// square root of a negative, a division by zero).
    NotFinite = "E0211" => "give a finite value";
    /// A friction coefficient written as a percentage (`mu_t 80%`).
    FrictionAsPercentage = "E0212" => "write the coefficient as a plain number, e.g. `mu_t 0.8`";
    /// A foot leaves contact between phases without a lift-off event.
    LeavesWithoutLiftoff = "E0300" => "add `event liftoff FOOT` between the phases";
    /// A touchdown of a foot that is already in contact.
    TouchdownInContact = "E0301" => "drop the touchdown, or remove the foot from the earlier phase's contacts";
    /// A lift-off of a foot that is not in contact.
    LiftoffNotInContact = "E0302" => "drop the lift-off, or add the foot to the earlier phase's contacts";
    /// A foot comes into contact between phases without a touchdown event.
    ContactWithoutTouchdown = "E0303" => "add `event touchdown FOOT` between the phases";
    /// The contact set at the end of the half-stride, mapped through the
    /// periodicity map, is not the first phase's.
    CycleDoesNotClose = "E0304" => "make the last phase's contacts map through the mirror onto the first phase's";
    /// The phases' fractions of the period cannot add up to 100 %.
    FractionsDoNotFit = "E0305" => "make the phases' fractions add up to 100 %";
    /// An event before the first phase.
    EventBeforePhase = "E0306" => "move the event after the phase it ends";
    /// The mirror map is not an involution (a joint or foot mapped twice, or a
    /// one-way map).
    MirrorNotInvolution = "E0400" => "map each joint and foot to exactly one image, and the image back";
    /// Paired joints whose axes do not mirror (or of different types).
    MirrorAxesDiffer = "E0401" => "pair joints that rotate about mirrored axes";
    /// Paired joints whose limits do not mirror.
    MirrorLimitsDiffer = "E0402" => "pair joints whose URDF limits mirror";
    /// A movable, not held joint (or a foot) left out of the mirror map.
    MirrorUnmapped = "E0403" => "pair it with its counterpart, or map it to itself with `self`";
    /// A pattern pair whose counterpart joint does not exist.
    MirrorNoCounterpart = "E0404" => "pair such joints explicitly, or map them to themselves with `self`";
    /// Periodicity through the mirror map without a `mirror` block.
    PeriodicWithoutMirror = "E0405" => "add a `mirror` block, or make the periodicity map the identity";
    /// A swing-foot constraint on a foot in contact during its phases.
    SwingConstraintOnStanceFoot = "E0500" => "apply the constraint to phases where the foot swings";
    /// `liftoff_force` on a foot without a lift-off after the phase.
    LiftoffForceWithoutLiftoff = "E0501" => "apply it to a foot that lifts off after the phase";
    /// `joule_loss` without motor data for every free joint.
    JouleLossWithoutMotors = "E0502" => "give every free joint a motor (`motor` block)";
    /// `cop_in_sole` / `fri_in_sole` on a point foot.
    SoleConstraintOnPointFoot = "E0503" => "give the foot a `sole`, or drop the constraint";
    /// A Jacobi gain matrix of the wrong size or not symmetric positive
    /// definite.
    BadGainMatrix = "E0504" => "give a symmetric positive-definite matrix of the task's size";
    /// Compensation keyframes not in increasing time order.
    KeyframesOutOfOrder = "E0505" => "list the keyframes in increasing time";
    /// A vector with the wrong number of components.
    WrongVectorLength = "E0506" => "give as many components as the message says";
    /// `motor_envelope` on a robot with no motor `voltage` or
    /// `current_limit` on any free joint.
    MotorEnvelopeWithoutLimits = "E0507" => "add `voltage …` and `current_limit …` to the robot's `motor` block";
    /// A margin outside [0, 100 %).
    MarginOutOfRange = "E0508" => "give a share of the limit to keep back, e.g. `margin 20%`";
    /// `step_width` on a robot without a pair of feet: no `pair` of feet in
    /// the `mirror` block, and not exactly two feet.
    StepWidthWithoutFeetPair = "E0509" => "pair the feet in the `mirror` block (`pair left <-> right`)";
    /// `tracking phase` with a phase that has no foot in contact: the phase
    /// variable is measured from the stance foot, and a flight phase has
    /// none.
    PhaseTrackingWithoutStance = "E0510" => "give every phase a foot in contact, or use `tracking time`";
    /// Warning: a foot that is never in contact and named by no event.
    FootNeverInContact = "W0001" => "put the foot in a phase's contacts, or drop it";
    /// Warning: position bounds wider than the URDF limits.
    BoundsWiderThanUrdf = "W0002" => "the URDF limits apply anyway; narrow the bounds to them";
    /// Warning: something the URDF reader dropped or tolerated.
    UrdfTolerated = "W0003" => "check that the URDF says what you mean";
    /// Warning: the `periodic` block applies `positions`, `velocities` and
    /// `torques` and also `forces`. The contact wrenches are a function of the
    /// state and the torques (the contact-constrained dynamics), so their
    /// periodicity rows would repeat the others and make the constraint
    /// Jacobian rank-deficient (IPOPT then stalls with a large dual
    /// infeasibility). The compiler leaves the `forces` rows out.
    ForcesPeriodicityDropped = "W0004" => "leave `forces` out of the periodic `apply` list";
    /// Warning: a `swing_height` profile rises with a positive slope at the
    /// start of a phase whose swing foot was in contact just before, with no
    /// impact in between, so the foot leaves the ground at rest. `z(t) >=
    /// profile(t)` then needs an unbounded acceleration as `t -> 0`: the
    /// collocation meets it only at the nodes, with an acceleration of about `2
    /// slope / h` at the first one, which grows as the grid is refined (on
    /// tud17 the paper's `sin` profile defeated the adaptive mesh refinement).
    /// A profile with zero slope there, such as `A * sin(pi * t / T)^2`, has no
    /// such corner.
    SwingProfileCorner = "W0005" => "use a profile with zero slope at the lift-off, e.g. `A * sin(pi * t / T)^2`";
    /// Warning: `zmp_in_hull` on feet that are point contacts, for which
    /// it writes no rows (a point foot's CoP is the point itself).
    ZmpOnPointFeet = "W0006" => "constrain the normal forces instead: `normal_force >= 0 N`";
    /// Warning: `impact_impulse off` leaves the impact impulses free, so the
    /// gait may need the ground to pull on a foot at a touchdown, which no
    /// ground does.
    ImpactImpulseOff = "W0007" => "keep `impact_impulse` on; a foot that would need a pull can leave at the impact (a `liftoff` event after the same phase)";
    /// Warning: URDF limits of free joints that the spec keeps and that
    /// look like placeholders (an effort or velocity of 1000 or more, a
    /// position range of 20 rad or more).
    PlaceholderLimit = "W0008" => "give the real limits in a `joint` block and cite where they come from";
    /// Warning: `self_collision off` leaves the legs free to pass through
    /// each other and the soles to overlap.
    SelfCollisionOff = "W0009" => "keep `self_collision` on; give a smaller `clearance` if the default is too much";
    /// Warning: a URDF `<transmission>` of one joint and one actuator that
    /// gives a rotor inertia (Drake's `<drake:rotor_inertia>` under
    /// `<actuator>`) puts the armature `G² J_rotor` on the joint, with the
    /// reduction G from `<drake:gear_ratio>` or ROS's
    /// `<mechanicalReduction>` (under `<actuator>`, `<joint>` or
    /// `<transmission>`, in that order; 1 without). The message names the
    /// joint and the values; a spec's `joint { armature … }` or motor
    /// `rotor_inertia` takes its place and silences it. Also given for what
    /// is not imported: a coupled transmission's rotor inertia, a
    /// non-finite value, or reductions other than ±1 without a rotor
    /// inertia (the reflected inertia is then unknown). Placed at the
    /// transmission's line.
    UrdfArmature = "W0101" => "check the imported values, or give the joint's `armature` in the spec";
    /// Warning: a URDF joint with a `<mimic>` tag that the spec neither
    /// holds nor fixes. The compiler does not enforce mimic tags: the joint
    /// is a coordinate of its own. Placed at the joint's line.
    UrdfMimicIgnored = "W0102" => "hold the joint, or treat it as a joint of its own";
    /// Warning: a moving body (a link with the links welded to it by fixed
    /// or held joints) whose least principal moment about its centre of
    /// mass is below `m (1 mm)²`: a radius of gyration under 1 mm, which
    /// no solid part has (exported point masses and placeholders look like
    /// this), so a joint turning it about that axis sees almost no inertia.
    /// A planar model counts the moment about y only. Also a moving joint
    /// that carries no mass and no armature: the mass matrix is singular.
    /// Placed at the link's (or joint's) line.
    UrdfThinInertia = "W0103" => "give the link the inertia tensor of its real shape";
    /// Warning: a URDF effort or velocity limit that is zero or negative,
    /// on a joint where the spec does not use it (held, fixed, given its
    /// own bound, or without a `bounds` constraint on that quantity).
    /// Placed at the joint's line.
    UrdfDriveLimitUnused = "W0104" => "give the joint its drive's real limits in the URDF";
    /// `humanoidc compile`: the solve ended without a feasible point and this
    /// constraint group (at its spec span) takes part in the conflict. The
    /// diagnosis (`compiler/src/diagnose.rs`) first solves the kinematic
    /// relaxation: the problem without the dynamics and every contact-force
    /// condition, with the stance feet held in place at position level (the
    /// group `contact`, at the phase). When that has no feasible point either,
    /// a deletion filter finds the conflict among the kinematic constraints,
    /// and E0901 marks each group the others are feasible without. Otherwise
    /// each group whose removal makes the full problem feasible is an E0901;
    /// when there is none, every violated group is. The relaxed solves share a
    /// budget of 240 s (`compile --diagnosis-seconds S` sets it); when it runs
    /// out, `compile` says so and a group whose relaxed solve did not run gets
    /// no verdict.
    ConflictGroup = "E0901" => "relax this constraint or another one of the conflict";
    /// `humanoidc compile`: the solver stopped without an optimal point
    /// (iteration limit, numerical error), but the problem is not infeasible:
    /// solved for feasibility alone (zero objective) from the failed solve's
    /// final point or the initial point, every constraint holds to 1e-6. Also
    /// when the diagnosis ran out of its 240 s budget before it showed a
    /// conflict: the message says so, and the violated groups follow as W0901.
    /// Nothing is blamed on the spec; raise `max_iterations` (or `--max-
    /// iterations`), try the other backend or start from a previous solution.
    /// Also given, without that sentence, when the solve failed while no
    /// constraint is violated.
    SolveStopped = "E0902" => "raise `max_iterations`, try the other backend or start from a previous solution";
    /// `humanoidc compile`: the problem is infeasible. Either its kinematic
    /// relaxation has no feasible point (then the full problem has none, and
    /// the message says "even without the dynamics and the contact-force
    /// conditions"), or, when the whole problem solved for feasibility alone
    /// has no feasible point either, re-solving without each violated group
    /// made it feasible for the groups named (the message then says "the
    /// problem looks infeasible": a local solver's failure to find a feasible
    /// point is evidence, not proof). Followed by an E0901 at each of them; a
    /// constraint through which the step length enters (foot placement, the
    /// periodicity's offset) also labels the gait's `step` entry.
    Infeasible = "E0903" => "relax one of the constraints the E0901s name";
    /// `humanoidc compile`: the solved motion puts a point of the robot
    /// below the ground (a link's origin, a sole corner or a point foot,
    /// lower than the verification's 1 mm tolerance at a 1 kHz sample),
    /// whatever the solver's status; no program is written. The bounds
    /// usually allow a pose the robot cannot take on the ground, such as
    /// the base below the feet.
    BelowGround = "E0904" => "bound the base height or the joints so that the robot stands on its feet; check the bounds against this URDF's zero pose";
    /// `humanoidc compile --time-limit`: the budget ran out before the
    /// compile finished. It leaves `solution.json` and `report.md` of the
    /// last grid that solved (or of the stopped solve's final iterate) and
    /// no program, and exits 3.
    TimeLimit = "E0905" => "start the next compile from the solution.json it wrote, or raise `--time-limit`";
    /// `humanoidc compile`: Ctrl-C stopped the compile. It leaves
    /// `solution.json` and `report.md` as for E0905 and exits 130 (a second
    /// Ctrl-C ends it at once).
    Interrupted = "E0906" => "start the next compile from the solution.json it wrote";
    /// `humanoidc compile`: a group that may take part in the conflict but was
    /// not shown to: the solve without it ended neither feasible nor with the
    /// verdict Infeasible (iteration limit, numerical error), so the deletion
    /// filter kept it; or, on the full problem, a group violated at the failed
    /// solve's final point whose removal did not give a feasible point either.
    /// Also a violated group the diagnosis did not test because its 240 s
    /// budget ran out (then with an E0902 first). The test is one-sided (a
    /// solver that stops is no proof of infeasibility).
    PossibleConflictGroup = "W0901" => "if the named conflict does not explain the failure, look at this constraint too";
}

impl Code {
    /// The code whose id is `id` (`"E0102"`), if any.
    pub fn from_id(id: &str) -> Option<Code> {
        Code::ALL.iter().copied().find(|c| c.id() == id)
    }

    /// True for the warning codes (`W…`).
    pub fn is_warning(self) -> bool {
        self.id().starts_with('W')
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

impl serde::Serialize for Code {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.id())
    }
}

#[cfg(test)]
mod tests {
    use super::Code;

    #[test]
    fn ids_are_unique_and_well_formed() {
        let ids: Vec<&str> = Code::ALL.iter().map(|c| c.id()).collect();
        for id in &ids {
            assert_eq!(id.len(), 5, "{id}");
            assert!(id.starts_with('E') || id.starts_with('W'), "{id}");
            assert!(id[1..].bytes().all(|b| b.is_ascii_digit()), "{id}");
        }
        let unique: std::collections::BTreeSet<&str> = ids.iter().copied().collect();
        assert_eq!(unique.len(), ids.len(), "duplicate ids");
        for c in Code::ALL {
            assert_eq!(Code::from_id(c.id()), Some(*c));
            assert!(!c.meaning().is_empty() && !c.help().is_empty(), "{c}");
        }
        assert_eq!(Code::from_id(&format!("E{}", 9999)), None);
    }
}
