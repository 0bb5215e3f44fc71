//! `animation.html` in a real headless browser: Debian's Chromium driven
//! through its WebDriver (`chromedriver`, W3C WebDriver over HTTP, with a
//! small client on `std::net` and serde_json). The page is the one
//! `emit::write_all` writes for the synthetic five-link half stride
//! (`five_link_synthetic`), so the test solves nothing.
//!
//! It checks that the page fetches nothing, that the animation runs (the
//! time advances while playing and stops on pause), and that at two slider
//! times the swing foot's circle is drawn, in the side and the top view,
//! where the forward kinematics of `trajectory.csv`'s positions at that
//! time puts the foot, to within 1.5 px; the world-to-pixel map is the
//! browser's own (`getScreenCTM`), the drawn position its layout
//! (`getBoundingClientRect`).
//!
//! Without `chromium` and `chromedriver` on the PATH the test fails under
//! `CI` (`.ci/run` installs them, `scripts/install-browser.sh`) and
//! elsewhere says loudly that it skipped.

mod five_link_synthetic;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use five_link_synthetic::{gait, problem};
use humanoidc::emit::{self, SpecInput, files};
use humanoidc::lower::RobotModel;
use humanoidc::solve::FootShape;
use nalgebra::DVector;
use serde_json::{Value, json};

fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

/// A chromedriver process and one headless Chromium session.
struct Driver {
    child: Child,
    port: u16,
    session: String,
}

impl Driver {
    /// Starts chromedriver and a session, or `None` (after saying so)
    /// when the browser is missing outside CI.
    fn start() -> Option<Driver> {
        let (driver, browser) = (which("chromedriver"), which("chromium"));
        let (Some(driver), Some(browser)) = (driver, browser) else {
            assert!(
                !in_ci(),
                "CI: chromium and chromedriver are missing; .ci/run installs them \
                 (scripts/install-browser.sh)"
            );
            // Straight to the process's stderr: the test harness captures
            // `eprintln!` of a passing test, and a skip must be seen.
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED animation_browser: chromium or chromedriver not on the PATH \
                 (install them with `bash scripts/install-browser.sh`; under CI=true \
                 this test fails instead)"
            );
            return None;
        };
        // Debian's /usr/bin/chromium is a wrapper script; the browser
        // itself sits beside chromedriver's default location.
        let real = Path::new("/usr/lib/chromium/chromium");
        let browser = if real.is_file() {
            real.to_path_buf()
        } else {
            browser
        };
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let child = Command::new(driver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let mut d = Driver {
            child,
            port,
            session: String::new(),
        };
        let t0 = Instant::now();
        loop {
            let ready = d
                .try_http("GET", "/status", None)
                .is_some_and(|v| v["value"]["ready"] == json!(true));
            if ready {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "chromedriver not ready"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": browser.to_string_lossy(),
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                         "--disable-dev-shm-usage", "--window-size=1300,1100"]
            }
        }}});
        let v = d.http("POST", "/session", Some(caps));
        d.session = v["value"]["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {v}"))
            .to_string();
        Some(d)
    }

    fn try_http(&self, method: &str, path: &str, body: Option<Value>) -> Option<Value> {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).ok()?;
        s.set_read_timeout(Some(Duration::from_secs(60))).ok()?;
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let req = format!(
            "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
            self.port,
            body.len()
        );
        s.write_all(req.as_bytes()).ok()?;
        // chromedriver keeps the connection open: read the head, then as
        // many bytes as it announces (or chunks up to the last one).
        let mut raw = Vec::new();
        let mut buf = [0u8; 8192];
        let head_end = loop {
            if let Some(i) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
                break i + 4;
            }
            let n = s.read(&mut buf).ok()?;
            if n == 0 {
                return None;
            }
            raw.extend_from_slice(&buf[..n]);
        };
        let head = String::from_utf8_lossy(&raw[..head_end]).to_ascii_lowercase();
        let length = head
            .lines()
            .find_map(|l| l.strip_prefix("content-length:"))
            .and_then(|v| v.trim().parse::<usize>().ok());
        let chunked = head.contains("transfer-encoding: chunked");
        loop {
            let have = raw.len() - head_end;
            let done = match length {
                Some(n) => have >= n,
                None if chunked => raw.ends_with(b"0\r\n\r\n"),
                None => false,
            };
            if done {
                break;
            }
            let n = s.read(&mut buf).ok()?;
            if n == 0 {
                break;
            }
            raw.extend_from_slice(&buf[..n]);
        }
        let text = String::from_utf8_lossy(&raw[head_end..]).into_owned();
        let body = if chunked { dechunk(&text) } else { text };
        serde_json::from_str(&body).ok()
    }

    fn http(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        self.try_http(method, path, body)
            .unwrap_or_else(|| panic!("{method} {path}: no answer from chromedriver"))
    }

    /// Runs `script` in the page with `args`, returning its value.
    fn exec(&self, script: &str, args: Value) -> Value {
        let v = self.http(
            "POST",
            &format!("/session/{}/execute/sync", self.session),
            Some(json!({"script": script, "args": args})),
        );
        assert!(v["value"].get("error").is_none(), "{script}: {v}");
        v["value"].clone()
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let _ = self.try_http("DELETE", &format!("/session/{}", self.session), None);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The body of a chunked HTTP response.
fn dechunk(mut s: &str) -> String {
    let mut out = String::new();
    while let Some((size, rest)) = s.split_once("\r\n") {
        let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if n == 0 || rest.len() < n {
            break;
        }
        out.push_str(&rest[..n]);
        s = rest[n..].trim_start_matches("\r\n");
    }
    out
}

/// `trajectory.csv`'s control row at time `t`: its positions by column.
fn positions_at(csv: &str, names: &[String], t: f64) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let row: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| r[0] == "control" && (r[col("t")].parse::<f64>().expect("t") - t).abs() < 1e-12)
        .unwrap_or_else(|| panic!("no control row at {t}"));
    names
        .iter()
        .map(|n| row[col(&format!("q.{n}"))].parse().expect("number"))
        .collect()
}

