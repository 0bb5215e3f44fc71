//! Hock-Schittkowski problems (numbering and formulations of Hock &
//! Schittkowski 1981, LNEMS 187; optima as published there and in
//! Schittkowski's 2009 report). Inequalities are written `g(x) ≥ 0` as in
//! the book unless both sides are given.

use super::{S, TestProblem, k};
use num_dual::DualNum;

const INF: f64 = f64::INFINITY;

fn rosen(x: &[S]) -> S {
    (x[1] - x[0].powi(2)).powi(2) * 100.0 + (k(1.0) - x[0]).powi(2)
}

/// The objective of HS46 and of HS49 (the two differ in their rows).
fn hs046_objective(x: &[S]) -> S {
    (x[0] - x[1]).powi(2) + (x[2] - 1.0).powi(2) + (x[3] - 1.0).powi(4) + (x[4] - 1.0).powi(6)
}

/// Every Hock-Schittkowski problem of the suite, in numerical order.
pub fn all() -> Vec<TestProblem> {
    let s2 = 2f64.sqrt();
    let s3 = 3f64.sqrt();
    let mut v = vec![
        TestProblem::new("hs001", vec![-2.0, 1.0], rosen, 0.0)
            .bounds(vec![-INF, -1.5], vec![INF, INF])
            .x_star(vec![1.0, 1.0]),
        TestProblem::new("hs002", vec![-2.0, 1.0], rosen, 0.0504261879)
            .bounds(vec![-INF, 1.5], vec![INF, INF])
            .x_star(vec![1.224370749, 1.5]),
        TestProblem::new(
            "hs003",
            vec![10.0, 1.0],
            |x| x[1] + (x[1] - x[0]).powi(2) * 1e-5,
            0.0,
        )
        .bounds(vec![-INF, 0.0], vec![INF, INF])
        .x_star(vec![0.0, 0.0]),
        TestProblem::new(
            "hs004",
            vec![1.125, 0.125],
            |x| (x[0] + 1.0).powi(3) / 3.0 + x[1],
            8.0 / 3.0,
        )
        .bounds(vec![1.0, 0.0], vec![INF, INF])
        .x_star(vec![1.0, 0.0]),
        TestProblem::new(
            "hs005",
            vec![0.0, 0.0],
            |x| (x[0] + x[1]).sin() + (x[0] - x[1]).powi(2) - x[0] * 1.5 + x[1] * 2.5 + 1.0,
            -0.5 * s3 - std::f64::consts::PI / 3.0,
        )
        .bounds(vec![-1.5, -3.0], vec![4.0, 3.0])
        .x_star(vec![
            0.5 - std::f64::consts::PI / 3.0,
            -0.5 - std::f64::consts::PI / 3.0,
        ]),
        TestProblem::new("hs006", vec![-1.2, 1.0], |x| (k(1.0) - x[0]).powi(2), 0.0)
            .cons(|x| vec![(x[1] - x[0].powi(2)) * 10.0], 1, 0)
            .x_star(vec![1.0, 1.0]),
        TestProblem::new(
            "hs007",
            vec![2.0, 2.0],
            |x| (x[0].powi(2) + 1.0).ln() - x[1],
            -s3,
        )
        .cons(
            |x| vec![(x[0].powi(2) + 1.0).powi(2) + x[1].powi(2) - 4.0],
            1,
            0,
        )
        .x_star(vec![0.0, s3]),
        TestProblem::new("hs008", vec![2.0, 1.0], |_| k(-1.0), -1.0).cons(
            |x| vec![x[0].powi(2) + x[1].powi(2) - 25.0, x[0] * x[1] - 9.0],
            2,
            0,
        ),
        TestProblem::new(
            "hs009",
            vec![0.0, 0.0],
            |x| {
                let pi = std::f64::consts::PI;
                (x[0] * (pi / 12.0)).sin() * (x[1] * (pi / 16.0)).cos()
            },
            -0.5,
        )
        .cons(|x| vec![x[0] * 4.0 - x[1] * 3.0], 1, 0),
        TestProblem::new("hs010", vec![-10.0, 10.0], |x| x[0] - x[1], -1.0)
            .cons(
                |x| vec![-x[0].powi(2) * 3.0 + x[0] * x[1] * 2.0 - x[1].powi(2) + 1.0],
                0,
                1,
            )
            .x_star(vec![0.0, 1.0]),
        TestProblem::new(
            "hs011",
            vec![4.9, 0.1],
            |x| (x[0] - 5.0).powi(2) + x[1].powi(2) - 25.0,
            -8.498464223,
        )
        .cons(|x| vec![-x[0].powi(2) + x[1]], 0, 1)
        .x_star(vec![1.234679831, 1.524459173]),
        TestProblem::new(
            "hs012",
            vec![0.0, 0.0],
            |x| x[0].powi(2) * 0.5 + x[1].powi(2) - x[0] * x[1] - x[0] * 7.0 - x[1] * 7.0,
            -30.0,
        )
        .cons(|x| vec![-x[0].powi(2) * 4.0 - x[1].powi(2) + 25.0], 0, 1)
        .x_star(vec![2.0, 3.0]),
        TestProblem::new(
            "hs013",
            vec![-2.0, -2.0],
            |x| (x[0] - 2.0).powi(2) + x[1].powi(2),
            1.0,
        )
        .cons(|x| vec![(k(1.0) - x[0]).powi(3) - x[1]], 0, 1)
        .bounds(vec![0.0, 0.0], vec![INF, INF])
        .x_star(vec![1.0, 0.0]),
        TestProblem::new(
            "hs014",
            vec![2.0, 2.0],
            |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
            9.0 - 2.875 * 7f64.sqrt(),
        )
        .cons(
            |x| {
                vec![
                    x[0] - x[1] * 2.0 + 1.0,
                    -x[0].powi(2) / 4.0 - x[1].powi(2) + 1.0,
                ]
            },
            1,
            1,
        )
        .x_star(vec![0.5 * (7f64.sqrt() - 1.0), 0.25 * (7f64.sqrt() + 1.0)]),
        TestProblem::new("hs015", vec![-2.0, 1.0], rosen, 306.5)
            .cons(|x| vec![x[0] * x[1] - 1.0, x[0] + x[1].powi(2)], 0, 2)
            .bounds(vec![-INF, -INF], vec![0.5, INF])
            .x_star(vec![0.5, 2.0]),
        TestProblem::new("hs016", vec![-2.0, 1.0], rosen, 0.25)
            .cons(|x| vec![x[0] + x[1].powi(2), x[0].powi(2) + x[1]], 0, 2)
            .bounds(vec![-0.5, -INF], vec![0.5, 1.0])
            .x_star(vec![0.5, 0.25]),
        TestProblem::new("hs017", vec![-2.0, 1.0], rosen, 1.0)
            .cons(|x| vec![x[1].powi(2) - x[0], x[0].powi(2) - x[1]], 0, 2)
            .bounds(vec![-0.5, -INF], vec![0.5, 1.0])
            .x_star(vec![0.0, 0.0]),
        TestProblem::new(
            "hs018",
            vec![2.0, 2.0],
            |x| x[0].powi(2) * 0.01 + x[1].powi(2),
            5.0,
        )
        .cons(
            |x| vec![x[0] * x[1] - 25.0, x[0].powi(2) + x[1].powi(2) - 25.0],
            0,
            2,
        )
        .bounds(vec![2.0, 0.0], vec![50.0, 50.0])
        .x_star(vec![250f64.sqrt(), 2.5f64.sqrt()]),
        TestProblem::new(
            "hs019",
            vec![20.1, 5.84],
            |x| (x[0] - 10.0).powi(3) + (x[1] - 20.0).powi(3),
            -6961.81381,
        )
        .cons(
            |x| {
                vec![
                    (x[0] - 5.0).powi(2) + (x[1] - 5.0).powi(2) - 100.0,
                    -(x[1] - 5.0).powi(2) - (x[0] - 6.0).powi(2) + 82.81,
                ]
            },
            0,
            2,
        )
        .bounds(vec![13.0, 0.0], vec![100.0, 100.0])
        .x_star(vec![14.095, 0.84296079]),
        TestProblem::new("hs020", vec![-2.0, 1.0], rosen, 81.5 - 25.0 * s3)
            .cons(
                |x| {
                    vec![
                        x[0] + x[1].powi(2),
                        x[0].powi(2) + x[1],
                        x[0].powi(2) + x[1].powi(2) - 1.0,
                    ]
                },
                0,
                3,
            )
            .bounds(vec![-0.5, -INF], vec![0.5, INF])
            .x_star(vec![0.5, 0.5 * s3]),
        TestProblem::new(
            "hs021",
            vec![-1.0, -1.0],
            |x| x[0].powi(2) * 0.01 + x[1].powi(2) - 100.0,
            -99.96,
        )
        .cons(|x| vec![x[0] * 10.0 - x[1] - 10.0], 0, 1)
        .bounds(vec![2.0, -50.0], vec![50.0, 50.0])
        .x_star(vec![2.0, 0.0]),
        TestProblem::new(
            "hs022",
            vec![2.0, 2.0],
            |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
            1.0,
        )
        .cons(|x| vec![-x[0] - x[1] + 2.0, -x[0].powi(2) + x[1]], 0, 2)
        .x_star(vec![1.0, 1.0]),
        TestProblem::new(
            "hs023",
            vec![3.0, 1.0],
            |x| x[0].powi(2) + x[1].powi(2),
            2.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] - 1.0,
                    x[0].powi(2) + x[1].powi(2) - 1.0,
                    x[0].powi(2) * 9.0 + x[1].powi(2) - 9.0,
                    x[0].powi(2) - x[1],
                    x[1].powi(2) - x[0],
                ]
            },
            0,
            5,
        )
        .bounds(vec![-50.0; 2], vec![50.0; 2])
        .x_star(vec![1.0, 1.0]),
        TestProblem::new(
            "hs024",
            vec![1.0, 0.5],
            |x| ((x[0] - 3.0).powi(2) - 9.0) * x[1].powi(3) / (27.0 * 3f64.sqrt()),
            -1.0,
        )
        .cons(
            |x| {
                let s3 = 3f64.sqrt();
                vec![x[0] / s3 - x[1], x[0] + x[1] * s3, -x[0] - x[1] * s3 + 6.0]
            },
            0,
            3,
        )
        .bounds(vec![0.0; 2], vec![INF; 2])
        .x_star(vec![3.0, s3]),
        TestProblem::new(
            "hs026",
            vec![-2.6, 2.0, 2.0],
            |x| (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4),
            0.0,
        )
        .cons(
            |x| vec![(x[1].powi(2) + 1.0) * x[0] + x[2].powi(4) - 3.0],
            1,
            0,
        )
        .x_star(vec![1.0, 1.0, 1.0]),
        TestProblem::new(
            "hs027",
            vec![2.0, 2.0, 2.0],
            |x| (x[0] - 1.0).powi(2) * 0.01 + (x[1] - x[0].powi(2)).powi(2),
            0.04,
        )
        .cons(|x| vec![x[0] + x[2].powi(2) + 1.0], 1, 0)
        .x_star(vec![-1.0, 1.0, 0.0]),
        TestProblem::new(
            "hs028",
            vec![-4.0, 1.0, 1.0],
            |x| (x[0] + x[1]).powi(2) + (x[1] + x[2]).powi(2),
            0.0,
        )
        .cons(|x| vec![x[0] + x[1] * 2.0 + x[2] * 3.0 - 1.0], 1, 0)
        .x_star(vec![0.5, -0.5, 0.5]),
        TestProblem::new(
            "hs029",
            vec![1.0, 1.0, 1.0],
            |x| -x[0] * x[1] * x[2],
            -16.0 * s2,
        )
        .cons(
            |x| vec![-x[0].powi(2) - x[1].powi(2) * 2.0 - x[2].powi(2) * 4.0 + 48.0],
            0,
            1,
        )
        .x_star(vec![4.0, 2.0 * s2, 2.0]),
        TestProblem::new(
            "hs030",
            vec![1.0, 1.0, 1.0],
            |x| x[0].powi(2) + x[1].powi(2) + x[2].powi(2),
            1.0,
        )
        .cons(|x| vec![x[0].powi(2) + x[1].powi(2) - 1.0], 0, 1)
        .bounds(vec![1.0, -10.0, -10.0], vec![10.0; 3])
        .x_star(vec![1.0, 0.0, 0.0]),
        TestProblem::new(
            "hs031",
            vec![1.0, 1.0, 1.0],
            |x| x[0].powi(2) * 9.0 + x[1].powi(2) + x[2].powi(2) * 9.0,
            6.0,
        )
        .cons(|x| vec![x[0] * x[1] - 1.0], 0, 1)
        .bounds(vec![-10.0, 1.0, -10.0], vec![10.0, 10.0, 1.0])
        .x_star(vec![1.0 / s3, s3, 0.0]),
        TestProblem::new(
            "hs032",
            vec![0.1, 0.7, 0.2],
            |x| (x[0] + x[1] * 3.0 + x[2]).powi(2) + (x[0] - x[1]).powi(2) * 4.0,
            1.0,
        )
        .cons(
            |x| {
                vec![
                    k(1.0) - x[0] - x[1] - x[2],
                    x[1] * 6.0 + x[2] * 4.0 - x[0].powi(3) - 3.0,
                ]
            },
            1,
            1,
        )
        .bounds(vec![0.0; 3], vec![INF; 3])
        .x_star(vec![0.0, 0.0, 1.0]),
        TestProblem::new(
            "hs033",
            vec![0.0, 0.0, 3.0],
            |x| (x[0] - 1.0) * (x[0] - 2.0) * (x[0] - 3.0) + x[2],
            s2 - 6.0,
        )
        .cons(
            |x| {
                vec![
                    x[2].powi(2) - x[0].powi(2) - x[1].powi(2),
                    x[0].powi(2) + x[1].powi(2) + x[2].powi(2) - 4.0,
                ]
            },
            0,
            2,
        )
        .bounds(vec![0.0; 3], vec![INF, INF, 5.0])
        .x_star(vec![0.0, s2, s2]),
        TestProblem::new("hs034", vec![0.0, 1.05, 2.9], |x| -x[0], -(10f64.ln().ln()))
            .cons(|x| vec![x[1] - x[0].exp(), x[2] - x[1].exp()], 0, 2)
            .bounds(vec![0.0; 3], vec![100.0, 100.0, 10.0])
            .x_star(vec![10f64.ln().ln(), 10f64.ln(), 10.0]),
        TestProblem::new(
            "hs035",
            vec![0.5, 0.5, 0.5],
            |x| {
                k(9.0) - x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
                    + x[0].powi(2) * 2.0
                    + x[1].powi(2) * 2.0
                    + x[2].powi(2)
                    + x[0] * x[1] * 2.0
                    + x[0] * x[2] * 2.0
            },
            1.0 / 9.0,
        )
        .cons(|x| vec![k(3.0) - x[0] - x[1] - x[2] * 2.0], 0, 1)
        .bounds(vec![0.0; 3], vec![INF; 3])
        .x_star(vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]),
        TestProblem::new(
            "hs036",
            vec![10.0, 10.0, 10.0],
            |x| -x[0] * x[1] * x[2],
            -3300.0,
        )
        .cons(|x| vec![k(72.0) - x[0] - x[1] * 2.0 - x[2] * 2.0], 0, 1)
        .bounds(vec![0.0; 3], vec![20.0, 11.0, 42.0])
        .x_star(vec![20.0, 11.0, 15.0]),
        TestProblem::new(
            "hs037",
            vec![10.0, 10.0, 10.0],
            |x| -x[0] * x[1] * x[2],
            -3456.0,
        )
        .cons(
            |x| {
                vec![
                    k(72.0) - x[0] - x[1] * 2.0 - x[2] * 2.0,
                    x[0] + x[1] * 2.0 + x[2] * 2.0,
                ]
            },
            0,
            2,
        )
        .bounds(vec![0.0; 3], vec![42.0; 3])
        .x_star(vec![24.0, 12.0, 12.0]),
        TestProblem::new(
            "hs038",
            vec![-3.0, -1.0, -3.0, -1.0],
            |x| {
                (x[1] - x[0].powi(2)).powi(2) * 100.0
                    + (k(1.0) - x[0]).powi(2)
                    + (x[3] - x[2].powi(2)).powi(2) * 90.0
                    + (k(1.0) - x[2]).powi(2)
                    + ((x[1] - 1.0).powi(2) + (x[3] - 1.0).powi(2)) * 10.1
                    + (x[1] - 1.0) * (x[3] - 1.0) * 19.8
            },
            0.0,
        )
        .bounds(vec![-10.0; 4], vec![10.0; 4])
        .x_star(vec![1.0; 4]),
        TestProblem::new("hs039", vec![2.0; 4], |x| -x[0], -1.0)
            .cons(
                |x| {
                    vec![
                        x[1] - x[0].powi(3) - x[2].powi(2),
                        x[0].powi(2) - x[1] - x[3].powi(2),
                    ]
                },
                2,
                0,
            )
            .x_star(vec![1.0, 1.0, 0.0, 0.0]),
        TestProblem::new("hs040", vec![0.8; 4], |x| -x[0] * x[1] * x[2] * x[3], -0.25)
            .cons(
                |x| {
                    vec![
                        x[0].powi(3) + x[1].powi(2) - 1.0,
                        x[0].powi(2) * x[3] - x[2],
                        x[3].powi(2) - x[1],
                    ]
                },
                3,
                0,
            )
            .x_star(vec![
                2f64.powf(-1.0 / 3.0),
                2f64.powf(-0.5),
                2f64.powf(-11.0 / 12.0),
                2f64.powf(-0.25),
            ]),
        TestProblem::new(
            "hs041",
            vec![2.0; 4],
            |x| k(2.0) - x[0] * x[1] * x[2],
            52.0 / 27.0,
        )
        .cons(|x| vec![x[0] + x[1] * 2.0 + x[2] * 2.0 - x[3]], 1, 0)
        .bounds(vec![0.0; 4], vec![1.0, 1.0, 1.0, 2.0])
        .x_star(vec![2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 2.0]),
        TestProblem::new(
            "hs042",
            vec![1.0; 4],
            |x| {
                (x[0] - 1.0).powi(2)
                    + (x[1] - 2.0).powi(2)
                    + (x[2] - 3.0).powi(2)
                    + (x[3] - 4.0).powi(2)
            },
            28.0 - 10.0 * s2,
        )
        .cons(
            |x| vec![x[0] - 2.0, x[2].powi(2) + x[3].powi(2) - 2.0],
            2,
            0,
        )
        .x_star(vec![2.0, 2.0, 0.6 * s2, 0.8 * s2]),
        TestProblem::new(
            "hs043",
            vec![0.0; 4],
            |x| {
                x[0].powi(2) + x[1].powi(2) + x[2].powi(2) * 2.0 + x[3].powi(2)
                    - x[0] * 5.0
                    - x[1] * 5.0
                    - x[2] * 21.0
                    + x[3] * 7.0
            },
            -44.0,
        )
        .cons(
            |x| {
                vec![
                    k(8.0) - x[0].powi(2) - x[1].powi(2) - x[2].powi(2) - x[3].powi(2) - x[0]
                        + x[1]
                        - x[2]
                        + x[3],
                    k(10.0) - x[0].powi(2) - x[1].powi(2) * 2.0 - x[2].powi(2) - x[3].powi(2) * 2.0
                        + x[0]
                        + x[3],
                    k(5.0) - x[0].powi(2) * 2.0 - x[1].powi(2) - x[2].powi(2) - x[0] * 2.0
                        + x[1]
                        + x[3],
                ]
            },
            0,
            3,
        )
        .x_star(vec![0.0, 1.0, 2.0, -1.0]),
        TestProblem::new(
            "hs044",
            vec![0.0; 4],
            |x| x[0] - x[1] - x[2] - x[0] * x[2] + x[0] * x[3] + x[1] * x[2] - x[1] * x[3],
            -15.0,
        )
        .cons(
            |x| {
                vec![
                    k(8.0) - x[0] - x[1] * 2.0,
                    k(12.0) - x[0] * 4.0 - x[1],
                    k(12.0) - x[0] * 3.0 - x[1] * 4.0,
                    k(8.0) - x[2] * 2.0 - x[3],
                    k(8.0) - x[2] - x[3] * 2.0,
                    k(5.0) - x[2] - x[3],
                ]
            },
            0,
            6,
        )
        .bounds(vec![0.0; 4], vec![INF; 4])
        .x_star(vec![0.0, 3.0, 0.0, 4.0]),
        TestProblem::new(
            "hs045",
            vec![2.0; 5],
            |x| k(2.0) - x[0] * x[1] * x[2] * x[3] * x[4] / 120.0,
            1.0,
        )
        .bounds(vec![0.0; 5], vec![1.0, 2.0, 3.0, 4.0, 5.0])
        .x_star(vec![1.0, 2.0, 3.0, 4.0, 5.0]),
        TestProblem::new(
            "hs046",
            vec![0.5 * s2, 1.75, 0.5, 2.0, 2.0],
            hs046_objective,
            0.0,
        )
        .cons(
            |x| {
                vec![
                    x[0].powi(2) * x[3] + (x[3] - x[4]).sin() - 1.0,
                    x[1] + x[2].powi(4) * x[3].powi(2) - 2.0,
                ]
            },
            2,
            0,
        )
        .x_star(vec![1.0; 5]),
        TestProblem::new(
            "hs047",
            vec![2.0, s2, -1.0, 2.0 - s2, 0.5],
            |x| {
                (x[0] - x[1]).powi(2)
                    + (x[1] - x[2]).powi(3)
                    + (x[2] - x[3]).powi(4)
                    + (x[3] - x[4]).powi(4)
            },
            0.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1].powi(2) + x[2].powi(3) - 3.0,
                    x[1] - x[2].powi(2) + x[3] - 1.0,
                    x[0] * x[4] - 1.0,
                ]
            },
            3,
            0,
        )
        .x_star(vec![1.0; 5]),
        TestProblem::new(
            "hs048",
            vec![3.0, 5.0, -3.0, 2.0, -2.0],
            |x| (x[0] - 1.0).powi(2) + (x[1] - x[2]).powi(2) + (x[3] - x[4]).powi(2),
            0.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] + x[2] + x[3] + x[4] - 5.0,
                    x[2] - (x[3] + x[4]) * 2.0 + 3.0,
                ]
            },
            2,
            0,
        )
        .x_star(vec![1.0; 5]),
        TestProblem::new(
            "hs049",
            vec![10.0, 7.0, 2.0, -3.0, 0.8],
            hs046_objective,
            0.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] + x[2] + x[3] * 4.0 - 7.0,
                    x[2] + x[4] * 5.0 - 6.0,
                ]
            },
            2,
            0,
        )
        .x_star(vec![1.0; 5]),
        TestProblem::new(
            "hs050",
            vec![35.0, -31.0, 11.0, 5.0, -5.0],
            |x| {
                (x[0] - x[1]).powi(2)
                    + (x[1] - x[2]).powi(2)
                    + (x[2] - x[3]).powi(4)
                    + (x[3] - x[4]).powi(2)
            },
            0.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] * 2.0 + x[2] * 3.0 - 6.0,
                    x[1] + x[2] * 2.0 + x[3] * 3.0 - 6.0,
                    x[2] + x[3] * 2.0 + x[4] * 3.0 - 6.0,
                ]
            },
            3,
            0,
        )
        .x_star(vec![1.0; 5]),
        TestProblem::new("hs051", vec![2.5, 0.5, 2.0, -1.0, 0.5], hs051_f, 0.0)
            .cons(
                |x| {
                    vec![
                        x[0] + x[1] * 3.0 - 4.0,
                        x[2] + x[3] - x[4] * 2.0,
                        x[1] - x[4],
                    ]
                },
                3,
                0,
            )
            .x_star(vec![1.0; 5]),
        TestProblem::new(
            "hs052",
            vec![2.0; 5],
            |x| {
                (x[0] * 4.0 - x[1]).powi(2)
                    + (x[1] + x[2] - 2.0).powi(2)
                    + (x[3] - 1.0).powi(2)
                    + (x[4] - 1.0).powi(2)
            },
            1859.0 / 349.0,
        )
        .cons(hs052_g, 3, 0)
        .x_star(
            [-33.0, 11.0, 180.0, -158.0, 11.0]
                .iter()
                .map(|v| v / 349.0)
                .collect(),
        ),
        TestProblem::new("hs053", vec![2.0; 5], hs051_f, 176.0 / 43.0)
            .cons(hs052_g, 3, 0)
            .bounds(vec![-10.0; 5], vec![10.0; 5])
            .x_star(
                [-33.0, 11.0, 27.0, -5.0, 11.0]
                    .iter()
                    .map(|v| v / 43.0)
                    .collect(),
            ),
    ];
    v.extend(more());
    v.extend(later());
    v.extend(super::hs2::all());
    v.sort_by_key(|p| p.name);
    v
}

