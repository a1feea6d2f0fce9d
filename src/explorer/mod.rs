//! The explorer: a live terminal UI over the running simulation.
//!
//! Event-driven, in the style of ratatui's templates: a background [`worker`] owns the
//! [`Simulation`](crate::Simulation) and sends owned snapshots; an input thread forwards
//! key presses and resizes; both feed one channel the main loop sleeps on. The state and
//! its pure update function are in [`app`] (events in, commands out), the view in [`ui`].
//! The loop ([`Session`]) is generic over ratatui's `Backend` and over a [`Driver`] (where
//! events come from), so whole sessions run headless against `TestBackend` with a
//! synchronous, in-thread worker ([`SyncDriver`]) that the test steps explicitly.

pub mod app;
pub mod event;
pub mod history;
pub mod keymap;
pub mod knobs;
pub mod link;
pub mod overlays;
pub mod picture;
pub mod scale;
pub mod sgr;
pub mod share;
pub mod term;
pub mod theme;
pub mod ui;
pub mod worker;

pub use app::{App, Options};
pub use event::{Command, Event, SimCommand, SimEvent, Speed};
pub use theme::{ColorDepth, ColorMode, Palette, Theme};
pub use worker::Worker;

use crate::model::overrides::{self, Set};
use crate::presets::Preset;
use crossterm::event::{self as ct, KeyEventKind};
use crossterm::{ExecutableCommand, cursor, terminal};
use ratatui::Terminal;
use ratatui::backend::{Backend, CrosstermBackend};
use std::collections::VecDeque;
use std::error::Error;
use std::io;
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Where the loop's events come from and where simulation commands go.
pub trait Driver {
    /// Hands a command to the worker.
    fn send(&mut self, cmd: SimCommand);
    /// The next event, waiting for it; `None` when there will be no more.
    fn next(&mut self) -> Option<Event>;
    /// The next event if one is ready now.
    fn try_next(&mut self) -> Option<Event>;
    /// The next event, waiting for it at most `wait`.
    fn next_timeout(&mut self, wait: Duration) -> Waited;
}

/// What waiting for an event at most some time gave ([`Driver::next_timeout`]).
#[derive(Debug)]
pub enum Waited {
    /// An event.
    Event(Event),
    /// None came in time.
    Timeout,
    /// There will be no more.
    Closed,
}

/// The worker in the calling thread: commands take effect at once, steps happen only in
/// [`SyncDriver::advance`]. No clocks, no threads: sessions are deterministic.
#[derive(Debug)]
pub struct SyncDriver {
    /// The worker, for a test to look at.
    pub worker: Worker,
    queue: VecDeque<Event>,
}

impl SyncDriver {
    /// A driver over `worker`, with the worker's first events queued.
    pub fn new(worker: Worker) -> Self {
        let mut d = Self {
            worker,
            queue: VecDeque::new(),
        };
        d.collect();
        d
    }

    fn collect(&mut self) {
        self.queue
            .extend(self.worker.take_events().into_iter().map(Event::Sim));
    }

    /// Lets a running worker take up to `steps` steps (none while paused, finished or stopped).
    pub fn advance(&mut self, steps: usize) {
        for _ in 0..steps {
            if !self.worker.is_active() {
                break;
            }
            self.worker.advance();
        }
        self.collect();
    }

    /// Queues an event (a key, a resize) as if it came from the terminal.
    pub fn push(&mut self, ev: Event) {
        self.queue.push_back(ev);
    }
}

impl Driver for SyncDriver {
    fn send(&mut self, cmd: SimCommand) {
        if !self.worker.handle(cmd) {
            self.queue.push_back(Event::Sim(SimEvent::Gone));
        }
        self.collect();
    }

    fn next(&mut self) -> Option<Event> {
        self.queue.pop_front()
    }

    fn try_next(&mut self) -> Option<Event> {
        self.queue.pop_front()
    }

    /// No clocks: what is queued, else at once a timeout.
    fn next_timeout(&mut self, _: Duration) -> Waited {
        self.queue
            .pop_front()
            .map_or(Waited::Timeout, Waited::Event)
    }
}

/// Events the channel to the main loop holds (worker updates and keys): bounded, so that
/// a worker faster than the screen waits instead of piling up snapshots, and a key is
/// never more than this many events behind.
pub(crate) const EVENT_QUEUE: usize = 4;

