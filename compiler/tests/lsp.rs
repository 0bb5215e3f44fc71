//! `humanoidc lsp` driven as an editor drives it: the binary spawned, JSON-RPC
//! messages with Content-Length framing over its stdin and stdout. Every
//! byte it writes to stdout must be a framed protocol message.
//!
//! The document is tud17's shipped spec (its URI in `specs/`, so that the
//! URDF resolves as `check` resolves it) with the text edited in the
//! editor, never on disk.

use humanoidc::diagnostic::Code;
use serde_json::{Value, json};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

/// How long any one answer may take (a check of tud17 takes well under a
/// second; CI machines are slow and shared).
const WAIT: Duration = Duration::from_secs(60);

struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    rx: Receiver<Result<Value, String>>,
    next_id: i64,
    /// Notifications received while waiting for a response.
    pending: Vec<Value>,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_humanoidc"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("humanoidc lsp starts");
        let stdout = child.stdout.take().expect("stdout");
        let stdin = child.stdin.take();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                match read_message(&mut r) {
                    Ok(Some(v)) => {
                        if tx.send(Ok(v)).is_err() {
                            return;
                        }
                    }
                    Ok(None) => return,
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                }
            }
        });
        let mut c = Client {
            child,
            stdin,
            rx,
            next_id: 0,
            pending: Vec::new(),
        };
        let init = c.request(
            "initialize",
            json!({ "processId": null, "rootUri": null, "capabilities": {} }),
        );
        let caps = &init["result"]["capabilities"];
        assert_eq!(caps["textDocumentSync"], 1, "full sync: {init}");
        assert_eq!(caps["hoverProvider"], true);
        assert_eq!(caps["definitionProvider"], true);
        assert!(caps["completionProvider"].is_object());
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: &Value) {
        let body = v.to_string();
        let stdin = self.stdin.as_mut().expect("stdin open");
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write");
        stdin.flush().expect("flush");
    }

    fn next(&mut self) -> Value {
        match self.rx.recv_timeout(WAIT) {
            Ok(Ok(v)) => v,
            Ok(Err(e)) => panic!("the server wrote something that is not a message: {e}"),
            Err(e) => panic!("no message from the server: {e}"),
        }
    }

    /// Sends a request and returns its response (id, result or error).
    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(&json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        loop {
            let v = self.next();
            if v.get("id") == Some(&json!(id)) && v.get("method").is_none() {
                return v;
            }
            self.pending.push(v);
        }
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    /// The next diagnostics published for `uri`.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        let is_ours = |v: &Value| {
            v["method"] == "textDocument/publishDiagnostics" && v["params"]["uri"] == uri
        };
        if let Some(i) = self.pending.iter().position(is_ours) {
            let v = self.pending.remove(i);
            return v["params"]["diagnostics"]
                .as_array()
                .cloned()
                .unwrap_or_default();
        }
        loop {
            let v = self.next();
            if is_ours(&v) {
                return v["params"]["diagnostics"]
                    .as_array()
                    .cloned()
                    .unwrap_or_default();
            }
            self.pending.push(v);
        }
    }

    fn at(&mut self, method: &str, uri: &str, (line, character): (usize, usize)) -> Value {
        let r = self.request(
            method,
            json!({
                "textDocument": { "uri": uri },
                "position": { "line": line, "character": character },
            }),
        );
        assert!(r.get("error").is_none(), "{method}: {r}");
        r["result"].clone()
    }

    /// The labels of the completions at a position.
    fn completion(&mut self, uri: &str, at: (usize, usize)) -> Vec<String> {
        let items = self.at("textDocument/completion", uri, at);
        items
            .as_array()
            .expect("a list")
            .iter()
            .map(|i| i["label"].as_str().expect("a label").to_string())
            .collect()
    }

    /// The shutdown/exit handshake; the server's exit status.
    fn shutdown(mut self) -> std::process::ExitStatus {
        let r = self.request("shutdown", Value::Null);
        assert_eq!(r["result"], Value::Null, "{r}");
        assert!(r.get("error").is_none());
        self.notify("exit", Value::Null);
        drop(self.stdin.take());
        // After exit the server writes nothing more and stops.
        for _ in 0..(WAIT.as_millis() / 50) {
            if let Some(status) = self.child.try_wait().expect("wait") {
                assert!(self.rx.try_recv().is_err(), "a message after exit");
                return status;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        panic!("the server did not exit");
    }
}

/// One framed message: `Content-Length: N` (and other headers), a blank
/// line, N bytes of JSON. `None` at the end of the stream.
fn read_message(r: &mut impl BufRead) -> Result<Option<Value>, String> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).map_err(|e| e.to_string())? == 0 {
            return if length.is_none() {
                Ok(None)
            } else {
                Err("end of stream in headers".into())
            };
        }
        if line == "\r\n" {
            break;
        }
        let Some((name, value)) = line.trim_end().split_once(": ") else {
            return Err(format!("not a header: {line:?}"));
        };
        if name.eq_ignore_ascii_case("Content-Length") {
            length = Some(value.parse::<usize>().map_err(|e| e.to_string())?);
        }
    }
    let n = length.ok_or("no Content-Length")?;
    let mut body = vec![0; n];
    r.read_exact(&mut body).map_err(|e| e.to_string())?;
    serde_json::from_slice(&body)
        .map(Some)
        .map_err(|e| format!("{e}: {}", String::from_utf8_lossy(&body)))
}

