//! Hostile inputs rebuilt from the shared sample models (read in place from `../shared`,
//! written only to a temporary folder): the CLI must exit 0 or 2 within 10 s under
//! `ulimit -v 4194304` (4 GiB), never 101, a signal or a hang; the URI, device, FIFO and
//! image-bomb cases exit 2 with a one-line reason.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use pliant_testkit::shared_file;
use serde_json::{Value, json};

const LIMIT: Duration = Duration::from_secs(10);

/// Splits a GLB into its JSON and BIN chunk.
fn split_glb(bytes: &[u8]) -> (Value, Vec<u8>) {
    let u32_at = |i: usize| {
        u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]) as usize
    };
    let json_len = u32_at(12);
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).expect("GLB JSON");
    let bin_at = 20 + json_len;
    let bin = if bin_at + 8 <= bytes.len() {
        let len = u32_at(bin_at);
        bytes[bin_at + 8..bin_at + 8 + len].to_vec()
    } else {
        Vec::new()
    };
    (json, bin)
}

fn pack_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    pliant_testkit::glb_from_parts(json, bin)
}

/// A fresh temporary folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pliant-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

struct Outcome {
    code: Option<i32>,
    stderr: String,
    took: Duration,
}

/// Runs `pliant ARGS` under a 4 GiB address-space limit, killed after [`LIMIT`].
fn pliant(args: &[&str], env: &[(&str, &Path)]) -> Outcome {
    let mut command = Command::new("sh");
    command
        .arg("-c")
        .arg("ulimit -v 4194304; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_pliant"))
        .args(args)
        .env("PLIANT_SETTINGS", "/nonexistent/pliant-settings.toml")
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    for (key, value) in env {
        command.env(key, value);
    }
    let start = Instant::now();
    let mut child = command.spawn().expect("runs pliant");
    let mut stderr = child.stderr.take().expect("stderr");
    let reader = std::thread::Builder::new()
        .name("stderr-reader".into())
        .spawn(move || {
            let mut text = String::new();
            let _ = stderr.read_to_string(&mut text);
            text
        })
        .expect("reader thread");
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break Some(status);
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Outcome {
        code: status.and_then(|s| s.code()),
        stderr: reader.join().unwrap_or_default(),
        took: start.elapsed(),
    }
}

/// `inspect FILE` must exit 2 within the limit with one line naming `reason`.
fn refused(file: &Path, reason: &str) {
    let out = pliant(&["inspect", &file.to_string_lossy()], &[]);
    let label = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    eprintln!(
        "{label}: exit {:?} in {:?}: {}",
        out.code,
        out.took,
        out.stderr.trim()
    );
    assert_eq!(out.code, Some(2), "{label}: {}", out.stderr);
    assert!(out.took < LIMIT, "{label}");
    assert_eq!(
        out.stderr.trim().lines().count(),
        1,
        "{label}: {}",
        out.stderr
    );
    assert!(
        out.stderr.contains(reason),
        "{label}: want {reason:?}: {}",
        out.stderr
    );
}

fn robot() -> Option<(Value, Vec<u8>)> {
    let path = shared_file("hostile_files", "models/debug_robot_vrm1.vrm")?;
    Some(split_glb(&std::fs::read(path).expect("sample reads")))
}

fn scale_translations(json: &mut Value, nodes: &[usize], by: f64) {
    for &n in nodes {
        if let Some(t) = json["nodes"][n]["translation"].as_array_mut() {
            for c in t {
                *c = json!(c.as_f64().unwrap_or(0.0) * by);
            }
        } else {
            json["nodes"][n]["translation"] = json!([0.0, -by, 0.0]);
        }
    }
}

fn bone_node(json: &Value, bone: &str) -> usize {
    json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"][bone]["node"]
        .as_u64()
        .expect("bone mapped") as usize
}