/// The worker on its own thread, keys from an input thread, one channel to sleep on.
pub(crate) struct ThreadedDriver {
    commands: Sender<SimCommand>,
    events: Receiver<Event>,
    worker: Option<JoinHandle<()>>,
}

impl ThreadedDriver {
    /// Starts the worker thread, the thread that forwards `signals` (caught from before the
    /// terminal was taken: [`ending_signals`]) and the terminal input thread.
    /// With `acks`, the input thread asks the terminal about each frame written
    /// ([`link::Acks`]).
    /// With `follow`, a thread watches that file for a broadcasting explorer's screens
    /// ([`follow_watch`]).
    pub fn spawn(
        worker: Worker,
        signals: Signals,
        acks: Option<Arc<link::Acks>>,
        follow: Option<std::path::PathBuf>,
    ) -> io::Result<Self> {
        let (cmd_tx, cmd_rx) = mpsc::channel();
        let (ev_tx, ev_rx) = mpsc::sync_channel(EVENT_QUEUE);
        let handle = worker::spawn(worker, cmd_rx, ev_tx.clone())?;
        signal_loop(signals, ev_tx.clone())?;
        hangup_watch(ev_tx.clone())?;
        if let Some(path) = follow {
            follow_watch(path, ev_tx.clone())?;
        }
        std::thread::Builder::new()
            .name("poromix-input".into())
            .spawn(move || {
                if acks.is_none_or(|a| input_with_answers(&ev_tx, &a)) {
                    input_loop(&ev_tx);
                }
            })?;
        Ok(Self {
            commands: cmd_tx,
            events: ev_rx,
            worker: Some(handle),
        })
    }
}

/// Forwards terminal events; blocks in `read` (no polling), ends when the loop is gone.
/// When the terminal's input fails, the program quits instead of waiting (a hang-up is
/// seen by [`hangup_watch`]).
fn input_loop(tx: &SyncSender<Event>) {
    while let Ok(ev) = ct::read() {
        if !forward(tx, ev) {
            return;
        }
    }
    let _ = tx.send(Event::Terminate);
}

/// Sends a terminal event on to the loop (keys, resizes, the mouse but its bare motion,
/// which would wake the loop for nothing); false when the loop is gone.
fn forward(tx: &SyncSender<Event>, ev: ct::Event) -> bool {
    let ev = match ev {
        ct::Event::Key(k) if k.kind != KeyEventKind::Release => Event::Key(k),
        ct::Event::Resize(w, h) => Event::Resize(w, h),
        ct::Event::Mouse(m) if m.kind != ct::MouseEventKind::Moved => Event::Mouse(m),
        _ => return true,
    };
    tx.send(ev).is_ok()
}

/// [`input_loop`] for a terminal that answers: after each frame written ([`link::Acks`]) it
/// asks the terminal where its cursor is, and sends [`Event::Delivered`] with each answer
/// ([`link::Questions`]). It looks for new frames every [`link::GLANCE`] while frames or
/// keys come, and once a second otherwise (paused, it wakes once a second and sends
/// nothing). True when the terminal left a question unanswered for [`link::GIVE_UP`]: the
/// frames then stop waiting ([`Event::Delivered`] with `u64::MAX`) and [`input_loop`] takes
/// over; false when the loop is gone or the input ended.
fn input_with_answers(tx: &SyncSender<Event>, acks: &link::Acks) -> bool {
    let mut questions = link::Questions::default();
    let mut busy_until = Instant::now() + 2 * link::SLOWEST_FRAME;
    let mut seen = acks.written();
    loop {
        let written = acks.written();
        if written != seen {
            seen = written;
            busy_until = Instant::now() + 2 * link::SLOWEST_FRAME;
        }
        if questions.should_ask(written) {
            questions.asked(written, Instant::now());
            // Writes the question and waits up to 2 s for the oldest answer; the keys that
            // come meanwhile are kept, and forwarded below.
            match crossterm::cursor::position() {
                Ok(_) => {
                    if let Some(frames) = questions.answered()
                        && tx.send(Event::Delivered(frames)).is_err()
                    {
                        return false;
                    }
                }
                Err(_) if questions.waiting(Instant::now()) >= link::GIVE_UP => {
                    return tx.send(Event::Delivered(u64::MAX)).is_ok();
                }
                Err(_) => {}
            }
        }
        let wait = if questions.is_empty() && Instant::now() >= busy_until {
            link::SLOWEST_FRAME
        } else {
            link::GLANCE
        };
        match ct::poll(wait) {
            Ok(false) => {}
            Ok(true) => match ct::read() {
                Ok(ev) => {
                    busy_until = Instant::now() + 2 * link::SLOWEST_FRAME;
                    if !forward(tx, ev) {
                        return false;
                    }
                }
                Err(_) => break,
            },
            Err(_) => break,
        }
    }
    let _ = tx.send(Event::Terminate);
    false
}

