//! A mesh baked on a worker thread while the window keeps drawing: its progress, then the layout
//! (or the bake's typed error).

use crate::bake_dialog::BakeRequest;
use placement::{BakeError, Baked, Progress};
use std::sync::mpsc;

/// A bake's messages to the window: progress, then the result.
enum Message {
    Progress(String, f32),
    Done(Box<Result<Baked, BakeError>>),
}

/// One bake running in the background.
pub struct BackgroundBake {
    request: BakeRequest,
    messages: mpsc::Receiver<Message>,
}

/// What [`BackgroundBake::poll`] found.
pub enum Polled {
    /// Still baking: the latest stage and how far (0-1), if it said.
    Running(Option<(String, f32)>),
    Done(Box<Result<Baked, BakeError>>),
    /// The worker ended without a result (it panicked).
    Lost,
}

impl BackgroundBake {
    pub fn start(request: BakeRequest) -> BackgroundBake {
        let (tx, messages) = mpsc::channel();
        let (mesh, options) = (request.mesh.clone(), request.options());
        std::thread::spawn(move || {
            let progress_tx = tx.clone();
            let mut progress = move |p: Progress| {
                let (text, fraction) = match p {
                    Progress::Stage(stage) => (stage.to_string(), 0.0),
                    Progress::Relax { iteration, max, .. } => (
                        format!("relaxing {iteration}/{max}"),
                        iteration as f32 / max.max(1) as f32,
                    ),
                };
                let _ = progress_tx.send(Message::Progress(text, fraction));
            };
            let result = placement::bake(&mesh, &options, &mut progress);
            let _ = tx.send(Message::Done(Box::new(result)));
        });
        BackgroundBake { request, messages }
    }

    /// What was asked for.
    pub fn request(&self) -> &BakeRequest {
        &self.request
    }

    /// Everything the worker said since the last poll.
    pub fn poll(&self) -> Polled {
        let mut latest = None;
        loop {
            match self.messages.try_recv() {
                Ok(Message::Progress(text, f)) => latest = Some((text, f)),
                Ok(Message::Done(result)) => return Polled::Done(result),
                Err(mpsc::TryRecvError::Empty) => return Polled::Running(latest),
                Err(mpsc::TryRecvError::Disconnected) => return Polled::Lost,
            }
        }
    }
}
