//! Starting and stopping the servers: a tokio runtime of the API's own on a named thread,
//! so neither the UI nor the sim ever runs or waits on it.

use std::net::{SocketAddr, TcpListener as StdListener};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use tokio::sync::watch;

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
    tits_addr: Option<SocketAddr>,
    desk: Arc<Desk>,
    stop: watch::Sender<bool>,
    thread: Option<JoinHandle<()>>,
}

fn bind(config: &ApiConfig, port: u16) -> Result<StdListener, ApiError> {
    let addr = SocketAddr::new(config.bind, port);
    let listener = StdListener::bind(addr).map_err(|source| ApiError::Bind { addr, source })?;
    listener
        .set_nonblocking(true)
        .map_err(|source| ApiError::Bind { addr, source })?;
    Ok(listener)
}

fn local_addr(listener: &StdListener, config: &ApiConfig) -> Result<SocketAddr, ApiError> {
    listener.local_addr().map_err(|source| ApiError::Bind {
        addr: SocketAddr::new(config.bind, 0),
        source,
    })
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
        let http_listener = bind(&config, config.http_port)?;
        let http_addr = local_addr(&http_listener, &config)?;
        let tits_listener = if config.tits_enabled {
            Some(bind(&config, config.tits_port)?)
        } else {
            None
        };
        let tits_addr = tits_listener
            .as_ref()
            .map(|l| local_addr(l, &config))
            .transpose()?;

        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(config.worker_threads.max(1))
            .thread_name("pliant-api-worker")
            .enable_all()
            .build()
            .map_err(ApiError::Runtime)?;
        let (http_listener, tits_listener) = {
            let _context = runtime.enter();
            let http =
                tokio::net::TcpListener::from_std(http_listener).map_err(ApiError::Runtime)?;
            let tits = tits_listener
                .map(tokio::net::TcpListener::from_std)
                .transpose()
                .map_err(ApiError::Runtime)?;
            (http, tits)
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
                    http_listener,
                    tits_listener,
                    stopped,
                ));
                // WebSocket sessions outlive graceful shutdown; this ends them.
                runtime.shutdown_timeout(Duration::from_millis(500));
            })
            .map_err(ApiError::Runtime)?;
        tracing::info!(%http_addr, ?tits_addr, "gift API listening");
        Ok(ApiServer {
            http_addr,
            tits_addr,
            desk,
            stop,
            thread: Some(thread),
        })
    }

    /// Where the HTTP server (REST, `/ws`, viewer page) listens.
    pub fn http_addr(&self) -> SocketAddr {
        self.http_addr
    }

    /// Where the T.I.T.S.-compatible server listens, if enabled.
    pub fn tits_addr(&self) -> Option<SocketAddr> {
        self.tits_addr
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

async fn serve(
    desk: Arc<Desk>,
    mut hits: tokio::sync::broadcast::Receiver<super::link::HitEvent>,
    http_listener: tokio::net::TcpListener,
    tits_listener: Option<tokio::net::TcpListener>,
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
    let http_server = listener::serve(
        http_listener,
        http::router(Arc::clone(&desk)),
        Arc::clone(&limits),
        stopped.clone(),
    );
    let tits_server = async {
        if let Some(listener) = tits_listener {
            listener::serve(
                listener,
                tits::router(Arc::clone(&desk)),
                Arc::clone(&limits),
                stopped.clone(),
            )
            .await;
        }
    };
    let both = async { tokio::join!(http_server, tits_server) };
    let mut stop_signal = stopped.clone();
    tokio::select! {
        ((), ()) = both => {}
        // Graceful shutdown waits for open connections; give them a bounded grace.
        () = async {
            let _ = stop_signal.wait_for(|stop| *stop).await;
            tokio::time::sleep(SHUTDOWN_GRACE).await;
        } => {}
    }
}