impl Driver for ThreadedDriver {
    fn send(&mut self, cmd: SimCommand) {
        // A failed send means the worker is gone; its farewell event says so.
        let _ = self.commands.send(cmd);
    }

    fn next(&mut self) -> Option<Event> {
        self.events.recv().ok()
    }

    fn try_next(&mut self) -> Option<Event> {
        self.events.try_recv().ok()
    }

    fn next_timeout(&mut self, wait: Duration) -> Waited {
        match self.events.recv_timeout(wait) {
            Ok(ev) => Waited::Event(ev),
            Err(mpsc::RecvTimeoutError::Timeout) => Waited::Timeout,
            Err(mpsc::RecvTimeoutError::Disconnected) => Waited::Closed,
        }
    }
}

impl Drop for ThreadedDriver {
    fn drop(&mut self) {
        let _ = self.commands.send(SimCommand::Quit);
        // Close the event channel first: a worker blocked on a full queue then gets an
        // error instead of waiting for a loop that no longer reads.
        drop(std::mem::replace(&mut self.events, mpsc::sync_channel(0).1));
        if let Some(h) = self.worker.take() {
            let _ = h.join();
        }
    }
}

/// The loop: events into the app, its commands out to the driver or to the file system,
/// and a redraw whenever something changed (only from the newest snapshot).
pub struct Session<B: Backend, D: Driver> {
    /// The terminal drawn on.
    pub terminal: Terminal<B>,
    /// The explorer's state.
    pub app: App,
    /// Where events come from and simulation commands go.
    pub driver: D,
    /// Frames drawn so far.
    pub frames: u64,
    /// What Ctrl-Z / SIGTSTP does with the terminal (nothing for a test backend).
    pub on_suspend: fn(&mut Terminal<B>) -> io::Result<()>,
    /// What `M` does with the terminal: capture the mouse (true) or give it back (nothing
    /// for a test backend).
    pub on_mouse: fn(&mut Terminal<B>, bool) -> io::Result<()>,
    /// The shortest time between two frames drawn for the worker's news (`--fps`); what the
    /// user does is drawn at once. `None` draws every change as it comes (a test's session).
    /// A slow link widens it ([`link::Pacer`]).
    pub frame_interval: Option<Duration>,
    /// The pace of the frames of news on the link ([`link::Pacer`]).
    pub pacer: link::Pacer,
    /// The bytes written to the terminal so far, when the session counts them
    /// ([`link::Frames::counter`]): each frame's tell the pacer the link's rate.
    pub written: Option<std::sync::Arc<std::sync::atomic::AtomicU64>>,
    /// The frames written, for the input thread to ask the terminal about, when the terminal
    /// answers ([`link::Acks`]): then no frame is drawn while the last one is on its way.
    pub acks: Option<Arc<link::Acks>>,
    /// Frames written while [`Session::acks`] counts them, and those the terminal has taken.
    sent: u64,
    delivered: u64,
    /// Input came while a frame was on its way: drawn as soon as it has arrived.
    held_input: bool,
    /// The file rewritten with the screen's share string whenever it changes
    /// (`explore --broadcast`), and the string last written.
    pub broadcast: Option<std::path::PathBuf>,
    broadcast_last: String,
    last_frame: Option<Instant>,
    /// [`Session::written`] at the end of the last frame.
    written_before: u64,
    suspend_requested: bool,
    /// The file name the last `w` wrote its preset under.
    written_preset: Option<String>,
}

