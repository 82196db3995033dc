//! The viewer in a real (virtual) window: under Xvfb it draws a few frames, writes a screenshot and
//! exits, and the screenshot is what `render` draws for the same view. Needs `xvfb-run` (Debian:
//! `apt-get install xvfb xauth`; `.ci/run` installs it) and a GPU adapter (llvmpipe will do).

use glam::DVec3;
use placement::LensLayout;
use renderer::{Camera, Gpu, HashedRenderer, Optics, Preset};
use std::path::Path;
use std::process::Command;

fn default_layout() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/default.lens")
}

#[test]
fn under_xvfb_the_screenshot_matches_render_of_the_same_view() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let camera = Camera {
        from: DVec3::new(0.8, -1.2, 3.0),
        at: DVec3::new(0.0, 0.0, 0.4),
        up: DVec3::Z,
        fov: 35.0,
        thin_lens: None,
    };
    let v = |p: DVec3| format!("{},{},{}", p.x, p.y, p.z);
    let args = [
        default_layout().display().to_string(),
        "--frames".into(),
        "3".into(),
        "--screenshot".into(),
        shot.display().to_string(),
        "--size".into(),
        "160x120".into(),
        "--look-from".into(),
        v(camera.from),
        "--look-at".into(),
        v(camera.at),
        "--up".into(),
        v(camera.up),
        "--fov".into(),
        "35".into(),
    ];
    viewer_under_xvfb(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let shot = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(shot.dimensions(), (160, 120));

    let layout = LensLayout::read(&default_layout()).unwrap();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let expected = HashedRenderer::new(&gpu)
        .render(
            &gpu,
            &layout,
            "default",
            &camera,
            &Optics::DEFAULT,
            &Preset::Balanced.quality(),
            160,
            120,
        )
        .unwrap();
    let diff = mean_difference(shot.as_raw(), &expected.rgba);
    assert!(
        diff < 0.5,
        "screenshot differs from render by {diff:.3} levels on average"
    );
}

/// The embedding example (`examples/embed.rs`: its own winit window, wgpu device and swapchain,
/// the renderer recording into them) draws under Xvfb what `render` draws for the same view.
#[test]
fn the_embedding_example_draws_renders_image_into_its_own_swapchain() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("embed.png");
    // Cargo builds the examples beside the test binaries' `deps` directory.
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("examples/embed");
    let command = [example.to_str().unwrap(), "4", shot.to_str().unwrap()];
    let (code, _, stderr) = under_xvfb("800x600x24", &command, &[]);
    assert_eq!(code, Some(0), "the embedding example failed: {stderr}");
    let shot = image::open(&shot).unwrap().to_rgba8();
    let layout = LensLayout::read(&default_layout()).unwrap();
    let gpu = Gpu::new().unwrap_or_else(|e| panic!("this test needs a GPU adapter: {e}"));
    let (w, h) = shot.dimensions();
    let expected = HashedRenderer::new(&gpu)
        .render(
            &gpu,
            &layout,
            "default",
            &Camera::framing(&layout, Camera::DEFAULT_FOV),
            &Optics::DEFAULT,
            &renderer::Quality::DEFAULT,
            w,
            h,
        )
        .unwrap();
    let diff = mean_difference(shot.as_raw(), &expected.rgba);
    assert!(
        diff <= 1.0,
        "the example's frame differs from render by {diff:.3} levels on average"
    );
}

/// A scripted orbit reports every frame's time: the orbit's frames preview the moving view, then
/// the still view is refined band by band until it converges, and the run ends there.
#[test]
fn a_scripted_orbit_reports_every_frames_time_and_ends_once_the_view_converged() {
    let json = orbit_timings(&["--orbit-frames", "6"]);
    let frames = json["frames"].as_array().unwrap();
    let drew = |f: &serde_json::Value| f["drew"].as_str().unwrap().to_string();
    assert!(frames.len() > 6, "{json}");
    // Each orbiting frame drew the moved view: a preview, or on a fast GPU the whole view.
    for f in frames.iter().take(6) {
        assert_eq!(f["orbiting"], true);
        assert!(["preview", "full"].contains(&drew(f).as_str()), "{f}");
        assert!(f["interval_ms"].as_f64().unwrap() > 0.0);
    }
    assert!(frames[6..].iter().all(|f| f["orbiting"] == false));
    assert_eq!(drew(frames.last().unwrap()), "converged", "{json}");
    assert_eq!(
        json["orbit"]["frames"], 5,
        "the first frame opens the window"
    );
    assert!(json["orbit"]["fps"].as_f64().unwrap() > 0.0);
    let (full, last, settled) = (
        json["full_view_after_orbit_ms"].as_f64().unwrap(),
        json["final_view_after_orbit_ms"].as_f64().unwrap(),
        json["settled_after_orbit_ms"].as_f64().unwrap(),
    );
    // `balanced` (more samples on the lens outlines only) draws its view in one pass: the whole
    // view shown is the finished one.
    assert!(0.0 < full && full == last && last < settled, "{json}");
}