const DRAWN: &str = r#"
const s = document.getElementById("slider");
s.value = arguments[0];
s.dispatchEvent(new Event("input"));
const out = [];
for (const view of ["side", "top"]) {
  const c = document.getElementById(view + "-foot-" + arguments[1]);
  const r = c.getBoundingClientRect();
  const g = c.parentNode;
  const p = g.ownerSVGElement.createSVGPoint();
  const w = view === "side" ? arguments[2] : arguments[3];
  p.x = w[0]; p.y = w[1];
  const m = g.getScreenCTM();
  const q = p.matrixTransform(m);
  out.push({drawn: [r.left + r.width / 2, r.top + r.height / 2], expected: [q.x, q.y],
            px_per_m: Math.hypot(m.a, m.b), swing: c.classList.contains("swing")});
}
return out;
"#;

#[test]
fn the_animation_plays_and_draws_the_swing_foot_where_the_trajectory_puts_it() {
    let g = gait(FootShape::Point);
    let (ir, text) = problem();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animation_browser");
    let _ = std::fs::remove_dir_all(&dir);
    emit::write_all(
        &dir,
        &g,
        &ir,
        SpecInput {
            path: Path::new("specs/five_link_walker.gait"),
            source: &text,
        },
        None,
    )
    .expect("write_all");
    let page = dir.join(files::ANIMATION);
    let html = std::fs::read_to_string(&page).expect("animation.html");
    // Self-contained: no address to fetch anything from.
    for fetch in [
        "http:", "https:", "src=", "href=", "<link", "@import", "url(",
    ] {
        assert!(!html.contains(fetch), "{fetch} in animation.html");
    }
    let Some(d) = Driver::start() else {
        return;
    };
    let url = format!(
        "file://{}",
        page.canonicalize().expect("path").to_string_lossy()
    );
    d.http(
        "POST",
        &format!("/session/{}/url", d.session),
        Some(json!({ "url": url })),
    );
    let fetched = d.exec(
        "return performance.getEntriesByType('resource').length",
        json!([]),
    );
    assert_eq!(fetched, json!(0), "the page fetched something");

    // It runs: the time advances while playing and stands on pause.
    let time = |d: &Driver| {
        d.exec(
            "return Number(document.getElementById('slider').value)",
            json!([]),
        )
        .as_f64()
        .expect("slider value")
    };
    assert_eq!(time(&d), 0.0);
    d.exec("document.getElementById('play').click()", json!([]));
    std::thread::sleep(Duration::from_millis(800));
    let played = time(&d);
    assert!(played > 0.1, "time after 0.8 s of play: {played}");
    d.exec("document.getElementById('play').click()", json!([]));
    let paused = time(&d);
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(time(&d), paused, "time moves while paused");
    let label = d.exec(
        "return document.getElementById('time').textContent",
        json!([]),
    );
    assert_eq!(label, json!(format!("{paused:.3} s")));

    // The swing foot (left: the right foot stands in the synthetic half
    // stride) at two slider times, against the kinematics of the CSV.
    let csv = std::fs::read_to_string(dir.join(files::TRAJECTORY)).expect("csv");
    let robot = RobotModel::from_ir(&ir).expect("model");
    let mut data = humanoid_dynamics::Data::<f64>::new(&robot.model);
    let left = g
        .robot
        .feet
        .iter()
        .position(|f| f.name == "left")
        .expect("left");
    let mut seen = Vec::new();
    for t in [0.2, 0.5] {
        let q = positions_at(&csv, &g.robot.q_names, t);
        let q = robot.unit_base(&DVector::from_vec(q));
        robot.kinematics(&mut data, &q);
        let p = robot.foot_pose(&data, left).0;
        let out = d.exec(DRAWN, json!([t, "left", [p.x, p.z], [p.x, p.y]]));
        for (view, o) in ["side", "top"].iter().zip(out.as_array().expect("views")) {
            let xy = |k: &str| {
                let a = o[k].as_array().expect("pair");
                (a[0].as_f64().expect("x"), a[1].as_f64().expect("y"))
            };
            let (drawn, expected) = (xy("drawn"), xy("expected"));
            let err = (drawn.0 - expected.0).hypot(drawn.1 - expected.1);
            let scale = o["px_per_m"].as_f64().expect("scale");
            assert!(scale > 100.0, "{view}: {scale} px/m");
            assert!(
                err < 1.5,
                "{view} at t = {t}: foot drawn at {drawn:?}, trajectory.csv puts it at \
                 {expected:?} ({err:.2} px)"
            );
            assert_eq!(o["swing"], json!(true), "{view} at {t}: swing foot hollow");
            if *view == "side" {
                seen.push(drawn);
            }
        }
    }
    // The two times show the foot in two places, so the check above is
    // not that of a still picture.
    let moved = (seen[0].0 - seen[1].0).hypot(seen[0].1 - seen[1].1);
    assert!(moved > 10.0, "the swing foot moved {moved:.1} px");
}