impl<B: Backend, D: Driver> Session<B, D>
where
    B::Error: Send + Sync + 'static,
{
    /// A session with no frame drawn yet and a suspension that does nothing.
    pub fn new(terminal: Terminal<B>, mut app: App, driver: D) -> Self {
        if let Ok(size) = terminal.size() {
            app.screen.size = (size.width, size.height);
        }
        Self {
            terminal,
            app,
            driver,
            frames: 0,
            on_suspend: |_| Ok(()),
            on_mouse: |_, _| Ok(()),
            frame_interval: None,
            pacer: link::Pacer::default(),
            written: None,
            acks: None,
            sent: 0,
            delivered: 0,
            held_input: false,
            broadcast: None,
            broadcast_last: String::new(),
            last_frame: None,
            written_before: 0,
            suspend_requested: false,
            written_preset: None,
        }
    }

    /// Feeds one event, then everything already waiting, and redraws if needed: at once
    /// after input, else when a frame is due ([`Session::frame_interval`]); a change not
    /// drawn yet waits for [`Session::run`] to draw it when its frame is due.
    pub fn handle(&mut self, ev: Event) -> Result<(), B::Error> {
        let mut input = ev.is_input();
        self.feed(ev);
        while !self.app.should_quit() {
            match self.driver.try_next() {
                Some(ev) => {
                    input |= ev.is_input();
                    self.feed(ev);
                }
                None => break,
            }
        }
        if self.in_flight() {
            self.held_input |= input;
        } else if input || std::mem::take(&mut self.held_input) || self.until_frame().is_zero() {
            self.draw_if_dirty()?;
        }
        Ok(())
    }

    /// True while the terminal has not taken the last frame written ([`Session::acks`]).
    fn in_flight(&self) -> bool {
        self.acks.is_some() && self.delivered < self.sent
    }

    /// How long until the next frame may be drawn for the worker's news (zero: now): the
    /// interval of `--fps`, widened by a slow link ([`Pacer::interval`]).
    fn until_frame(&self) -> Duration {
        match (self.frame_interval, self.last_frame) {
            (Some(interval), Some(last)) => self
                .pacer
                .interval(interval, Instant::now())
                .saturating_sub(last.elapsed()),
            _ => Duration::ZERO,
        }
    }

    fn feed(&mut self, ev: Event) {
        if let Event::Delivered(frames) = ev {
            self.delivered = self.delivered.max(frames);
            if frames == u64::MAX {
                // The terminal stopped answering: frames no longer wait for it.
                self.acks = None;
            }
            return;
        }
        for cmd in self.app.update(ev) {
            match cmd {
                Command::Sim(c) => self.driver.send(c),
                Command::WriteFile { path, text, params } => {
                    let res = write_new(&path, text.as_bytes())
                        .map(|written| {
                            self.app.written(&params);
                            self.written_preset = written
                                .file_name()
                                .map(|n| n.to_string_lossy().into_owned());
                            format!("wrote preset {}", written.display())
                        })
                        .map_err(|e| event::Failure::Write {
                            path: path.clone(),
                            reason: e.to_string(),
                        });
                    self.app.update(Event::Done(res));
                }
                Command::WriteShare { path, text } => {
                    let res = write_new(&path, format!("{text}\n").as_bytes())
                        .map(|written| {
                            format!(
                                "wrote {}: the share string below ({} characters; explore --open or snapshot --open rebuild this screen)",
                                written.display(),
                                text.chars().count()
                            )
                        })
                        .map_err(|e| event::Failure::Write {
                            path: path.clone(),
                            reason: e.to_string(),
                        });
                    self.app.update(Event::Done(res));
                }
                Command::WriteLesson { path, text } => {
                    // The lesson names the preset file as it was written, beside it.
                    let name = self.written_preset.clone().unwrap_or_default();
                    let text = text.replace(event::WRITTEN_PRESET, &name);
                    let res = write_new(&path, text.as_bytes())
                        .map(|written| {
                            format!(
                                "wrote the bookmarks as a lesson: {} (explore --lesson it)",
                                written.display()
                            )
                        })
                        .map_err(|e| event::Failure::Write {
                            path: path.clone(),
                            reason: e.to_string(),
                        });
                    self.app.update(Event::Done(res));
                }
                Command::Picture { path } => {
                    let res = self
                        .terminal
                        .size()
                        .map_err(|e| std::io::Error::other(e.to_string()))
                        .and_then(|size| {
                            let buf = picture::render(&self.app, size.width, size.height);
                            // By the name's format; an SVG for any other name.
                            let format =
                                picture::Format::from_path(&path).unwrap_or(picture::Format::Svg);
                            let bytes = picture::encode(&buf, self.app.screen.colors.theme, format)
                                .map_err(std::io::Error::other)?;
                            write_new(&path, &bytes)
                        })
                        .map(|written| format!("wrote picture {}", written.display()))
                        .map_err(|e| event::Failure::Write {
                            path: path.clone(),
                            reason: e.to_string(),
                        });
                    self.app.update(Event::Done(res));
                }
                Command::Suspend => self.suspend_requested = true,
                Command::Mouse(on) => {
                    if let Err(e) = (self.on_mouse)(&mut self.terminal, on) {
                        self.app
                            .update(Event::Done(Err(event::Failure::Mouse(e.to_string()))));
                    }
                }
                Command::Quit => {}
            }
        }
    }

    /// Redraws if the app changed since the last frame.
    pub fn draw_if_dirty(&mut self) -> Result<(), B::Error> {
        if self.app.take_dirty() {
            self.draw()?;
        }
        Ok(())
    }

    /// Redraws now. The frame is written whole before this returns: news that comes while
    /// the terminal takes it is drawn by the next frame, from the newest state (no frame
    /// waits behind another).
    pub fn draw(&mut self) -> Result<(), B::Error> {
        let app = &self.app;
        let mut drawn = app.screen.drawn;
        let start = Instant::now();
        let mut rendered = Duration::ZERO;
        self.terminal.draw(|f| {
            drawn = ui::render(app, f);
            rendered = start.elapsed();
        })?;
        // The rest of the draw: the diff and the writes, which block on a slow link.
        let now = Instant::now();
        let bytes = self.written.as_ref().map_or(0, |w| {
            let total = w.load(std::sync::atomic::Ordering::Relaxed);
            total - std::mem::replace(&mut self.written_before, total)
        });
        self.pacer.wrote(
            bytes,
            now.saturating_duration_since(start)
                .saturating_sub(rendered),
            now,
        );
        self.app.screen.drawn = drawn;
        self.frames += 1;
        if let Some(acks) = &self.acks {
            self.sent += 1;
            acks.wrote(self.sent);
        }
        self.held_input = false;
        self.last_frame = Some(Instant::now());
        self.broadcast();
        Ok(())
    }

    /// Rewrites the broadcast file ([`Session::broadcast`]) atomically when the screen's
    /// share string changed (while the run runs, only what the user does changes it: its
    /// followers run along); a failure is said once, and tried again at the next change.
    fn broadcast(&mut self) {
        let Some(path) = &self.broadcast else {
            return;
        };
        let text = share::encode(&self.app.share(true));
        if text == self.broadcast_last {
            return;
        }
        let res = crate::artifacts::atomic::write_atomic(path, format!("{text}\n").as_bytes());
        self.broadcast_last = text;
        if let Err(e) = res {
            let path = path.clone();
            self.app.update(Event::Done(Err(event::Failure::Write {
                path,
                reason: e.to_string(),
            })));
        }
    }

    /// Runs until the user quits or the events end. Paused, it sleeps on the next event;
    /// with news not drawn yet, it sleeps at most until that frame is due.
    pub fn run(&mut self) -> Result<(), Box<dyn Error>> {
        self.draw()?;
        while !self.app.should_quit() {
            let ev = if self.app.is_dirty() && !self.in_flight() {
                match self.driver.next_timeout(self.until_frame()) {
                    Waited::Event(ev) => ev,
                    Waited::Timeout => {
                        self.draw_if_dirty()?;
                        continue;
                    }
                    Waited::Closed => break,
                }
            } else {
                let Some(ev) = self.driver.next() else { break };
                ev
            };
            self.handle(ev)?;
            if std::mem::take(&mut self.suspend_requested) {
                self.settle();
                (self.on_suspend)(&mut self.terminal)?;
                // Everything again (`clear` would ask the terminal for the cursor, whose
                // answer the input thread reads first).
                let size = self.terminal.size()?;
                self.terminal
                    .resize(ratatui::layout::Rect::new(0, 0, size.width, size.height))?;
                self.draw()?;
            }
        }
        self.settle();
        if self.app.worker_gone() {
            return Err("the simulation worker ended unexpectedly".into());
        }
        Ok(())
    }

    /// Waits a little (half a second at most) for the terminal to answer about the last
    /// frame, so that its answer does not come after the terminal is given back (at the end
    /// or on Ctrl-Z: it would show at the shell's prompt).
    fn settle(&mut self) {
        let until = Instant::now() + link::SLOWEST_FRAME / 2;
        while self.in_flight() {
            let left = until.saturating_duration_since(Instant::now());
            match self.driver.next_timeout(left) {
                // What else comes meanwhile is taken in too (news, keys), not lost.
                Waited::Event(ev) => self.feed(ev),
                _ => break,
            }
            if left.is_zero() {
                break;
            }
        }
    }
}

