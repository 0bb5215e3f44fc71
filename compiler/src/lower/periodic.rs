//! Periodicity (paper Sect. 3.1 item 2): the half stride ends where the
//! next one starts with the legs swapped, so the state at the first node
//! is the mirror image of the state at the last (`q⁰ = P q^N`,
//! `v⁰ = P v⁺`, `v⁺` after the impact of the last phase's events when one
//! is an inelastic touchdown). The mirror map swaps paired joints with
//! their signs and gives the base's rotational and linear quantities the
//! mirror's signs; without mirroring it is the identity.
//!
//! The base translations have no position row, and with a flat foot in
//! contact at the start neither has the base orientation: the foot
//! placements (the first foot at the origin, the landing foot at
//! `x = step`) and the periodic joint angles imply them, and rows for both
//! would make the constraint Jacobian rank-deficient. The step offset is
//! therefore the landing foot's placement.
//!
//! The spec chooses what applies: positions, velocities, joint torques
//! (each actuated joint's torque at the first node equals its image's at
//! the last, signed) and contact wrenches (each foot in contact at the
//! start has the mirrored wrench of its image at the end, when the
//! image is in contact there).

use super::events::post_contacts;
use super::kernel::Kernel;
use super::layout::Layout;
use super::placement::step_label;
use super::{Builder, GroupKind, PeriodicMap};
use crate::ir;

impl Builder<'_> {
    /// A group of periodicity rows: each an equality, all at the
    /// `periodic` block.
    fn periodic_group(&mut self, what: &str) -> u32 {
        self.group("periodic", what, GroupKind::Equality, self.p.spans.periodic)
    }

    /// The periodicity rows, and the q/v row maps with the feet of the
    /// impact at the end (`None` without periodicity).
    pub(super) fn periodicity(&mut self, l: &Layout) -> Option<PeriodicMap> {
        let (p, robot) = (self.p, self.r);
        let (phases, shape, stride) = (&l.phases, &l.shape, l.stride);
        let planar = robot.planar;
        let step_label = step_label(p);
        let mut periodic_map = None;
        if let Some(per) = &p.periodic {
            let tag = self.periodic_group("mirrored start = end (+ step)");
            if let Some(sl) = &step_label
                && per.offset.iter().any(|&o| o != 0.0)
            {
                self.groups[tag as usize].related.push(sl.clone());
            }
            let lp = phases.len() - 1;
            let (post, touch, _) = post_contacts(p, phases, lp);
            let impact = if touch { post.clone() } else { Vec::new() };
            let mirror = per.mirror.then_some(p.mirror.as_ref()).flatten();
            let (rot, lin) = mirror.map_or(([1.0; 3], [1.0; 3]), |m| (m.rotational, m.linear));
            let flat_start = phases[0]
                .contacts
                .iter()
                .any(|&f| robot.feet[f].sole.is_some());
            let mut q_map = Vec::new();
            let mut v_map = Vec::new();
            // Torque rows `(actuated index at start, at end, sign)`.
            let mut u_map = Vec::new();
            if planar {
                if !flat_start || phases[0].contacts.is_empty() {
                    q_map.push((2, 2, rot[1]));
                }
                v_map.extend([(0, 0, lin[0]), (1, 1, lin[2]), (2, 2, rot[1])]);
            } else if robot.floating {
                if !flat_start || phases[0].contacts.is_empty() {
                    q_map.extend([(3, 3, rot[0]), (4, 4, rot[1]), (5, 5, rot[2])]);
                }
                for i in 0..3 {
                    v_map.push((i, i, lin[i]));
                    v_map.push((3 + i, 3 + i, rot[i]));
                }
                v_map.sort_by_key(|e| e.0);
            }
            for (k, id) in robot.act_ir.iter().enumerate() {
                let (img, sign) = mirror.and_then(|m| m.joint(*id)).unwrap_or((*id, 1.0));
                let Some(kb) = robot.act_ir.iter().position(|x| *x == img) else {
                    continue;
                };
                q_map.push((robot.act_q[kb], robot.act_q[k], sign));
                v_map.push((robot.act_v[kb], robot.act_v[k], sign));
                u_map.push((kb, k, sign));
            }
            u_map.sort_by_key(|e| e.0);
            q_map.sort_by_key(|e| e.0);
            v_map.sort_by_key(|e| e.0);
            if !per.apply.positions {
                q_map.clear();
            }
            if !per.apply.velocities {
                v_map.clear();
            }
            let last = phases[lp].nodes - 1;
            let vars: Vec<usize> = l.node_vars(lp, last).chain(l.node_vars(0, 0)).collect();
            periodic_map = Some((q_map.clone(), v_map.clone(), impact.clone()));
            if !q_map.is_empty() || !v_map.is_empty() {
                self.push(
                    tag,
                    "periodic[state]".into(),
                    Kernel::Periodic {
                        q_map,
                        v_map,
                        impact,
                    },
                    vars.clone(),
                    0.0,
                    0.0,
                );
            }
            if per.apply.torques {
                let utag = self.periodic_group("mirrored joint torques");
                let tau0 = shape.tau().start;
                let end = phases[lp].first_var + last * stride + tau0;
                let start = phases[0].first_var + tau0;
                for &(kb, ka, sign) in &u_map {
                    self.push(
                        utag,
                        format!("periodic[torque {}]", robot.act_names[kb]),
                        Kernel::Linear {
                            coef: vec![-sign, 1.0],
                        },
                        vec![end + ka, start + kb],
                        0.0,
                        0.0,
                    );
                }
            }
            if per.apply.forces {
                let ftag = self.periodic_group("mirrored contact wrenches");
                for &fb in &phases[0].contacts {
                    let fa = mirror.map_or(fb, |m| m.foot(ir::FootId(fb)).0);
                    if !phases[lp].contacts.contains(&fa) || (touch && lp == 0) {
                        continue;
                    }
                    let signs = [lin[0], lin[1], lin[2], rot[0], rot[1], rot[2]];
                    self.push(
                        ftag,
                        format!("periodic[wrench {}]", robot.feet[fb].name),
                        Kernel::PeriodicForce {
                            contacts_a: phases[lp].contacts.clone(),
                            foot_a: fa,
                            contacts_b: phases[0].contacts.clone(),
                            foot_b: fb,
                            signs,
                        },
                        vars.clone(),
                        0.0,
                        0.0,
                    );
                }
            }
        }
        periodic_map
    }
}
