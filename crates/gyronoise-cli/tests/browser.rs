//! End-to-end browser test of `gyronoise report`: headless Chromium loads the report and
//! is driven over the DevTools protocol on a pipe (`--remote-debugging-pipe`: fd 3 in,
//! fd 4 out, NUL-terminated JSON messages). It asserts that the page loads with no
//! console error, no uncaught exception and no network request, that every figure is
//! there, and that each figure's area, captured on its own, is not blank.
//!
//! The pipes are `os_pipe`'s (close-on-exec), placed at the child's fds 3 and 4 by
//! `command-fds`; screenshots arrive as base64 (`base64`) PNG (`png`).
//!
//! Chromium is found as `$CHROMIUM` or `chromium` on the PATH. Without it the test is
//! skipped with a note, except under CI (`CI` set and not `false`/`0`), where it fails:
//! `.ci/run` installs Debian's chromium.
//!
//! Set `GYRONOISE_SCREENSHOT_DIR` to keep a full-page screenshot of each report there.

mod common;

use assert_cmd::Command;
use base64::Engine as _;
use command_fds::{CommandFdExt, FdMapping};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// How long any one step (start, load, a screenshot) may take.
const STEP_TIMEOUT: Duration = Duration::from_secs(90);

/// Viewport of the page, CSS pixels.
const VIEWPORT: (u32, u32) = (1280, 1000);

/// A figure is "not blank" when at least this fraction of its pixels is not white…
const MIN_INK_FRACTION: f64 = 0.01;
/// …and at least this many pixels are coloured (data series, not only black axes).
const MIN_COLOURED_PIXELS: usize = 200;

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file())
}

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// A Chromium driven over the DevTools pipe.
struct Browser {
    child: Child,
    to_browser: os_pipe::PipeWriter,
    from_browser: Receiver<Value>,
    next_id: u64,
    /// Every event received so far.
    events: Vec<Value>,
    stderr_log: PathBuf,
}

