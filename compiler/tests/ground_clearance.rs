//! The default `ground_clearance` on tud17: at every interior node of the
//! single support the swing sole's four corners (16 cm x 9 cm about the foot
//! frame) are rows of their height above the ground, and a stance foot
//! has none.

mod common;

use humanoid_dynamics::Data;
use nalgebra::{DVector, Vector3};

#[test]
fn the_rows_are_the_swing_sole_corners_heights() {
    let p = common::tud17(Some(4));
    let (nlp, x, g) = common::rows_at_guess(&p);
    let r = &nlp.robot;
    let mut data = Data::<f64>::new(&r.model);
    let blocks = common::node_blocks(&nlp, "ground_clearance.ground[");
    for b in &blocks {
        assert_eq!(
            b.name,
            format!("ground_clearance.ground[left][sls][{}]", b.k)
        );
        let s = nlp.node_start(b.phase, b.k);
        r.kinematics(&mut data, &DVector::from_column_slice(&x[s..s + r.nq]));
        let (pos, rot) = r.foot_pose(&data, 0);
        assert_eq!(b.rows, 4);
        for (i, (cx, cy)) in [
            (-0.08, -0.045),
            (-0.08, 0.045),
            (0.08, -0.045),
            (0.08, 0.045),
        ]
        .into_iter()
        .enumerate()
        {
            let want = (pos + rot * Vector3::new(cx, cy, 0.0)).z;
            assert!((g[b.row + i] - want).abs() < 1e-12, "{} corner {i}", b.name);
        }
    }
    // The single support's two interior nodes (at its ends the foot is on
    // the ground by the placement rows); the double support has no swing
    // foot.
    assert_eq!(blocks.len(), 2);
}
