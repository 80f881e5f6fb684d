//! The viewer page in headless Chromium, driven by chromedriver over its W3C WebDriver HTTP
//! protocol: the page shows the items with their pictures at phone size, a click on a
//! throw button reaches the runtime as a Throw, and a published hit appears in the list.
//!
//! Needs Debian's `chromium` and `chromium-driver` (or `PLIANT_CHROMIUM` /
//! `PLIANT_CHROMEDRIVER` pointing at them). Skips without them, fails under
//! `PLIANT_REQUIRE_ALL=1`.

mod api_support;

use std::net::{SocketAddr, TcpListener};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use api_support::{Rig, request, unlimited};
use pliant_app::api::{ApiCommand, HitEvent};
use pliant_avatar::HumanoidBone;
use serde_json::{Value, json};

/// The W3C WebDriver key of an element reference.
const ELEMENT_KEY: &str = "element-6066-11e4-a52e-4f735466cecf";

fn program(env: &str, default: &str) -> Option<PathBuf> {
    let path = std::env::var_os(env).map_or_else(|| PathBuf::from(default), PathBuf::from);
    path.is_file().then_some(path)
}

/// chromedriver, killed (by its own handle) when dropped, and the browser profile folder.
struct Driver {
    child: Child,
    addr: SocketAddr,
    profile: PathBuf,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

impl Driver {
    fn start(chromedriver: &PathBuf) -> Driver {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let child = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let profile =
            std::env::temp_dir().join(format!("pliant-chromium-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&profile).expect("profile folder");
        let driver = Driver {
            child,
            addr: SocketAddr::from(([127, 0, 0, 1], port)),
            profile,
        };
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if std::net::TcpStream::connect(driver.addr).is_ok()
                && driver.call("GET", "/status", None)["value"]["ready"] == true
            {
                return driver;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        panic!("chromedriver did not become ready in 20 s");
    }

    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let headers = [("Content-Type", "application/json")];
        request(self.addr, method, path, &headers, body.as_bytes()).json()
    }
}

struct Session<'a> {
    driver: &'a Driver,
    id: String,
}

impl Drop for Session<'_> {
    fn drop(&mut self) {
        let _ = self
            .driver
            .call("DELETE", &format!("/session/{}", self.id), None);
    }
}

impl Session<'_> {
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let response = self
            .driver
            .call(method, &format!("/session/{}{path}", self.id), body);
        response["value"].clone()
    }

    fn script(&self, script: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({ "script": script, "args": [] })),
        )
    }

    /// Runs `script` until it returns something truthy (bounded), returning that.
    fn wait_for_script(&self, script: &str, timeout: Duration) -> Value {
        let deadline = Instant::now() + timeout;
        loop {
            let value = self.script(script);
            let truthy = !matches!(&value, Value::Null | Value::Bool(false))
                && value != json!(0)
                && value != json!("");
            if truthy || Instant::now() > deadline {
                return value;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

#[test]
fn viewer_page_throws_from_a_headless_browser() {
    let chromium = program("PLIANT_CHROMIUM", "/usr/bin/chromium");
    let chromedriver = program("PLIANT_CHROMEDRIVER", "/usr/bin/chromedriver");
    let available = chromium.is_some() && chromedriver.is_some();
    if !pliant_testkit::require(
        available,
        "viewer_page_throws_from_a_headless_browser",
        "chromium and chromedriver (apt-get install chromium chromium-driver)",
    ) {
        return;
    }
    let (Some(chromium), Some(chromedriver)) = (chromium, chromedriver) else {
        return;
    };

    let rig = Rig::start(unlimited(), 100);
    let driver = Driver::start(&chromedriver);
    let created = driver.call(
        "POST",
        "/session",
        Some(json!({ "capabilities": { "alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": chromium.display().to_string(),
                "args": [
                    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    "--window-size=390,844",
                    format!("--user-data-dir={}", driver.profile.display()),
                ],
            },
        }}})),
    );
    let id = created["value"]["sessionId"]
        .as_str()
        .unwrap_or_else(|| panic!("no session: {created}"))
        .to_owned();
    let session = Session {
        driver: &driver,
        id,
    };
    session.call(
        "POST",
        "/url",
        Some(json!({ "url": rig.server.viewer_url() })),
    );

    // All four items with their pictures loaded (256 px PNGs shown at phone size).
    let loaded = session.wait_for_script(
        "const imgs = [...document.querySelectorAll('#items img')];
         return imgs.length === 4 && imgs.every(i => i.complete && i.naturalWidth === 256);",
        Duration::from_secs(15),
    );
    assert_eq!(loaded, json!(true), "pictures did not load");
    let width = session.script("return document.documentElement.scrollWidth <= window.innerWidth;");
    assert_eq!(
        width,
        json!(true),
        "the page scrolls sideways at phone width"
    );

    let found = session.call(
        "POST",
        "/element",
        Some(json!({ "using": "css selector", "value": "button[data-item='ball']" })),
    );
    let element = found[ELEMENT_KEY]
        .as_str()
        .unwrap_or_else(|| panic!("no throw button: {found}"))
        .to_owned();
    let clicked = session.call(
        "POST",
        &format!("/element/{element}/click"),
        Some(json!({})),
    );
    assert!(clicked.is_null(), "click failed: {clicked}");

    assert!(
        rig.sim.wait_for(Duration::from_secs(10), |c| {
            c.iter().any(
                |cmd| matches!(cmd, ApiCommand::Throw(o) if o.item.id == "ball" && o.count == 1),
            )
        }),
        "the runtime received no Throw of the ball: {:?}",
        rig.sim.received()
    );
    let status = session.wait_for_script(
        "const s = document.getElementById('status').textContent;
         return s.startsWith('Thrown') ? s : '';",
        Duration::from_secs(5),
    );
    assert_eq!(status, json!("Thrown: Ball"));

    // A hit published by the runtime shows up in the page's list (via /ws).
    let item = rig.catalogue.read().expect("lock").items()[1].clone();
    let hit = HitEvent::new("fox", HumanoidBone::Head, &item, [0.0, -6.0, 0.0]);
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut shown = Value::Null;
    while Instant::now() < deadline {
        rig.sim.hits.publish(hit.clone());
        shown = session.script(
            "const li = document.querySelector('#hits li:not(.none)'); return li ? li.textContent : '';",
        );
        if shown.as_str().is_some_and(|s| !s.is_empty()) {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let shown = shown.as_str().unwrap_or_default().to_owned();
    assert!(
        shown.contains("ball") && shown.contains("fox") && shown.contains("head"),
        "{shown:?}"
    );

    // Keep a phone-sized screenshot for people to look at.
    if let Some(png) = session.call("GET", "/screenshot", None).as_str() {
        use base64::Engine;
        if let Ok(bytes) = base64::engine::general_purpose::STANDARD.decode(png) {
            let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer_page.png");
            let _ = std::fs::write(out, bytes);
        }
    }
}