/// The `--timings` JSON of a scripted orbit (`orbit`: its flags) in a 640×480 window.
fn orbit_timings(orbit: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let timings = dir.path().join("timings.json");
    let path = timings.to_str().unwrap();
    let mut args = orbit.to_vec();
    args.extend(["--timings", path, "--window", "640x480"]);
    viewer_under_xvfb(&args);
    serde_json::from_str(&std::fs::read_to_string(&timings).unwrap()).unwrap()
}

/// With `--orbit-after-settle` the orbit waits for the first view to settle, as a user turns an
/// eye the window has shown; the times after it count from its last frame.
#[test]
fn a_scripted_orbit_after_the_first_view_settled_starts_there() {
    let json = orbit_timings(&["--orbit-frames", "4", "--orbit-after-settle"]);
    let frames = json["frames"].as_array().unwrap();
    let orbiting: Vec<usize> = (0..frames.len())
        .filter(|&i| frames[i]["orbiting"] == true)
        .collect();
    assert_eq!(orbiting.len(), 4, "{json}");
    assert!(orbiting.windows(2).all(|w| w[1] == w[0] + 1), "{json}");
    let start = orbiting[0];
    assert!(start > 0, "{json}");
    assert_eq!(frames[start - 1]["drew"], "converged", "{json}");
    assert_eq!(frames.last().unwrap()["drew"], "converged", "{json}");
    let after: f64 = frames[orbiting[3] + 1..]
        .iter()
        .map(|f| f["interval_ms"].as_f64().unwrap())
        .sum();
    let settled = json["settled_after_orbit_ms"].as_f64().unwrap();
    assert!((settled - after).abs() < 1e-6, "{settled} against {after}");
}

/// Mean absolute difference of two images' bytes, in levels.
fn mean_difference(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(&a, &b)| (a as f64 - b as f64).abs())
        .sum::<f64>()
        / a.len() as f64
}

/// Runs the viewer under Xvfb with `args`, asserting it succeeds.
/// Runs the `command` the viewer printed in a shell from `dir`, the binaries beside the viewer's
/// first on the PATH, and checks that the `view.png` it writes is the viewer's `shot` (within one
/// level on average); returns what it printed on stderr.
fn run_printed_command(command: &str, dir: &Path, shot: &Path) -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_viewer")).parent().unwrap();
    for tool in ["bake", "render"] {
        assert!(
            bin.join(tool).exists(),
            "{tool} is not built beside the viewer (cargo build --workspace)"
        );
    }
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let run = Command::new("sh")
        .args(["-c", command])
        .current_dir(dir)
        .env("PATH", path)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{command}: {stderr}");
    let (drawn, shown) = (
        image::open(dir.join("view.png")).unwrap().to_rgba8(),
        image::open(shot).unwrap().to_rgba8(),
    );
    assert_eq!(drawn.dimensions(), shown.dimensions());
    let diff = mean_difference(drawn.as_raw(), shown.as_raw());
    assert!(
        diff < 1.0,
        "render of the printed command differs from the viewer by {diff:.3} levels"
    );
    stderr
}