impl Browser {
    fn launch(exe: &Path, work: &Path) -> Browser {
        // Close-on-exec pipes; command-fds places the child's ends at 3 and 4.
        let (in_read, in_write) = os_pipe::pipe().expect("pipe for chromium's input");
        let (out_read, out_write) = os_pipe::pipe().expect("pipe for chromium's output");
        let profile = work.join("profile");
        std::fs::create_dir_all(&profile).unwrap();
        let stderr_log = work.join("chromium-stderr.log");
        let mut cmd = std::process::Command::new(exe);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--hide-scrollbars",
            "--remote-debugging-pipe",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={},{}", VIEWPORT.0, VIEWPORT.1))
        .arg("about:blank")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&stderr_log).unwrap());
        cmd.fd_mappings(vec![
            FdMapping {
                parent_fd: in_read.into(),
                child_fd: 3,
            },
            FdMapping {
                parent_fd: out_write.into(),
                child_fd: 4,
            },
        ])
        .expect("fds 3 and 4 are mapped once each");
        // The parent's copies of the child's ends are owned by `cmd` and closed with it.
        let child = cmd.spawn().expect("start chromium");
        drop(cmd);
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut out_read = out_read;
            let mut pending = Vec::new();
            let mut buf = vec![0u8; 1 << 16];
            loop {
                let n = match out_read.read(&mut buf) {
                    Ok(0) | Err(_) => return,
                    Ok(n) => n,
                };
                pending.extend_from_slice(&buf[..n]);
                while let Some(end) = pending.iter().position(|&b| b == 0) {
                    let msg: Vec<u8> = pending.drain(..=end).collect();
                    let v: Value = serde_json::from_slice(&msg[..msg.len() - 1]).unwrap();
                    if tx.send(v).is_err() {
                        return;
                    }
                }
            }
        });
        Browser {
            child,
            to_browser: in_write,
            from_browser: rx,
            next_id: 0,
            events: Vec::new(),
            stderr_log,
        }
    }

    fn recv(&mut self, deadline: Instant) -> Value {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.from_browser.recv_timeout(left) {
            Ok(v) => v,
            Err(e) => panic!(
                "no message from chromium ({e}); its stderr:\n{}",
                std::fs::read_to_string(&self.stderr_log).unwrap_or_default()
            ),
        }
    }

    /// Sends a command and waits for its result, keeping the events that arrive first.
    fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if let Some(s) = session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.to_browser.write_all(&bytes).unwrap();
        let deadline = Instant::now() + STEP_TIMEOUT;
        loop {
            let v = self.recv(deadline);
            if v["id"] == json!(id) {
                if let Some(e) = v.get("error") {
                    panic!("{method} failed: {e}");
                }
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    /// Waits for an event `method` (or finds it among those already received).
    fn wait_event(&mut self, method: &str) {
        if self.events.iter().any(|e| e["method"] == method) {
            return;
        }
        let deadline = Instant::now() + STEP_TIMEOUT;
        loop {
            let v = self.recv(deadline);
            let hit = v["method"] == method;
            self.events.push(v);
            if hit {
                return;
            }
        }
    }

    fn close(mut self) {
        self.next_id += 1;
        let msg = json!({"id": self.next_id, "method": "Browser.close", "params": {}});
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        let _ = self.to_browser.write_all(&bytes);
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Decodes a PNG to (width, height, RGBA8 pixels).
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<[u8; 4]>) {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = match info.color_type {
        png::ColorType::Rgba => buf[..info.buffer_size()]
            .chunks(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect(),
        png::ColorType::Rgb => buf[..info.buffer_size()]
            .chunks(3)
            .map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        other => panic!("unexpected PNG colour type {other:?}"),
    };
    (info.width, info.height, px)
}

/// (fraction of non-white pixels, number of clearly coloured pixels).
fn ink(px: &[[u8; 4]]) -> (f64, usize) {
    let inked = px
        .iter()
        .filter(|p| p[0] < 235 || p[1] < 235 || p[2] < 235)
        .count();
    let coloured = px
        .iter()
        .filter(|p| {
            let (mx, mn) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
            mx - mn > 60
        })
        .count();
    (inked as f64 / px.len().max(1) as f64, coloured)
}

fn screenshot(b: &mut Browser, session: &str, x: f64, y: f64, w: f64, h: f64) -> Vec<u8> {
    let r = b.call(
        Some(session),
        "Page.captureScreenshot",
        json!({"format": "png", "captureBeyondViewport": true, "fromSurface": true,
               "clip": {"x": x, "y": y, "width": w, "height": h, "scale": 1}}),
    );
    base64::engine::general_purpose::STANDARD
        .decode(r["data"].as_str().unwrap())
        .expect("screenshot data is base64")
}

/// Loads `html` in Chromium and checks it; returns the number of figures checked.
fn check_report(exe: &Path, html: &Path, expected_figures: usize, shot_name: &str) -> usize {
    let work = tempfile::tempdir().unwrap();
    let mut b = Browser::launch(exe, work.path());
    let target = b.call(None, "Target.createTarget", json!({"url": "about:blank"}));
    let target_id = target["targetId"].as_str().unwrap().to_string();
    let att = b.call(
        None,
        "Target.attachToTarget",
        json!({"targetId": target_id, "flatten": true}),
    );
    let s = att["sessionId"].as_str().unwrap().to_string();
    for m in [
        "Runtime.enable",
        "Log.enable",
        "Page.enable",
        "Network.enable",
    ] {
        b.call(Some(&s), m, json!({}));
    }
    b.call(
        Some(&s),
        "Emulation.setDeviceMetricsOverride",
        json!({"width": VIEWPORT.0, "height": VIEWPORT.1, "deviceScaleFactor": 1, "mobile": false}),
    );
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    b.events.clear();
    let nav = b.call(Some(&s), "Page.navigate", json!({"url": url}));
    assert!(nav.get("errorText").is_none(), "navigation failed: {nav}");
    b.wait_event("Page.loadEventFired");

    // The page's own view of itself.
    let probe = r#"JSON.stringify({
        figures: [...document.querySelectorAll('figure.plot')].map(f => {
            const svg = f.querySelector('svg');
            const r = (svg || f).getBoundingClientRect();
            return {id: f.id, svg: !!svg, x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height};
        }),
        figureErrors: [...document.querySelectorAll('.figure-error')].map(e => e.id + ': ' + e.textContent),
        tables: document.querySelectorAll('table').length,
        width: document.documentElement.scrollWidth,
        height: document.documentElement.scrollHeight,
        title: document.title
    })"#;
    let r = b.call(
        Some(&s),
        "Runtime.evaluate",
        json!({"expression": probe, "returnByValue": true}),
    );
    let page: Value = serde_json::from_str(r["result"]["value"].as_str().unwrap()).unwrap();

    // No console error, no uncaught exception, no request except the report itself.
    let mut problems = Vec::new();
    for e in &b.events {
        let p = &e["params"];
        match e["method"].as_str().unwrap_or("") {
            "Runtime.exceptionThrown" => {
                problems.push(format!("exception: {}", p["exceptionDetails"]))
            }
            "Runtime.consoleAPICalled"
                if matches!(p["type"].as_str(), Some("error" | "assert" | "warning")) =>
            {
                problems.push(format!("console {}: {}", p["type"], p["args"]))
            }
            "Log.entryAdded"
                if matches!(p["entry"]["level"].as_str(), Some("error" | "warning")) =>
            {
                problems.push(format!("log: {}", p["entry"]))
            }
            "Network.requestWillBeSent" => {
                let u = p["request"]["url"].as_str().unwrap_or("");
                if u != url && !u.starts_with("data:") {
                    problems.push(format!("request: {u}"));
                }
            }
            "Network.loadingFailed" => problems.push(format!("loading failed: {p}")),
            _ => {}
        }
    }
    assert!(problems.is_empty(), "{}: {problems:#?}", html.display());
    assert!(
        page["figureErrors"].as_array().unwrap().is_empty(),
        "figures not drawn: {}",
        page["figureErrors"]
    );
    assert!(page["title"]
        .as_str()
        .unwrap()
        .starts_with("gyronoise report"));
    assert!(page["tables"].as_u64().unwrap() >= 5);
    let figures = page["figures"].as_array().unwrap().clone();
    assert_eq!(figures.len(), expected_figures, "{figures:#?}");

    // Each figure area, captured on its own, is not blank.
    for f in &figures {
        let id = f["id"].as_str().unwrap();
        assert!(f["svg"].as_bool().unwrap(), "{id} has no inline SVG");
        let (x, y, w, h) = (
            f["x"].as_f64().unwrap(),
            f["y"].as_f64().unwrap(),
            f["w"].as_f64().unwrap(),
            f["h"].as_f64().unwrap(),
        );
        assert!(w >= 400.0 && h >= 250.0, "{id} is only {w} x {h} px");
        let (pw, ph, px) = decode_png(&screenshot(&mut b, &s, x, y, w, h));
        // A layout box has fractional CSS pixels (e.g. 580.5 px high); the captured
        // PNG has whole device pixels, rounded either way by the compositor.
        assert!(
            (f64::from(pw) - w).abs() <= 1.0 && (f64::from(ph) - h).abs() <= 1.0,
            "{id}: captured {pw} x {ph} px of a {w} x {h} px box"
        );
        let (ink_fraction, coloured) = ink(&px);
        assert!(
            ink_fraction >= MIN_INK_FRACTION && coloured >= MIN_COLOURED_PIXELS,
            "{id} looks blank: {:.2} % inked, {coloured} coloured pixels",
            100.0 * ink_fraction
        );
    }

    // A full-page screenshot, to look at.
    let (w, h) = (
        page["width"].as_f64().unwrap(),
        page["height"].as_f64().unwrap().min(30_000.0),
    );
    let full = screenshot(&mut b, &s, 0.0, 0.0, w, h);
    let (fw, fh, _) = decode_png(&full);
    assert_eq!((fw, fh), (w.round() as u32, h.round() as u32));
    if let Some(dir) = std::env::var_os("GYRONOISE_SCREENSHOT_DIR") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(format!("{shot_name}.png")), &full).unwrap();
        std::fs::copy(html, dir.join(format!("{shot_name}.html"))).unwrap();
        // The page in screen-sized pieces, easier to read than one tall picture.
        let step = f64::from(VIEWPORT.1);
        let mut k = 0;
        while f64::from(k) * step < h {
            let y = f64::from(k) * step;
            let part = screenshot(&mut b, &s, 0.0, y, w, step.min(h - y));
            std::fs::write(dir.join(format!("{shot_name}-{:02}.png", k + 1)), part).unwrap();
            k += 1;
        }
    }
    b.close();
    figures.len()
}

