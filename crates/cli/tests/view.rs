//! End-to-end tests of `mosum view`: the server (fixed routes, 127.0.0.1 only, Ctrl-C) and the
//! page in a real headless Chromium (frames advance, no JavaScript errors, figures drawn). The
//! browser tests print that they skipped and pass where no Chromium is installed
//! (`apt-get install chromium`; `MOSUM_CHROMIUM` names another binary).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn mosum(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_mosum"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mosum binary runs");
    assert!(
        out.status.success(),
        "mosum {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A running `mosum view`, killed when dropped.
struct Viewer {
    child: Child,
    url: String,
    port: u16,
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `mosum view ARGS --port 0` in `dir` and reads the address it prints.
fn start_viewer(args: &[&str], dir: &Path) -> Viewer {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mosum"))
        .arg("view")
        .args(args)
        .args(["--port", "0"])
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the mosum binary runs");
    let stdout = child.stdout.take().unwrap();
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = send.send(line);
    });
    let line = match receive.recv_timeout(Duration::from_secs(120)) {
        Ok(line) if !line.is_empty() => line,
        _ => {
            let _ = child.kill();
            let mut stderr = String::new();
            let _ = child.stderr.take().unwrap().read_to_string(&mut stderr);
            panic!("mosum view printed no address; stderr:\n{stderr}");
        }
    };
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    let authority = url.trim_start_matches("http://").trim_end_matches('/');
    let (host, port) = authority.rsplit_once(':').unwrap();
    assert_eq!(host, "127.0.0.1", "the viewer listens on loopback only: {url}");
    let port: u16 = port.parse().unwrap();
    assert_ne!(port, 0);
    Viewer { child, url, port }
}

/// Sends one raw HTTP request to 127.0.0.1:`port`; returns the status code and the body.
fn request(port: u16, path: &str, host: &str) -> (u16, String) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(stream, "GET {path} HTTP/1.0\r\nHost: {host}\r\nConnection: close\r\n\r\n").unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    let status = response
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no status line in {response:?}"));
    let body = response.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_string();
    (status, body)
}

#[test]
fn server_answers_only_its_routes_on_loopback_and_stops_on_ctrl_c() {
    let dir = tempfile::tempdir().unwrap();
    let mut viewer = start_viewer(&["--demo"], dir.path());
    let host = format!("127.0.0.1:{}", viewer.port);
    let (status, page) = request(viewer.port, "/", &host);
    assert_eq!(status, 200);
    assert!(page.contains("<canvas id=\"scene\""), "{page}");
    assert_eq!(request(viewer.port, "/app.js", &host).0, 200);
    let (status, json) = request(viewer.port, "/motions.json", &host);
    assert_eq!(status, 200);
    let data: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(data["clips"].as_array().unwrap().len(), 1);
    assert!(!data["timeline"]["segments"].as_array().unwrap().is_empty());
    // A file beside the server's working folder must never be served.
    std::fs::write(dir.path().join("secret.txt"), "do not serve").unwrap();
    for path in [
        "/secret.txt",
        "/../secret.txt",
        "/%2e%2e/secret.txt",
        "/etc/passwd",
        "/app.js/../secret.txt",
        "/motions.json/x",
        "/favicon.ico",
    ] {
        let (status, body) = request(viewer.port, path, &host);
        assert_eq!(status, 404, "{path}");
        assert!(!body.contains("do not serve"), "{path}");
    }
    // Another site's name (DNS rebinding) is refused.
    assert_eq!(request(viewer.port, "/", &format!("evil.example:{}", viewer.port)).0, 403);
    // Bound to 127.0.0.1 only: another loopback address of this machine is not answered.
    let other = std::net::SocketAddr::from(([127, 0, 0, 2], viewer.port));
    assert!(
        TcpStream::connect_timeout(&other, Duration::from_secs(5)).is_err(),
        "the viewer must not listen on every address"
    );
    // Ctrl-C stops it with the interrupt handler's status.
    let pid = viewer.child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let started = Instant::now();
    let status = loop {
        if let Some(status) = viewer.child.try_wait().unwrap() {
            break status;
        }
        assert!(started.elapsed() < Duration::from_secs(20), "still running after Ctrl-C");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(130), "{status:?}");
}

