//! Frames that fail without taking the process down with a panic message.
//!
//! winit's X11 backend unwraps the geometry query a frame makes, so a window destroyed while a
//! frame is drawn (closed under the viewer, its X client killed) panics inside winit. [`catching`]
//! runs a window event's handling with that panic caught and its message kept, not printed, so
//! the viewer can end cleanly: quietly when the window is gone, with one error line otherwise.

use std::cell::{Cell, RefCell};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    static CATCHING: Cell<bool> = const { Cell::new(false) };
    static CAUGHT: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Runs `work`; a panic inside it is `Err` with its message (and, while caught, not printed).
pub fn catching<T>(work: impl FnOnce() -> T) -> Result<T, String> {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if CATCHING.get() {
                let message = match info.payload().downcast_ref::<&str>() {
                    Some(s) => s.to_string(),
                    None => info
                        .payload()
                        .downcast_ref::<String>()
                        .cloned()
                        .unwrap_or_else(|| "a panic".into()),
                };
                CAUGHT.set(Some(message));
            } else {
                previous(info);
            }
        }));
    });
    let outer = CATCHING.replace(true);
    let result = catch_unwind(AssertUnwindSafe(work));
    CATCHING.set(outer);
    result.map_err(|_| CAUGHT.take().unwrap_or_else(|| "a panic".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_is_an_error_with_its_message_and_outside_nothing_changes() {
        assert_eq!(catching(|| 7), Ok(7));
        let caught = catching(|| -> u32 { panic!("the window is gone") });
        assert_eq!(caught, Err("the window is gone".to_string()));
        let formatted = catching(|| -> u32 { panic!("frame {}", 3) });
        assert_eq!(formatted, Err("frame 3".to_string()));
        // Nested: the inner catch does not end the outer one.
        let nested = catching(|| catching(|| -> u32 { panic!("inner") }).unwrap_err());
        assert_eq!(nested, Ok("inner".to_string()));
    }
}