fn render_report(manifest: &Path, out: &Path, extra: &[&str]) {
    Command::cargo_bin("gyronoise")
        .unwrap()
        .arg("report")
        .arg(manifest)
        .args(extra)
        .arg("-o")
        .arg(out)
        .assert()
        .success();
}

#[test]
fn report_renders_in_headless_chromium() {
    let Some(exe) = chromium() else {
        assert!(
            !in_ci(),
            "chromium is not installed, but CI is set: .ci/run must install it (apt-get install chromium)"
        );
        eprintln!(
            "note: browser test skipped: chromium is not installed (apt-get install chromium)"
        );
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let m = common::sweep_manifest(d.path(), &common::TWO_CAMPAIGNS, 16384, true);
    let html = d.path().join("report.html");
    render_report(&m, &html, &["--terms", "a0,a1,a2"]);
    // Figures: one per run, one overlay per campaign, the sweep.
    let n = check_report(&exe, &html, 6 + 2 + 1, "report-generated");
    assert_eq!(n, 9);

    // The shipped example, when it is there.
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweep/manifest.toml");
    if example.is_file() {
        let manifest = gyronoise::manifest::Manifest::load(&example).unwrap();
        let mut campaigns: Vec<&str> = Vec::new();
        for r in &manifest.runs {
            if !campaigns.contains(&r.campaign.as_str()) {
                campaigns.push(&r.campaign);
            }
        }
        let html = d.path().join("example.html");
        render_report(&example, &html, &[]);
        check_report(
            &exe,
            &html,
            manifest.runs.len() + campaigns.len() + 1,
            "report-example",
        );
    } else {
        eprintln!("note: examples/sweep/manifest.toml is not there; only the generated manifest was checked");
    }
}

/// The checks catch what they are for: a blank figure, a console error, a request.
#[test]
fn checks_catch_blank_figures_console_errors_and_requests() {
    let Some(exe) = chromium() else {
        assert!(!in_ci(), "chromium is not installed, but CI is set");
        eprintln!("note: browser self-test skipped: chromium is not installed");
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let page = |name: &str, body: &str| {
        let p = d.path().join(name);
        std::fs::write(
            &p,
            format!(
                "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>gyronoise report: test</title></head><body>\
                 {}<figure class=\"plot\" id=\"fig-1\">{body}</figure></body></html>",
                "<table></table>".repeat(5)
            ),
        )
        .unwrap();
        p
    };
    let fails_with = |p: &Path, needle: &str| {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            check_report(&exe, p, 1, "self-test")
        }));
        let msg = match r {
            Ok(_) => panic!("{} passed the checks", p.display()),
            Err(e) => e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default(),
        };
        assert!(msg.contains(needle), "{needle:?} not in {msg:?}");
    };
    let white = r##"<svg width="800" height="500" viewBox="0 0 800 500" xmlns="http://www.w3.org/2000/svg"><rect width="800" height="500" fill="#FFFFFF"/></svg>"##;
    fails_with(&page("blank.html", white), "looks blank");
    let drawn = r##"<svg width="800" height="500" viewBox="0 0 800 500" xmlns="http://www.w3.org/2000/svg"><rect width="800" height="500" fill="#FFFFFF"/><path d="M0 0 L800 500 M0 500 L800 0" stroke="#0072B2" stroke-width="6"/></svg>"##;
    assert_eq!(
        check_report(&exe, &page("ok.html", drawn), 1, "self-test"),
        1
    );
    let err = format!("{drawn}<script>console.error('boom')</script>");
    fails_with(&page("console.html", &err), "console");
    let fetch = format!("{drawn}<img src=\"http://127.0.0.1:9/x.png\">");
    fails_with(&page("fetch.html", &fetch), "request");
}