/// Writes `bytes` to `path` (its folder made first) atomically, or beside it under a free
/// name when it is taken; the path written.
fn write_new(path: &std::path::Path, bytes: &[u8]) -> io::Result<std::path::PathBuf> {
    path.parent()
        .map_or(Ok(()), std::fs::create_dir_all)
        .and_then(|()| crate::artifacts::atomic::write_atomic_new(path, bytes))
}

/// The explorer's terminal: crossterm on stdout, each frame written whole and counted
/// ([`link::Frames`]), the 16 basic colours written as SGR 30–37 / 90–97 in 16-colour mode
/// ([`sgr::Basic16`]).
type Tty = Terminal<CrosstermBackend<link::Frames<sgr::Basic16<io::Stdout>>>>;

/// Gives the terminal back, stops the process (SIGSTOP, as the shell's job control
/// expects after Ctrl-Z), and on `fg` takes the terminal again.
fn suspend_crossterm(_: &mut Tty) -> io::Result<()> {
    restore_terminal();
    signal_hook::low_level::raise(signal_hook::consts::SIGSTOP)?;
    // Resumed by SIGCONT.
    take_terminal()
}

/// The explorer's catch of the signals that end a program (and SIGTSTP).
pub(crate) type Signals = signal_hook::iterator::Signals;

