//! Hostile clients on every listener: a browser Origin on the T.I.T.S. socket is refused,
//! a half-sent header is closed within 15 s, one address cannot hold more than its share
//! of connections, oversize WebSocket messages close with 1009, invalid messages count
//! against the rate limit, and error bodies quote at most 200 bytes of the request.

mod api_support;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use api_support::{Rig, get, unlimited};
use futures_util::{SinkExt, StreamExt};
use pliant_app::api::{ApiConfig, MAX_CONNECTIONS_PER_IP, RateLimit};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tits_socket_refuses_a_browser_origin() {
    let rig = Rig::start(unlimited(), 100);
    let url = format!("ws://{}/websocket", rig.tits());
    let mut request = url.as_str().into_client_request().expect("request");
    request
        .headers_mut()
        .insert("Origin", "http://evil.example".parse().expect("header"));
    let refused = tokio_tungstenite::connect_async(request).await;
    match refused {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            eprintln!("evil origin: HTTP {}", response.status());
            assert_eq!(response.status(), 403);
        }
        other => panic!("a foreign origin must be refused, got {other:?}"),
    }
    // A bot without an Origin still connects (an allowed origin does too: `api_tits.rs`).
    let (socket, _) = tokio_tungstenite::connect_async(url.as_str())
        .await
        .expect("no Origin connects");
    drop(socket);
}

/// Sends half a request header and waits for the server to close.
fn half_header_closed_after(addr: std::net::SocketAddr) -> Duration {
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream
        .write_all(b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: a")
        .expect("write");
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .expect("timeout");
    let start = Instant::now();
    let mut buffer = [0u8; 512];
    // EOF (or a reset, or a 408 and then EOF) means closed.
    loop {
        match stream.read(&mut buffer) {
            Ok(0) | Err(_) => return start.elapsed(),
            Ok(_) => {}
        }
    }
}

#[test]
fn half_a_header_is_closed_within_15_s_on_both_listeners() {
    let rig = Rig::start(unlimited(), 100);
    let (http, tits) = std::thread::scope(|scope| {
        let http = scope.spawn(|| half_header_closed_after(rig.http()));
        let tits = scope.spawn(|| half_header_closed_after(rig.tits()));
        (
            http.join().expect("http thread"),
            tits.join().expect("tits thread"),
        )
    });
    eprintln!("half header closed after: HTTP {http:?}, T.I.T.S. {tits:?}");
    assert!(http < Duration::from_secs(15), "HTTP {http:?}");
    assert!(tits < Duration::from_secs(15), "T.I.T.S. {tits:?}");
}

#[test]
fn one_address_cannot_hold_every_connection() {
    let rig = Rig::start(unlimited(), 100);
    let mut held = Vec::new();
    for _ in 0..MAX_CONNECTIONS_PER_IP + 20 {
        let mut stream = TcpStream::connect(rig.http()).expect("connect");
        stream.write_all(b"GET").expect("write");
        held.push(stream);
    }
    // The ones beyond the cap are closed at once.
    let mut closed = 0;
    for stream in &mut held {
        stream
            .set_read_timeout(Some(Duration::from_millis(300)))
            .expect("timeout");
        let mut byte = [0u8; 1];
        if matches!(stream.read(&mut byte), Ok(0)) {
            closed += 1;
        }
    }
    eprintln!("{} connections opened, {closed} closed at once", held.len());
    assert!(closed >= 20, "{closed}");
    drop(held);
    // Once they are gone the address is served again.
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(get(rig.http(), "/api/state").status, 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn oversize_websocket_messages_close_with_1009() {
    let config = ApiConfig {
        max_body_bytes: 1024,
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    for url in [
        format!("ws://{}/ws", rig.http()),
        format!("ws://{}/websocket", rig.tits()),
    ] {
        let (mut socket, _) = tokio_tungstenite::connect_async(url.as_str())
            .await
            .expect("connects");
        socket
            .send(Message::Text("x".repeat(4096).into()))
            .await
            .expect("sends");
        let frame = tokio::time::timeout(Duration::from_secs(5), async {
            while let Some(message) = socket.next().await {
                if let Ok(Message::Close(frame)) = message {
                    return frame;
                }
            }
            None
        })
        .await
        .expect("closes in time");
        eprintln!("{url}: close frame {frame:?}");
        assert_eq!(frame.map(|f| f.code), Some(CloseCode::Size), "{url}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_messages_are_charged_and_a_flood_is_closed_with_1008() {
    let config = ApiConfig {
        request_rate: RateLimit {
            per_second: 1.0,
            burst: 5.0,
        },
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{}/ws", rig.http()))
        .await
        .expect("connects");
    let mut statuses = Vec::new();
    let mut close = None;
    for _ in 0..400 {
        if socket
            .send(Message::Text("{not json".into()))
            .await
            .is_err()
        {
            break;
        }
        match socket.next().await {
            Some(Ok(Message::Text(text))) => {
                let reply: serde_json::Value = serde_json::from_str(&text).expect("JSON");
                statuses.push(reply["status"].as_u64().unwrap_or(0));
            }
            Some(Ok(Message::Close(frame))) => {
                close = frame;
                break;
            }
            _ => break,
        }
    }
    let limited = statuses.iter().filter(|&&s| s == 429).count();
    eprintln!(
        "{} replies, {} were 429, close {close:?}",
        statuses.len(),
        limited
    );
    // The upgrade request took one token of the burst of 5.
    assert_eq!(
        &statuses[..4],
        &[400; 4],
        "the rest of the burst answers 400"
    );
    assert!(limited > 100, "garbage is rate limited too");
    assert_eq!(close.map(|f| f.code), Some(CloseCode::Policy));
}

#[test]
fn error_bodies_quote_at_most_200_bytes() {
    let rig = Rig::start(unlimited(), 100);
    let long = "a".repeat(60_000);
    let response = get(rig.http(), &format!("/{long}"));
    assert_eq!(response.status, 404);
    eprintln!("404 body: {} bytes", response.body.len());
    let message = response.json()["error"]
        .as_str()
        .expect("error text")
        .to_string();
    assert!(message.len() <= 200, "{} bytes", message.len());
    assert!(response.body.len() < 300, "{}", response.body.len());
}
