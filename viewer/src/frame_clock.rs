//! The viewer's clock between frames: the frame rate and the eye's drawing time as measured, when
//! the panel's numbers that change every frame are next brought up to date (a few times a second,
//! and at once when the view settles: egui draws the window's panels again only when what they
//! show changed), and the time between presented frames.

use std::time::Instant;

/// Seconds between updates of the panel's numbers that change every frame.
pub const PANEL_REFRESH: f64 = 0.25;

pub struct FrameClock {
    /// When the eye was last drawn, and when a frame was last presented.
    drawn: Instant,
    presented: Instant,
    /// The frame rate (smoothed) and the eye's last drawing time, in milliseconds.
    fps: f64,
    frame_ms: f64,
    /// When the panel's numbers were last brought up to date; whether the view had settled then.
    panel_at: Instant,
    was_settled: bool,
}

/// The numbers the panel shows, when they are due.
pub struct PanelNumbers {
    pub fps: f64,
    pub frame_ms: f64,
}

impl FrameClock {
    pub fn new() -> FrameClock {
        let now = Instant::now();
        FrameClock {
            drawn: now,
            presented: now,
            fps: 0.0,
            frame_ms: 0.0,
            panel_at: now,
            was_settled: false,
        }
    }

    /// The eye's drawing took `ms` this frame.
    pub fn set_frame_ms(&mut self, ms: f64) {
        self.frame_ms = ms;
    }

    /// The eye's part of a frame is done (`settled`: the view is drawn whole; `refining`: a still
    /// view is drawn on): the frame rate moves on, and the panel's numbers come back when they are
    /// due. While a still view refines they wait for it to settle: drawing the panels again
    /// costs a software driver about 60 ms in a 1600×1000 window, which every fourth band paid
    /// (the finished `balanced` view came 0.8 s later for it).
    pub fn eye_done(&mut self, settled: bool, refining: bool) -> Option<PanelNumbers> {
        let now = Instant::now();
        let dt = now.duration_since(self.drawn).as_secs_f64().max(1e-6);
        self.drawn = now;
        self.fps = 0.9 * self.fps + 0.1 / dt;
        let just_settled = settled && !self.was_settled;
        self.was_settled = settled;
        let due = !refining && now.duration_since(self.panel_at).as_secs_f64() >= PANEL_REFRESH;
        (just_settled || due).then(|| {
            self.panel_at = now;
            PanelNumbers {
                fps: self.fps,
                frame_ms: self.frame_ms,
            }
        })
    }

    /// A frame was presented: seconds since the one before.
    pub fn presented(&mut self) -> f64 {
        let now = Instant::now();
        let interval = now.duration_since(self.presented).as_secs_f64();
        self.presented = now;
        interval
    }
}