fn spec_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../specs/tud17_half_stride.gait")
        .canonicalize()
        .expect("the tud17 spec")
}

fn uri_of(p: &Path) -> String {
    format!("file://{}", p.display())
}

/// Line and UTF-16 column of the first `needle` after `after` in `text`.
fn pos(text: &str, after: &str, needle: &str) -> (usize, usize) {
    let from = text.find(after).unwrap_or_else(|| panic!("{after:?}"));
    let at = from
        + text[from..]
            .find(needle)
            .unwrap_or_else(|| panic!("{needle:?}"));
    let line = text[..at].matches('\n').count();
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..at].encode_utf16().count())
}

fn range(start: (usize, usize), len: usize) -> Value {
    json!({
        "start": { "line": start.0, "character": start.1 },
        "end": { "line": start.0, "character": start.1 + len },
    })
}

fn open(c: &mut Client, uri: &str, text: &str) {
    c.notify(
        "textDocument/didOpen",
        json!({ "textDocument": { "uri": uri, "languageId": "gait", "version": 1, "text": text } }),
    );
}

/// The limits of a URDF joint as the URDF writes them: (lower, upper,
/// effort, velocity).
fn urdf_limits(joint: &str) -> [f64; 4] {
    let urdf = std::fs::read_to_string(spec_path().with_file_name("robots/tud17.urdf"))
        .expect("tud17.urdf");
    let at = urdf
        .find(&format!("<joint name=\"{joint}\""))
        .expect("joint");
    let limit = &urdf[at + urdf[at..].find("<limit").expect("limit")..];
    let limit = &limit[..limit.find("/>").expect("tag end")];
    ["lower", "upper", "effort", "velocity"].map(|a| {
        let v = &limit[limit.find(&format!("{a}=\"")).expect(a) + a.len() + 2..];
        v[..v.find('"').expect("quote")].parse().expect("number")
    })
}

