//! WebSocket helpers shared by the `/ws` and T.I.T.S. tests (a real tokio-tungstenite
//! client). Every wait is bounded by [`WAIT`].

use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use pliant_app::api::HitEvent;
use serde_json::Value;
use tokio_tungstenite::tungstenite::Message;

use super::Rig;

/// A client socket.
pub type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// The longest any reply is waited for.
pub const WAIT: Duration = Duration::from_secs(5);

/// Connects to `url` (`ws://…`), panicking when the server refuses.
pub async fn connect(url: &str) -> Socket {
    tokio_tungstenite::connect_async(url)
        .await
        .expect("connects")
        .0
}

/// The next text message as JSON, or `None` after [`WAIT`].
pub async fn next_json(socket: &mut Socket) -> Option<Value> {
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        let message = tokio::time::timeout_at(deadline, socket.next())
            .await
            .ok()??
            .ok()?;
        if let Message::Text(text) = message {
            return serde_json::from_str(text.as_str()).ok();
        }
    }
}

/// Sends `message` as a text frame.
pub async fn send_json(socket: &mut Socket, message: &Value) {
    socket
        .send(Message::Text(message.to_string().into()))
        .await
        .expect("sent");
}

/// Publishes `hit` through the rig's fake sim until the first text message arrives on
/// `socket` (the server subscribes as the socket opens, so early hits may go unseen), at
/// most 50 times 100 ms apart; that message as JSON.
pub async fn first_hit_message(rig: &Rig, socket: &mut Socket, hit: &HitEvent) -> Option<Value> {
    for _ in 0..50 {
        rig.sim.hits.publish(hit.clone());
        if let Ok(Some(Ok(Message::Text(text)))) =
            tokio::time::timeout(Duration::from_millis(100), socket.next()).await
        {
            return serde_json::from_str(text.as_str()).ok();
        }
    }
    None
}