/// Runs `command` (a program and its arguments) under `xvfb-run -a` on a screen of `screen`
/// (`WxHxD`); returns the program's own exit code, its stdout and its stderr. The code is read from a
/// line the wrapping shell prints: `xvfb-run` returns its own (5) where cleaning up its temporary
/// directory fails, which under a loaded CI machine it sometimes does after the program ended.
///
/// A viewer finding no X server ("Failed to open connection to X server") was seen in CI several
/// times, never here. The guards: each call searches for a free display from a number of its
/// own (`xvfb-run -a` alone starts every search at 99, so tests starting at once could race for
/// one); the server runs with `-noreset` (an X server resets when its last client leaves, as
/// [`viewer_window_gets`]'s display probe does just before the viewer connects); and a run whose
/// program could not connect at all is run once more on a new server, that failure being the
/// display's, not the viewer's (whose own "no display" answer
/// `without_a_display_it_says_so_in_one_line_and_points_to_render` checks).
fn under_xvfb(
    screen: &str,
    command: &[&str],
    env: &[(&str, &str)],
) -> (Option<i32>, String, String) {
    let run = under_xvfb_once(screen, command, env);
    if run.2.contains("Failed to open connection to X server") {
        eprintln!(
            "no connection to the new X server; once more on another: {}",
            run.2
        );
        return under_xvfb_once(screen, command, env);
    }
    run
}

