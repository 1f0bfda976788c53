//! `shadelab serve`: the interactive explorer. A small HTTP/1.1 server on
//! `std::net` (GET only, one request per connection) hands the embedded
//! page out and renders on request with one [`Renderer`] shared by every
//! client.
//!
//! Threads: one accepts connections and passes them to a fixed pool of
//! workers through a bounded queue (a full queue gets 503 at once); the
//! workers parse and validate requests; one render thread owns the
//! renderer and takes jobs from a short list in which a newer frame of the
//! same page replaces the older one still waiting (the older request gets
//! 409), so a drag never builds a backlog. Of the user's files only the
//! scene given at start-up is read (besides the pipeline cache and Mesa's
//! shader cache, as every render does); requests for another host or from
//! another site are refused ([`Gate`]).

mod cache;
mod http;
mod jobs;
pub mod light;
pub mod view;
mod wire;

use std::collections::VecDeque;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::Ordering;
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Condvar, Mutex};
use std::thread;
use std::time::Duration;

use crate::gpu::{Context, ContextOptions, Renderer};
use crate::scene::Scene;
use http::{handle, respond, Load};
use jobs::{render_loop, Shared};
use view::View;

pub use http::{
    parse_head, Gate, Refusal, Request, ANSWER_DEADLINE, ANSWER_STALL_BUSY, HEAD_DEADLINE,
    HEAD_DEADLINE_BUSY, MAX_HEAD,
};

/// Most triangles a scene given to `serve` may have (each panel draws them
/// all, twice with an overlay).
pub const MAX_SCENE_TRIANGLES: usize = 1_000_000;

/// How the server runs.
pub struct ServeOptions {
    /// Where to listen.
    pub address: SocketAddr,
    /// Worker threads parsing requests (and waiting for renders).
    pub workers: usize,
    /// Connections waiting for a worker before new ones get 503.
    pub queue: usize,
    /// The scene every view starts from.
    pub scene: Scene,
    /// Its file, as given on the command line (for the compare command).
    pub scene_file: Option<String>,
    /// The Vulkan context's options.
    pub context: ContextOptions,
}

/// What can stop the server from starting.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The address cannot be listened on.
    #[error("cannot listen on {address}: {source}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// The cause.
        source: std::io::Error,
    },
    /// The scene is too big to explore interactively.
    #[error("the scene has {0} triangles; serve accepts at most {MAX_SCENE_TRIANGLES}")]
    TooManyTriangles(usize),
    /// The renderer could not start.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    /// A thread could not be started.
    #[error("cannot start a thread: {0}")]
    Thread(std::io::Error),
}

/// A started server: listening, its renderer ready.
pub struct Server {
    listener: TcpListener,
    /// The address listened on (the port chosen for port 0).
    address: SocketAddr,
    shared: Arc<Shared>,
    workers: usize,
    queue: usize,
    /// The device's name.
    pub device: String,
}

impl Server {
    /// Binds, starts the render thread and waits until its renderer exists.
    pub fn start(options: ServeOptions) -> Result<Server, ServeError> {
        let triangles: usize = options
            .scene
            .objects
            .iter()
            .map(|o| o.mesh.triangle_count())
            .sum();
        if triangles > MAX_SCENE_TRIANGLES {
            return Err(ServeError::TooManyTriangles(triangles));
        }
        let listener = TcpListener::bind(options.address).map_err(|source| ServeError::Bind {
            address: options.address,
            source,
        })?;
        let address = listener.local_addr().map_err(|source| ServeError::Bind {
            address: options.address,
            source,
        })?;
        let initial = View::initial(options.scene_file.is_some());
        let shared = Arc::new(Shared {
            jobs: Mutex::new(VecDeque::new()),
            ready: Condvar::new(),
            index_html: http::page_for(&initial),
            initial,
        });
        let (started, ready) = mpsc::channel();
        let context = options.context.clone();
        let base = options.scene;
        let scene_file = options.scene_file;
        let render_shared = shared.clone();
        thread::Builder::new()
            .name("render".into())
            .spawn(move || {
                let renderer = Context::new(&context).and_then(Renderer::new);
                match renderer {
                    Ok(renderer) => {
                        let _ = started.send(Ok(renderer.context().device_name().to_string()));
                        render_loop(renderer, &render_shared, &base, scene_file.as_deref());
                    }
                    Err(e) => {
                        let _ = started.send(Err(e));
                    }
                }
            })
            .map_err(ServeError::Thread)?;
        let device = ready.recv().map_err(|_| {
            ServeError::Thread(std::io::Error::other("the render thread stopped"))
        })??;
        Ok(Server {
            listener,
            address,
            shared,
            workers: options.workers.max(1),
            queue: options.queue.max(1),
            device,
        })
    }

    /// The address listened on (with the port the system chose for port 0).
    pub fn local_address(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// Serves until the process ends.
    pub fn run(self) -> Result<(), ServeError> {
        let (send, receive) = mpsc::sync_channel::<TcpStream>(self.queue);
        let receive = Arc::new(Mutex::new(receive));
        let gate = Gate {
            address: self.address,
        };
        let load = Arc::new(Load {
            workers: self.workers,
            ..Load::default()
        });
        for i in 0..self.workers {
            let receive = receive.clone();
            let shared = self.shared.clone();
            let load = load.clone();
            thread::Builder::new()
                .name(format!("http-{i}"))
                .spawn(move || worker(&receive, &shared, &gate, &load))
                .map_err(ServeError::Thread)?;
        }
        accept_loop(&self.listener, &send, &load);
        Ok(())
    }
}

fn accept_loop(listener: &TcpListener, send: &SyncSender<TcpStream>, load: &Load) {
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        load.queued.fetch_add(1, Ordering::Relaxed);
        match send.try_send(stream) {
            Ok(()) => {}
            Err(TrySendError::Full(mut stream)) => {
                load.queued.fetch_sub(1, Ordering::Relaxed);
                let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
                let _ = respond(
                    &mut stream,
                    load,
                    503,
                    "text/plain; charset=utf-8",
                    b"busy: too many requests at once; try again\n",
                    false,
                );
            }
            Err(TrySendError::Disconnected(_)) => {
                load.queued.fetch_sub(1, Ordering::Relaxed);
                return;
            }
        }
    }
}

fn worker(receive: &Mutex<Receiver<TcpStream>>, shared: &Shared, gate: &Gate, load: &Load) {
    loop {
        let stream = match receive.lock() {
            Ok(r) => r.recv(),
            Err(_) => return,
        };
        let Ok(mut stream) = stream else { return };
        load.queued.fetch_sub(1, Ordering::Relaxed);
        // Each request has deadlines of its own, for its head and for its
        // answer (http.rs), not only per read or write.
        let _ = handle(&mut stream, shared, gate, load);
    }
}
