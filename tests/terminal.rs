//! The explorer on a real pseudo-terminal (no tmux): the terminal is given back on every
//! signal that ends it, and a terminal that vanishes ends it instead of leaving it spinning.
#![cfg(unix)]

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// A pseudo-terminal pair of 80×24: (master, slave).
fn open_pty() -> (OwnedFd, OwnedFd) {
    open_pty_sized(80, 24)
}

/// A pseudo-terminal pair of `cols`×`rows`: (master, slave).
fn open_pty_sized(cols: u16, rows: u16) -> (OwnedFd, OwnedFd) {
    let (mut master, mut slave) = (-1, -1);
    let size = libc::winsize {
        ws_row: rows,
        ws_col: cols,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    // SAFETY: openpty writes two descriptors that we then own; the name and termios
    // pointers may be null, the window size outlives the call.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            &size,
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // Not inherited by the explorer (it gets its own copies of the slave), so that closing
    // ours closes the terminal.
    for fd in [master, slave] {
        // SAFETY: fcntl on descriptors we own.
        assert_eq!(
            unsafe { libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC) },
            0
        );
    }
    // SAFETY: both descriptors were just opened for us and are closed only by OwnedFd.
    unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) }
}

/// The explorer on `slave` (its stdin, stdout and stderr), with everything it writes to the
/// terminal collected from `master` by a thread, which also holds the only reading end.
struct Explorer {
    child: Child,
    /// A second descriptor of the master, for typing.
    keyboard: Option<File>,
    screen: Arc<Mutex<Vec<u8>>>,
    /// Set to make the reader close the master: the terminal vanishes.
    hang_up: Arc<AtomicBool>,
}

impl Explorer {
    fn start(slave: &OwnedFd, master: OwnedFd) -> Self {
        let e = Self::spawn(slave, master, &["explore", "default"]);
        e.wait_for_output(b"\x1b[?1049h");
        e
    }

    /// `poromix ARGS` on the terminal, without waiting for it to draw.
    fn spawn(slave: &OwnedFd, master: OwnedFd, args: &[&str]) -> Self {
        Self::spawn_env(slave, master, args, &[])
    }

    /// [`Explorer::spawn`] with `env` set over the xterm's defaults (`TERM=xterm-256color`,
    /// `LANG=C.UTF-8`, no `NO_COLOR`, `LC_ALL` or `LC_CTYPE`).
    fn spawn_env(slave: &OwnedFd, master: OwnedFd, args: &[&str], env: &[(&str, &str)]) -> Self {
        let io = || Stdio::from(slave.try_clone().unwrap());
        let child = Command::new(env!("CARGO_BIN_EXE_poromix"))
            .args(args)
            .env("TERM", "xterm-256color")
            .env("LANG", "C.UTF-8")
            .env_remove("NO_COLOR")
            .env_remove("LC_ALL")
            .env_remove("LC_CTYPE")
            .envs(env.iter().copied())
            .stdin(io())
            .stdout(io())
            .stderr(io())
            .spawn()
            .expect("poromix starts");
        let mut reader = File::from(master);
        let keyboard = reader.try_clone().unwrap();
        let mut answers = reader.try_clone().unwrap();
        let screen = Arc::new(Mutex::new(Vec::new()));
        let hang_up = Arc::new(AtomicBool::new(false));
        let (sink, stop) = (Arc::clone(&screen), Arc::clone(&hang_up));
        thread::spawn(move || {
            let mut buf = [0u8; 4096];
            let mut scanned: usize = 0;
            while !stop.load(Ordering::SeqCst) {
                let mut fd = libc::pollfd {
                    fd: reader.as_raw_fd(),
                    events: libc::POLLIN,
                    revents: 0,
                };
                // SAFETY: one valid pollfd for the duration of the call.
                if unsafe { libc::poll(&mut fd, 1, 20) } <= 0 {
                    continue;
                }
                // Ends with EIO once every slave descriptor is closed.
                match reader.read(&mut buf) {
                    Ok(n) if n > 0 => {
                        let mut out = sink.lock().unwrap();
                        out.extend_from_slice(&buf[..n]);
                        // Where the cursor is, as a terminal answers (DSR 6).
                        let from = scanned.saturating_sub(QUESTION.len() - 1);
                        for _ in 0..questions_in(&out[from..]) {
                            let _ = answers.write_all(b"\x1b[1;1R");
                        }
                        scanned = out.len();
                    }
                    _ => break,
                }
            }
            // Dropping `reader` closes the master's last descriptor.
        });
        Self {
            child,
            keyboard: Some(keyboard),
            screen,
            hang_up,
        }
    }