/// One run of [`under_xvfb`].
fn under_xvfb_once(
    screen: &str,
    command: &[&str],
    env: &[(&str, &str)],
) -> (Option<i32>, String, String) {
    static CALLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let first_display = 100 + 10 * (call % 500);
    let mut run = Command::new("xvfb-run");
    run.arg("-a")
        .args(["-n", &first_display.to_string()])
        .args(["-s", &format!("-screen 0 {screen} -noreset")])
        .args(["sh", "-c", r#""$@"; echo "exit-code=$?" >&2"#, "sh"])
        .args(command)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir());
    for (k, v) in env {
        run.env(k, v);
    }
    let out = run
        .output()
        .unwrap_or_else(|e| panic!("xvfb-run: {e}; install it (apt-get install xvfb xauth)"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = stderr
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("exit-code=")?.trim().parse::<i32>().ok())
        .or(out.status.code());
    let stderr: String = stderr
        .lines()
        .filter(|l| {
            !l.starts_with("exit-code=")
                && !l.starts_with("xvfb-run: error: problem while cleaning up")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    (
        code,
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

/// Runs the viewer on a virtual display; returns what it printed.
fn viewer_under_xvfb(args: &[&str]) -> String {
    viewer_under_xvfb_at_scale(args, 1.0)
}

/// The same on a display of `scale` physical pixels per logical pixel (winit's X11 override).
fn viewer_under_xvfb_at_scale(args: &[&str], scale: f64) -> String {
    let scale = scale.to_string();
    let command: Vec<&str> = [env!("CARGO_BIN_EXE_viewer")]
        .into_iter()
        .chain(args.iter().copied())
        .collect();
    let (code, stdout, stderr) = under_xvfb(
        "3000x2000x24",
        &command,
        &[("WINIT_X11_SCALE_FACTOR", &scale)],
    );
    assert_eq!(code, Some(0), "the viewer under Xvfb failed: {stderr}");
    stdout
}

/// The micro-CT fly eye, a closed shell, opened as a new user would (`viewer LEye.stl`): it is
/// baked on its outer side, and the command the panel prints (bake, then render) runs as printed
/// and draws what the viewer shows.
#[test]
fn a_baked_micro_ct_eye_prints_a_bake_and_render_command_that_runs() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("viewer.png");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/real/drosophila/LEye.stl");
    let printed = viewer_under_xvfb(&[
        mesh.to_str().unwrap(),
        "--frames",
        "2",
        "--size",
        "96",
        "--screenshot",
        shot.to_str().unwrap(),
        "--print-command",
    ]);
    let command = printed
        .lines()
        .last()
        .expect("a printed command")
        .to_string();
    assert!(
        command.starts_with("bake ") && command.contains(" && render LEye.lens "),
        "{command}"
    );
    let stderr = run_printed_command(&command, dir.path(), &shot);
    assert!(stderr.contains("kept its outer side"), "{stderr}");
}

#[test]
fn the_turntable_writes_its_frames_and_an_animated_gif() {
    use image::AnimationDecoder as _;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("turn");
    let out_arg = out.display().to_string();
    viewer_under_xvfb(&[
        "--frames",
        "1",
        "--size",
        "64",
        "--turntable",
        &out_arg,
        "--turntable-frames",
        "4",
    ]);
    for k in 0..4 {
        let frame = image::open(out.join(format!("frame_{k:03}.png"))).unwrap();
        assert_eq!(frame.width(), 64);
    }
    let first = image::open(out.join("frame_000.png")).unwrap().to_rgba8();
    let second = image::open(out.join("frame_001.png")).unwrap().to_rgba8();
    assert_ne!(first, second, "the eye turns between frames");
    let gif = std::fs::File::open(out.join("turntable.gif")).unwrap();
    let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(gif))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 4);
}

#[test]
fn a_mesh_given_at_start_is_baked_in_the_background_then_shown() {
    let dir = tempfile::tempdir().unwrap();
    let (baked, default) = (dir.path().join("baked.png"), dir.path().join("default.png"));
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/ellipsoid_cap.obj");
    let (mesh_arg, baked_arg, default_arg) = (
        mesh.display().to_string(),
        baked.display().to_string(),
        default.display().to_string(),
    );
    viewer_under_xvfb(&[
        &mesh_arg,
        "--frames",
        "2",
        "--size",
        "96",
        "--screenshot",
        &baked_arg,
    ]);
    viewer_under_xvfb(&[
        "--frames",
        "2",
        "--size",
        "96",
        "--screenshot",
        &default_arg,
    ]);
    let (baked, default) = (image::open(&baked).unwrap(), image::open(&default).unwrap());
    assert_ne!(
        baked, default,
        "the screenshot shows the baked ellipsoid cap, not the default eye"
    );
}

#[test]
fn a_mesh_that_fails_to_bake_ends_a_scripted_run_with_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("broken.obj");
    std::fs::write(&mesh, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let shot = dir.path().join("shot.png");
    let (code, _, stderr) = under_xvfb(
        "1280x1024x24",
        &[
            env!("CARGO_BIN_EXE_viewer"),
            mesh.to_str().unwrap(),
            "--frames",
            "2",
            "--size",
            "64",
            "--screenshot",
            shot.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, Some(1), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(errors[0].contains("broken.obj"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!shot.exists(), "a failed run writes no screenshot");
}

#[test]
fn resizing_the_window_resizes_the_view() {
    let dir = tempfile::tempdir().unwrap();
    let (before, after) = (dir.path().join("before.png"), dir.path().join("after.png"));
    let (b, a) = (before.display().to_string(), after.display().to_string());
    viewer_under_xvfb(&["--frames", "4", "--screenshot", &b]);
    viewer_under_xvfb(&[
        "--frames",
        "12",
        "--resize-to",
        "700x500",
        "--screenshot",
        &a,
    ]);
    let (before, after) = (image::open(&before).unwrap(), image::open(&after).unwrap());
    assert!(
        after.width() < before.width() && after.height() < before.height(),
        "the view follows the window: {}x{} before, {}x{} after",
        before.width(),
        before.height(),
        after.width(),
        after.height()
    );
}

#[test]
fn on_a_hidpi_display_the_view_has_twice_the_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("x1.png"), dir.path().join("x2.png"));
    let (a, b) = (one.display().to_string(), two.display().to_string());
    viewer_under_xvfb_at_scale(&["--frames", "3", "--screenshot", &a], 1.0);
    viewer_under_xvfb_at_scale(&["--frames", "3", "--screenshot", &b], 2.0);
    let (one, two) = (image::open(&one).unwrap(), image::open(&two).unwrap());
    let ratio = two.width() as f64 / one.width() as f64;
    assert!(
        (ratio - 2.0).abs() < 0.05,
        "{} then {} pixels wide",
        one.width(),
        two.width()
    );
}

#[test]
fn without_a_display_it_says_so_in_one_line_and_points_to_render() {
    let run = Command::new(env!("CARGO_BIN_EXE_viewer"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("display") && stderr.contains("render"),
        "{stderr}"
    );
}

/// Starts the viewer under Xvfb with `args`, lets it draw a while, then runs the shell `steps` on
/// its window (`$w`, with xdotool) while it draws; returns the viewer's exit code and stderr.
fn viewer_window_gets(args: &str, steps: &str) -> (Option<i32>, String) {
    // One such viewer at a time: each draws flat out on the shared CPU (llvmpipe), and several
    // at once starved each other's windows of the time to appear under CI.
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let script = format!(
        r#"# The display first: twice in CI the viewer, started at once, found no X server to connect to.
for i in $(seq 1 100); do xdotool getdisplaygeometry >/dev/null 2>&1 && break; sleep 0.1; done
xdotool getdisplaygeometry >/dev/null 2>&1 || exit 94
{viewer} {args} 2> "$ERR" &
pid=$!
# The window can take a while to appear when the other tests load the machine: up to 120 s.
for i in $(seq 1 1200); do
  w=$(xdotool search --pid $pid 2>/dev/null | head -1)
  [ -n "$w" ] && break
  kill -0 $pid 2>/dev/null || {{ cat "$ERR" >&2; exit 93; }}
  sleep 0.1
done
[ -n "$w" ] || {{ kill -9 $pid; exit 92; }}
sleep 1
{steps} || exit 90
for i in $(seq 1 300); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
kill -0 $pid 2>/dev/null && {{ kill -9 $pid; exit 91; }}
wait $pid"#,
        viewer = env!("CARGO_BIN_EXE_viewer"),
    );
    let dir = tempfile::tempdir().unwrap();
    let err = dir.path().join("stderr");
    let err_path = err.display().to_string();
    let (code, stdout, script_stderr) = under_xvfb(
        "1280x1024x24",
        &["sh", "-c", &script],
        &[("ERR", &err_path)],
    );
    let run = format!("{stdout}{script_stderr}");
    let stderr = std::fs::read_to_string(&err).unwrap_or_default();
    assert_ne!(
        code,
        Some(90),
        "xdotool failed (apt-get install xdotool): {run:?}"
    );
    assert_ne!(code, Some(91), "the viewer did not end: {stderr}");
    assert_ne!(
        code,
        Some(92),
        "the viewer's window did not appear within 120 s: {stderr}"
    );
    assert_ne!(
        code,
        Some(94),
        "the X server xvfb-run started accepted no connection within 10 s: {run:?}"
    );
    assert_ne!(
        code,
        Some(93),
        "the viewer ended before its window appeared: {stderr}"
    );
    (code, stderr)
}

/// Frames enough to be drawing still when the window is acted on.
const MANY_FRAMES: &str = "--frames 1000000 --no-vsync";

#[test]
fn minimising_and_restoring_the_window_mid_run_changes_nothing() {
    // Unmapped (what minimising does to an X window) and mapped again, then the screenshot. The
    // steps start a second after the window appears; 1500 frames (about 6 s on llvmpipe, 4 ms a
    // frame once the view has settled and the panel is kept) keep it drawing through them and
    // end inside the 30 s the helper waits, even at three times slower under load.
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("after.png");
    let args = format!(
        "--frames 1500 --no-vsync --size 64 --screenshot {}",
        shot.display()
    );
    let (code, stderr) = viewer_window_gets(
        &args,
        r#"xdotool windowunmap --sync "$w" && sleep 0.5 && xdotool windowmap --sync "$w""#,
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(code, Some(0), "{stderr}");
    let image = image::open(&shot).expect("the screenshot was written");
    assert_eq!((image.width(), image.height()), (64, 64));
}

/// Once its view has settled the viewer waits for events: it uses no CPU until something moves.
/// (Read from the process's CPU ticks while it idles, then it is closed; a viewer drawing frame
/// after frame uses a core.)
#[test]
fn a_settled_viewer_waits_for_events() {
    let steps = r#"pid=$(xdotool getwindowpid "$w")
ticks() { awk '{print $14 + $15}' /proc/$pid/stat; }
for i in $(seq 1 30); do a=$(ticks); sleep 2; b=$(ticks); [ $((b - a)) -lt 10 ] && break; done
echo "idle-ticks=$((b - a))" >> "$ERR"
xdotool windowclose "$w""#;
    let (code, stderr) = viewer_window_gets("--window 640x480", steps);
    assert_eq!(code, Some(0), "{stderr}");
    let ticks: u64 = stderr
        .lines()
        .find_map(|l| l.strip_prefix("idle-ticks="))
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no idle reading: {stderr}"));
    // Two seconds idle: under 10 ticks (0.1 s of CPU); drawing flat out takes about 200.
    assert!(ticks < 10, "{ticks} CPU ticks in two idle seconds");
}

#[test]
fn closing_the_window_mid_frame_ends_the_viewer_quietly() {
    // The window destroyed under the viewer while it draws frame after frame.
    let (code, stderr) = viewer_window_gets(MANY_FRAMES, r#"xdotool windowclose "$w""#);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn killing_the_viewers_display_connection_ends_it_in_one_line() {
    // The X server drops the viewer's connection (as `xkill` does): Xlib's one line, exit 1.
    let (code, stderr) = viewer_window_gets(MANY_FRAMES, r#"xdotool windowkill "$w""#);
    assert!(!stderr.contains("panicked"), "{stderr}");
    // Xlib's I/O error handler ends the process; its status is Xlib's (1), or another library's
    // where the broken connection surfaces first (5 was seen once under CI, from the driver's
    // side): non-zero, and not the script's own codes.
    assert!(
        matches!(code, Some(c) if c != 0 && !(90..=93).contains(&c)),
        "{code:?}: {stderr}"
    );
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
        .collect();
    assert_eq!(lines.len(), 1, "{stderr}");
}

#[test]
fn a_gpu_device_lost_mid_session_ends_the_viewer_with_one_line() {
    let (code, _, stderr) = under_xvfb(
        "1280x1024x24",
        &[
            env!("CARGO_BIN_EXE_viewer"),
            "--frames",
            "30",
            "--lose-device-at-frame",
            "5",
        ],
        &[],
    );
    assert_eq!(code, Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(errors[0].contains("GPU device was lost"), "{stderr}");
}

/// The viewer as a microscope (`--focus-depth`, `--na`, `--rhabdom fly`, `--light antidromic`):
/// focused at the default eye's centre of curvature it shows the deep pseudopupil, bright at the
/// view's centre, and the `render` command it prints draws the same image.
#[test]
fn the_viewer_as_a_microscope_shows_the_deep_pseudopupil_and_prints_its_render_command() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("viewer.png");
    let printed = viewer_under_xvfb(&[
        default_layout().to_str().unwrap(),
        "--frames",
        "2",
        "--size",
        "96",
        "--look-from",
        "0,2.11,4.53",
        "--look-at",
        "0,0,0",
        "--fov",
        "12",
        "--focus-depth",
        "1.02",
        "--na",
        "0.2",
        "--rhabdom",
        "fly",
        "--light",
        "antidromic",
        "--screenshot",
        shot.to_str().unwrap(),
        "--print-command",
    ]);
    let command = printed
        .lines()
        .last()
        .expect("a printed command")
        .to_string();
    for flag in [
        "--focus ",
        "--na 0.2",
        "--rhabdom fly",
        "--light antidromic",
    ] {
        assert!(command.contains(flag), "{flag} in {command}");
    }
    let shown = image::open(&shot).unwrap().to_luma8();
    // The deep pseudopupil: the centre of the view far brighter than its rim.
    let mean = |inner: bool| {
        let (mut sum, mut n) = (0.0, 0);
        for (x, y, p) in shown.enumerate_pixels() {
            let r = ((x as f64 - 47.5).powi(2) + (y as f64 - 47.5).powi(2)).sqrt();
            if (inner && r < 12.0) || (!inner && r > 40.0) {
                sum += p[0] as f64;
                n += 1;
            }
        }
        sum / n as f64
    };
    assert!(
        mean(true) > 2.0 * mean(false),
        "centre {:.1}, rim {:.1}",
        mean(true),
        mean(false)
    );
    run_printed_command(&command, dir.path(), &shot);
}

#[test]
fn the_viewer_draws_facet_lenses_and_prints_the_render_command_that_draws_them() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("viewer.png");
    let printed = viewer_under_xvfb(&[
        default_layout().to_str().unwrap(),
        "--frames",
        "2",
        "--size",
        "96",
        "--optics",
        "apis",
        "--screenshot",
        shot.to_str().unwrap(),
        "--print-command",
    ]);
    let command = printed
        .lines()
        .last()
        .expect("a printed command")
        .to_string();
    assert!(command.contains("--optics apis"), "{command}");
    run_printed_command(&command, dir.path(), &shot);
}
