//! `Walker::update` allocates nothing: counted by a global allocator, over
//! ramp, running with Jacobi and teach-in compensation, a fault and safe hold.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use humanoid_runtime::Walker;
use humanoid_runtime::kinematics::ModelKinematics;
use humanoid_runtime::program::{
    CartesianKeyframe, JacobiTask, JointKeyframe, JointTeachIn, TaskPoint,
};
use humanoid_runtime::testing::{
    ConstantJacobian, ScriptedHardware, hold_program, ramp_keyframes, sine_program,
    tud17_bent_knees, tud17_hip_shift_tasks,
};
use humanoid_runtime::walker::{Mode, SafetyConfig};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Counting is on for this thread: the harness's other threads may
    /// allocate meanwhile (they did, on a loaded machine).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.with(Cell::get) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

/// Allocations on this thread while `f` runs.
fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCS.load(Ordering::SeqCst) - before
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn update_allocates_nothing() {
    let names = ["hip", "knee", "ankle"];
    let mut p = sine_program(&names);
    p.compensation.tasks.push(JacobiTask {
        name: "shift".into(),
        point: TaskPoint::CenterOfMass,
        directions: [false, true, false],
        orientation: [false; 3],
        joints: names.iter().map(|s| s.to_string()).collect(),
        gain: vec![10.0],
        heuristic: ramp_keyframes(0.5, [0.0, 0.01, 0.0]),
        teach_in: vec![CartesianKeyframe {
            t: 0.3,
            dp: [0.0, 0.002, 0.0],
        }],
    });
    p.compensation.joint_teach_in.push(JointTeachIn {
        joint: "knee".into(),
        keyframes: vec![
            JointKeyframe { t: 0.1, dq: 0.0 },
            JointKeyframe { t: 0.9, dq: 0.02 },
        ],
    });
    let mut kin = ConstantJacobian {
        jacobians: vec![
            [
                [0.0, 0.0, 0.0, 0.3, 0.2, 0.1, 0.0, 0.0, 0.0].as_slice(),
                &[0.0; 9],
            ]
            .concat(),
        ],
    };
    let hw_names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let mut hw = ScriptedHardware::new(&names, &[0.1, 0.1, 0.1]);
    let mut w = Walker::configure(p, &hw_names, SafetyConfig::default()).expect("configure");
    w.activate(&mut hw, 0.0);
    let dt = 1.0 / 250.0;
    let mut running = 0;
    let n = allocations(|| {
        for k in 1..3000 {
            let t = f64::from(k) * dt;
            if k == 2900 {
                hw.nan_joint = Some(0);
            }
            hw.step(t);
            if let Mode::Running { .. } = w.update(&mut hw, &mut kin, t) {
                running += 1;
            }
        }
    });
    assert_eq!(n, 0, "update allocated {n} times");
    assert!(running > 2000, "ran {running} ticks");
    assert_eq!(w.mode(), Mode::SafeHold);
    assert!(w.jacobi_offsets()[1].abs() > 1e-4);

    // The same with the tud17 model's Jacobians (two hip-shift tasks).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/robots/tud17.urdf");
    let model =
        humanoid_dynamics::Model::from_urdf_file(&path, &Default::default()).expect("tud17");
    let posture = tud17_bent_knees();
    let mut p = hold_program(&posture, "");
    p.compensation.tasks = tud17_hip_shift_tasks(10.0, &[(0.0, 0.0), (0.5, 0.01)], 1.0);
    let mut kin = ModelKinematics::new(model, &p).expect("kinematics");
    let names: Vec<&str> = posture.iter().map(|j| j.0).collect();
    let q0: Vec<f64> = posture.iter().map(|j| j.1).collect();
    let hw_names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    let mut hw = ScriptedHardware::new(&names, &q0);
    let mut w = Walker::configure(p, &hw_names, SafetyConfig::default()).expect("configure");
    w.activate(&mut hw, 0.0);
    let n = allocations(|| {
        for k in 1..1000 {
            let t = f64::from(k) * dt;
            hw.step(t);
            w.update(&mut hw, &mut kin, t);
        }
    });
    assert_eq!(n, 0, "update with model kinematics allocated {n} times");
    assert!(matches!(w.mode(), Mode::Running { .. }));
    assert!(w.jacobi_offsets().iter().any(|d| d.abs() > 1e-4));
}

/// Runs the committed program `tests/data/{name}_compiled.program.bin` on
/// the simulator from a moving start for `ticks` physics steps, counting
/// the allocations of `update`; returns them and the walker.
fn simulated_allocations(name: &str, ticks: u32) -> (usize, Walker) {
    use humanoid_runtime::Program;
    use humanoid_runtime::hardware::Hardware;
    use humanoid_runtime::sim::{RunOptions, Simulator};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("tests/data/{name}_compiled.program.bin"));
    let p = Program::load_embedded(&path).expect("program");
    let model = p.robot_model().expect("model");
    let opts = RunOptions::for_program(&p);
    let mut sim = Simulator::new(model.clone(), &p, opts.sim.clone()).expect("sim");
    assert!(sim.start_moving(&p));
    let mut safety = opts.safety;
    safety.min_ramp_time = 0.0;
    let every = (1.0 / (p.control_rate_hz * opts.sim.dt)).round() as u32;
    let mut kin = ModelKinematics::new(model, &p).expect("kinematics");
    let mut w = Walker::configure(p, &sim.joint_names(), safety).expect("configure");
    w.activate(&mut sim, 0.0);
    let mut n = 0;
    for k in 0..ticks {
        if k % every == 0 {
            let t = sim.time();
            n += allocations(|| {
                w.update(&mut sim, &mut kin, t);
            });
        }
        sim.step();
    }
    (n, w)
}

/// Phase tracking (the compiled five-link walker on the simulator, the
/// walker reading the IMU and the stance foot's kinematics every tick)
/// allocates nothing in `update` either, through its touchdowns.
#[test]
fn phase_tracked_update_allocates_nothing() {
    // 2 s: about three half strides of 0.7 s.
    let (n, w) = simulated_allocations("five_link", 2000);
    assert_eq!(n, 0, "update allocated {n} times");
    assert!(w.touchdowns() >= 2, "{} touchdowns", w.touchdowns());
    assert!(matches!(w.mode(), Mode::Running { .. }));
}

/// Nor does balance (Bolt's feed-forward, foot placement, torso balance
/// and touchdown correction, with the foot Jacobians every tick), through
/// a touchdown.
#[test]
fn balanced_update_allocates_nothing() {
    let (n, w) = simulated_allocations("bolt", 600);
    assert_eq!(n, 0, "update allocated {n} times");
    assert!(w.touchdowns() >= 1, "{} touchdowns", w.touchdowns());
}