#[test]
fn diagnostics_hover_definition_and_completion_over_json_rpc() {
    let path = spec_path();
    let uri = uri_of(&path);
    let shipped = std::fs::read_to_string(&path).expect("spec");
    let mut c = Client::start();

    // The shipped spec checks clean.
    open(&mut c, &uri, &shipped);
    assert_eq!(c.diagnostics(&uri), Vec::<Value>::new());

    // A misspelt joint: E0102 on exactly its name, with the URDF's name
    // as the suggestion.
    let text = shipped.replace("joint l_knee {", "joint l_kne {");
    c.notify(
        "textDocument/didChange",
        json!({
            "textDocument": { "uri": uri, "version": 2 },
            "contentChanges": [{ "text": text }],
        }),
    );
    let ds = c.diagnostics(&uri);
    assert_eq!(ds.len(), 1, "{ds:?}");
    let d = &ds[0];
    assert_eq!(d["code"], Code::UnknownJoint.id());
    assert_eq!(d["severity"], 1);
    assert_eq!(
        d["range"],
        range(pos(&text, "joint l_kne", "l_kne"), "l_kne".len())
    );
    assert!(d["message"].as_str().unwrap().contains("`l_knee`"), "{d}");

    // Completion after `joint ` offers the URDF's joints and links; at the
    // start of a line in `robot`, the block's settings and blocks.
    let (line, col) = pos(&text, "joint l_kne", "l_kne");
    let labels = c.completion(&uri, (line, col + 2));
    for name in [
        "l_knee",
        "r_knee",
        "l_hip_x",
        "r_ankle_x",
        "waist_z",
        "l_shoulder_y",
        "l_sole",
        "torso",
        "left",
        "sls",
    ] {
        assert!(labels.iter().any(|l| l == name), "{name} in {labels:?}");
    }
    let (line, _) = pos(&text, "robot tud17", "base floating");
    let labels = c.completion(&uri, (line, 4));
    assert_eq!(labels, ["urdf", "base", "hold", "joint", "motor"]);
    let (line, _) = pos(&text, "constraint cop", "cop_in_sole");
    let labels = c.completion(&uri, (line, 4));
    assert!(
        labels.starts_with(&["phases".into(), "bounds".into(), "friction_cone".into()]),
        "{labels:?}"
    );

    // Hover on a joint: its type, axis and the URDF's limits.
    let [lower, upper, effort, velocity] = urdf_limits("r_knee");
    let at = pos(&text, "joint r_knee", "r_knee");
    let h = c.at("textDocument/hover", &uri, (at.0, at.1 + 1));
    let shown = h["contents"]["value"].as_str().expect("markdown");
    for part in [
        "`r_knee` (revolute)".to_string(),
        "axis [0, 1, 0]".to_string(),
        format!("position {lower} .. {upper} rad"),
        format!("velocity ±{velocity} rad/s"),
        format!("effort ±{effort} Nm"),
    ] {
        assert!(shown.contains(&part), "{part:?} in {shown:?}");
    }
    assert_eq!(h["range"], range(at, "r_knee".len()));
    // On a keyword: the sentence of docs/language.md; on a unit, its SI
    // scale.
    let at = pos(&text, "foot left", "link l_sole");
    let h = c.at("textDocument/hover", &uri, at);
    assert!(
        h["contents"]["value"]
            .as_str()
            .unwrap()
            .contains("the link the contact is attached to"),
        "{h}"
    );
    let at = pos(&text, "foot left", "cm x 9");
    let h = c.at("textDocument/hover", &uri, at);
    assert_eq!(h["contents"]["value"], "`cm`: a length (m); 1 cm = 0.01 m");

    // Go to definition: a phase named in a constraint lands on the name
    // in its `phase` block; `T_sls` too; a foot in `contact` on its block.
    let decl = pos(&text, "phase dls", "dls");
    let at = pos(&text, "constraint liftoff", "dls");
    let loc = c.at("textDocument/definition", &uri, (at.0, at.1 + 1));
    assert_eq!(loc["uri"], uri.as_str());
    assert_eq!(loc["range"], range(decl, 3));
    let at = pos(&text, "swing_height left >=", "T_sls");
    let loc = c.at("textDocument/definition", &uri, at);
    assert_eq!(loc["range"], range(pos(&text, "phase sls", "sls"), 3));
    let at = pos(&text, "phase dls", "left");
    let loc = c.at("textDocument/definition", &uri, at);
    assert_eq!(loc["range"], range(pos(&text, "foot left", "left"), 4));
    // A compensation's name lands on its task.
    let at = pos(&text, "compensation r_hip_shift", "r_hip_shift");
    let loc = c.at("textDocument/definition", &uri, at);
    assert_eq!(
        loc["range"],
        range(pos(&text, "task r_hip_shift", "r_hip_shift"), 11)
    );
    // Hover on a link: its mass in the URDF.
    let urdf_text = std::fs::read_to_string(spec_path().with_file_name("robots/tud17.urdf"))
        .expect("tud17.urdf");
    let link = &urdf_text[urdf_text.find("<link name=\"l_hip_x_link\"").expect("link")..];
    let mass = &link[link.find("<mass value=\"").expect("mass") + 13..];
    let mass: f64 = mass[..mass.find('"').expect("quote")]
        .parse()
        .expect("a number");
    let h = c.at(
        "textDocument/hover",
        &uri,
        pos(&text, "foot left", "l_hip_x_link"),
    );
    assert_eq!(
        h["contents"]["value"],
        format!("**link** `l_hip_x_link`: mass {mass} kg")
    );
    // A joint's definition is its element in the URDF.
    let at = pos(&text, "hold waist_z", "waist_z");
    let loc = c.at("textDocument/definition", &uri, at);
    let urdf = spec_path().with_file_name("robots/tud17.urdf");
    assert_eq!(loc["uri"], uri_of(&urdf));
    let urdf_text = std::fs::read_to_string(&urdf).unwrap();
    let tag = "<joint name=\"waist_z\"";
    let tag_at = pos(&urdf_text, tag, tag);
    assert_eq!(loc["range"]["start"], range(tag_at, 0)["start"]);

    // An unknown request: MethodNotFound, and the server goes on.
    let r = c.request(
        "textDocument/references",
        json!({
            "textDocument": { "uri": uri },
            "position": { "line": 0, "character": 0 },
            "context": { "includeDeclaration": true },
        }),
    );
    assert_eq!(r["error"]["code"], -32601, "{r}");

    // A document that does not parse: its syntax error, no crash.
    let broken_uri = uri_of(&path.with_file_name("broken.gait"));
    let broken = "robot r {\n    urdf \"robots/tud17.urdf\"\n";
    open(&mut c, &broken_uri, broken);
    let ds = c.diagnostics(&broken_uri);
    assert!(!ds.is_empty());
    assert!(ds.iter().all(|d| d["code"] == Code::Syntax.id()), "{ds:?}");
    // Hover and completion in it still answer.
    let h = c.at("textDocument/hover", &broken_uri, (1, 5));
    assert!(h.is_null() || h["contents"].is_object(), "{h}");
    c.at("textDocument/completion", &broken_uri, (1, 4));

    // Closing a document clears its diagnostics.
    c.notify(
        "textDocument/didClose",
        json!({ "textDocument": { "uri": broken_uri } }),
    );
    assert_eq!(c.diagnostics(&broken_uri), Vec::<Value>::new());

    let status = c.shutdown();
    assert!(status.success(), "{status}");
}

