//! Constraint kinds, one module each.
//!
//! A module holds everything about its kind: the spec syntax and its
//! checks ([`Kind::parse`]), the IR form (the module's type, a variant of
//! [`ConstraintKind`]), the one rule for where it applies
//! ([`Kind::sites`], called by both the lowering and the 1 kHz
//! verification, so the two cannot disagree), its kernel (rows, locals and
//! an `eval` generic over the scalar, [`PathKernelRule`]), its lowering
//! ([`Kind::lower`]) and its verification measure ([`Kind::measure`]).
//!
//! A kind is registered by one line of the `constraint_kinds!` list
//! below. The list generates [`ConstraintKind`] (the IR enum) and
//! [`PathKernel`] (the kernels' enum) with exhaustive `match`es over the
//! kinds, so a kind that misses a rule is a compile error. Enum dispatch,
//! not trait objects: the kernels' `eval` is generic over the scalar (dual
//! numbers for the Jacobian), which trait objects cannot carry.

use humanoid_dynamics::Data;
use nalgebra::{DVector, Matrix3, Vector3};

use crate::check::Checker;
use crate::check::build::Ctx;
use crate::diagnostic::{Code, Diagnostic};
use crate::ir::{self, BoundSet, FootId, PhaseId};
use crate::lower::kernel::{Dur, Kernel, NodeShape, node};
use crate::lower::robot::{Real, RobotModel, c};
use crate::lower::{Builder, GroupKind};
use crate::source::{FileId, SrcSpan};
use crate::verify::{Checks, SpecSpan};
use humanoid_grammar::{Entry, OpKind, Term};

