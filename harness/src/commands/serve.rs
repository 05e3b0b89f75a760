//! `watch --serve[=ADDR]`: the student's page over HTTP, for a browser that cannot open the
//! grader's files (a dev container, GitHub Codespaces, a remote machine with a forwarded port).
//!
//! It serves the folder of pages (`target/kata/page/`) and nothing else: `/` redirects to the
//! current page, `/NAME.html` and `/page-status.js` are the files there; any other path, a
//! name with anything but letters, digits, `.`, `_` and `-`, a dotted name, a folder, a
//! symbolic link or a method other than GET and HEAD is refused (404, or 405 for the method).
//! Names are never decoded or joined as paths, so `..` and `%2e%2e` cannot leave the folder.
//! It binds loopback (127.0.0.1) unless given another address; the server is tiny_http
//! (four small dependencies, no async runtime), one thread.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The address `--serve` binds when given none.
pub const DEFAULT_ADDRESS: &str = "127.0.0.1:8717";

/// A running server.
pub struct PageServer {
    /// The address it listens on (the port chosen, when 0 was asked).
    pub address: SocketAddr,
    /// The page `/` redirects to (`ex2.html`), set by `watch` as it moves on.
    pub current: Arc<Mutex<String>>,
}

impl PageServer {
    /// The URL to open.
    pub fn url(&self) -> String {
        format!("http://{}/", self.address)
    }
}

/// Whether `name` is a file the server may answer with.
fn servable(name: &str) -> Option<&'static str> {
    let plain = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if !plain {
        return None;
    }
    if name.ends_with(".html") {
        Some("text/html; charset=utf-8")
    } else if name == crate::page::live::STATUS_FILE {
        Some("text/javascript; charset=utf-8")
    } else {
        None
    }
}

/// What to answer for a GET of `path` (query string already removed): status, content type,
/// body, and a redirect target.
fn answer(dir: &Path, path: &str, current: &str) -> (u16, &'static str, Vec<u8>, Option<String>) {
    if path == "/" {
        return (302, "text/plain", Vec::new(), Some(format!("/{current}")));
    }
    let not_found = (
        404,
        "text/plain; charset=utf-8",
        b"Not found: this server serves only the grader's pages.\n".to_vec(),
        None,
    );
    let Some(name) = path.strip_prefix('/') else {
        return not_found;
    };
    let Some(kind) = servable(name) else {
        return not_found;
    };
    let file = dir.join(name);
    match std::fs::symlink_metadata(&file) {
        Ok(meta) if meta.is_file() => match std::fs::read(&file) {
            Ok(bytes) => (200, kind, bytes, None),
            Err(_) => not_found,
        },
        _ => not_found,
    }
}

/// Starts serving `dir` on `address` in a thread.
pub fn start(dir: PathBuf, address: &str, current: &str) -> anyhow::Result<PageServer> {
    let server = tiny_http::Server::http(address)
        .map_err(|e| anyhow::anyhow!("cannot serve the page on {address}: {e}"))?;
    let address = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| anyhow::anyhow!("the server is not on an IP address"))?;
    let current = Arc::new(Mutex::new(current.to_string()));
    let shared = Arc::clone(&current);
    std::thread::spawn(move || {
        for request in server.incoming_requests() {
            let _ = respond(&dir, &shared, request);
        }
    });
    Ok(PageServer { address, current })
}

fn respond(
    dir: &Path,
    current: &Mutex<String>,
    request: tiny_http::Request,
) -> std::io::Result<()> {
    use tiny_http::{Header, Method, Response};
    let header = |k: &str, v: &str| Header::from_bytes(k.as_bytes(), v.as_bytes()).expect("ascii");
    let head = *request.method() == Method::Head;
    if *request.method() != Method::Get && !head {
        let response = Response::from_string("Only GET and HEAD.\n")
            .with_status_code(405)
            .with_header(header("Allow", "GET, HEAD"));
        return request.respond(response);
    }
    let path = request
        .url()
        .split(['?', '#'])
        .next()
        .unwrap_or("")
        .to_string();
    let page = current.lock().map(|c| c.clone()).unwrap_or_default();
    let (status, kind, body, location) = answer(dir, &path, &page);
    let body = if head { Vec::new() } else { body };
    let mut response = Response::from_data(body)
        .with_status_code(status)
        .with_header(header("Content-Type", kind))
        .with_header(header("Cache-Control", "no-store"))
        .with_header(header("X-Content-Type-Options", "nosniff"));
    if let Some(location) = location {
        response = response.with_header(header("Location", &location));
    }
    request.respond(response)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Read, Write};

    fn get(address: SocketAddr, path: &str) -> String {
        let mut stream = std::net::TcpStream::connect(address).unwrap();
        write!(
            stream,
            "GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        let mut out = String::new();
        stream.read_to_string(&mut out).unwrap();
        out
    }

    #[test]
    fn serves_the_pages_on_loopback_and_nothing_else() {
        let root = std::env::temp_dir().join(format!("kata-serve-{}", std::process::id()));
        let dir = root.join("page");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("ex2.html"), "<p>the page</p>").unwrap();
        std::fs::write(dir.join("page-status.js"), "kataStatus({});").unwrap();
        std::fs::write(dir.join("notes.txt"), "private").unwrap();
        std::fs::write(root.join("secret.html"), "secret").unwrap();
        let server = start(dir.clone(), "127.0.0.1:0", "ex2.html").unwrap();
        assert!(server.address.ip().is_loopback());
        let page = get(server.address, "/ex2.html?reload=1");
        assert!(page.starts_with("HTTP/1.1 200"), "{page}");
        assert!(page.contains("text/html") && page.ends_with("<p>the page</p>"));
        assert!(get(server.address, "/page-status.js").contains("kataStatus"));
        let root_page = get(server.address, "/");
        assert!(root_page.starts_with("HTTP/1.1 302") && root_page.contains("Location: /ex2.html"));
        for path in [
            "/../secret.html",
            "/%2e%2e/secret.html",
            "/..%2fsecret.html",
            "//etc/passwd",
            "/notes.txt",
            "/.hidden.html",
            "/missing.html",
            "/page/ex2.html",
        ] {
            let answer = get(server.address, path);
            assert!(answer.starts_with("HTTP/1.1 404"), "{path}: {answer}");
            assert!(!answer.contains("secret") && !answer.contains("private"));
        }
        let mut stream = std::net::TcpStream::connect(server.address).unwrap();
        write!(
            stream,
            "POST /ex2.html HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
        )
        .unwrap();
        let mut out = String::new();
        stream.read_to_string(&mut out).unwrap();
        assert!(out.starts_with("HTTP/1.1 405"), "{out}");
        let _ = std::fs::remove_dir_all(root);
    }
}