    fn output(&self) -> Vec<u8> {
        self.screen.lock().unwrap().clone()
    }

    /// Waits until the terminal has received `needle` (the explorer is drawing).
    fn wait_for_output(&self, needle: &[u8]) {
        let start = Instant::now();
        while !contains(&self.output(), needle) {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "no {needle:?} from the explorer"
            );
            thread::sleep(Duration::from_millis(20));
        }
    }

    fn type_keys(&mut self, keys: &[u8]) {
        let m = self.keyboard.as_mut().unwrap();
        m.write_all(keys).unwrap();
        m.flush().unwrap();
    }

    /// The exit status within `limit`, or a failed test (the child is killed).
    fn wait_exit(&mut self, limit: Duration) -> std::process::ExitStatus {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            if start.elapsed() > limit {
                self.child.kill().ok();
                panic!("the explorer did not exit within {limit:?}");
            }
            thread::sleep(Duration::from_millis(20));
        }
    }
}

/// The explorer's questions where the cursor is (DSR 6) in `out`.
fn questions_in(out: &[u8]) -> usize {
    out.windows(QUESTION.len())
        .filter(|w| *w == QUESTION)
        .count()
}

/// Where is the cursor (DSR 6): the explorer asks it after each frame of a terminal that
/// answers it.
const QUESTION: &[u8] = b"\x1b[6n";

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

/// Canonical mode and echo: the terminal is cooked again.
fn is_cooked(slave: &OwnedFd) -> bool {
    // SAFETY: termios is plain data; tcgetattr fills it for a valid descriptor.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    assert_eq!(unsafe { libc::tcgetattr(slave.as_raw_fd(), &mut t) }, 0);
    t.c_lflag & libc::ICANON != 0 && t.c_lflag & libc::ECHO != 0
}

/// The bytes that give a terminal back: leave the alternate screen, show the cursor.
fn restored_after_entering(out: &[u8]) -> bool {
    let enter = out.windows(8).position(|w| w == b"\x1b[?1049h");
    let leave = out.windows(8).rposition(|w| w == b"\x1b[?1049l");
    let cursor = out.windows(6).rposition(|w| w == b"\x1b[?25h");
    matches!((enter, leave, cursor), (Some(e), Some(l), Some(c)) if l > e && c > e)
}

#[test]
fn every_ending_signal_gives_the_terminal_back() {
    for signal in [
        libc::SIGTERM,
        libc::SIGHUP,
        libc::SIGINT,
        libc::SIGQUIT,
        libc::SIGUSR1,
    ] {
        let (master, slave) = open_pty();
        let mut e = Explorer::start(&slave, master);
        assert!(!is_cooked(&slave), "raw mode while running");
        // SAFETY: kill with a valid pid and signal number.
        assert_eq!(unsafe { libc::kill(e.child.id() as i32, signal) }, 0);
        let status = e.wait_exit(Duration::from_secs(10));
        assert!(status.success(), "signal {signal}: {status:?}");
        assert!(
            restored_after_entering(&e.output()),
            "signal {signal}: alternate screen or cursor left on"
        );
        assert!(is_cooked(&slave), "signal {signal}: raw mode left on");
    }
}

#[test]
fn a_paused_explorer_whose_terminal_vanishes_exits() {
    let (master, slave) = open_pty();
    let mut e = Explorer::start(&slave, master);
    e.type_keys(b" ");
    // The header's pause mark.
    e.wait_for_output("‖".as_bytes());
    // The terminal goes away: the master closes and the explorer holds the last slave.
    drop(slave);
    e.keyboard = None;
    e.hang_up.store(true, Ordering::SeqCst);
    let status = e.wait_exit(Duration::from_secs(10));
    // 0, or 1 when a last frame could not be drawn; not a panic (101) or a signal.
    assert!(matches!(status.code(), Some(0 | 1)), "{status:?}");
}

