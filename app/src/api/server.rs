//! Starting and stopping the servers: a tokio runtime of the API's own on a named thread,
//! so neither the UI nor the sim ever runs or waits on it.

use std::net::SocketAddr;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use tokio::sync::watch;

use super::bind::{Bound, bind_all};
use super::config::ApiConfig;
use super::desk::{Caller, Desk, ThrowOutcome, ThrowRequest};
use super::error::{ApiError, RequestError};
use super::guard::generate_token;
use super::link::ApiHandles;
use super::listener::{self, ConnectionLimits};
use super::{http, tits};

/// How long shutdown waits for open requests before dropping them.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(2);

/// The running gift API. Dropping it shuts it down (as [`ApiServer::shutdown`] does).
#[derive(Debug)]
pub struct ApiServer {
    http_addr: SocketAddr,
    http_addrs: Vec<SocketAddr>,
    tits_addrs: Vec<SocketAddr>,
    desk: Arc<Desk>,
    stop: watch::Sender<bool>,
    thread: Option<JoinHandle<()>>,
}

/// The token in force: the configured one, or a generated one when a token is required.
fn resolve_token(config: &ApiConfig) -> Result<Option<String>, ApiError> {
    match (&config.token, config.token_required()) {
        (Some(token), _) => {
            if token.len() < 8 {
                return Err(ApiError::BadToken("shorter than 8 characters"));
            }
            if !token
                .chars()
                .all(|c| c.is_ascii_graphic() && c != '&' && c != '=')
            {
                return Err(ApiError::BadToken(
                    "use printable ASCII without spaces, '&' or '='",
                ));
            }
            Ok(Some(token.clone()))
        }
        (None, true) => generate_token().map(Some).map_err(ApiError::Token),
        (None, false) => Ok(None),
    }
}

impl ApiServer {
    /// Binds the HTTP server (and the T.I.T.S. server unless disabled) and starts serving
    /// on a background thread named `pliant-api`. Returns once both ports are bound, so
    /// [`ApiServer::http_addr`] is final (useful with port 0).
    pub fn start(config: ApiConfig, handles: ApiHandles) -> Result<ApiServer, ApiError> {
        let token = resolve_token(&config)?;
        let http_bound = bind_all("HTTP API", config.bind, config.http_port)?;
        let tits_bound = if config.tits_enabled {
            bind_all("T.I.T.S. socket", config.tits_bind(), config.tits_port)?
        } else {
            Vec::new()
        };
        let http_addrs: Vec<SocketAddr> = http_bound.iter().map(|b| b.addr).collect();
        let http_addr = http_addrs
            .first()
            .copied()
            .unwrap_or_else(|| SocketAddr::new(config.bind, config.http_port));
        let tits_addrs: Vec<SocketAddr> = tits_bound.iter().map(|b| b.addr).collect();
        if config.tits_enabled && config.tits_lan {
            tracing::warn!(
                ?tits_addrs,
                "the T.I.T.S. socket is open to the LAN without a token: anyone on this network can throw (rate limits still apply)"
            );
        }

        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(config.worker_threads.max(1))
            .thread_name("pliant-api-worker")
            .enable_all()
            .build()
            .map_err(ApiError::Runtime)?;
        let (http_listeners, tits_listeners) = {
            let _context = runtime.enter();
            (to_tokio(http_bound)?, to_tokio(tits_bound)?)
        };

        // Subscribe now, so hits published right after start are remembered.
        let hits = handles.subscribe_hits();
        let desk = Arc::new(Desk::new(config, handles, token, runtime.handle().clone()));
        let (stop, stopped) = watch::channel(false);
        let serving_desk = Arc::clone(&desk);
        let thread = std::thread::Builder::new()
            .name("pliant-api".into())
            .spawn(move || {
                runtime.block_on(serve(
                    serving_desk,
                    hits,
                    http_listeners,
                    tits_listeners,
                    stopped,
                ));
                // WebSocket sessions outlive graceful shutdown; this ends them.
                runtime.shutdown_timeout(Duration::from_millis(500));
            })
            .map_err(ApiError::Runtime)?;
        tracing::info!(?http_addrs, ?tits_addrs, "gift API listening");
        Ok(ApiServer {
            http_addr,
            http_addrs,
            tits_addrs,
            desk,
            stop,
            thread: Some(thread),
        })
    }

