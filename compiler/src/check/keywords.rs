//! The spec's keywords: the block kinds and the settings and nested blocks
//! each kind takes. The block checkers sort a block's lines with these
//! lists (`Checker::fields`), and the language server's completion and the
//! editor grammar's test read the same lists (with the constraint kinds
//! and cost terms of their registries, [`all`]), so none of them can drift
//! from what the checker accepts.

/// The lines one block kind takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockKeywords {
    /// The block kind, as written before the block's name.
    pub kind: &'static str,
    /// The kind of the block it nests in (`None` at the top level).
    pub parent: Option<&'static str>,
    /// Its settings (entry keys).
    pub settings: &'static [&'static str],
    /// The kinds of the blocks it holds.
    pub blocks: &'static [&'static str],
}

/// The `robot` block.
pub const ROBOT: BlockKeywords = BlockKeywords {
    kind: "robot",
    parent: None,
    settings: &["urdf", "base", "hold"],
    blocks: &["joint", "motor"],
};

/// A `joint` block in `robot`; the first three are bounds.
pub const JOINT: BlockKeywords = BlockKeywords {
    kind: "joint",
    parent: Some("robot"),
    settings: &["position", "velocity", "torque", "armature"],
    blocks: &[],
};

/// A `motor` block in `robot`; the first three are required.
pub const MOTOR: BlockKeywords = BlockKeywords {
    kind: "motor",
    parent: Some("robot"),
    settings: &[
        "resistance",
        "gear_ratio",
        "torque_constant",
        "voltage",
        "current_limit",
        "rotor_inertia",
    ],
    blocks: &[],
};

/// A `foot` block.
pub const FOOT: BlockKeywords = BlockKeywords {
    kind: "foot",
    parent: None,
    settings: &[
        "link",
        "sole",
        "point",
        "offset",
        "reference",
        "mu_t",
        "mu_d",
        "hip",
    ],
    blocks: &[],
};

/// The `mirror` block.
pub const MIRROR: BlockKeywords = BlockKeywords {
    kind: "mirror",
    parent: None,
    settings: &["pair", "map", "self", "sign"],
    blocks: &[],
};

/// The `periodic` block.
pub const PERIODIC: BlockKeywords = BlockKeywords {
    kind: "periodic",
    parent: None,
    settings: &["map", "offset", "apply"],
    blocks: &[],
};

/// The `gait` block.
pub const GAIT: BlockKeywords = BlockKeywords {
    kind: "gait",
    parent: None,
    settings: &["step", "period", "event"],
    blocks: &["phase"],
};

/// A `phase` block in `gait`.
pub const PHASE: BlockKeywords = BlockKeywords {
    kind: "phase",
    parent: Some("gait"),
    settings: &["contact", "nodes", "duration"],
    blocks: &[],
};

/// A `constraint` block: `phases` and one line of a constraint kind (the
/// kinds are the registry's, [`crate::constraint::ConstraintKind::syntax`]).
pub const CONSTRAINT: BlockKeywords = BlockKeywords {
    kind: "constraint",
    parent: None,
    settings: &["phases"],
    blocks: &[],
};

/// The `cost` block: its lines are cost terms
/// ([`crate::cost::CostKind::names`]).
pub const COST: BlockKeywords = BlockKeywords {
    kind: "cost",
    parent: None,
    settings: &[],
    blocks: &[],
};

/// The `discretization` block.
pub const DISCRETIZATION: BlockKeywords = BlockKeywords {
    kind: "discretization",
    parent: None,
    settings: &[
        "scheme",
        "formulation",
        "refine",
        "mesh_tolerance",
        "max_nodes",
    ],
    blocks: &[],
};

/// The `solver` block.
pub const SOLVER: BlockKeywords = BlockKeywords {
    kind: "solver",
    parent: None,
    settings: &[
        "backend",
        "tolerance",
        "max_iterations",
        "initial_guess",
        "hessian",
    ],
    blocks: &[],
};

/// The `runtime` block.
pub const RUNTIME: BlockKeywords = BlockKeywords {
    kind: "runtime",
    parent: None,
    settings: &[
        "rate",
        "teach_in",
        "tracking",
        "feedforward",
        "foot_placement",
    ],
    blocks: &["pd", "task", "compensation", "torso"],
};