/// The problem of the suite called `name` (`"hs071"`).
pub fn named(name: &str) -> TestProblem {
    all()
        .into_iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("{name} is in the suite"))
}

fn hs051_f(x: &[S]) -> S {
    (x[0] - x[1]).powi(2)
        + (x[1] + x[2] - 2.0).powi(2)
        + (x[3] - 1.0).powi(2)
        + (x[4] - 1.0).powi(2)
}

fn hs052_g(x: &[S]) -> Vec<S> {
    vec![x[0] + x[1] * 3.0, x[2] + x[3] - x[4] * 2.0, x[1] - x[4]]
}

fn more() -> Vec<TestProblem> {
    let a56 = (1.0f64 / 4.2).sqrt().asin();
    let b56 = (5.0f64 / 7.2).sqrt().asin();
    vec![
        TestProblem::new(
            "hs056",
            vec![1.0, 1.0, 1.0, a56, a56, a56, b56],
            |x| -x[0] * x[1] * x[2],
            -3.456,
        )
        .cons(
            |x| {
                vec![
                    x[0] - x[3].sin().powi(2) * 4.2,
                    x[1] - x[4].sin().powi(2) * 4.2,
                    x[2] - x[5].sin().powi(2) * 4.2,
                    x[0] + x[1] * 2.0 + x[2] * 2.0 - x[6].sin().powi(2) * 7.2,
                ]
            },
            4,
            0,
        ),
        TestProblem::new(
            "hs060",
            vec![2.0; 3],
            |x| (x[0] - 1.0).powi(2) + (x[0] - x[1]).powi(2) + (x[1] - x[2]).powi(4),
            0.0325682003,
        )
        .cons(
            |x| vec![x[0] * (x[1].powi(2) + 1.0) + x[2].powi(4) - 4.0 - 3.0 * 2f64.sqrt()],
            1,
            0,
        )
        .bounds(vec![-10.0; 3], vec![10.0; 3])
        .x_star(vec![1.104859024, 1.196674194, 1.535262257]),
        TestProblem::new(
            "hs061",
            vec![0.0; 3],
            |x| {
                x[0].powi(2) * 4.0 + x[1].powi(2) * 2.0 + x[2].powi(2) * 2.0 - x[0] * 33.0
                    + x[1] * 16.0
                    - x[2] * 24.0
            },
            -143.6461422,
        )
        .cons(
            |x| {
                vec![
                    x[0] * 3.0 - x[1].powi(2) * 2.0 - 7.0,
                    x[0] * 4.0 - x[2].powi(2) - 11.0,
                ]
            },
            2,
            0,
        )
        .x_star(vec![5.326770157, -2.118998639, 3.210464239]),
        TestProblem::new(
            "hs063",
            vec![2.0; 3],
            |x| {
                k(1000.0)
                    - x[0].powi(2)
                    - x[1].powi(2) * 2.0
                    - x[2].powi(2)
                    - x[0] * x[1]
                    - x[0] * x[2]
            },
            961.7151721,
        )
        .cons(
            |x| {
                vec![
                    x[0] * 8.0 + x[1] * 14.0 + x[2] * 7.0 - 56.0,
                    x[0].powi(2) + x[1].powi(2) + x[2].powi(2) - 25.0,
                ]
            },
            2,
            0,
        )
        .bounds(vec![0.0; 3], vec![INF; 3])
        .x_star(vec![3.512118414, 0.2169881741, 3.552174034]),
        TestProblem::new(
            "hs064",
            vec![1.0; 3],
            |x| {
                x[0] * 5.0
                    + x[0].recip() * 50000.0
                    + x[1] * 20.0
                    + x[1].recip() * 72000.0
                    + x[2] * 10.0
                    + x[2].recip() * 144000.0
            },
            6299.842428,
        )
        .cons(
            |x| vec![k(1.0) - x[0].recip() * 4.0 - x[1].recip() * 32.0 - x[2].recip() * 120.0],
            0,
            1,
        )
        .bounds(vec![1e-5; 3], vec![INF; 3])
        .x_star(vec![108.7347175, 85.12613942, 204.3247078]),
        TestProblem::new(
            "hs065",
            vec![-5.0, 5.0, 0.0],
            |x| (x[0] - x[1]).powi(2) + (x[0] + x[1] - 10.0).powi(2) / 9.0 + (x[2] - 5.0).powi(2),
            0.9535288567,
        )
        .cons(
            |x| vec![k(48.0) - x[0].powi(2) - x[1].powi(2) - x[2].powi(2)],
            0,
            1,
        )
        .bounds(vec![-4.5, -4.5, -5.0], vec![4.5, 4.5, 5.0])
        .x_star(vec![3.650461821, 3.65046168, 4.6204170507]),
        TestProblem::new(
            "hs066",
            vec![0.0, 1.05, 2.9],
            |x| x[2] * 0.2 - x[0] * 0.8,
            0.5181632741,
        )
        .cons(|x| vec![x[1] - x[0].exp(), x[2] - x[1].exp()], 0, 2)
        .bounds(vec![0.0; 3], vec![100.0, 100.0, 10.0])
        .x_star(vec![0.1841264879, 1.202167873, 3.327322322]),
        TestProblem::new(
            "hs071",
            vec![1.0, 5.0, 5.0, 1.0],
            |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
            17.0140173,
        )
        .cons(
            |x| {
                vec![
                    x[0].powi(2) + x[1].powi(2) + x[2].powi(2) + x[3].powi(2) - 40.0,
                    x[0] * x[1] * x[2] * x[3] - 25.0,
                ]
            },
            1,
            1,
        )
        .bounds(vec![1.0; 4], vec![5.0; 4])
        .x_star(vec![1.0, 4.7429994, 3.8211503, 1.3794082]),
        TestProblem::new(
            "hs076",
            vec![0.5; 4],
            |x| {
                x[0].powi(2) + x[1].powi(2) * 0.5 + x[2].powi(2) + x[3].powi(2) * 0.5 - x[0] * x[2]
                    + x[2] * x[3]
                    - x[0]
                    - x[1] * 3.0
                    + x[2]
                    - x[3]
            },
            -4.681818181,
        )
        .cons(
            |x| {
                vec![
                    k(5.0) - x[0] - x[1] * 2.0 - x[2] - x[3],
                    k(4.0) - x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3],
                    x[1] + x[2] * 4.0 - 1.5,
                ]
            },
            0,
            3,
        )
        .bounds(vec![0.0; 4], vec![INF; 4])
        .x_star(vec![0.2727273, 2.090909, 0.0, 0.5454545]),
        TestProblem::new(
            "hs077",
            vec![2.0; 5],
            |x| {
                (x[0] - 1.0).powi(2)
                    + (x[0] - x[1]).powi(2)
                    + (x[2] - 1.0).powi(2)
                    + (x[3] - 1.0).powi(4)
                    + (x[4] - 1.0).powi(6)
            },
            0.24150513,
        )
        .cons(
            |x| {
                let s2 = 2f64.sqrt();
                vec![
                    x[0].powi(2) * x[3] + (x[3] - x[4]).sin() - 2.0 * s2,
                    x[1] + x[2].powi(4) * x[3].powi(2) - 8.0 - s2,
                ]
            },
            2,
            0,
        )
        .x_star(vec![1.166172, 1.182111, 1.380257, 1.506036, 0.6109203]),
        TestProblem::new(
            "hs078",
            vec![-2.0, 1.5, 2.0, -1.0, -1.0],
            |x| x[0] * x[1] * x[2] * x[3] * x[4],
            -2.91970041,
        )
        .cons(hs078_g, 3, 0)
        .x_star(vec![-1.717142, 1.595708, 1.827248, -0.7636429, -0.7636435]),
        TestProblem::new(
            "hs079",
            vec![2.0; 5],
            |x| {
                (x[0] - 1.0).powi(2)
                    + (x[0] - x[1]).powi(2)
                    + (x[1] - x[2]).powi(2)
                    + (x[2] - x[3]).powi(4)
                    + (x[3] - x[4]).powi(4)
            },
            0.0787768209,
        )
        .cons(
            |x| {
                let s2 = 2f64.sqrt();
                vec![
                    x[0] + x[1].powi(2) + x[2].powi(3) - 2.0 - 3.0 * s2,
                    x[1] - x[2].powi(2) + x[3] + 2.0 - 2.0 * s2,
                    x[0] * x[4] - 2.0,
                ]
            },
            3,
            0,
        )
        .x_star(vec![1.191127, 1.362603, 1.472818, 1.635017, 1.679081]),
        TestProblem::new(
            "hs080",
            vec![-2.0, 2.0, 2.0, -1.0, -1.0],
            |x| (x[0] * x[1] * x[2] * x[3] * x[4]).exp(),
            0.0539498478,
        )
        .cons(hs078_g, 3, 0)
        .bounds(
            vec![-2.3, -2.3, -3.2, -3.2, -3.2],
            vec![2.3, 2.3, 3.2, 3.2, 3.2],
        )
        .x_star(vec![-1.717143, 1.595709, 1.827247, -0.7636413, -0.7636450]),
        TestProblem::new(
            "hs081",
            vec![-2.0, 2.0, 2.0, -1.0, -1.0],
            |x| {
                (x[0] * x[1] * x[2] * x[3] * x[4]).exp()
                    - (x[0].powi(3) + x[1].powi(3) + 1.0).powi(2) * 0.5
            },
            0.0539498478,
        )
        .cons(hs078_g, 3, 0)
        .bounds(
            vec![-2.3, -2.3, -3.2, -3.2, -3.2],
            vec![2.3, 2.3, 3.2, 3.2, 3.2],
        )
        .x_star(vec![-1.717143, 1.595709, 1.827247, -0.7636413, -0.7636450]),
        TestProblem::new(
            "hs100",
            vec![1.0, 2.0, 0.0, 4.0, 0.0, 1.0, 1.0],
            |x| {
                (x[0] - 10.0).powi(2)
                    + (x[1] - 12.0).powi(2) * 5.0
                    + x[2].powi(4)
                    + (x[3] - 11.0).powi(2) * 3.0
                    + x[4].powi(6) * 10.0
                    + x[5].powi(2) * 7.0
                    + x[6].powi(4)
                    - x[5] * x[6] * 4.0
                    - x[5] * 10.0
                    - x[6] * 8.0
            },
            680.6300573,
        )
        .cons(
            |x| {
                vec![
                    k(127.0)
                        - x[0].powi(2) * 2.0
                        - x[1].powi(4) * 3.0
                        - x[2]
                        - x[3].powi(2) * 4.0
                        - x[4] * 5.0,
                    k(282.0) - x[0] * 7.0 - x[1] * 3.0 - x[2].powi(2) * 10.0 - x[3] + x[4],
                    k(196.0) - x[0] * 23.0 - x[1].powi(2) - x[5].powi(2) * 6.0 + x[6] * 8.0,
                    -x[0].powi(2) * 4.0 - x[1].powi(2) + x[0] * x[1] * 3.0
                        - x[2].powi(2) * 2.0
                        - x[5] * 5.0
                        + x[6] * 11.0,
                ]
            },
            0,
            4,
        )
        .x_star(vec![
            2.330499, 1.951372, -0.4775414, 4.365726, -0.6244870, 1.038131, 1.594227,
        ]),
        TestProblem::new(
            "hs113",
            vec![2.0, 3.0, 5.0, 5.0, 1.0, 2.0, 7.0, 3.0, 6.0, 10.0],
            |x| {
                x[0].powi(2) + x[1].powi(2) + x[0] * x[1] - x[0] * 14.0 - x[1] * 16.0
                    + (x[2] - 10.0).powi(2)
                    + (x[3] - 5.0).powi(2) * 4.0
                    + (x[4] - 3.0).powi(2)
                    + (x[5] - 1.0).powi(2) * 2.0
                    + x[6].powi(2) * 5.0
                    + (x[7] - 11.0).powi(2) * 7.0
                    + (x[8] - 10.0).powi(2) * 2.0
                    + (x[9] - 7.0).powi(2)
                    + 45.0
            },
            24.3062091,
        )
        .cons(
            |x| {
                vec![
                    k(105.0) - x[0] * 4.0 - x[1] * 5.0 + x[6] * 3.0 - x[7] * 9.0,
                    -x[0] * 10.0 + x[1] * 8.0 + x[6] * 17.0 - x[7] * 2.0,
                    x[0] * 8.0 - x[1] * 2.0 - x[8] * 5.0 + x[9] * 2.0 + 12.0,
                    -(x[0] - 2.0).powi(2) * 3.0 - (x[1] - 3.0).powi(2) * 4.0 - x[2].powi(2) * 2.0
                        + x[3] * 7.0
                        + 120.0,
                    -x[0].powi(2) * 5.0 - x[1] * 8.0 - (x[2] - 6.0).powi(2) + x[3] * 2.0 + 40.0,
                    -(x[0] - 8.0).powi(2) * 0.5 - (x[1] - 4.0).powi(2) * 2.0 - x[4].powi(2) * 3.0
                        + x[5]
                        + 30.0,
                    -x[0].powi(2) - (x[1] - 2.0).powi(2) * 2.0 + x[0] * x[1] * 2.0 - x[4] * 14.0
                        + x[5] * 6.0,
                    x[0] * 3.0 - x[1] * 6.0 - (x[8] - 8.0).powi(2) * 12.0 + x[9] * 7.0,
                ]
            },
            0,
            8,
        )
        .x_star(vec![
            2.171996, 2.363683, 8.773926, 5.095984, 0.9906548, 1.430574, 1.321644, 9.828726,
            8.280092, 8.375927,
        ]),
        hs118(),
    ]
}