    /// Where the HTTP server (REST, `/ws`, viewer page) listens: the configured address
    /// (on loopback, the IPv4 one).
    pub fn http_addr(&self) -> SocketAddr {
        self.http_addr
    }

    /// Every address the HTTP server listens on (on loopback also `[::1]`, where the
    /// machine has IPv6).
    pub fn http_addrs(&self) -> &[SocketAddr] {
        &self.http_addrs
    }

    /// Where the T.I.T.S.-compatible server listens, if enabled (its first address).
    pub fn tits_addr(&self) -> Option<SocketAddr> {
        self.tits_addrs.first().copied()
    }

    /// Every address the T.I.T.S.-compatible server listens on (empty when disabled).
    pub fn tits_addrs(&self) -> &[SocketAddr] {
        &self.tits_addrs
    }

    /// Whether the T.I.T.S. socket is open to the LAN without a token (show a warning).
    pub fn tits_lan(&self) -> bool {
        self.desk.config.tits_enabled && self.desk.config.tits_lan
    }

    /// The token clients must send, if one is in force (show it in the UI).
    pub fn token(&self) -> Option<&str> {
        self.desk.token.as_deref()
    }

    /// The viewer page's URL, with the token when one is needed.
    pub fn viewer_url(&self) -> String {
        match self.token() {
            Some(token) => format!("http://{}/?token={token}", self.http_addr),
            None => format!("http://{}/", self.http_addr),
        }
    }

    /// Throws on the app's own behalf (a "Drop gift" button): the same clamping, cooldowns
    /// and object cap as viewers get, without the per-client rate limit.
    pub fn throw(&self, request: &ThrowRequest) -> Result<ThrowOutcome, RequestError> {
        self.desk.throw(Caller::App, request)
    }

    /// Fires a trigger on the app's own behalf; returns how many gifts it will throw.
    pub fn activate_trigger(&self, trigger: &str) -> Result<u32, RequestError> {
        self.desk
            .activate_trigger(Caller::App, trigger)
            .map(|(_, accepted)| accepted)
    }

    /// Asks the runtime to remove every gift object.
    pub fn clear(&self) -> Result<(), RequestError> {
        self.desk.clear(Caller::App)
    }

    /// Stops both servers and waits for the API thread to end.
    pub fn shutdown(mut self) {
        self.stop_and_join();
    }

    fn stop_and_join(&mut self) {
        let _ = self.stop.send(true);
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            tracing::error!("the gift API thread panicked");
        }
    }
}

impl Drop for ApiServer {
    fn drop(&mut self) {
        self.stop_and_join();
    }
}

/// Hands bound sockets to tokio (inside the API runtime's context).
fn to_tokio(bound: Vec<Bound>) -> Result<Vec<tokio::net::TcpListener>, ApiError> {
    bound
        .into_iter()
        .map(|b| tokio::net::TcpListener::from_std(b.listener).map_err(ApiError::Runtime))
        .collect()
}

async fn serve(
    desk: Arc<Desk>,
    mut hits: tokio::sync::broadcast::Receiver<super::link::HitEvent>,
    http_listeners: Vec<tokio::net::TcpListener>,
    tits_listeners: Vec<tokio::net::TcpListener>,
    stopped: watch::Receiver<bool>,
) {
    let hits_desk = Arc::clone(&desk);
    tokio::spawn(async move {
        use tokio::sync::broadcast::error::RecvError;
        loop {
            match hits.recv().await {
                Ok(hit) => hits_desk.record_hit(hit),
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => break,
            }
        }
    });

    let limits = Arc::new(ConnectionLimits::default());
    let http_router = http::router(Arc::clone(&desk));
    let tits_router = tits::router(Arc::clone(&desk));
    let servers = http_listeners
        .into_iter()
        .map(|l| (l, http_router.clone()))
        .chain(tits_listeners.into_iter().map(|l| (l, tits_router.clone())))
        .map(|(listener, router)| {
            listener::serve(listener, router, Arc::clone(&limits), stopped.clone())
        });
    let all = futures_util::future::join_all(servers);
    let mut stop_signal = stopped.clone();
    tokio::select! {
        _ = all => {}
        // Graceful shutdown waits for open connections; give them a bounded grace.
        () = async {
            let _ = stop_signal.wait_for(|stop| *stop).await;
            tokio::time::sleep(SHUTDOWN_GRACE).await;
        } => {}
    }
}
