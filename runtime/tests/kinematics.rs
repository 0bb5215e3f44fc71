//! Jacobi-task Jacobians on tud17 against central differences of the
//! forward kinematics, and the walker with model kinematics allocating
//! nothing is covered in `no_alloc.rs`.

use humanoid_dynamics::{Data, Model, ModelOptions};
use humanoid_runtime::kinematics::ModelKinematics;
use humanoid_runtime::program::{JacobiTask, TaskPoint};
use humanoid_runtime::testing::{hold_program, tud17_bent_knees, tud17_hip_shift_tasks};
use humanoid_runtime::walker::TaskKinematics;
use nalgebra::{DVector, Vector3};

fn tud17() -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/robots/tud17.urdf");
    Model::from_urdf_file(&p, &ModelOptions::default()).expect("tud17")
}

/// Position of the task point (root at identity) for program posture `q`.
fn point(model: &Model, names: &[String], q: &[f64], task: &JacobiTask) -> Vector3<f64> {
    let mut full: DVector<f64> = model.neutral();
    for (n, v) in names.iter().zip(q) {
        let id = model.joint_id(n).expect("joint");
        full[model.q_index(id).expect("q")] = *v;
    }
    let mut data = Data::new(model);
    match &task.point {
        TaskPoint::Link { link, offset } => {
            humanoid_dynamics::kinematics::forward_kinematics(model, &mut data, &full);
            let l = model.link_id(link).expect("link");
            humanoid_dynamics::jacobian::point_position(model, &data, l, &Vector3::from(*offset))
        }
        TaskPoint::CenterOfMass => humanoid_dynamics::com::center_of_mass(model, &mut data, &full),
    }
}

#[test]
fn task_jacobians_match_finite_differences() {
    let model = tud17();
    let mut program = hold_program(&tud17_bent_knees(), "");
    let mut tasks = tud17_hip_shift_tasks(10.0, &[(0.0, 0.01)], 1.0);
    tasks.push(JacobiTask {
        name: "com".into(),
        point: TaskPoint::CenterOfMass,
        directions: [true, true, true],
        orientation: [false; 3],
        joints: vec!["l_hip_y".into(), "waist_z".into(), "r_knee".into()],
        gain: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        heuristic: vec![],
        teach_in: vec![],
    });
    tasks[0].point = TaskPoint::Link {
        link: "l_foot".into(),
        offset: [0.03, -0.01, -0.04],
    };
    program.compensation.tasks = tasks.clone();
    let names: Vec<String> = program.joints.iter().map(|j| j.name.clone()).collect();
    let mut kin = ModelKinematics::new(model.clone(), &program).expect("kin");
    // A non-trivial posture.
    let q: Vec<f64> = (0..names.len())
        .map(|i| 0.1 + 0.07 * (i as f64).sin())
        .collect();
    kin.set_configuration(&q);
    for (k, task) in tasks.iter().enumerate() {
        let n = task.joints.len();
        let mut jac = vec![0.0; 6 * n];
        kin.point_jacobian(k, &mut jac);
        for (c, jn) in task.joints.iter().enumerate() {
            let i = names.iter().position(|x| x == jn).expect("joint");
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let d =
                (point(&model, &names, &qp, task) - point(&model, &names, &qm, task)) / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (jac[r * n + c] - d[r]).abs() < 1e-7,
                    "task {} joint {jn} row {r}: {} vs {}",
                    task.name,
                    jac[r * n + c],
                    d[r]
                );
            }
        }
    }
    // The hip roll moves the left sole laterally: a nonzero y entry.
    let mut jac = vec![0.0; 36];
    kin.point_jacobian(1, &mut jac);
    assert!(jac[6].abs() > 0.3, "r_hip_x lateral lever {}", jac[6]);
}

#[test]
fn unknown_names_are_refused() {
    let model = tud17();
    let mut program = hold_program(&[("l_knee", 0.3), ("wrist", 0.0)], "");
    assert!(ModelKinematics::new(model.clone(), &program).is_err());
    program.joints.pop();
    program.compensation.tasks = vec![JacobiTask {
        name: "t".into(),
        point: TaskPoint::Link {
            link: "no_such_link".into(),
            offset: [0.0; 3],
        },
        directions: [true, false, false],
        orientation: [false; 3],
        joints: vec!["l_knee".into()],
        gain: vec![1.0],
        heuristic: vec![],
        teach_in: vec![],
    }];
    assert!(ModelKinematics::new(model, &program).is_err());
}