#[test]
fn exit_without_shutdown_is_status_one() {
    let mut c = Client::start();
    c.notify("exit", Value::Null);
    drop(c.stdin.take());
    let status = c.child.wait().expect("wait");
    assert_eq!(status.code(), Some(1));
}

/// A diagnostic placed in the URDF (W0102, a `<mimic>` the compiler does
/// not enforce) is published to the URDF's URI at its element, and a copy
/// stands on the spec's `urdf` string.
#[test]
fn urdf_diagnostics_go_to_the_urdf_and_to_the_urdf_line() {
    let dir = std::env::temp_dir().join(format!("humanoidc-lsp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let inertial = r#"<inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let joint = |name: &str, parent: &str, child: &str, extra: &str| {
        format!(
            r#"  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="5" velocity="3"/>{extra}</joint>"#
        )
    };
    let urdf_text = [
        "<robot name=\"two\">".to_string(),
        format!("  <link name=\"base\">{inertial}</link>"),
        format!("  <link name=\"a\">{inertial}</link>"),
        format!("  <link name=\"b\">{inertial}</link>"),
        joint("j1", "base", "a", ""),
        joint("j2", "a", "b", "<mimic joint=\"j1\"/>"),
        "</robot>\n".to_string(),
    ]
    .join("\n");
    let urdf = dir.join("two.urdf");
    std::fs::write(&urdf, &urdf_text).expect("write the URDF");
    let spec = dir.join("two.gait");
    let text = "robot two {\n    urdf \"two.urdf\"\n}\n";
    let (uri, urdf_uri) = (uri_of(&spec), uri_of(&urdf));

    let mut c = Client::start();
    open(&mut c, &uri, text);
    let in_urdf = c.diagnostics(&urdf_uri);
    let mimic = Code::UrdfMimicIgnored.id();
    let d = in_urdf
        .iter()
        .find(|d| d["code"] == mimic)
        .unwrap_or_else(|| panic!("{mimic} in {in_urdf:?}"));
    let tag = "<joint name=\"j2\"";
    let tag_at = pos(&urdf_text, tag, tag);
    let tag_len = urdf_text[urdf_text.find(tag).unwrap()..].find('>').unwrap() + 1;
    assert_eq!(d["range"], range(tag_at, tag_len));
    assert_eq!(d["severity"], 2);
    let in_spec = c.diagnostics(&uri);
    let copy = in_spec
        .iter()
        .find(|d| d["code"] == mimic)
        .unwrap_or_else(|| panic!("{mimic} in {in_spec:?}"));
    assert_eq!(copy["range"], range(pos(text, "urdf", "\"two.urdf\""), 10));
    assert!(copy["message"].as_str().unwrap().starts_with("two.urdf: "));
    assert_eq!(
        copy["relatedInformation"][0]["location"]["uri"],
        urdf_uri.as_str()
    );
    let status = c.shutdown();
    assert!(status.success());
    let _ = std::fs::remove_dir_all(&dir);
}
