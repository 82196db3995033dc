//! Scripted runs (`--frames N` and `--orbit-frames N`, for scripts, tests and benchmarks): the
//! frames counted (a run ends once they are drawn and the view has settled: drawn whole at its
//! preset and its pupil read), an orbit turned a step a frame, each frame's time, the faults
//! injected, a resize halfway, and what is written when the run ends.

use crate::exports;
use crate::options::{ViewerError, ViewerOptions};
use crate::orbit::Orbit;
use renderer::{Camera, Frame, RenderError};
use std::path::{Path, PathBuf};

/// Radians the scripted orbit turns a frame.
pub const ORBIT_STEP: f64 = 0.02;

/// One presented frame, for `--timings`.
#[derive(Clone, Debug)]
pub struct FrameTime {
    /// Milliseconds since the frame before was presented.
    pub interval_ms: f64,
    /// Milliseconds the eye's drawing took within it.
    pub eye_ms: f64,
    /// What the eye's drawing was: "preview", "band", "full" (the band that completed the view,
    /// at one sample a pixel where the preset takes more), "sharp" (the band that completed the
    /// pixels of more samples: the view as `render` draws it), "readback", "converged" (the view
    /// and its judging frame read back, the pupil read) or "none".
    pub drew: &'static str,
    /// Whether the scripted orbit turned the view this frame.
    pub orbiting: bool,
}

pub struct Script {
    /// Frames to draw before ending, and those drawn (frames drawn while a bake runs do not
    /// count).
    frames: Option<u64>,
    drawn: u64,
    /// Frames of the scripted orbit (counted among `frames`), and the frame it starts at: the
    /// first, or with `orbit_after_settle` the one after the first view settled (`None` until).
    orbit_frames: u64,
    orbit_start: Option<u64>,
    timings: Option<PathBuf>,
    times: Vec<FrameTime>,
    lose_device_at: Option<u64>,
    resize_to: Option<(u32, u32)>,
    screenshot: Option<PathBuf>,
    turntable: Option<PathBuf>,
    capture_window: Option<PathBuf>,
    print_command: bool,
}

impl Script {
    pub fn new(options: &ViewerOptions) -> Script {
        Script {
            frames: options.frames.max(options.orbit_frames),
            drawn: 0,
            orbit_frames: options.orbit_frames.unwrap_or(0),
            orbit_start: (!options.orbit_after_settle).then_some(0),
            timings: options.timings.clone(),
            times: Vec::new(),
            lose_device_at: options.lose_device_at_frame,
            resize_to: options.resize_to,
            screenshot: options.screenshot.clone(),
            turntable: options.turntable.clone(),
            capture_window: options.capture_window.clone(),
            print_command: options.print_command,
        }
    }

    /// Fault injection: whether the GPU device is to be destroyed before this frame.
    pub fn lose_device_now(&self) -> bool {
        self.lose_device_at == Some(self.drawn)
    }

    /// Whether this is a scripted run (it draws frame after frame until it ends).
    pub fn active(&self) -> bool {
        self.frames.is_some()
    }

    /// Whether the scripted orbit turns the view this frame.
    pub fn orbiting(&self) -> bool {
        self.orbit_start
            .is_some_and(|s| (s..s + self.orbit_frames).contains(&self.drawn))
    }

    /// Whether the scripted orbit has turned all its frames.
    fn orbited(&self) -> bool {
        self.orbit_start
            .is_some_and(|s| self.drawn >= s + self.orbit_frames)
    }

    /// Records a presented frame's times.
    pub fn record(&mut self, time: FrameTime) {
        if self.timings.is_some() {
            self.times.push(time);
        }
    }

    /// Where the window is to be captured this frame: the last (its frames drawn and the view
    /// `settled`), unless a bake still runs.
    pub fn capture_now(&self, baking: bool, settled: bool) -> Option<&Path> {
        let last = !baking && settled && self.frames.is_some_and(|n| self.drawn + 1 >= n);
        self.capture_window.as_deref().filter(|_| last)
    }

    /// Counts a presented frame; returns the logical size to resize the window to when the run is
    /// half way.
    pub fn frame_drawn(&mut self, baking: bool) -> Option<(u32, u32)> {
        if baking {
            return None;
        }
        self.drawn += 1;
        self.resize_to
            .filter(|_| self.frames.is_some_and(|n| self.drawn == n / 2))
    }

    /// The view has `settled` this frame: an orbit waiting for that starts with the next.
    pub fn view_settled(&mut self, settled: bool) {
        if settled && self.orbit_start.is_none() {
            self.orbit_start = Some(self.drawn);
        }
    }

    /// Whether the run is over: its frames drawn, its orbit turned and the view `settled`.
    pub fn finished(&self, settled: bool) -> bool {
        settled && self.orbited() && self.frames.is_some_and(|n| self.drawn >= n)
    }

    /// The end of a run, once the window has drawn its frames at its final size and the view
    /// settled: the screenshot (`shown`, the view as the window shows it, read back, where it is
    /// of the final view; else drawn), the turntable asked for, the frame times, and the `render`
    /// command printed if asked.
    pub fn finish(
        &self,
        orbit: &Orbit,
        turntable_frames: u32,
        command: &str,
        shown: Option<&Frame>,
        draw: impl Fn(&Camera) -> Result<Frame, RenderError>,
    ) -> Result<(), ViewerError> {
        if let Some(path) = &self.screenshot {
            match shown {
                Some(frame) => renderer::write_png(path, &frame.to_image())?,
                None => exports::screenshot(path, &orbit.camera(), &draw)?,
            }
        }
        if let Some(path) = &self.timings {
            let json = timings_json(&self.times);
            renderer::write_file(path, format!("{json:#}\n").as_bytes())?;
        }
        if let Some(dir) = &self.turntable {
            exports::turntable(dir, orbit, turntable_frames, &draw)?;
        }
        if self.print_command {
            println!("{command}");
        }
        Ok(())
    }
}

/// The frame times as JSON: each frame's, the orbit's median and frames a second, and the
/// milliseconds from the orbit's end to the full view shown (at one sample a pixel where the
/// preset takes more), to the view as `render` draws it, and to the view settled (its pupil read).
fn timings_json(times: &[FrameTime]) -> serde_json::Value {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (!v.is_empty()).then(|| v[v.len() / 2])
    };
    // The first frame opens the window and compiles the shaders: not part of the orbit.
    let orbit: Vec<f64> = times
        .iter()
        .skip(1)
        .filter(|t| t.orbiting)
        .map(|t| t.interval_ms)
        .collect();
    let orbit_end = times.iter().rposition(|t| t.orbiting).map_or(0, |i| i + 1);
    let after = |last: &str| {
        let mut ms = 0.0;
        for t in &times[orbit_end..] {
            ms += t.interval_ms;
            if t.drew == last {
                return Some(ms);
            }
        }
        None
    };
    let orbit_median = median(orbit.clone());
    serde_json::json!({
        "orbit": {
            "frames": orbit.len(),
            "median_ms": orbit_median,
            "fps": orbit_median.map(|m| 1e3 / m),
        },
        "full_view_after_orbit_ms": after("full"),
        "final_view_after_orbit_ms": after("sharp").or(after("full")),
        "settled_after_orbit_ms": after("converged"),
        "frames": times.iter().map(|t| serde_json::json!({
            "interval_ms": t.interval_ms,
            "eye_ms": t.eye_ms,
            "drew": t.drew,
            "orbiting": t.orbiting,
        })).collect::<Vec<_>>(),
    })
}
