//! Frame sequences as Python iterators: one worker thread renders the
//! batch through [`Renderer::render_many`] (two frames in flight) and hands
//! each image over a small bounded channel as it arrives, the way
//! `shadelab render --turntable` hands its frames to PNG writer threads.
//! What Python does with a frame (keep it, save it, drop it) overlaps the
//! rendering of the next ones, and frames nobody keeps are freed at once,
//! so their memory is reused instead of freshly faulted in
//! (docs/performance.md, "Python").
//!
//! The worker holds the renderer for the whole batch and never touches
//! Python, so it needs no GIL; the iterator waits for it with the GIL
//! released.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use anyhow::{anyhow, Result};
use pyo3::prelude::*;
use shadelab::{Image, Renderer};

use crate::errors::IntoPy as _;
use crate::pixels::Pixels;

/// Frames that may wait in the channel besides the two in flight: enough
/// to keep the device busy while Python takes one, little memory.
const WAITING: usize = 1;

/// The renderer a Python `Renderer` owns, shared with its frame thread.
pub type SharedRenderer = Arc<Mutex<Option<Renderer>>>;

/// What the iterator and its renderer share about one running sequence.
pub struct Stream {
    /// `None` once stopped: dropping it tells the worker to stop.
    receiver: Mutex<Option<Receiver<Result<Image>>>>,
    worker: Mutex<Option<JoinHandle<()>>>,
    /// Set by the worker when it has let go of the renderer.
    finished: Arc<AtomicBool>,
    /// Frames not yet handed over: after the last one the worker is
    /// waited for, so the renderer is free as soon as the caller has it.
    left: AtomicUsize,
}

impl Stream {
    /// Starts rendering `count` frames on a new thread. `render` gets the
    /// renderer and the hand-over for each frame; the hand-over fails once
    /// the iterator is gone, and that error stops the batch.
    pub fn start<F>(renderer: SharedRenderer, count: usize, render: F) -> Result<Arc<Stream>>
    where
        F: FnOnce(
                &mut Renderer,
                &mut dyn FnMut(Image) -> Result<(), shadelab::Error>,
            ) -> Result<(), shadelab::Error>
            + Send
            + 'static,
    {
        let (sender, receiver) = sync_channel::<Result<Image>>(WAITING);
        let finished = Arc::new(AtomicBool::new(false));
        let done = Arc::clone(&finished);
        let worker = std::thread::Builder::new()
            .name("shadelab-frames".into())
            .spawn(move || {
                {
                    let mut guard = match renderer.lock() {
                        Ok(guard) => guard,
                        Err(_) => {
                            let _ = sender.send(Err(anyhow!(
                                "the renderer was poisoned by an earlier failure"
                            )));
                            done.store(true, Ordering::Release);
                            return;
                        }
                    };
                    match guard.as_mut() {
                        None => {
                            let _ = sender.send(Err(anyhow!("the renderer is closed")));
                        }
                        Some(r) => {
                            let mut stopped = false;
                            let result = render(r, &mut |image| {
                                if sender.send(Ok(image)).is_ok() {
                                    Ok(())
                                } else {
                                    // The iterator is gone: stop the batch
                                    // (the error itself goes nowhere).
                                    stopped = true;
                                    Err(shadelab::Error::Io {
                                        path: Default::default(),
                                        source: "the frame iterator was closed".into(),
                                    })
                                }
                            });
                            if let (Err(error), false) = (result, stopped) {
                                let _ = sender.send(Err(error.into()));
                            }
                        }
                    }
                }
                done.store(true, Ordering::Release);
            })
            .map_err(|e| anyhow!("could not start the frame thread: {e}"))?;
        Ok(Arc::new(Stream {
            receiver: Mutex::new(Some(receiver)),
            worker: Mutex::new(Some(worker)),
            finished,
            left: AtomicUsize::new(count),
        }))
    }

    /// Whether the worker still holds the renderer.
    pub fn running(&self) -> bool {
        !self.finished.load(Ordering::Acquire)
    }

    /// The next frame, waiting for it; `None` when the sequence is over.
    /// An error ends the sequence too.
    fn next(&self) -> Option<Result<Image>> {
        let item = {
            let guard = self.receiver.lock().ok()?;
            guard.as_ref()?.recv().ok()
        };
        let last = match item {
            Some(Ok(_)) => self.left.fetch_sub(1, Ordering::AcqRel) <= 1,
            _ => true,
        };
        if last {
            self.stop();
        }
        item
    }

    /// Stops the worker (if still rendering) and waits until it has let go
    /// of the renderer: at most the frames in flight are finished first.
    pub fn stop(&self) {
        if let Ok(mut receiver) = self.receiver.lock() {
            receiver.take();
        }
        let worker = self.worker.lock().ok().and_then(|mut w| w.take());
        if let Some(worker) = worker {
            let _ = worker.join();
        }
    }
}

/// An iterator over the frames of one sequence, used from Python as
/// `shadelab.Frames`' engine. Each item is a frame's [`Pixels`].
#[pyclass(module = "shadelab._native", name = "FrameStream", frozen)]
pub struct FrameStream {
    stream: Arc<Stream>,
}

impl FrameStream {
    /// The iterator of a started stream.
    pub fn new(stream: Arc<Stream>) -> Self {
        FrameStream { stream }
    }
}

#[pymethods]
impl FrameStream {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__(&self, py: Python<'_>) -> PyResult<Option<Pixels>> {
        let stream = &self.stream;
        match py.detach(|| stream.next()) {
            None => Ok(None),
            Some(item) => {
                let image = item.py_err(py)?;
                Ok(Some(Pixels::new(
                    image.width,
                    image.height,
                    4,
                    image.pixels,
                )?))
            }
        }
    }

    /// Stops rendering and lets go of the renderer (waiting, with the GIL
    /// released, for the frames in flight).
    fn close(&self, py: Python<'_>) {
        let stream = &self.stream;
        py.detach(|| stream.stop());
    }
}

impl Drop for FrameStream {
    fn drop(&mut self) {
        // The worker never takes the GIL, so waiting here for the frames in
        // flight cannot deadlock; afterwards the renderer is free again.
        self.stream.stop();
    }
}