/// The Chromium binary, if one is installed.
fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("MOSUM_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let candidates = ["/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"];
    candidates.iter().map(PathBuf::from).find(|p| p.is_file())
}

/// Runs headless Chromium on `url` with `extra` flags and a fresh profile; returns stdout.
fn run_chromium(browser: &Path, extra: &[String], url: &str) -> String {
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--window-size=1280,900",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("chromium starts");
    let mut stdout = child.stdout.take().unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stdout.read_to_string(&mut text);
        text
    });
    let err = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish in 120 s: {}", err.join().unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let text = out.join().unwrap();
    assert!(status.success(), "chromium failed ({status}): {}", err.join().unwrap_or_default());
    text
}

/// The value of attribute `name` of the element with id `id` in a dumped DOM.
fn attribute(dom: &str, id: &str, name: &str) -> Option<String> {
    let start = dom.find(&format!("id=\"{id}\""))?;
    let tag_start = dom[..start].rfind('<')?;
    let tag_end = start + dom[start..].find('>')?;
    let tag = &dom[tag_start..tag_end];
    let key = format!("{name}=\"");
    let value = &tag[tag.find(&key)? + key.len()..];
    Some(value[..value.find('"')?].to_string())
}

/// The text of the element with id `id` (no nested elements).
fn text(dom: &str, id: &str) -> String {
    let Some(start) = dom.find(&format!("id=\"{id}\"")) else { return String::new() };
    let open = start + dom[start..].find('>').unwrap() + 1;
    let close = open + dom[open..].find('<').unwrap();
    dom[open..close].to_string()
}

/// What the page reported after playing for `budget_ms` of virtual time.
struct PageState {
    ready: bool,
    frame: i64,
    draws: u64,
    bones: u64,
    motions: u64,
    errors: String,
}

fn page_state(browser: &Path, url: &str, budget_ms: u64) -> PageState {
    let dom = run_chromium(
        browser,
        &["--dump-dom".into(), format!("--virtual-time-budget={budget_ms}")],
        url,
    );
    let number = |name: &str| attribute(&dom, "status", name).and_then(|v| v.parse::<f64>().ok());
    PageState {
        ready: attribute(&dom, "status", "data-ready").as_deref() == Some("1"),
        frame: number("data-frame").unwrap_or(-1.0) as i64,
        draws: number("data-draws").unwrap_or(0.0) as u64,
        bones: number("data-bones").unwrap_or(0.0) as u64,
        motions: number("data-motions").unwrap_or(0.0) as u64,
        errors: format!(
            "{} error(s): {}",
            attribute(&dom, "errors", "data-count").unwrap_or_default(),
            text(&dom, "errors")
        ),
    }
}

/// Plays the page twice for different virtual times and checks that it loaded `motions` clips,
/// drew `bones` bones, advanced frames and logged no errors; keeps a screenshot as `name.png`
/// under the target folder and returns its path.
fn check_in_browser(browser: &Path, url: &str, motions: u64, bones: u64, name: &str) -> PathBuf {
    let early = page_state(browser, url, 1500);
    let late = page_state(browser, url, 4000);
    for state in [&early, &late] {
        assert!(
            state.errors.starts_with("0 error(s): ") && state.errors.ends_with(": "),
            "{}",
            state.errors
        );
        assert!(state.ready, "the page did not start ({})", state.errors);
        assert_eq!(state.motions, motions);
        assert_eq!(state.bones, bones, "every bone of every figure is drawn");
        assert!(state.draws > 1, "only {} draws", state.draws);
    }
    assert!(early.frame > 0, "frame {} after 1.5 s", early.frame);
    assert!(late.frame > early.frame, "frames do not advance: {} then {}", early.frame, late.frame);
    let folder = Path::new(env!("CARGO_TARGET_TMPDIR")).join("view");
    std::fs::create_dir_all(&folder).unwrap();
    let shot = folder.join(format!("{name}.png"));
    let _ = std::fs::remove_file(&shot);
    run_chromium(
        browser,
        &[format!("--screenshot={}", shot.display()), "--virtual-time-budget=3000".into()],
        &format!("{url}?paused=1&t=6"),
    );
    let bytes = std::fs::read(&shot).expect("chromium wrote the screenshot");
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000, "{}", shot.display());
    eprintln!("screenshot: {}", shot.display());
    shot
}