/// Catches the signals that end a program (and SIGTSTP) from now on: taken before the
/// terminal is (raw mode, the alternate screen), so that no signal can end the program
/// between the two with the terminal left raw.
pub(crate) fn ending_signals() -> io::Result<Signals> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP, SIGUSR1};
    Signals::new([SIGTERM, SIGHUP, SIGINT, SIGQUIT, SIGUSR1, SIGTSTP])
}

/// Forwards the caught `signals` as events, so that the loop quits (or suspends) through its
/// normal path and the terminal is restored.
fn signal_loop(mut signals: Signals, tx: SyncSender<Event>) -> io::Result<()> {
    use signal_hook::consts::SIGTSTP;
    std::thread::Builder::new()
        .name("poromix-signals".into())
        .spawn(move || {
            for sig in signals.forever() {
                let ev = if sig == SIGTSTP {
                    Event::Suspend
                } else {
                    Event::Terminate
                };
                if tx.send(ev).is_err() {
                    return;
                }
            }
        })?;
    Ok(())
}

/// Quits the program when the terminal hangs up (its other end closed: an SSH session or a
/// terminal window gone). The thread sleeps in poll(2) on standard input, which the explorer
/// requires to be the terminal, asking for no event, so only a hang-up or an error wakes it.
/// crossterm cannot say so itself: its reader retries a hung-up terminal's EIO forever.
/// How often the followed file is looked at: 4 times a second.
pub const FOLLOW_POLL: Duration = Duration::from_millis(250);

/// Sends the followed file's text ([`Event::Shared`]) whenever it changed: its
/// modification time, length and inode are looked at every [`FOLLOW_POLL`] (no inotify:
/// the file may sit on a shared folder, where only polling sees another machine's writes).
/// The broadcaster replaces it atomically, so a read sees a whole string.
fn follow_watch(path: std::path::PathBuf, tx: SyncSender<Event>) -> io::Result<()> {
    use std::os::unix::fs::MetadataExt as _;
    std::thread::Builder::new()
        .name("poromix-follow".into())
        .spawn(move || {
            let mut seen = None;
            let mut last = String::new();
            loop {
                if let Ok(m) = std::fs::metadata(&path) {
                    let stamp = (m.modified().ok(), m.len(), m.ino());
                    if seen != Some(stamp) {
                        seen = Some(stamp);
                        if let Ok(text) = std::fs::read_to_string(&path)
                            && text != last
                        {
                            last.clone_from(&text);
                            if tx.send(Event::Shared(text)).is_err() {
                                return;
                            }
                        }
                    }
                }
                std::thread::sleep(FOLLOW_POLL);
            }
        })?;
    Ok(())
}