#[test]
fn q_quits_and_gives_the_terminal_back() {
    let (master, slave) = open_pty();
    let mut e = Explorer::start(&slave, master);
    e.type_keys(b"q");
    let status = e.wait_exit(Duration::from_secs(10));
    assert!(status.success(), "{status:?}");
    assert!(restored_after_entering(&e.output()));
    assert!(is_cooked(&slave));
}

#[test]
fn explore_set_errors_like_run_set_before_the_terminal_is_touched() {
    let bad = "mechanics.kinematics=big";
    let (master, slave) = open_pty();
    let mut e = Explorer::spawn(&slave, master, &["explore", "default", "--set", bad]);
    let status = e.wait_exit(Duration::from_secs(10));
    assert_eq!(status.code(), Some(2), "{status:?}");
    // The same line as `run --set` says.
    let run = Command::new(env!("CARGO_BIN_EXE_poromix"))
        .args(["run", "default", "--set", bad, "--out"])
        .arg(std::env::temp_dir().join("poromix-explore-set-never-written"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let said = String::from_utf8(run.stderr).unwrap();
    assert!(said.starts_with("poromix: error: --set "), "{said}");
    // Give the reader a moment to collect what the explorer wrote.
    thread::sleep(Duration::from_millis(100));
    let out = e.output();
    let shown = String::from_utf8_lossy(&out);
    assert!(shown.contains(said.trim_end()), "{shown:?} vs {said:?}");
    assert!(
        !contains(&out, b"\x1b[?1049h"),
        "the alternate screen was entered"
    );
    assert!(is_cooked(&slave));
}

#[test]
fn explore_set_runs_every_preset_as_a_what_if() {
    let (master, slave) = open_pty();
    let mut e = Explorer::spawn(
        &slave,
        master,
        &[
            "explore",
            "static-ic2-kg1-csat",
            "--set",
            "mechanics.kinematics=small",
        ],
    );
    e.wait_for_output("(what-if)".as_bytes());
    e.wait_for_output("what-if: kinematics finite → small".as_bytes());
    // The command line's own changes are not work a first `q` warns about.
    e.type_keys(b"q");
    let status = e.wait_exit(Duration::from_secs(10));
    assert!(status.success(), "{status:?}");
    assert!(restored_after_entering(&e.output()));
}

/// `explore --paused` opens at t = 0, paused, and stays there (a class sees the screen
/// before anything moves); `space` starts the run.
#[test]
fn explore_paused_waits_at_t_0_for_space() {
    let (master, slave) = open_pty();
    let mut e = Explorer::spawn(&slave, master, &["explore", "default", "--paused"]);
    e.wait_for_output("‖".as_bytes());
    thread::sleep(Duration::from_millis(300));
    let first = e.output();
    // Paused from the start, nothing is drawn after the first frames: not a step, not a
    // byte.
    thread::sleep(Duration::from_millis(800));
    assert_eq!(
        e.output().len(),
        first.len(),
        "it drew while paused: {:?}",
        String::from_utf8_lossy(&e.output()[first.len()..])
    );
    e.type_keys(b" ");
    e.wait_for_output("▶".as_bytes());
    e.type_keys(b"q");
    let status = e.wait_exit(Duration::from_secs(10));
    assert!(status.success(), "{status:?}");
}

/// Mouse capture's codes: X10/normal tracking, button-event, any-event, SGR.
const MOUSE_ON: &[u8] = b"\x1b[?1000h";

/// Mouse capture is off unless asked for (`--mouse`, or `M` while it runs), so that the
/// terminal selects and copies text; `--no-mouse` is still accepted.
#[test]
fn the_mouse_is_the_terminals_unless_asked_for() {
    for args in [
        &["explore", "default"][..],
        &["explore", "default", "--no-mouse"],
    ] {
        let (master, slave) = open_pty();
        let mut e = Explorer::spawn(&slave, master, args);
        e.wait_for_output(b" mouse off");
        assert!(!contains(&e.output(), MOUSE_ON), "{args:?}: captured");
        // `M` captures it (the footer's state: the explorer's snapshot tests).
        e.type_keys(b"M");
        e.wait_for_output(MOUSE_ON);
        e.type_keys(b"q");
        let status = e.wait_exit(Duration::from_secs(10));
        assert!(status.success(), "{status:?}");
        // Given back on the way out.
        let out = e.output();
        let on = out.windows(MOUSE_ON.len()).rposition(|w| w == MOUSE_ON);
        let off = out.windows(8).rposition(|w| w == b"\x1b[?1000l");
        assert!(matches!((on, off), (Some(a), Some(b)) if b > a), "{args:?}");
    }
    let (master, slave) = open_pty();
    let mut e = Explorer::spawn(&slave, master, &["explore", "default", "--mouse"]);
    e.wait_for_output(MOUSE_ON);
    e.wait_for_output(b" mouse on");
    e.type_keys(b"q");
    assert!(e.wait_exit(Duration::from_secs(10)).success());
}

/// TERM=dumb gets one line naming what works without a screen, exit 2, and not one control
/// code.
#[test]
fn a_terminal_that_cannot_move_the_cursor_gets_one_line_and_exit_2() {
    let (master, slave) = open_pty();
    let mut e = Explorer::spawn_env(&slave, master, &["explore", "default"], &[("TERM", "dumb")]);
    let status = e.wait_exit(Duration::from_secs(10));
    assert_eq!(status.code(), Some(2), "{status:?}");
    thread::sleep(Duration::from_millis(100));
    let out = e.output();
    let said = String::from_utf8_lossy(&out);
    assert!(!out.contains(&0x1b), "a control code was sent: {said:?}");
    assert_eq!(said.trim_end().lines().count(), 1, "{said:?}");
    for names in [
        "TERM=dumb",
        "poromix snapshot default --out F.txt",
        "--out -",
        "poromix run default",
    ] {
        assert!(said.contains(names), "{names} not in {said:?}");
    }
    assert!(is_cooked(&slave));
}

/// A locale whose characters are not UTF-8 gets the ASCII screen, not one byte over 127.
#[test]
fn a_locale_without_utf8_gets_ascii() {
    for env in [&[("LANG", "C")][..], &[("LC_ALL", "POSIX")]] {
        let (master, slave) = open_pty();
        let mut e = Explorer::spawn_env(&slave, master, &["explore", "default"], env);
        e.wait_for_output(b" quit");
        thread::sleep(Duration::from_millis(600));
        e.type_keys(b"q");
        assert!(e.wait_exit(Duration::from_secs(10)).success());
        let out = e.output();
        let wide: Vec<u8> = out.iter().copied().filter(|b| *b > 0x7f).collect();
        assert!(wide.is_empty(), "{env:?}: {} bytes over 127", wide.len());
    }
}

/// The start of a frame as the explorer writes it (synchronized output, DEC mode 2026).
const FRAME_START: &[u8] = b"\x1b[?2026h";

/// The frames in `out` that draw something (more than a few bytes).
fn frames_in(out: &[u8]) -> usize {
    let starts: Vec<usize> = (0..out.len().saturating_sub(FRAME_START.len()))
        .filter(|&i| out[i..].starts_with(FRAME_START))
        .collect();
    starts
        .iter()
        .enumerate()
        .filter(|&(k, &a)| {
            let end = starts.get(k + 1).copied().unwrap_or(out.len());
            end - a > 32
        })
        .count()
}

/// A terminal at the end of a link that carries 2 kB/s: its reader takes 100 bytes every
/// 50 ms from the master, and, when it `answers`, answers the explorer's questions where
/// the cursor is (DSR 6) as it reads them, as a terminal does.
struct SlowTerminal {
    child: Child,
    keyboard: File,
    got: Arc<Mutex<Vec<u8>>>,
    /// Set: the reader stops reading (the link stalls).
    hold: Arc<AtomicBool>,
    /// Set: the reader reads everything that waits into `gulped`, then clears it.
    gulp: Arc<AtomicBool>,
    gulped: Arc<Mutex<Vec<u8>>>,
    stop: Arc<AtomicBool>,
    reader: Option<thread::JoinHandle<()>>,
}

impl SlowTerminal {
    /// `poromix explore default` at 160×40 (where the news at 4 frames a second needs more
    /// than 2 kB/s), on xterm-256color.
    fn start(answers: bool) -> Self {
        let (master, slave) = open_pty_sized(160, 40);
        let io = || Stdio::from(slave.try_clone().unwrap());
        let child = Command::new(env!("CARGO_BIN_EXE_poromix"))
            .args(["explore", "default"])
            .env("TERM", "xterm-256color")
            .env("LANG", "C.UTF-8")
            .env_remove("NO_COLOR")
            .env_remove("COLORTERM")
            .env_remove("LC_ALL")
            .env_remove("LC_CTYPE")
            .stdin(io())
            .stdout(io())
            .stderr(io())
            .spawn()
            .expect("poromix starts");
        let mut reader = File::from(master);
        let keyboard = reader.try_clone().unwrap();
        let mut answer = reader.try_clone().unwrap();
        let got = Arc::new(Mutex::new(Vec::new()));
        let flag = || Arc::new(AtomicBool::new(false));
        let (hold, gulp, stop) = (flag(), flag(), flag());
        let gulped = Arc::new(Mutex::new(Vec::new()));
        let (sink, held, gulping, chunk, done) = (
            Arc::clone(&got),
            Arc::clone(&hold),
            Arc::clone(&gulp),
            Arc::clone(&gulped),
            Arc::clone(&stop),
        );
        let ready = |fd: &File, ms: i32| {
            let mut p = libc::pollfd {
                fd: fd.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd for the duration of the call.
            unsafe { libc::poll(&mut p, 1, ms) > 0 }
        };
        let handle = thread::spawn(move || {
            let mut scanned: usize = 0;
            let mut buf = [0u8; 100];
            let mut big = [0u8; 4096];
            while !done.load(Ordering::SeqCst) {
                if held.load(Ordering::SeqCst) {
                    thread::sleep(Duration::from_millis(10));
                    continue;
                }
                let n = if gulping.load(Ordering::SeqCst) {
                    // All that waits: until nothing comes for 300 ms.
                    let mut all = Vec::new();
                    while ready(&reader, 300) {
                        match reader.read(&mut big) {
                            Ok(n) if n > 0 => all.extend_from_slice(&big[..n]),
                            _ => break,
                        }
                    }
                    sink.lock().unwrap().extend_from_slice(&all);
                    *chunk.lock().unwrap() = all;
                    gulping.store(false, Ordering::SeqCst);
                    1
                } else {
                    thread::sleep(Duration::from_millis(50));
                    if !ready(&reader, 0) {
                        continue;
                    }
                    match reader.read(&mut buf) {
                        Ok(n) if n > 0 => {
                            sink.lock().unwrap().extend_from_slice(&buf[..n]);
                            n
                        }
                        _ => 0,
                    }
                };
                if n == 0 {
                    break;
                }
                if answers {
                    let out = sink.lock().unwrap();
                    let from = scanned.saturating_sub(QUESTION.len() - 1);
                    for _ in 0..questions_in(&out[from..]) {
                        let _ = answer.write_all(b"\x1b[1;1R");
                    }
                    scanned = out.len();
                }
            }
        });
        Self {
            child,
            keyboard,
            got,
            hold,
            gulp,
            gulped,
            stop,
            reader: Some(handle),
        }
    }

    fn received(&self) -> Vec<u8> {
        self.got.lock().unwrap().clone()
    }

    /// The backlog after the link stalls for `stall`: everything written to the terminal
    /// and not yet taken by it, read at once.
    fn backlog_after(&self, stall: Duration) -> Vec<u8> {
        self.hold.store(true, Ordering::SeqCst);
        thread::sleep(stall);
        self.gulp.store(true, Ordering::SeqCst);
        self.hold.store(false, Ordering::SeqCst);
        while self.gulp.load(Ordering::SeqCst) {
            thread::sleep(Duration::from_millis(20));
        }
        self.gulped.lock().unwrap().clone()
    }

    /// Types `key` and returns the bytes the terminal took before the frame that shows
    /// `effect` (from the key on), or `None` within 30 s.
    fn before_effect_of(&mut self, key: &[u8], effect: &[u8]) -> Option<Vec<u8>> {
        let at_key = self.received().len();
        self.keyboard.write_all(key).unwrap();
        let start = Instant::now();
        loop {
            let out = self.received();
            if let Some(i) = out[at_key..]
                .windows(effect.len())
                .position(|w| w == effect)
            {
                // The frame the key's effect is in starts at the last frame start before it.
                let frame = out[..at_key + i]
                    .windows(FRAME_START.len())
                    .rposition(|w| w == FRAME_START)
                    .unwrap();
                return Some(out[at_key..frame.max(at_key)].to_vec());
            }
            if start.elapsed() > Duration::from_secs(30) {
                return None;
            }
            thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for SlowTerminal {
    fn drop(&mut self) {
        let _ = self.keyboard.write_all(b"q");
        self.stop.store(true, Ordering::SeqCst);
        if let Some(h) = self.reader.take() {
            let _ = h.join();
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The frames in a backlog `chunk`: those that start in it, and the one it starts inside.
fn frames_queued(chunk: &[u8]) -> usize {
    let first = chunk
        .windows(FRAME_START.len())
        .position(|w| w == FRAME_START)
        .unwrap_or(chunk.len());
    frames_in(chunk) + usize::from(first > 32)
}

/// On a link that takes 2 kB/s to a terminal that answers where its cursor is (every
/// terminal does; DSR 6): the explorer asks after each frame and sends the next only when
/// the answer has come, so the backlog never holds more than two frames, from the first
/// screen on (which alone takes seconds), and a key's frame comes after at most one other
/// frame (the one on its way). Counted in frames and bytes, not seconds. (Paced only by how
/// its writes block, the explorer filled the pseudo-terminal's buffers first, some 20 kB,
/// and over SSH, whose buffers take megabytes, it would fill those.)
#[test]
fn on_a_2_kb_s_link_that_answers_the_backlog_never_exceeds_two_frames() {
    let mut t = SlowTerminal::start(true);
    // While the first screen is on its way, and later while the news comes.
    for (at, stall) in [(3, 4), (6, 4)] {
        thread::sleep(Duration::from_secs(at));
        let chunk = t.backlog_after(Duration::from_secs(stall));
        let frames = frames_queued(&chunk);
        assert!(
            frames <= 2,
            "{frames} frames ({} bytes) waited after a {stall} s stall",
            chunk.len()
        );
    }
    let between = t
        .before_effect_of(b"v", b"files at t")
        .expect("the key's frame never came");
    let frames = frames_in(&between);
    assert!(
        frames <= 1,
        "{frames} frames ({} bytes) were queued before the key's frame",
        between.len()
    );
    let got = t.received();
    assert!(
        questions_in(&got) >= 3 && frames_in(&got) >= 3,
        "the explorer did not ask after its frames: {} questions, {} frames",
        questions_in(&got),
        frames_in(&got)
    );
}

/// On a link that takes 2 kB/s to a terminal that does not answer where its cursor is: once
/// the explorer has seen the link (its first writes block), a key's frame comes after at
/// most one other frame (the one on its way), not behind a queue of them. Counted in
/// frames, not seconds. (Without the pacing, 2 frames, 2.7 kB, were queued before it when
/// this test was written.)
#[test]
fn on_a_2_kb_s_link_a_key_waits_behind_at_most_one_frame() {
    let mut t = SlowTerminal::start(false);
    // The first frames fill the terminal's buffers (some 20 kB) before a write blocks and
    // the explorer learns the link's rate; then they drain.
    thread::sleep(Duration::from_secs(40));
    let at_key = t.received().len();
    let between = t
        .before_effect_of(b"v", b"files at t")
        .expect("the key's frame never came");
    let frames = frames_in(&between);
    assert!(
        frames <= 1,
        "{frames} frames ({} bytes) were queued before the key's frame",
        between.len()
    );
    assert!(
        at_key > 40_000,
        "the link did not carry 2 kB/s: {at_key} bytes in 40 s"
    );
}

/// The screen a terminal of `rows`×`cols` shows after `out`, as text (a terminal emulator:
/// vt100).
fn screen_of(out: &[u8], rows: u16, cols: u16) -> String {
    let mut p = vt100::Parser::new(rows, cols, 0);
    p.process(out);
    p.screen().contents()
}

/// `screen` with each line's trailing blanks dropped.
fn trimmed(screen: &str) -> String {
    screen
        .lines()
        .map(str::trim_end)
        .collect::<Vec<_>>()
        .join("\n")
}

/// A class follows its lecturer: one explorer broadcasts (`--broadcast FILE`), one follows
/// (`--follow FILE`), each on its own 80×24 pseudo-terminal, drawn by a terminal emulator.
/// After each of five changes on the broadcaster (a field, a day, a what-if, a lesson
/// scene, a preset) the follower's screen equals the broadcaster's, but for the word
/// "following" in its header; `F` stops following (the follower looks around on its own)
/// and follows again.
#[test]
fn a_follower_draws_the_broadcasters_screen_after_each_change() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("class.pmx");
    let file_arg = file.to_str().unwrap();
    let (bm, bs) = open_pty();
    let mut lecturer = Explorer::spawn(
        &bs,
        bm,
        &[
            "explore",
            "--lesson",
            "isotropy-front",
            "--broadcast",
            file_arg,
        ],
    );
    lecturer.wait_for_output(b"\x1b[?1049h");
    let start = Instant::now();
    while !file.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "nothing broadcast"
        );
        thread::sleep(Duration::from_millis(50));
    }
    let (fm, fs) = open_pty();
    let mut student = Explorer::spawn(&fs, fm, &["explore", "--follow", file_arg]);
    student.wait_for_output(b"\x1b[?1049h");
    let screens = |a: &Explorer, b: &Explorer| {
        (
            trimmed(&screen_of(&a.output(), 24, 80)),
            trimmed(&screen_of(&b.output(), 24, 80).replacen(" │ following", "", 1)),
        )
    };
    // Waits until the broadcaster shows `mark`, then until both screens are equal.
    let same_after = |a: &Explorer, b: &Explorer, what: &str, mark: &str| {
        let start = Instant::now();
        loop {
            let (lect, stud) = screens(a, b);
            if lect.contains(mark) && lect == stud {
                eprintln!(
                    "after {what}: the screens are equal (found {} ms into the check, which looks every 200 ms)",
                    start.elapsed().as_millis()
                );
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "after {what}, the follower's screen is not the broadcaster's:\n{lect}\n---\n{stud}"
            );
            thread::sleep(Duration::from_millis(200));
        }
    };
    same_after(&lecturer, &student, "the start", "scene 1/7");
    let changes: [(&str, &[&[u8]], &str); 5] = [
        ("a field", &[b"h"], "heatmap φ_v"),
        ("a day", &[b"g", b"4\r"], "t = 4.00"),
        (
            "a what-if",
            &[b"e", b"\x1b[B\x1b[B\x1b[B\x1b[B\x1b[B", b"\x1b[D", b"\r"],
            "what-if run started",
        ),
        ("a lesson scene", &[b"\x1b[6~"], "scene 2/7"),
        ("a preset", &[b"]"], "loaded preset"),
    ];
    for (what, keys, mark) in changes {
        for k in keys {
            lecturer.type_keys(k);
            thread::sleep(Duration::from_millis(300));
        }
        same_after(&lecturer, &student, what, mark);
    }
    // `F`: the student looks around; the lecturer's next change does not reach them until
    // `F` again.
    student.type_keys(b"F");
    student.wait_for_output("paused following".as_bytes());
    student.type_keys(b"h");
    lecturer.type_keys(b"g");
    thread::sleep(Duration::from_millis(300));
    lecturer.type_keys(b"6\r");
    let start = Instant::now();
    while !screens(&lecturer, &student).0.contains("t = 6.00") {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the lecturer did not go to day 6"
        );
        thread::sleep(Duration::from_millis(100));
    }
    thread::sleep(Duration::from_secs(1));
    let (lect, stud) = screens(&lecturer, &student);
    assert_ne!(lect, stud.replacen(" │ paused following (F)", "", 1));
    student.type_keys(b"F");
    same_after(&lecturer, &student, "F again", "t = 6.00");
    for e in [&mut lecturer, &mut student] {
        e.type_keys(b"q");
        let status = e.wait_exit(Duration::from_secs(10));
        assert!(status.success(), "{status:?}");
    }
}