fn hs078_g(x: &[S]) -> Vec<S> {
    vec![
        x[0].powi(2) + x[1].powi(2) + x[2].powi(2) + x[3].powi(2) + x[4].powi(2) - 10.0,
        x[1] * x[2] - x[3] * x[4] * 5.0,
        x[0].powi(3) + x[1].powi(3) + 1.0,
    ]
}

/// HS118: a 15-variable convex QP with 17 two-sided linear rows (ramping
/// limits between consecutive periods) and 5 demand rows.
fn hs118() -> TestProblem {
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    for _ in 0..4 {
        lower.extend([-7.0, -7.0, -7.0]);
        upper.extend([6.0, 7.0, 6.0]);
    }
    lower.extend([60.0, 50.0, 70.0, 85.0, 100.0]);
    upper.extend([INF; 5]);
    let mut xl = vec![8.0, 43.0, 3.0];
    let mut xu = vec![21.0, 57.0, 16.0];
    for _ in 0..4 {
        xl.extend([0.0, 0.0, 0.0]);
        xu.extend([90.0, 120.0, 60.0]);
    }
    let mut x0 = vec![20.0, 55.0, 15.0];
    for _ in 0..4 {
        x0.extend([20.0, 60.0, 20.0]);
    }
    TestProblem::new(
        "hs118",
        x0,
        |x| {
            let mut f = k(0.0);
            for p in 0..5 {
                let (a, b, c) = (x[3 * p], x[3 * p + 1], x[3 * p + 2]);
                f += a * 2.3
                    + a.powi(2) * 1e-4
                    + b * 1.7
                    + b.powi(2) * 1e-4
                    + c * 2.2
                    + c.powi(2) * 1.5e-4;
            }
            f
        },
        664.8204500,
    )
    .cons(
        |x| {
            let mut g = Vec::new();
            for p in 1..5 {
                for i in 0..3 {
                    g.push(x[3 * p + i] - x[3 * (p - 1) + i]);
                }
            }
            for p in 0..5 {
                g.push(x[3 * p] + x[3 * p + 1] + x[3 * p + 2]);
            }
            g
        },
        0,
        17,
    )
    .sides(lower, upper)
    .bounds(xl, xu)
}

