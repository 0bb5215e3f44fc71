//! `humanoidc lsp`: a language server for `.gait` files over stdio, on
//! `lsp-server` (the synchronous transport of rust-analyzer) and
//! `lsp-types`.
//!
//! The loop reads one message at a time. A change replaces the document's
//! text (full sync) and re-parses it; the check (`check::check_source`,
//! the same diagnostics, codes and spans as `humanoidc check`) runs once
//! no message has come for 100 ms (`QUIET`), so a burst of keystrokes is checked
//! once. Requests
//! (hover, definition, completion) read the syntax tree of the latest
//! text; an unknown request gets `MethodNotFound`. A handler that panics
//! answers `InternalError` (or, for a check, publishes nothing) and the
//! server goes on. Nothing but protocol messages is written to stdout.
//!
//! Positions are UTF-16 columns ([`position`]). Included files and the
//! URDF are read from disk, relative to the file that names them.

pub mod diagnostics;
pub mod docs;
pub mod document;
pub mod features;
pub mod position;

use document::{Document, UrdfCache, urdf_line, uri_path};
use features::View;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, DidSaveTextDocument,
    Notification as _, PublishDiagnostics,
};
use lsp_types::request::{Completion, GotoDefinition, HoverRequest, Request as _};
use lsp_types::{
    CompletionOptions, CompletionParams, CompletionResponse, DidChangeTextDocumentParams,
    DidCloseTextDocumentParams, DidOpenTextDocumentParams, GotoDefinitionParams,
    GotoDefinitionResponse, HoverParams, HoverProviderCapability, OneOf, PublishDiagnosticsParams,
    ServerCapabilities, TextDocumentPositionParams, TextDocumentSyncCapability,
    TextDocumentSyncKind, Uri,
};
use std::collections::HashMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// How long the input stays quiet before changed documents are checked:
/// a burst of keystrokes is checked once.
const QUIET: std::time::Duration = std::time::Duration::from_millis(100);

/// Runs the server on stdin/stdout until `exit`; the exit code is 0 after
/// a `shutdown`, 1 otherwise (as the protocol asks).
pub fn serve() -> i32 {
    let (conn, io) = Connection::stdio();
    let code = match run(&conn) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("humanoidc lsp: {e}");
            1
        }
    };
    drop(conn);
    if let Err(e) = io.join() {
        eprintln!("humanoidc lsp: {e}");
    }
    code
}

/// The server's capabilities.
fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions::default()),
        ..ServerCapabilities::default()
    }
}

fn run(conn: &Connection) -> Result<i32, lsp_server::ProtocolError> {
    let (id, _params) = conn.initialize_start()?;
    let result = serde_json::json!({
        "capabilities": capabilities(),
        "serverInfo": { "name": "humanoidc", "version": env!("CARGO_PKG_VERSION") },
    });
    conn.initialize_finish(id, result)?;
    let mut server = Server::default();
    loop {
        let msg = if server.docs.values().any(|d| d.dirty) || !server.cleared.is_empty() {
            match conn.receiver.recv_timeout(QUIET) {
                Ok(m) => m,
                Err(e) if e.is_timeout() => {
                    server.check_dirty(conn);
                    continue;
                }
                Err(_) => return Ok(1),
            }
        } else {
            match conn.receiver.recv() {
                Ok(m) => m,
                Err(_) => return Ok(1),
            }
        };
        match msg {
            Message::Request(req) => {
                if conn.handle_shutdown(&req)? {
                    return Ok(0);
                }
                let resp = server.request(req);
                send(conn, resp.into());
            }
            Message::Notification(n) if n.method == "exit" => return Ok(1),
            Message::Notification(n) => server.notify(n),
            Message::Response(_) => {}
        }
    }
}

fn send(conn: &Connection, msg: Message) {
    // The writer thread is gone only when stdout closed: nothing to do.
    let _ = conn.sender.send(msg);
}

/// The open documents and the URDFs they name.
#[derive(Default)]
struct Server {
    docs: HashMap<Uri, Document>,
    urdfs: UrdfCache,
    /// URIs whose diagnostics go away (closed documents and what they
    /// published to).
    cleared: Vec<Uri>,
}