#[test]
fn absurd_skeletons_are_refused_and_serve_does_not_crash() {
    let Some((json, bin)) = robot() else { return };
    let dir = scratch("skeletons");
    let mut legs = json.clone();
    let leg_nodes: Vec<usize> = ["leftLowerLeg", "leftFoot", "rightLowerLeg", "rightFoot"]
        .iter()
        .map(|b| bone_node(&legs, b))
        .collect();
    scale_translations(&mut legs, &leg_nodes, 1e20);
    let legs_path = dir.join("legs_1e20.vrm");
    std::fs::write(&legs_path, pack_glb(&legs, &bin)).expect("write");
    refused(&legs_path, "not a plausible avatar");

    let count = json["nodes"].as_array().map_or(0, Vec::len);
    for (name, value) in [("all_1e20.vrm", 1e20), ("all_1e30.vrm", 1e30)] {
        let mut all = json.clone();
        for n in 0..count {
            all["nodes"][n]["translation"] = json!([value, value, value]);
        }
        let path = dir.join(name);
        std::fs::write(&path, pack_glb(&all, &bin)).expect("write");
        refused(&path, "");
    }

    for args in [
        vec![
            "serve",
            "--headless",
            "--http-port",
            "0",
            "--tits-port",
            "0",
            "--avatar",
        ],
        vec!["render", "--out", "/dev/null", "--avatar"],
    ] {
        let mut args = args;
        let file = legs_path.to_string_lossy().into_owned();
        args.push(&file);
        let out = pliant(&args, &[]);
        eprintln!(
            "{}: exit {:?} in {:?}: {}",
            args[0],
            out.code,
            out.took,
            out.stderr.trim()
        );
        assert_eq!(out.code, Some(2), "{}", out.stderr);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_vrm_reads_only_its_own_bytes() {
    let Some((json, bin)) = robot() else { return };
    let dir = scratch("uris");
    for (name, uri) in [
        ("image_passwd.vrm", "/etc/passwd"),
        ("image_dotdot.vrm", "../../../../../etc/passwd"),
        ("image_zero.vrm", "/dev/zero"),
    ] {
        let mut doc = json.clone();
        doc["images"]
            .as_array_mut()
            .expect("images")
            .push(json!({ "uri": uri }));
        let path = dir.join(name);
        std::fs::write(&path, pack_glb(&doc, &bin)).expect("write");
        refused(&path, "outside file");
    }
    for (name, uri) in [
        ("buffer_urandom.vrm", "/dev/urandom"),
        ("buffer_passwd.vrm", "/etc/passwd"),
    ] {
        let mut doc = json.clone();
        doc["buffers"]
            .as_array_mut()
            .expect("buffers")
            .push(json!({ "uri": uri, "byteLength": 16 }));
        let path = dir.join(name);
        std::fs::write(&path, pack_glb(&doc, &bin)).expect("write");
        refused(&path, "outside file");
    }
    // The avatar path itself: a device and a FIFO are refused before reading.
    refused(Path::new("/dev/zero"), "not a regular file");
    let fifo = dir.join("fifo.vrm");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    if made {
        refused(&fifo, "not a regular file");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_gltf_reads_only_regular_files_beside_it() {
    let Some((json, bin)) = robot() else { return };
    let dir = scratch("gltf");
    std::fs::write(dir.join("robot.bin"), &bin).expect("write bin");
    let mut doc = json.clone();
    doc["buffers"][0] = json!({ "uri": "robot.bin", "byteLength": bin.len() });
    let write = |name: &str, doc: &Value| {
        let path = dir.join(name);
        std::fs::write(&path, serde_json::to_vec(doc).expect("JSON")).expect("write");
        path
    };
    let fine = write("fine.gltf", &doc);
    let out = pliant(&["inspect", &fine.to_string_lossy()], &[]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);

    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", dir.join("zero.png")).expect("symlink");
        std::os::unix::fs::symlink("/etc/passwd", dir.join("passwd.bin")).expect("symlink");
    }
    let _ = Command::new("mkfifo").arg(dir.join("fifo.png")).status();
    for (name, image_uri, reason) in [
        ("abs.gltf", "/etc/passwd", "plain relative path"),
        (
            "dotdot.gltf",
            "../../../../etc/passwd",
            "leaves the file's folder",
        ),
        ("dev.gltf", "/dev/zero", "plain relative path"),
        ("link.gltf", "zero.png", "leads out"),
        ("fifo.gltf", "fifo.png", "not a regular file"),
    ] {
        let mut bad = doc.clone();
        bad["images"]
            .as_array_mut()
            .expect("images")
            .push(json!({ "uri": image_uri }));
        refused(&write(name, &bad), reason);
    }
    let mut bad = doc.clone();
    bad["buffers"][0]["uri"] = json!("passwd.bin");
    refused(&write("buffer_link.gltf", &bad), "leads out");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A real PNG of `side`² grey pixels (it compresses to almost nothing).
fn big_png(side: u32) -> Vec<u8> {
    use image::ImageEncoder as _;
    let pixels = vec![128u8; (side * side) as usize];
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut png,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::NoFilter,
    )
    .write_image(&pixels, side, side, image::ExtendedColorType::L8)
    .expect("encodes");
    png
}

/// The sample with twelve `images[]` entries all pointing at one `png`.
fn twelve_of(json: &Value, bin: &[u8], png: &[u8]) -> Vec<u8> {
    let mut doc = json.clone();
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let offset = bin.len();
    bin.extend(png);
    let views = doc["bufferViews"].as_array_mut().expect("views");
    views.push(json!({ "buffer": 0, "byteOffset": offset, "byteLength": png.len() }));
    let view = views.len() - 1;
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    let images = doc["images"].as_array_mut().expect("images");
    for _ in 0..12 {
        images.push(json!({ "bufferView": view, "mimeType": "image/png" }));
    }
    pack_glb(&doc, &bin)
}

#[test]
fn image_bombs_are_refused() {
    let Some((json, bin)) = robot() else { return };
    let dir = scratch("bombs");
    let huge = big_png(11_000);
    eprintln!("11000² PNG: {} KB", huge.len() / 1024);
    let path = dir.join("bomb_11000.vrm");
    std::fs::write(&path, twelve_of(&json, &bin, &huge)).expect("write");
    refused(&path, "pixels");
    // Each image within the per-image limit, twelve copies beyond the budget.
    let path = dir.join("bomb_budget.vrm");
    std::fs::write(&path, twelve_of(&json, &bin, &big_png(6_000))).expect("write");
    refused(&path, "budget");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A free loopback TCP port.
fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    listener.local_addr().expect("addr").port()
}

fn http(port: u16, request: &str) -> Option<String> {
    use std::io::Write as _;
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
    stream.set_read_timeout(Some(Duration::from_secs(5))).ok()?;
    stream.write_all(request.as_bytes()).ok()?;
    let mut text = String::new();
    let _ = stream.read_to_string(&mut text);
    Some(text)
}

fn rss_mb(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

#[test]
fn a_huge_max_count_in_settings_is_clamped_and_a_huge_throw_stays_small() {
    let dir = scratch("settings");
    let settings = dir.join("settings.toml");
    std::fs::write(
        &settings,
        "[api]\nmax_count = 4294967295\n\n[gifts]\nobject_cap = 4294967295\n",
    )
    .expect("write");
    let (http_port, tits_port) = (free_port(), free_port());
    let mut child = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4194304; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_pliant"))
        .args(["serve", "--headless", "--http-port", &http_port.to_string()])
        .args(["--tits-port", &tits_port.to_string()])
        .env("PLIANT_SETTINGS", &settings)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("serve starts");
    let start = Instant::now();
    let state = "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
    while http(http_port, state).is_none() && start.elapsed() < LIMIT {
        std::thread::sleep(Duration::from_millis(100));
    }
    let body = r#"{"item": "box", "count": 4294967295, "interval_s": 0}"#;
    let throw = format!(
        "POST /api/throw HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    let answer = http(http_port, &throw).unwrap_or_default();
    std::thread::sleep(Duration::from_secs(3));
    let alive = child.try_wait().expect("wait").is_none();
    let after = http(http_port, state).unwrap_or_default();
    let rss = rss_mb(child.id());
    let _ = child.kill();
    let _ = child.wait();
    let first_line = |t: &str| t.lines().next().unwrap_or_default().to_string();
    let accepted = answer.lines().last().unwrap_or_default().to_string();
    eprintln!(
        "throw: {} {accepted}; after 3 s: alive {alive}, {}, RSS {rss:.0} MB",
        first_line(&answer),
        first_line(&after)
    );
    assert!(answer.starts_with("HTTP/1.1 202"), "{answer}");
    assert!(accepted.contains("\"accepted\":"), "{accepted}");
    let accepted_n: u64 = accepted
        .split("\"accepted\":")
        .nth(1)
        .and_then(|r| r.split([',', '}']).next()?.trim().parse().ok())
        .unwrap_or(u64::MAX);
    assert!(accepted_n <= 1000, "clamped: {accepted}");
    assert!(alive && after.starts_with("HTTP/1.1 200"), "{after}");
    assert!(rss > 0.0 && rss < 500.0, "RSS {rss} MB");
    let _ = std::fs::remove_dir_all(&dir);
}