/// HS055, HS062, HS073, HS074, HS075, HS083, HS104, HS110, HS111, HS112.
fn later() -> Vec<TestProblem> {
    let mut v = vec![
        TestProblem::new(
            "hs055",
            vec![1.0, 2.0, 0.0, 0.0, 0.0, 2.0],
            |x| x[0] + x[1] * 2.0 + x[4] * 4.0 + (x[0] * x[3]).exp(),
            19.0 / 3.0,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] * 2.0 + x[4] * 5.0 - 6.0,
                    x[0] + x[1] + x[2] - 3.0,
                    x[3] + x[4] + x[5] - 2.0,
                    x[0] + x[3] - 1.0,
                    x[1] + x[4] - 2.0,
                    x[2] + x[5] - 2.0,
                ]
            },
            6,
            0,
        )
        .bounds(vec![0.0; 6], vec![1.0, INF, INF, 1.0, INF, INF])
        .x_star(vec![0.0, 4.0 / 3.0, 5.0 / 3.0, 1.0, 2.0 / 3.0, 1.0 / 3.0]),
        TestProblem::new(
            "hs062",
            vec![0.7, 0.2, 0.1],
            |x| {
                let a = ((x[0] + x[1] + x[2] + 0.03) / (x[0] * 0.09 + x[1] + x[2] + 0.03)).ln();
                let b = ((x[1] + x[2] + 0.03) / (x[1] * 0.07 + x[2] + 0.03)).ln();
                let c = ((x[2] + 0.03) / (x[2] * 0.13 + 0.03)).ln();
                (a * 255.0 + b * 280.0 + c * 290.0) * -32.174
            },
            -26272.51448,
        )
        .cons(|x| vec![x[0] + x[1] + x[2] - 1.0], 1, 0)
        .bounds(vec![0.0; 3], vec![1.0; 3])
        .x_star(vec![0.6178126908, 0.328202223, 0.0539850863]),
        TestProblem::new(
            "hs073",
            vec![1.0; 4],
            |x| x[0] * 24.55 + x[1] * 26.75 + x[2] * 39.0 + x[3] * 40.5,
            29.894378,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] + x[2] + x[3] - 1.0,
                    x[0] * 2.3 + x[1] * 5.6 + x[2] * 11.1 + x[3] * 1.3 - 5.0,
                    x[0] * 12.0 + x[1] * 11.9 + x[2] * 41.8 + x[3] * 52.1
                        - 21.0
                        - (x[0].powi(2) * 0.28
                            + x[1].powi(2) * 0.19
                            + x[2].powi(2) * 20.5
                            + x[3].powi(2) * 0.62)
                            .sqrt()
                            * 1.645,
                ]
            },
            1,
            2,
        )
        .bounds(vec![0.0; 4], vec![INF; 4])
        .x_star(vec![0.6355216, 0.0, 0.3127019, 0.05177655]),
        TestProblem::new(
            "hs083",
            vec![78.0, 33.0, 27.0, 27.0, 27.0],
            |x| x[2].powi(2) * 5.3578547 + x[0] * x[4] * 0.8356891 + x[0] * 37.293239 - 40792.141,
            -30665.53867,
        )
        .cons(
            |x| {
                vec![
                    x[1] * x[4] * 0.0056858 + x[0] * x[3] * 0.0006262 - x[2] * x[4] * 0.0022053
                        + 85.334407,
                    x[1] * x[4] * 0.0071317
                        + x[0] * x[1] * 0.0029955
                        + x[2].powi(2) * 0.0021813
                        + 80.51249,
                    x[2] * x[4] * 0.0047026
                        + x[0] * x[2] * 0.0012547
                        + x[2] * x[3] * 0.0019085
                        + 9.300961,
                ]
            },
            0,
            3,
        )
        .sides(vec![0.0, 90.0, 20.0], vec![92.0, 110.0, 25.0])
        .bounds(
            vec![78.0, 33.0, 27.0, 27.0, 27.0],
            vec![102.0, 45.0, 45.0, 45.0, 45.0],
        )
        .x_star(vec![78.0, 33.0, 29.99526, 45.0, 36.77581]),
        TestProblem::new(
            "hs104",
            vec![6.0, 3.0, 0.4, 0.2, 6.0, 6.0, 1.0, 0.5],
            hs104_f,
            3.9511634396,
        )
        .cons(
            |x| {
                vec![
                    k(1.0) - x[4] * x[6] * 0.0588 - x[0] * 0.1,
                    k(1.0) - x[5] * x[7] * 0.0588 - x[0] * 0.1 - x[1] * 0.1,
                    k(1.0)
                        - x[2] * 4.0 / x[4]
                        - x[2].powf(-0.71) * 2.0 / x[4]
                        - x[2].powf(-1.3) * x[6] * 0.0588,
                    k(1.0)
                        - x[3] * 4.0 / x[5]
                        - x[3].powf(-0.71) * 2.0 / x[5]
                        - x[3].powf(-1.3) * x[7] * 0.0588,
                    hs104_f(x),
                ]
            },
            0,
            5,
        )
        .sides(vec![0.0, 0.0, 0.0, 0.0, 0.1], vec![INF, INF, INF, INF, 4.2])
        .bounds(vec![0.1; 8], vec![10.0; 8])
        .x_star(vec![
            6.465114, 2.232709, 0.6673975, 0.5957564, 5.932676, 5.527235, 1.013322, 0.4006682,
        ]),
        TestProblem::new(
            "hs110",
            vec![9.0; 10],
            |x| {
                let mut s = k(0.0);
                let mut prod = k(1.0);
                for &xi in x {
                    s += (xi - 2.0).ln().powi(2) + (-xi + 10.0).ln().powi(2);
                    prod *= xi;
                }
                s - prod.powf(0.2)
            },
            -45.77846971,
        )
        .bounds(vec![2.001; 10], vec![9.999; 10])
        .x_star(vec![9.35025655; 10]),
        TestProblem::new(
            "hs111",
            vec![-2.3; 10],
            |x| {
                let total: S = x.iter().map(|v| v.exp()).sum();
                let mut f = k(0.0);
                for (j, &xj) in x.iter().enumerate() {
                    f += xj.exp() * (xj + HS112_C[j] - total.ln());
                }
                f
            },
            -47.76109026,
        )
        .cons(
            |x| {
                let e: Vec<S> = x.iter().map(|v| v.exp()).collect();
                vec![
                    e[0] + e[1] * 2.0 + e[2] * 2.0 + e[5] + e[9] - 2.0,
                    e[3] + e[4] * 2.0 + e[5] + e[6] - 1.0,
                    e[2] + e[6] + e[7] + e[8] * 2.0 + e[9] - 1.0,
                ]
            },
            3,
            0,
        )
        .bounds(vec![-100.0; 10], vec![100.0; 10]),
        TestProblem::new(
            "hs112",
            vec![0.1; 10],
            |x| {
                let total: S = x.iter().copied().sum();
                let mut f = k(0.0);
                for (j, &xj) in x.iter().enumerate() {
                    f += xj * ((xj / total).ln() + HS112_C[j]);
                }
                f
            },
            -47.76109026,
        )
        .cons(
            |x| {
                vec![
                    x[0] + x[1] * 2.0 + x[2] * 2.0 + x[5] + x[9] - 2.0,
                    x[3] + x[4] * 2.0 + x[5] + x[6] - 1.0,
                    x[2] + x[6] + x[7] + x[8] * 2.0 + x[9] - 1.0,
                ]
            },
            3,
            0,
        )
        .bounds(vec![1e-6; 10], vec![INF; 10]),
    ];
    v.extend([
        hs074_075("hs074", 0.55, 5126.4981),
        hs074_075("hs075", 0.48, 5174.4129),
    ]);
    v
}

