//! Progress on stderr for steps that can take over a second: a bar when the amount of work is
//! known, a spinner when it is not. Hidden with `--quiet` or when stderr is not a terminal
//! (pipes, CI logs and tests see nothing), and only drawn once a step has run for a moment,
//! so quick steps never flicker. The line is erased when the step ends.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Nothing is drawn before a step has run this long.
const DELAY: Duration = Duration::from_millis(400);
/// Redraw at most this often.
const EVERY: Duration = Duration::from_millis(100);
const WIDTH: usize = 30;

/// Whether progress should be drawn: not `quiet` and stderr is a terminal.
pub fn enabled(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// A progress bar over `0..=total` (any unit: samples, windows, time in thousandths).
pub struct Bar {
    label: String,
    total: u64,
    start: Instant,
    last_draw: Option<Instant>,
    visible: bool,
    drawn: bool,
}

impl Bar {
    /// A bar; draws nothing unless `enabled`.
    pub fn new(label: &str, total: u64, enabled: bool) -> Bar {
        Bar {
            label: label.to_string(),
            total: total.max(1),
            start: Instant::now(),
            last_draw: None,
            visible: enabled,
            drawn: false,
        }
    }

    /// Sets the position (clamped to `total`) and redraws if it is time to.
    pub fn set(&mut self, pos: u64) {
        if !self.visible {
            return;
        }
        let now = Instant::now();
        if now.duration_since(self.start) < DELAY {
            return;
        }
        if self
            .last_draw
            .is_some_and(|t| now.duration_since(t) < EVERY)
        {
            return;
        }
        self.last_draw = Some(now);
        let pos = pos.min(self.total);
        let filled = (pos as u128 * WIDTH as u128 / self.total as u128) as usize;
        let pct = pos as f64 * 100.0 / self.total as f64;
        let line = format!(
            "{} [{}{}] {:5.1}% {:.1}s",
            self.label,
            "#".repeat(filled),
            "-".repeat(WIDTH - filled),
            pct,
            now.duration_since(self.start).as_secs_f64()
        );
        draw(&line);
        self.drawn = true;
    }

    /// Erases the bar (also done on drop).
    pub fn finish(&mut self) {
        if self.drawn {
            clear();
            self.drawn = false;
        }
        self.visible = false;
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.finish();
    }
}

/// A spinner for a step of unknown length, animated by a background thread until dropped.
pub struct Spinner {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Spinner {
    /// Starts a spinner; draws nothing (and starts no thread) unless `enabled`.
    pub fn new(label: &str, enabled: bool) -> Spinner {
        let stop = Arc::new(AtomicBool::new(false));
        let thread = enabled.then(|| {
            let stop = Arc::clone(&stop);
            let label = label.to_string();
            std::thread::spawn(move || {
                const FRAMES: [char; 4] = ['|', '/', '-', '\\'];
                let start = Instant::now();
                let mut drawn = false;
                let mut frame = 0;
                while !stop.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(50));
                    let el = start.elapsed();
                    if el >= DELAY && !stop.load(Ordering::Relaxed) {
                        frame += 1;
                        draw(&format!(
                            "{label} {} {:.1}s",
                            FRAMES[(frame / 2) % 4],
                            el.as_secs_f64()
                        ));
                        drawn = true;
                    }
                }
                if drawn {
                    clear();
                }
            })
        });
        Spinner { stop, thread }
    }

    /// Stops and erases the spinner (also done on drop).
    pub fn finish(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        self.finish();
    }
}

fn draw(line: &str) {
    let mut e = std::io::stderr().lock();
    let _ = write!(e, "\r\x1b[2K{line}");
    let _ = e.flush();
}

fn clear() {
    let mut e = std::io::stderr().lock();
    let _ = write!(e, "\r\x1b[2K");
    let _ = e.flush();
}