fn hangup_watch(tx: SyncSender<Event>) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    let fd = io::stdin().as_raw_fd();
    std::thread::Builder::new()
        .name("poromix-hangup".into())
        .spawn(move || {
            loop {
                let mut p = libc::pollfd {
                    fd,
                    events: 0,
                    revents: 0,
                };
                // SAFETY: one valid pollfd for the duration of the call.
                let rc = unsafe { libc::poll(&mut p, 1, -1) };
                if rc < 0 {
                    if io::Error::last_os_error().kind() == io::ErrorKind::Interrupted {
                        continue;
                    }
                    return;
                }
                if p.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
                    let _ = tx.send(Event::Terminate);
                    return;
                }
            }
        })?;
    Ok(())
}

/// Takes the terminal back after a suspension: raw mode and the alternate screen, as
/// `ratatui::try_init` set them (the cursor is hidden again by the next draw).
fn take_terminal() -> io::Result<()> {
    terminal::enable_raw_mode()?;
    io::stdout().execute(terminal::EnterAlternateScreen)?;
    if MOUSE.load(std::sync::atomic::Ordering::Relaxed) {
        io::stdout().execute(ct::EnableMouseCapture)?;
    }
    Ok(())
}

/// Captures the mouse (`on`) or gives it back to the terminal, and remembers which for a
/// suspension ([`MOUSE`]).
fn mouse_crossterm(_: &mut Tty, on: bool) -> io::Result<()> {
    MOUSE.store(on, std::sync::atomic::Ordering::Relaxed);
    if on {
        io::stdout().execute(ct::EnableMouseCapture)?;
    } else {
        io::stdout().execute(ct::DisableMouseCapture)?;
    }
    Ok(())
}

/// Whether this process's explorer captures the mouse (set by [`run`] and by `M`, read
/// when the terminal is taken back after a suspension).
static MOUSE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Gives the terminal back: ratatui's restore (raw mode off, the main screen) and the
/// cursor. Errors are ignored: a terminal that is gone has nothing to give back, and
/// saying so on it would fail too.
fn restore_terminal() {
    // Mouse capture off whether or not it was on (harmless when it was not).
    let _ = io::stdout().execute(ct::DisableMouseCapture);
    let _ = ratatui::try_restore();
    let _ = io::stdout().execute(cursor::Show);
}

/// Restores the terminal when dropped: every exit path of [`run`] after
/// `ratatui::try_init` (whose panic hook covers a panic).
struct Restore;

impl Drop for Restore {
    fn drop(&mut self) {
        restore_terminal();
    }
}

/// What the explorer opens on: a preset with the session's changes, and a lesson to step
/// through or a run to compare with.
#[derive(Debug, Clone)]
pub struct Opening {
    /// The preset (a lesson's first scene's, when there is a lesson).
    pub preset: Preset,
    /// Changes applied to every preset the session loads (`--set`).
    pub sets: Vec<Set>,
    /// A lesson (`--lesson`): the explorer opens on its first scene.
    pub lesson: Option<crate::lesson::Lesson>,
    /// A preset run beside each one (`--compare`), the `--set`s applied to it too.
    pub compare: Option<Preset>,
    /// The lesson's scene it opens on (from 0).
    pub scene: usize,
    /// A screen to open (`--open`, or the followed file's at the start): its run, lesson,
    /// view and day, over the four above (which it was made from).
    pub share: Option<share::Opened>,
    /// Rewrite this file with the screen's share string whenever it changes
    /// (`--broadcast`).
    pub broadcast: Option<std::path::PathBuf>,
    /// Follow the explorer that broadcasts to this file (`--follow`).
    pub follow: Option<std::path::PathBuf>,
}

/// How the explorer meets its terminal (`explore`'s flags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Launch {
    /// The background [default: from `COLORFGBG`, else dark].
    pub theme: Option<Theme>,
    /// The colour depth [default: from the environment, [`ColorMode::detect`]].
    pub colors: Option<ColorMode>,
    /// Everything in pure ASCII (also without it when the locale is not UTF-8).
    pub ascii: bool,
    /// Capture the mouse from the start (`--mouse`; off by default, so that the terminal
    /// selects and copies text; `M` switches it).
    pub mouse: bool,
    /// The most frames a second drawn for the simulation's news (keys are drawn at once).
    pub fps: u32,
    /// Start paused at t = 0 (`space` starts the run).
    pub paused: bool,
}