impl Server {
    fn notify(&mut self, n: Notification) {
        match n.method.as_str() {
            DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(n.params) {
                    let path = doc_path(&p.text_document.uri);
                    self.docs.insert(
                        p.text_document.uri,
                        Document::new(path, p.text_document.text),
                    );
                }
            }
            DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(n.params)
                    && let Some(doc) = self.docs.get_mut(&p.text_document.uri)
                    && let Some(change) = p.content_changes.into_iter().next_back()
                {
                    doc.set_text(change.text);
                }
            }
            DidSaveTextDocument::METHOD => {
                // A saved include or URDF may change what every spec says.
                self.docs.values_mut().for_each(|d| d.dirty = true);
            }
            DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(n.params)
                    && let Some(doc) = self.docs.remove(&p.text_document.uri)
                {
                    self.cleared.push(p.text_document.uri);
                    self.cleared.extend(doc.published);
                }
            }
            _ => {}
        }
    }

    /// Checks every changed document and publishes its diagnostics.
    fn check_dirty(&mut self, conn: &Connection) {
        for uri in std::mem::take(&mut self.cleared) {
            publish(conn, uri, Vec::new());
        }
        for (uri, doc) in self.docs.iter_mut().filter(|(_, d)| d.dirty) {
            doc.dirty = false;
            let Ok(files) = catch_unwind(AssertUnwindSafe(|| diagnostics::check(doc, uri))) else {
                continue;
            };
            let others: Vec<Uri> = files.iter().skip(1).map(|(u, _)| u.clone()).collect();
            for gone in doc.published.iter().filter(|u| !others.contains(u)) {
                publish(conn, gone.clone(), Vec::new());
            }
            doc.published = others;
            for (u, ds) in files {
                publish(conn, u, ds);
            }
        }
    }

    fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        let method = req.method.clone();
        let answer = catch_unwind(AssertUnwindSafe(|| self.answer(req)));
        match answer {
            Ok(Some(resp)) => resp,
            Ok(None) => Response::new_err(
                id,
                ErrorCode::MethodNotFound as i32,
                format!("humanoidc lsp does not answer `{method}`"),
            ),
            Err(_) => Response::new_err(
                id,
                ErrorCode::InternalError as i32,
                format!("humanoidc lsp failed on `{method}`"),
            ),
        }
    }

    /// The response to `req`, `None` for a method the server has not.
    fn answer(&mut self, req: Request) -> Option<Response> {
        let id = req.id.clone();
        Some(match req.method.as_str() {
            HoverRequest::METHOD => self.at::<HoverParams, _>(
                id,
                req,
                |p| p.text_document_position_params,
                |v, o| v.hover(o),
            ),
            GotoDefinition::METHOD => self.at::<GotoDefinitionParams, _>(
                id,
                req,
                |p| p.text_document_position_params,
                |v, o| v.definition(o).map(GotoDefinitionResponse::Scalar),
            ),
            Completion::METHOD => self.at::<CompletionParams, _>(
                id,
                req,
                |p| p.text_document_position,
                |v, o| Some(CompletionResponse::Array(v.completion(o))),
            ),
            _ => return None,
        })
    }

    /// Answers a request at a position of a document with `f` on the
    /// document's view; `null` for a document that is not open.
    fn at<P, R>(
        &mut self,
        id: RequestId,
        req: Request,
        pos: impl FnOnce(P) -> TextDocumentPositionParams,
        f: impl FnOnce(&View<'_>, usize) -> Option<R>,
    ) -> Response
    where
        P: serde::de::DeserializeOwned,
        R: serde::Serialize,
    {
        let params: P = match serde_json::from_value(req.params) {
            Ok(p) => p,
            Err(e) => {
                return Response::new_err(id, ErrorCode::InvalidParams as i32, e.to_string());
            }
        };
        let tdp = pos(params);
        let Some(doc) = self.docs.get(&tdp.text_document.uri) else {
            return Response::new_ok(id, serde_json::Value::Null);
        };
        let includes = doc.includes();
        let mut sources = vec![&doc.source];
        sources.extend(includes.iter());
        let urdf = urdf_line(&sources).and_then(|(path, _, _)| self.urdfs.get(&path));
        let view = View {
            sources,
            urdf: urdf.as_deref(),
        };
        let offset = doc.source.index.offset(&doc.source.text, tdp.position);
        Response::new_ok(id, f(&view, offset))
    }
}

/// The path of a document (an unsaved one stands in the working
/// directory).
fn doc_path(uri: &Uri) -> PathBuf {
    uri_path(uri).unwrap_or_else(|| PathBuf::from("untitled.gait"))
}

fn publish(conn: &Connection, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>) {
    let params = PublishDiagnosticsParams {
        uri,
        diagnostics,
        version: None,
    };
    send(
        conn,
        Notification::new(PublishDiagnostics::METHOD.to_string(), params).into(),
    );
}