/// A `pd` block in `runtime`.
pub const PD: BlockKeywords = BlockKeywords {
    kind: "pd",
    parent: Some("runtime"),
    settings: &["kp", "kd"],
    blocks: &[],
};

/// A `torso` block in `runtime`: the torso balance gains.
pub const TORSO: BlockKeywords = BlockKeywords {
    kind: "torso",
    parent: Some("runtime"),
    settings: &["kp", "kd"],
    blocks: &[],
};

/// A `task` block in `runtime`.
pub const TASK: BlockKeywords = BlockKeywords {
    kind: "task",
    parent: Some("runtime"),
    settings: &["link", "com", "point", "directions", "gain"],
    blocks: &[],
};

/// A `compensation` block in `runtime`.
pub const COMPENSATION: BlockKeywords = BlockKeywords {
    kind: "compensation",
    parent: Some("runtime"),
    settings: &["keyframe"],
    blocks: &[],
};

/// Every block kind, top-level ones in the order `check` lists them.
pub static BLOCKS: [BlockKeywords; 17] = [
    ROBOT,
    FOOT,
    MIRROR,
    PERIODIC,
    GAIT,
    CONSTRAINT,
    COST,
    DISCRETIZATION,
    SOLVER,
    RUNTIME,
    JOINT,
    MOTOR,
    PHASE,
    PD,
    TASK,
    COMPENSATION,
    TORSO,
];

/// The top-level line `include "FILE"` (the grammar's one keyword).
pub const INCLUDE: &str = "include";

/// The top-level block kinds.
pub const TOP: [&str; 10] = [
    ROBOT.kind,
    FOOT.kind,
    MIRROR.kind,
    PERIODIC.kind,
    GAIT.kind,
    CONSTRAINT.kind,
    COST.kind,
    DISCRETIZATION.kind,
    SOLVER.kind,
    RUNTIME.kind,
];

/// The block kind `kind`.
pub fn block(kind: &str) -> Option<&'static BlockKeywords> {
    BLOCKS.iter().find(|b| b.kind == kind)
}

/// What a line of a `kind` block may start with: its settings, its nested
/// block kinds, and for `constraint` and `cost` the kinds and terms of
/// their registries.
pub fn line_starts(kind: &str) -> Vec<&'static str> {
    let Some(b) = block(kind) else {
        return Vec::new();
    };
    let mut out: Vec<&'static str> = b.settings.iter().chain(b.blocks).copied().collect();
    if kind == CONSTRAINT.kind {
        out.extend(constraint_kinds());
    } else if kind == COST.kind {
        out.extend(crate::cost::CostKind::names());
    }
    out
}

/// The constraint kinds' keywords, in registry order.
pub fn constraint_kinds() -> Vec<&'static str> {
    crate::constraint::ConstraintKind::syntax()
        .into_iter()
        .map(|(k, _)| k)
        .collect()
}

/// Every keyword of the language: `include`, the block kinds, their
/// settings, the constraint kinds and the cost terms, each once.
pub fn all() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = vec![INCLUDE];
    for b in &BLOCKS {
        for k in std::iter::once(b.kind).chain(b.settings.iter().copied()) {
            if !out.contains(&k) {
                out.push(k);
            }
        }
    }
    for k in constraint_kinds()
        .into_iter()
        .chain(crate::cost::CostKind::names())
    {
        if !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_declared_once_and_nests_in_a_declared_block() {
        for b in &BLOCKS {
            assert_eq!(BLOCKS.iter().filter(|o| o.kind == b.kind).count(), 1);
            match b.parent {
                None => assert!(TOP.contains(&b.kind), "{}", b.kind),
                Some(p) => assert!(block(p).is_some_and(|p| p.blocks.contains(&b.kind))),
            }
        }
        for k in TOP {
            assert_eq!(block(k).and_then(|b| b.parent), None, "{k}");
        }
    }

    #[test]
    fn all_holds_the_registries_kinds_and_terms() {
        let all = all();
        assert!(all.contains(&"friction_cone") && all.contains(&"joule_loss"));
        assert!(all.contains(&"rotor_inertia") && all.contains(&"compensation"));
        assert_eq!(line_starts("cost"), crate::cost::CostKind::names());
        assert!(line_starts("constraint").starts_with(&["phases", "bounds"]));
    }
}