/// Bones a figure of the clip at `path` has: one per non-root joint and one per End Site.
fn bones_of(path: &Path) -> u64 {
    let bytes = std::fs::read(path).unwrap();
    let file = mosum_bvh::parse(&bytes, &mosum_bvh::ReadOptions::default()).unwrap().file;
    let motion = file.to_motion().unwrap();
    let skeleton = motion.skeleton();
    let tips = skeleton.joints().iter().filter(|j| j.end_site.is_some()).count();
    (skeleton.num_joints() - 1 + tips) as u64
}

#[test]
fn browser_plays_the_demo_beside_its_summary() {
    let Some(browser) = chromium() else {
        eprintln!("browser_plays_the_demo_beside_its_summary: skipped, no Chromium installed");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    mosum(&["demo", "-o", "demo.bvh"], dir.path());
    mosum(
        &["fit", "demo.bvh", "--scale", "0.5", "-o", "half.bvh", "--report", "r.json"],
        dir.path(),
    );
    let viewer = start_viewer(&["demo.bvh", "half.bvh", "--report", "r.json"], dir.path());
    let bones = bones_of(&dir.path().join("demo.bvh"));
    let data: serde_json::Value = serde_json::from_str(
        &request(viewer.port, "/motions.json", &format!("127.0.0.1:{}", viewer.port)).1,
    )
    .unwrap();
    let times = data["clips"][1]["source_times"].as_array().expect("the report's source frames");
    assert_eq!(times.len() as u64, data["clips"][1]["num_frames"].as_u64().unwrap());
    check_in_browser(&browser, &viewer.url, 2, 2 * bones, "demo-summary");
}

/// One joint of the generated clip.
struct JointSpec {
    name: &'static str,
    parent: Option<usize>,
    offset: [f64; 3],
    end_site: Option<[f64; 3]>,
}

const fn joint(
    name: &'static str,
    parent: Option<usize>,
    offset: [f64; 3],
    end_site: Option<[f64; 3]>,
) -> JointSpec {
    JointSpec { name, parent, offset, end_site }
}

/// A small humanoid: 15 joints, 5 End Sites, Y up, centimetres.
const RIG: [JointSpec; 15] = [
    joint("Hips", None, [0.0, 95.0, 0.0], None),
    joint("Spine", Some(0), [0.0, 10.0, 0.0], None),
    joint("Neck", Some(1), [0.0, 45.0, 0.0], None),
    joint("Head", Some(2), [0.0, 10.0, 0.0], Some([0.0, 18.0, 0.0])),
    joint("LeftArm", Some(1), [18.0, 40.0, 0.0], None),
    joint("LeftForeArm", Some(4), [27.0, 0.0, 0.0], None),
    joint("LeftHand", Some(5), [25.0, 0.0, 0.0], Some([8.0, 0.0, 0.0])),
    joint("RightArm", Some(1), [-18.0, 40.0, 0.0], None),
    joint("RightForeArm", Some(7), [-27.0, 0.0, 0.0], None),
    joint("RightHand", Some(8), [-25.0, 0.0, 0.0], Some([-8.0, 0.0, 0.0])),
    joint("LeftUpLeg", Some(0), [9.0, -5.0, 0.0], None),
    joint("LeftLeg", Some(10), [0.0, -42.0, 0.0], None),
    joint("LeftFoot", Some(11), [0.0, -42.0, 0.0], Some([0.0, -6.0, 12.0])),
    joint("RightUpLeg", Some(0), [-9.0, -5.0, 0.0], None),
    joint("RightLeg", Some(13), [0.0, -42.0, 0.0], Some([0.0, -42.0, 0.0])),
];

/// Appends joint `j` of [`RIG`] and its children as BVH hierarchy text.
fn write_joint(text: &mut String, j: usize, depth: usize) {
    let pad = "  ".repeat(depth);
    let spec = &RIG[j];
    let kind = if spec.parent.is_none() { "ROOT" } else { "JOINT" };
    let [x, y, z] = spec.offset;
    text.push_str(&format!("{pad}{kind} mixamorig:{}\n{pad}{{\n", spec.name));
    text.push_str(&format!("{pad}  OFFSET {x} {y} {z}\n"));
    text.push_str(&format!(
        "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    ));
    if let Some([x, y, z]) = spec.end_site {
        text.push_str(&format!(
            "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {x} {y} {z}\n{pad}  }}\n"
        ));
    }
    for child in (0..RIG.len()).filter(|&c| RIG[c].parent == Some(j)) {
        write_joint(text, child, depth + 1);
    }
    text.push_str(&format!("{pad}}}\n"));
}

/// Writes a small Mixamo-style clip: `mixamorig:` names and six channels on every joint.
fn write_mixamo_clip(path: &Path) {
    let mut text = String::from("HIERARCHY\n");
    write_joint(&mut text, 0, 0);
    let frames = 150;
    text.push_str(&format!("MOTION\nFrames: {frames}\nFrame Time: 0.0333333\n"));
    for f in 0..frames {
        let t = f as f64 / 30.0;
        let swing = 30.0 * (t * 3.0).sin();
        let mut values = Vec::new();
        for (j, spec) in RIG.iter().enumerate() {
            let position = if spec.parent.is_none() {
                [20.0 * t, spec.offset[1] + 2.0 * (t * 6.0).sin(), 0.0]
            } else {
                spec.offset
            };
            let angle = match j {
                10 | 5 => swing,
                13 | 8 => -swing,
                11 | 14 => 20.0 + 20.0 * (t * 3.0).cos(),
                _ => 3.0 * (t + j as f64).sin(),
            };
            values.extend([position[0], position[1], position[2], 0.0, angle, 5.0 * t.sin()]);
        }
        let line: Vec<String> = values.iter().map(|v| format!("{v:.4}")).collect();
        text.push_str(&line.join(" "));
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn browser_draws_a_mixamo_rig_with_six_channel_joints() {
    let Some(browser) = chromium() else {
        eprintln!(
            "browser_draws_a_mixamo_rig_with_six_channel_joints: skipped, no Chromium installed"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let clip = dir.path().join("mixamo.bvh");
    write_mixamo_clip(&clip);
    mosum(
        &["fit", "mixamo.bvh", "--frames", "200", "--method", "resample", "-o", "long.bvh"],
        dir.path(),
    );
    let viewer = start_viewer(&["mixamo.bvh", "long.bvh"], dir.path());
    let host = format!("127.0.0.1:{}", viewer.port);
    let data: serde_json::Value =
        serde_json::from_str(&request(viewer.port, "/motions.json", &host).1).unwrap();
    let names = data["clips"][0]["point_names"].as_array().unwrap();
    assert!(names.iter().any(|n| n == "mixamorig:Hips"), "{names:?}");
    let bones = bones_of(&clip);
    assert_eq!(bones, 15 - 1 + 5);
    check_in_browser(&browser, &viewer.url, 2, 2 * bones, "mixamo");
}
