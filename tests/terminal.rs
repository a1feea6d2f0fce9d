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
        let screen = Arc::new(Mutex::new(Vec::new()));
        let hang_up = Arc::new(AtomicBool::new(false));
        let (sink, stop) = (Arc::clone(&screen), Arc::clone(&hang_up));
        thread::spawn(move || {
            let mut buf = [0u8; 4096];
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
                    Ok(n) if n > 0 => sink.lock().unwrap().extend_from_slice(&buf[..n]),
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
    assert_eq!(e.output().len(), first.len(), "it drew while paused");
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

/// On a link that takes 2 kB/s (a terminal whose reader drains it so), at 160×40, where the
/// news at 4 frames a second needs more than that: once the explorer has seen the link
/// (its first writes block), a key's frame comes after at most one other frame (the one on
/// its way), not behind a queue of them. Counted in frames, not seconds. (Without the
/// pacing, 2 frames, 2.7 kB, were queued before it when this test was written.)
#[test]
fn on_a_2_kb_s_link_a_key_waits_behind_at_most_one_frame() {
    let (master, slave) = open_pty_sized(160, 40);
    let child = Command::new(env!("CARGO_BIN_EXE_poromix"))
        .args(["explore", "default"])
        .env("TERM", "xterm-256color")
        .env("LANG", "C.UTF-8")
        .env_remove("NO_COLOR")
        .env_remove("COLORTERM")
        .env_remove("LC_ALL")
        .env_remove("LC_CTYPE")
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave.try_clone().unwrap()))
        .spawn()
        .expect("poromix starts");
    let mut child = child;
    let mut reader = File::from(master);
    let mut keyboard = reader.try_clone().unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let stop = Arc::new(AtomicBool::new(false));
    let (sink, done) = (Arc::clone(&got), Arc::clone(&stop));
    // 100 bytes every 50 ms: 2 kB/s.
    let drain = thread::spawn(move || {
        let mut buf = [0u8; 100];
        while !done.load(Ordering::SeqCst) {
            thread::sleep(Duration::from_millis(50));
            let mut fd = libc::pollfd {
                fd: reader.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            };
            // SAFETY: one valid pollfd for the duration of the call.
            if unsafe { libc::poll(&mut fd, 1, 0) } <= 0 {
                continue;
            }
            match reader.read(&mut buf) {
                Ok(n) if n > 0 => sink.lock().unwrap().extend_from_slice(&buf[..n]),
                _ => break,
            }
        }
    });
    // The first frames fill the terminal's buffers (some 20 kB) before a write blocks and
    // the explorer learns the link's rate; then they drain.
    thread::sleep(Duration::from_secs(40));
    let at_key = got.lock().unwrap().len();
    keyboard.write_all(b"v").unwrap();
    // The profiles' title: the key's effect.
    let needle = b"files at t";
    let start = Instant::now();
    let found = loop {
        let out = got.lock().unwrap().clone();
        if let Some(i) = out[at_key..]
            .windows(needle.len())
            .position(|w| w == needle)
        {
            break Some((out, at_key + i));
        }
        if start.elapsed() > Duration::from_secs(30) {
            break None;
        }
        thread::sleep(Duration::from_millis(50));
    };
    keyboard.write_all(b"q").unwrap();
    stop.store(true, Ordering::SeqCst);
    let _ = drain.join();
    let _ = child.kill();
    let _ = child.wait();
    let (out, at) = found.expect("the key's frame never came");
    // The frame the key's effect is in starts at the last frame start before it.
    let frame = out[..at]
        .windows(FRAME_START.len())
        .rposition(|w| w == FRAME_START)
        .unwrap();
    let between = &out[at_key..frame];
    let frames = frames_in(between);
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