/// Constants `c_j` of HS111 and HS112 (free energies over RT).
const HS112_C: [f64; 10] = [
    -6.089, -17.164, -34.054, -5.914, -24.721, -14.986, -24.1, -10.708, -26.662, -22.179,
];

fn hs104_f(x: &[S]) -> S {
    x[0].powf(0.67) * x[6].powf(-0.67) * 0.4 + x[1].powf(0.67) * x[7].powf(-0.67) * 0.4 + 10.0
        - x[0]
        - x[1]
}

/// HS074 (a = 0.55) and HS075 (a = 0.48): a power-dispatch problem.
fn hs074_075(name: &'static str, a: f64, f_star: f64) -> TestProblem {
    let base = TestProblem::new(
        name,
        vec![0.0; 4],
        |x| x[0] * 3.0 + x[0].powi(3) * 1e-6 + x[1] * 2.0 + x[1].powi(3) * (2e-6 / 3.0),
        f_star,
    )
    .cons(
        |x| {
            vec![
                (-x[2] - 0.25).sin() * 1000.0 + (-x[3] - 0.25).sin() * 1000.0 + 894.8 - x[0],
                (x[2] - 0.25).sin() * 1000.0 + (x[2] - x[3] - 0.25).sin() * 1000.0 + 894.8 - x[1],
                (x[3] - 0.25).sin() * 1000.0 + (x[3] - x[2] - 0.25).sin() * 1000.0 + 1294.8,
                x[3] - x[2],
            ]
        },
        3,
        1,
    )
    .sides(vec![-a], vec![a])
    .bounds(vec![0.0, 0.0, -a, -a], vec![1200.0, 1200.0, a, a]);
    if name == "hs074" {
        base.x_star(vec![679.9453, 1026.067, 0.1188764, -0.3962336])
    } else {
        base.x_star(vec![776.1592, 925.1949, 0.05110879, -0.4288911])
    }
}