/// The default of [`Launch::fps`]: 4 frames a second send under 4 kB/s at 120×36 (measured
/// with the default preset at the default speed: 3.9 kB/s, against 6.1 kB/s at 10 frames a
/// second and 10.2 kB/s uncapped), so that a class of 30 on one SSH server stays within
/// 1 Mbit/s; `--fps` up to 60 for a smoother picture on a fast link.
pub const DEFAULT_FPS: u32 = 4;

impl Default for Launch {
    fn default() -> Self {
        Self {
            theme: None,
            colors: None,
            ascii: false,
            mouse: false,
            fps: DEFAULT_FPS,
            paused: false,
        }
    }
}

/// Opens the explorer on `preset` in this terminal and runs until the user quits, with
/// `sets` applied to every preset the session loads (`explore --set`: each is a what-if
/// run). Changes that do not apply to `preset` are an error before the terminal is
/// touched.
pub fn run(opening: Opening, launch: &Launch) -> Result<(), Box<dyn Error>> {
    let Opening {
        preset,
        sets,
        lesson,
        compare,
        scene,
        share,
        broadcast,
        follow,
    } = opening;
    let params = overrides::apply(&preset.params, &sets)?;
    if let Some(refused) = crate::sim::cost::refusal(&params) {
        return Err(format!("{}: {refused}", preset.name).into());
    }
    if let Some(c) = &compare {
        let cp =
            overrides::apply(&c.params, &sets).map_err(|e| format!("--compare {}: {e}", c.name))?;
        if let Some(refused) = crate::sim::cost::refusal(&cp) {
            return Err(format!("--compare {}: {refused}", c.name).into());
        }
    }
    let options = Options {
        colors: launch.colors.unwrap_or_else(ColorMode::detect),
        theme: launch.theme.unwrap_or_else(Theme::detect),
        // A locale whose characters are not UTF-8 (LANG=C, LC_ALL=POSIX) gets ASCII.
        ascii: launch.ascii || !term::utf8_environment(),
        paused: launch.paused || lesson.is_some(),
        sets,
        lesson,
        scene,
        compare,
        mouse: launch.mouse,
        ..Options::default()
    };
    let mouse = launch.mouse;
    let mut app = App::new(preset, options);
    if let Some(o) = &share {
        app.set_up_share(o);
    }
    app.following = follow.clone().map(|file| app::Following {
        file,
        on: true,
        latest: None,
        message: None,
    });
    let worker = app.worker(app.paused, Speed::LADDER[app.control.speed_index])?;
    let signals = ending_signals()?;
    let guard = Restore;
    // Raw mode, the alternate screen and the panic hook that restores them, as ratatui
    // sets them up; then a terminal on stdout through the 16-colour rewriting.
    drop(ratatui::try_init()?);
    let basic16 = app.screen.colors.mode == ColorMode::Ansi16;
    let frames = link::Frames::new(sgr::Basic16::new(io::stdout(), basic16));
    let written = frames.counter();
    let terminal: Tty = Terminal::new(CrosstermBackend::new(frames))?;
    // Does the terminal answer where its cursor is (DSR 6)? Asked once before the first
    // frame, so that the answer takes one round trip, not a whole screen's time on a slow
    // link; a terminal that does not answer within 2 s gets frames paced by how its writes
    // block ([`link::Pacer`]) instead.
    let acks = crossterm::cursor::position()
        .is_ok()
        .then(|| Arc::new(link::Acks::default()));
    let driver = ThreadedDriver::spawn(worker, signals, acks.clone(), follow)?;
    let mut session = Session::new(terminal, app, driver);
    session.written = Some(written);
    session.acks = acks;
    session.broadcast = broadcast;
    if mouse {
        mouse_crossterm(&mut session.terminal, true)?;
    }
    session.on_suspend = suspend_crossterm;
    session.on_mouse = mouse_crossterm;
    session.frame_interval = Some(Duration::from_secs_f64(1.0 / f64::from(launch.fps.max(1))));
    let result = session.run();
    let Session {
        mut terminal,
        driver,
        ..
    } = session;
    drop(driver);
    // ratatui's `Terminal` shows the cursor when dropped and, when it cannot (the terminal
    // hung up), prints that with `eprintln!`, which panics on the same dead terminal. Show
    // it here; a terminal that is gone has nothing to give back.
    if terminal.show_cursor().is_err() {
        std::mem::forget(terminal);
    }
    drop(guard);
    result
}