/// Declares the registry: one line per kind, `Variant(module::Type)`, in
/// the order the spec keywords are listed to users. The line also declares
/// the module (`compiler/src/constraint/module.rs`).
macro_rules! constraint_kinds {
    ($( $(#[doc = $doc:literal])+ $name:ident($module:ident :: $kind:ident), )+) => {
        $( pub mod $module; )+

        /// A constraint kind in the IR: one variant per registered kind.
        #[derive(Debug, Clone, PartialEq)]
        pub enum ConstraintKind {
            $( $(#[doc = $doc])+ $name($module::$kind), )+
        }

        /// The kernel of a path-constraint instance: one variant per
        /// registered kind (its [`Kind::Kernel`]).
        #[derive(Debug, Clone, PartialEq)]
        pub enum PathKernel {
            $( $(#[doc = $doc])+ $name(<$module::$kind as Kind>::Kernel), )+
        }

        impl ConstraintKind {
            /// Every spec keyword with its syntax line, in registry order.
            pub fn syntax() -> Vec<(&'static str, &'static str)> {
                let mut out = Vec::new();
                $( out.extend_from_slice(<$module::$kind as Kind>::SYNTAX); )+
                out
            }

            /// Parses the constraint line of `keyword`; `None` when the
            /// keyword names no kind or the line has errors (reported).
            pub(crate) fn parse(keyword: &str, p: &mut Parse<'_, '_>) -> Option<ConstraintKind> {
                $(
                    if let Some(&(_, form)) =
                        <$module::$kind as Kind>::SYNTAX.iter().find(|s| s.0 == keyword)
                    {
                        p.form = form;
                        return <$module::$kind as Kind>::parse(keyword, p).map(ConstraintKind::$name);
                    }
                )+
                None
            }

            /// Where the constraint applies at one instant.
            pub fn sites(&self, at: &Instant<'_>) -> Vec<Site> {
                match self { $( ConstraintKind::$name(k) => k.sites(at), )+ }
            }

            /// Lowers the constraint at one node site.
            pub(crate) fn lower(&self, l: &mut Lower<'_, '_>, site: Site) {
                match self { $( ConstraintKind::$name(k) => k.lower(l, site), )+ }
            }

            /// Measures the constraint at one sample site.
            pub(crate) fn measure(&self, m: &mut Measure<'_>, site: Site) {
                match self { $( ConstraintKind::$name(k) => k.measure(m, site), )+ }
            }
        }

        impl PathKernel {
            /// Number of rows.
            pub fn rows(&self, r: &RobotModel) -> usize {
                match self { $( PathKernel::$name(k) => k.rows(r), )+ }
            }

            /// The locals the kernel reads directly (see
            /// [`Kernel::direct_locals`]).
            pub fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool> {
                match self { $( PathKernel::$name(k) => k.direct_locals(s, locals), )+ }
            }

            /// The contacts of the node dynamics at the instance's node, if
            /// the kernel reads them.
            pub fn dyn_contacts(&self) -> Option<&[usize]> {
                match self { $( PathKernel::$name(k) => k.dyn_contacts(), )+ }
            }

            /// Evaluates the rows (see [`PathKernelRule::eval`]).
            pub fn eval<T: Real>(&self, input: KernelInput<'_, T>, out: &mut [T]) {
                match self { $( PathKernel::$name(k) => k.eval(input, out), )+ }
            }
        }
    };
}

constraint_kinds! {
    /// Magnitude bounds on states and controls (paper item 1).
    Bounds(bounds::Bounds),
    /// Friction cone and torsional friction of each loaded foot (item 3).
    FrictionCone(friction_cone::FrictionCone),
    /// CoP, FRI or ZMP in the sole or support hull (item 3, Sect. 4.1).
    Sole(sole::Sole),
    /// Swing-foot height above a time profile (item 3).
    SwingHeight(swing_height::SwingHeight),
    /// Swing-foot orientation cone (item 3).
    SwingOrientation(swing_orientation::SwingOrientation),
    /// Hip-to-foot distance of the feet in contact (item 3).
    LegReach(leg_reach::LegReach),
    /// Base (torso) orientation cone.
    BaseOrientation(base_orientation::BaseOrientation),
    /// Stance feet at their placements, flat (item 4).
    FootPlacement(foot_placement::FootPlacement),
    /// Zero contact force at the end of a phase (item 2).
    LiftoffForce(liftoff_force::LiftoffForce),
    /// Minimum normal force of the loaded feet (item 3).
    NormalForce(normal_force::NormalForce),
    /// The legs never cross: one foot stays left of the other.
    LegDistance(leg_distance::LegDistance),
    /// Impact impulses the ground can give: pushes, in the cone and sole.
    ImpactImpulse(impact_impulse::ImpactImpulse),
    /// Motor current and voltage within their limits, with a margin.
    MotorEnvelope(motor_envelope::MotorEnvelope),
    /// The swing feet's soles at or above the ground.
    GroundClearance(ground_clearance::GroundClearance),
    /// The legs' links and the soles keep a clearance.
    SelfCollision(self_collision::SelfCollision),
    /// The feet's lateral distance within a range.
    StepWidth(step_width::StepWidth),
}

/// One constraint kind's rules (see the module docs).
pub trait Kind: Sized {
    /// The kernel its instances evaluate ([`NoKernel`] when its rows are
    /// variable bounds or are pushed elsewhere).
    type Kernel: PathKernelRule + Clone + std::fmt::Debug + PartialEq;

    /// Its spec keywords, each with its syntax line as `docs/language.md`
    /// shows it.
    const SYNTAX: &'static [(&'static str, &'static str)];

    /// Reads the constraint line of `keyword` (one of [`Kind::SYNTAX`]),
    /// reporting what is wrong.
    fn parse(keyword: &str, p: &mut Parse<'_, '_>) -> Option<Self>;

    /// Where it applies at one instant of a phase: the one rule for the
    /// lowering (at the nodes) and the verification (at the samples).
    fn sites(&self, at: &Instant<'_>) -> Vec<Site>;

    /// Pushes its rows for one site of one node.
    fn lower(&self, l: &mut Lower<'_, '_>, site: Site);

    /// Offers its violation at one site of one sample.
    fn measure(&self, m: &mut Measure<'_>, site: Site);
}

/// A kernel's rules: rows, the locals it reads, the node dynamics it
/// reads, and its value at any scalar.
pub trait PathKernelRule {
    /// Number of rows.
    fn rows(&self, r: &RobotModel) -> usize;

    /// Which of the instance's `locals` the kernel reads directly (the
    /// others enter only through the node dynamics, or not at all).
    fn direct_locals(&self, s: &NodeShape, locals: usize) -> Vec<bool>;

    /// The contacts of the node dynamics at the instance's node, when the
    /// kernel reads its contact forces.
    fn dyn_contacts(&self) -> Option<&[usize]> {
        None
    }

    /// Writes the rows at the instance's input.
    fn eval<T: Real>(&self, input: KernelInput<'_, T>, out: &mut [T]);
}

/// What a kernel reads: the robot, the node layout, scratch kinematics
/// (`data`), the locals `x` (one node, then extra variables) and the node's
/// stacked contact forces `forces` (empty without
/// [`PathKernelRule::dyn_contacts`]).
pub struct KernelInput<'a, T: Real> {
    /// The robot.
    pub r: &'a RobotModel,
    /// The node layout.
    pub s: &'a NodeShape,
    /// Scratch space for kinematics.
    pub data: &'a mut Data<T>,
    /// The instance's locals.
    pub x: &'a [T],
    /// The node's contact forces.
    pub forces: &'a [T],
}

impl<T: Real> KernelInput<'_, T> {
    /// The pose `(p, R)` of foot `foot` at the node the locals start with,
    /// after computing in `data` the link poses of the foot's chain and of
    /// link `also`, when given.
    pub fn foot_pose(
        &mut self,
        foot: usize,
        also: Option<humanoid_dynamics::LinkId>,
    ) -> (Vector3<T>, Matrix3<T>) {
        let (q, _, _) = node(self.s, self.x, 0);
        self.r.foot_kinematics(self.data, &q, foot, also);
        self.r.foot_pose(self.data, foot)
    }
}

/// Adds the constraint `kind`, named `name`, over all phases of `g` with
/// the spec span `span`, unless a constraint of the spec is of that kind:
/// a physical-validity kind the checker puts into every spec that does not
/// name it.
pub(crate) fn add_default(
    g: &ir::Gait,
    constraints: &mut Vec<ir::Constraint>,
    spans: &mut ir::Spans,
    name: &str,
    kind: ConstraintKind,
    span: SrcSpan,
) {
    let named = constraints
        .iter()
        .any(|c| std::mem::discriminant(&c.kind) == std::mem::discriminant(&kind));
    if named || g.phases.is_empty() {
        return;
    }
    constraints.push(ir::Constraint {
        name: name.into(),
        phases: (0..g.phases.len()).map(PhaseId).collect(),
        kind,
    });
    spans.constraints.push(span);
}

/// Whether the spec bounds the CoP or the FRI in the soles (see
/// [`Instant::has_cop`]).
pub fn has_cop(p: &ir::Problem) -> bool {
    p.constraints.iter().any(|c| {
        matches!(
            c.kind,
            ConstraintKind::Sole(sole::Sole {
                point: sole::SolePoint::Cop | sole::SolePoint::Fri,
                ..
            })
        )
    })
}

/// The kernel of a kind that has none.
#[derive(Debug, Clone, PartialEq)]
pub enum NoKernel {}

impl PathKernelRule for NoKernel {
    fn rows(&self, _: &RobotModel) -> usize {
        match *self {}
    }
    fn direct_locals(&self, _: &NodeShape, _: usize) -> Vec<bool> {
        match *self {}
    }
    fn eval<T: Real>(&self, _: KernelInput<'_, T>, _: &mut [T]) {
        match *self {}
    }
}

/// A mask over `locals` that keeps the range `keep`.
pub(crate) fn only(locals: usize, keep: std::ops::Range<usize>) -> Vec<bool> {
    (0..locals).map(|j| keep.contains(&j)).collect()
}

/// The wrench `[F; T]` of the foot at `slot` of `contacts` from the stacked
/// contact forces, in units of the robot's weight (O(1) rows, like the
/// others, instead of O(m g)).
pub(crate) fn scaled_wrench<T: Real>(
    r: &RobotModel,
    contacts: &[usize],
    slot: usize,
    forces: &[T],
) -> [T; 6] {
    let f = DVector::from_column_slice(forces);
    let scale: T = c(r.wrench_scale());
    r.wrenches(contacts, &f)[slot].map(|w| w * scale)
}

/// Where a constraint applies at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Site {
    /// The whole node (state, base, one named foot).
    Node,
    /// One foot in contact: its position in the contact list and its index.
    Foot {
        /// Position in the instant's contacts.
        slot: usize,
        /// Foot index.
        foot: usize,
    },
}

impl Site {
    /// The whole node where `applies`, else no site.
    pub fn node_if(applies: bool) -> Vec<Site> {
        if applies {
            vec![Site::Node]
        } else {
            Vec::new()
        }
    }
}

/// One instant of a phase: a node of the grid, or a sample of the 1 kHz
/// verification.
pub struct Instant<'a> {
    /// The robot (feet: soles, hips, torsional friction).
    pub robot: &'a RobotModel,
    /// Feet in contact.
    pub contacts: &'a [usize],
    /// At the phase's first node (or its start time).
    pub start: bool,
    /// At the phase's last node (or its end time).
    pub end: bool,
    /// Feet whose contact force is zero at the end of the phase
    /// ([`liftoff_force::zero_force_feet`]).
    pub zero_at_end: &'a [usize],
    /// Whether the spec bounds the CoP or the FRI in the soles (then a ZMP
    /// constraint adds nothing: the ZMP is inside the hull of the CoPs).
    pub has_cop: bool,
    /// The post-impact contact set of the events that end the phase, when
    /// one of them is an inelastic touchdown (else empty;
    /// `lower::events::post_contacts`).
    pub impact: &'a [usize],
}

impl Instant<'_> {
    /// The feet in contact, as sites.
    pub fn contact_feet(&self) -> Vec<Site> {
        self.contacts
            .iter()
            .enumerate()
            .map(|(slot, &foot)| Site::Foot { slot, foot })
            .collect()
    }

    /// The feet in contact that carry force: all but those whose force is
    /// zero at the end of the phase, at its end.
    pub fn loaded_feet(&self) -> Vec<Site> {
        self.contact_feet()
            .into_iter()
            .filter(|s| !matches!(*s, Site::Foot { foot, .. } if self.end && self.zero_at_end.contains(&foot)))
            .collect()
    }
}

/// What a kind's parser reads: the checker, the constraint block's line
/// and the spec context around it.
pub struct Parse<'c, 'a> {
    /// The checker (diagnostics, spans, values).
    pub(crate) c: &'c mut Checker,
    /// Names of feet and phases, the URDF.
    pub(crate) ctx: &'a Ctx,
    /// The file.
    pub(crate) f: FileId,
    /// The constraint line (`keyword args`).
    pub(crate) entry: &'a Entry,
    /// The `phases` line.
    pub(crate) phases_entry: &'a Entry,
    /// The phases it applies to.
    pub(crate) phases: &'a [PhaseId],
    /// The feet, when they checked.
    pub(crate) feet: &'a Option<Vec<ir::Foot>>,
    /// The gait, when it checked.
    pub(crate) gait: Option<&'a ir::Gait>,
    /// The robot, when it checked.
    pub(crate) robot: Option<&'a ir::Robot>,
    /// The syntax line of the keyword (from its kind's [`Kind::SYNTAX`]).
    pub(crate) form: &'static str,
}

impl Parse<'_, '_> {
    /// Reports the line as malformed: it should read `expected`.
    pub fn malformed_as(&mut self, expected: &str, label: &str) {
        let d = Diagnostic::error(
            Code::MalformedConstraint,
            format!("expected {expected}"),
            self.line_span(),
            label,
        );
        self.c.push(d);
    }

    /// Reports the line as not of its keyword's syntax line.
    pub fn malformed(&mut self, label: &str) {
        self.malformed_as(&format!("`{}`", self.form), label);
    }

    /// The line's arguments (after the keyword).
    pub fn args(&self) -> &[Term] {
        &self.entry.terms[1..]
    }

    /// The keyword.
    pub fn keyword(&self) -> &str {
        self.entry
            .key()
            .map(|k| k.name.as_str())
            .unwrap_or_default()
    }

    /// The span of term `t`.
    pub fn span(&self, t: &Term) -> SrcSpan {
        self.c.sp(self.f, t.span())
    }

    /// The span of the whole line.
    pub fn line_span(&self) -> SrcSpan {
        self.c.sp(self.f, self.entry.span)
    }

    /// The line's optional `margin SHARE` (its only arguments): the share
    /// of a limit kept back for feedback on hardware, 0 without it; `None`
    /// after reporting a malformed line or a share outside [0, 100 %).
    pub fn margin(&mut self) -> Option<f64> {
        match self.args() {
            [] => Some(0.0),
            [Term::Expr(humanoid_grammar::Expr::Ident(i)), _] if i.name == "margin" => {
                let m = self.quantity(1, crate::check::units::Dim::NONE, "the margin")?;
                if !(0.0..1.0).contains(&m) {
                    self.error_at(
                        1,
                        Code::MarginOutOfRange,
                        format!("the margin must be at least 0 and below 100 %, not {m}"),
                        "out of range",
                    );
                    return None;
                }
                Some(m)
            }
            _ => {
                self.malformed("malformed constraint");
                None
            }
        }
    }

    /// Checks the line has no arguments.
    pub fn no_args(&mut self) -> bool {
        let kw = self.keyword().to_string();
        self.c.arity(self.f, self.entry, 0, &kw)
    }

    /// The line as `ARGS… OP VALUE` with the operator `want` at argument
    /// `at` and one value after it (the keyword's syntax line); gives the
    /// value's argument index.
    pub fn relation_at(&mut self, want: OpKind, at: usize) -> Option<usize> {
        let a = self.args();
        let pos = a.iter().position(|t| matches!(t, Term::Op(..)));
        let label = match pos {
            Some(i) if matches!(a[i], Term::Op(k, _) if k == want) && i + 2 == a.len() => {
                if i == at {
                    return Some(i + 1);
                }
                "malformed"
            }
            _ => "malformed constraint",
        };
        self.malformed(label);
        None
    }

    /// The foot named by argument `i`.
    pub fn foot(&mut self, i: usize) -> Option<FootId> {
        let t = &self.entry.terms[1 + i];
        self.c.foot_ref(self.f, self.ctx, t)
    }

    /// A quantity of dimension `want` at argument `i`.
    pub fn quantity(
        &mut self,
        i: usize,
        want: crate::check::units::Dim,
        what: &str,
    ) -> Option<f64> {
        let t = &self.entry.terms[1 + i];
        self.c.quantity(self.f, t, want, what)
    }

    /// An error at argument `i`.
    pub fn arg_error(
        &self,
        i: usize,
        code: Code,
        message: impl Into<String>,
        label: &str,
    ) -> Diagnostic {
        Diagnostic::error(code, message, self.span(&self.entry.terms[1 + i]), label)
    }

    /// Reports `message` at argument `i`.
    pub fn error_at(&mut self, i: usize, code: Code, message: impl Into<String>, label: &str) {
        let d = self.arg_error(i, code, message, label);
        self.c.push(d);
    }

    /// Whether `foot` is in contact in phase `p`.
    pub fn in_contact(&self, foot: FootId, p: PhaseId) -> bool {
        self.gait
            .and_then(|g| g.phases.get(p.0))
            .is_some_and(|ph| ph.contacts.contains(&foot))
    }

    /// E0500 for each phase where the swing foot `foot` (argument `i`) is
    /// in contact.
    pub fn swing_foot(&mut self, foot: FootId, i: usize) {
        let kw = self.keyword().to_string();
        for &p in self.phases {
            if self.in_contact(foot, p) {
                let d = self
                    .arg_error(
                        i,
                        Code::SwingConstraintOnStanceFoot,
                        format!(
                            "`{kw}` applies to a swing foot, but `{}` is in contact in phase `{}`",
                            self.ctx.feet[foot.0].0, self.ctx.phases[p.0]
                        ),
                        "in contact",
                    )
                    .with_label(
                        self.c.sp(self.f, self.phases_entry.span),
                        "during these phases",
                    );
                self.c.push(d);
            }
        }
    }

    /// An angle bound at argument `i`, not negative.
    pub fn angle_bound(&mut self, i: usize) -> Option<f64> {
        self.non_negative(i, crate::check::units::Dim::ANGLE, "the orientation bound")
    }

    /// `what`, a quantity of dimension `want` at argument `i`, not
    /// negative.
    pub fn non_negative(
        &mut self,
        i: usize,
        want: crate::check::units::Dim,
        what: &str,
    ) -> Option<f64> {
        let v = self.quantity(i, want, what)?;
        if v < 0.0 {
            self.error_at(
                i,
                Code::NotPositive,
                format!("{what} must not be negative"),
                "negative",
            );
            return None;
        }
        Some(v)
    }

    /// The feet in contact in the constraint's phases, with the phase.
    pub fn stance_feet(&self) -> Vec<(FootId, PhaseId)> {
        let Some(g) = self.gait else {
            return Vec::new();
        };
        self.phases
            .iter()
            .flat_map(|&p| g.phases[p.0].contacts.iter().map(move |&f| (f, p)))
            .collect()
    }
}

/// What a kind's lowering writes into: the NLP builder and the node.
pub struct Lower<'b, 'p> {
    /// The builder (groups, rows).
    pub(crate) b: &'b mut Builder<'p>,
    /// The robot.
    pub(crate) robot: &'p RobotModel,
    /// The constraint's name.
    pub(crate) name: &'b str,
    /// The constraint's spec span.
    pub(crate) span: Option<SrcSpan>,
    /// Phase index and name.
    pub(crate) phase: (usize, &'b str),
    /// Node index in the phase.
    pub(crate) k: usize,
    /// The node's time as a fraction of the phase duration.
    pub(crate) at: f64,
    /// The phase's duration layout.
    pub(crate) dur: crate::lower::DurLayout,
    /// Fixed phase durations (NaN where variable).
    pub(crate) durations: &'b [f64],
    /// The node's contacts.
    pub(crate) contacts: &'b [usize],
    /// The post-impact contact set after the phase (see [`Instant::impact`]).
    pub(crate) impact: &'b [usize],
    /// The node's variables.
    pub(crate) vars: Vec<usize>,
    /// Variable bounds: `(phase, set, span)` per `bounds` constraint.
    pub(crate) bounds: &'b mut Vec<(usize, BoundSet, Option<SrcSpan>)>,
}

impl Lower<'_, '_> {
    /// Row label `name.what[foot][phase][k]`.
    pub fn label(&self, what: &str, foot: usize) -> String {
        format!(
            "{}.{what}[{}][{}][{}]",
            self.name, self.robot.feet[foot].name, self.phase.1, self.k
        )
    }

    /// The group `what` of this constraint.
    pub fn group(&mut self, what: &str, kind: GroupKind) -> u32 {
        self.b.group(self.name, what, kind, self.span)
    }

    /// The node's variables followed by the duration when it is variable,
    /// and the duration as the kernel reads it.
    pub fn vars_with_duration(&self) -> (Vec<usize>, Dur) {
        let mut vars = self.vars.clone();
        let dur = match self.dur {
            crate::lower::DurLayout::Fixed(d) => Dur::Fixed(d),
            crate::lower::DurLayout::Var(i) => {
                vars.push(i);
                Dur::Var(vars.len() - 1)
            }
        };
        (vars, dur)
    }

    /// Pushes inequality rows `kernel ≥ lower`.
    pub fn push_ge(&mut self, what: &str, label: String, kernel: PathKernel, lower: f64) {
        self.push_ge_with(what, label, kernel, self.vars.clone(), lower);
    }

    /// Pushes inequality rows `kernel ≥ lower` over `vars`.
    pub fn push_ge_with(
        &mut self,
        what: &str,
        label: String,
        kernel: PathKernel,
        vars: Vec<usize>,
        lower: f64,
    ) {
        let tag = self.group(what, GroupKind::Inequality);
        self.b
            .push(tag, label, Kernel::Path(kernel), vars, lower, f64::INFINITY);
    }

    /// Pushes inequality rows `lower ≤ kernel ≤ upper`.
    pub fn push_range(
        &mut self,
        what: &str,
        label: String,
        kernel: PathKernel,
        (lower, upper): (f64, f64),
    ) {
        let tag = self.group(what, GroupKind::Inequality);
        self.b.push(
            tag,
            label,
            Kernel::Path(kernel),
            self.vars.clone(),
            lower,
            upper,
        );
    }

    /// Pushes second-order-cone rows.
    pub fn push_cone(&mut self, what: &str, label: String, kernel: PathKernel) {
        let tag = self.group(what, GroupKind::Cone);
        self.b
            .push_cone(tag, label, Kernel::Path(kernel), self.vars.clone());
    }
}

/// What a kind's verification reads at one 1 kHz sample, and where it
/// offers its violations.
pub struct Measure<'a> {
    /// The robot; `data` holds its kinematics at the sample.
    pub(crate) robot: &'a RobotModel,
    /// The problem.
    pub(crate) problem: &'a ir::Problem,
    /// Kinematics at the sample.
    pub(crate) data: &'a Data<f64>,
    /// The sample's state and torques.
    pub(crate) q: &'a DVector<f64>,
    /// Velocities.
    pub(crate) v: &'a [f64],
    /// Torques.
    pub(crate) tau: &'a [f64],
    /// The contact wrenches at the sample (per contact), when the contact
    /// problem is regular.
    pub(crate) wrenches: Option<&'a [[f64; 6]]>,
    /// Time of the sample (s, from the half stride's start) and in the
    /// phase.
    pub(crate) t: f64,
    /// Time in the phase (s).
    pub(crate) t_phase: f64,
    /// Phase index and its duration.
    pub(crate) phase: (usize, f64),
    /// Every phase's duration.
    pub(crate) durations: &'a [f64],
    /// The robot's weight (N).
    pub(crate) mg: f64,
    /// Foot positions at the phase start.
    pub(crate) start_feet: &'a [Vector3<f64>],
    /// The post-impact contact set after the phase (see [`Instant::impact`]).
    pub(crate) impact: &'a [usize],
    /// The checks.
    pub(crate) checks: &'a mut Checks,
    /// The constraint's name and spec span.
    pub(crate) name: &'a str,
    /// Spec span.
    pub(crate) span: Option<SpecSpan>,
}

impl Measure<'_> {
    /// Offers `value` (a violation when positive) for the check `what`.
    pub fn offer(
        &mut self,
        what: &str,
        unit: &'static str,
        value: f64,
        at: impl FnOnce() -> String,
    ) {
        let i = self.checks.slot(self.name, what, unit, self.span.clone());
        self.checks.offer(i, value, self.t, at);
    }

    /// Records `value`, a distance the constraint keeps at least `bound`,
    /// for the least value over the samples (reported beside the
    /// violations).
    pub fn record_min(&mut self, what: &'static str, bound: f64, value: f64, at: String) {
        self.checks
            .record_min(self.name, what, bound, value, self.t, at);
    }

    /// Attaches `note` (how the measure is computed, for the report) to the
    /// least value of `what` that [`Self::record_min`] keeps.
    pub fn note(&mut self, what: &'static str, note: String) {
        self.checks.note(self.name, what, note);
    }

    /// The name of foot `f`, for a check's location.
    pub fn foot_name(&self, f: usize) -> impl FnOnce() -> String + use<> {
        let n = self.robot.feet[f].name.clone();
        move || n
    }
}

/// Rows `[U, angles]` of an orientation cone over
/// [`RobotModel::cone_angles`].
pub(crate) fn orientation_cone<T: Real>(r: &RobotModel, max: f64, a: &[T; 3], out: &mut [T]) {
    let angles = r.cone_angles(a);
    out[0] = c(max);
    out[1..=angles.len()].copy_from_slice(angles);
}

/// Euclidean norm of the angles an orientation cone bounds
/// ([`RobotModel::cone_angles`]).
pub(crate) fn angle_norm(r: &RobotModel, a: &[f64; 3]) -> f64 {
    r.cone_angles(a).iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::ConstraintKind;

    /// Each kind's syntax line is the one `docs/language.md` shows for it.
    #[test]
    fn syntax_lines_are_the_language_reference() {
        let doc = include_str!("../../../docs/language.md");
        let section = doc
            .split("## constraint\n")
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .expect("a constraint section");
        for (kw, line) in ConstraintKind::syntax() {
            assert!(
                section
                    .lines()
                    .any(|l| l.trim_start().starts_with(&format!("- `{line}`"))),
                "docs/language.md's constraint section has no line `- `{line}`` for `{kw}`"
            );
        }
    }
}
