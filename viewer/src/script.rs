//! Scripted runs (`--frames N`, for scripts and tests): the frames counted, the faults injected, a
//! resize halfway, and what is written when the run ends.

use crate::exports;
use crate::options::{ViewerError, ViewerOptions};
use crate::orbit::Orbit;
use renderer::{Camera, Frame, RenderError};
use std::path::{Path, PathBuf};

pub struct Script {
    /// Frames to draw before ending, and those drawn (frames drawn while a bake runs do not
    /// count).
    frames: Option<u64>,
    drawn: u64,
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
            frames: options.frames,
            drawn: 0,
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

    /// Where the window is to be captured this frame: the last, unless a bake still runs.
    pub fn capture_now(&self, baking: bool) -> Option<&Path> {
        let last = !baking && self.frames.is_some_and(|n| self.drawn + 1 >= n);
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

    pub fn finished(&self) -> bool {
        self.frames.is_some_and(|n| self.drawn >= n)
    }

    /// The end of a run, once the window has drawn its frames at its final size: the screenshot
    /// and turntable asked for, and the `render` command printed if asked.
    pub fn finish(
        &self,
        orbit: &Orbit,
        turntable_frames: u32,
        command: &str,
        draw: impl Fn(&Camera) -> Result<Frame, RenderError>,
    ) -> Result<(), ViewerError> {
        if let Some(path) = &self.screenshot {
            exports::screenshot(path, &orbit.camera(), &draw)?;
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
