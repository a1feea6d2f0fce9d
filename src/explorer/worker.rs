//! The simulation worker: owns the [`Simulation`] and the run's CSV [`Recorder`], obeys
//! [`SimCommand`]s and reports owned [`Snapshot`]s. The core ([`Worker`]) is synchronous and knows no clocks, so tests
//! drive it step by step; [`spawn`] runs it on a background thread at a given speed.

use super::event::{ContinueError, Event, Failure, SimCommand, SimEvent, Speed};
use super::history::Stride;
use crate::model::params::Params;
use crate::model::schema::{Key, Value};
use crate::sim::observe::Driver;
use crate::sim::{Observer, SetupError, Simulation, Snapshot, SolverError, StepStats};
use crate::study::output::{FieldGrid, Recorder};
use crate::study::runner::RunOutcome;
use crate::study::series::Series;
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Hours between the full-field rows `s` saves (as `poromix run` does by default).
pub const FIELD_EVERY_HOURS: f64 = 6.0;

/// The UI gets at most one update per this interval (~30 a second).
pub(crate) const FRAME: Duration = Duration::from_millis(33);

/// A simulation with its run state, and the events not yet handed out. It drives the run
/// with the driver `poromix run` uses ([`Driver`]), one step at a time, with the run's
/// recorder, series and statistics as observers, and the feed of what the UI is sent.
#[derive(Debug)]
pub struct Worker {
    params: Params,
    sim: Simulation,
    epoch: u64,
    paused: bool,
    /// Finished or stopped by the solver: nothing more to advance until a restart.
    done: bool,
    speed: Speed,
    /// The run's driver: its solver time and stop.
    driver: Driver,
    /// Every state of the current run, as `probe.csv` and `fields.csv` rows (bounded in
    /// memory: it spills to temporary files).
    recorder: Recorder,
    /// The run's probe history and step statistics, for the summary `s` saves.
    series: Series,
    stats: StepStats,
    /// What the UI is sent of the run.
    feed: Feed,
    out: Vec<SimEvent>,
    /// Pause at the first step at or after this day ([`SimCommand::RunTo`]).
    run_to: Option<f64>,
    /// The compared run, stepped to the main run's time after each of its steps.
    compare: Option<Lane>,
}

/// What the UI is sent of a run (an observer of every step): the states its
/// [`History`](super::history::History) keeps ([`Stride`]), those that apply protocol
/// steps (the history keeps every change), and at each update the newest state, which
/// the header and the live probe show.
#[derive(Debug, Default)]
struct Feed {
    /// The steps the UI's history keeps.
    stride: Stride,
    /// The states to send, oldest first.
    batch: Vec<Snapshot>,
    /// The newest state, when it is not the last of `batch` (its storage reused).
    newest: Snapshot,
    /// True when `newest` is to be sent after `batch`.
    pending: bool,
}

impl Observer for Feed {
    fn observe(&mut self, s: &Snapshot) -> std::io::Result<()> {
        let kept = self.stride.keeps(s.step);
        if kept {
            self.stride.keep();
        }
        if kept || !s.changes.is_empty() {
            self.batch.push(s.clone());
            self.pending = false;
        } else {
            self.newest.clone_from(s);
            self.pending = true;
        }
        Ok(())
    }
}

impl Feed {
    /// True when there is something to send.
    fn has_output(&self) -> bool {
        self.pending || !self.batch.is_empty()
    }

    /// The states to send, oldest first, the newest last.
    fn take(&mut self) -> Vec<Snapshot> {
        let mut out = std::mem::take(&mut self.batch);
        if std::mem::take(&mut self.pending) {
            out.push(self.newest.clone());
        }
        out
    }
}

/// A second run beside the main one ([`SimCommand::SetCompare`]), driven as the main one.
#[derive(Debug)]
struct Lane {
    params: Params,
    sim: Simulation,
    driver: Driver,
    /// Finished or stopped.
    done: bool,
    feed: Feed,
    stopped: Option<SolverError>,
}

impl Lane {
    fn new(params: Params) -> Result<Self, SetupError> {
        let sim = Simulation::new(params.clone())?;
        let mut feed = Feed::default();
        // The feed keeps everything in memory: it never fails.
        let driver = Driver::start(&sim, &mut [&mut feed]).unwrap_or_default();
        Ok(Self {
            params,
            sim,
            driver,
            done: false,
            feed,
            stopped: None,
        })
    }

    /// Steps until its time reaches `t_days` (or its end, or its solver gives up).
    fn catch_up(&mut self, t_days: f64) {
        while !self.done && self.sim.time_days() < t_days - 1e-9 {
            self.step();
        }
    }

    fn step(&mut self) {
        if self.driver.is_over(&self.sim) {
            self.done = true;
            return;
        }
        let _ = self.driver.step(&mut self.sim, &mut [&mut self.feed]);
        self.done = self.driver.is_over(&self.sim);
        self.stopped = self.driver.stop().cloned();
    }
}

impl Worker {
    /// A worker at t = 0 of `params` (epoch 0); the t = 0 state is its first update.
    pub fn new(params: Params, paused: bool, speed: Speed) -> Result<Self, SetupError> {
        let sim = Simulation::new(params.clone())?;
        let mut w = Self {
            recorder: recorder_for(&params),
            series: Series::default(),
            stats: StepStats::new(),
            params,
            sim,
            epoch: 0,
            paused,
            done: false,
            speed,
            driver: Driver::default(),
            feed: Feed::default(),
            out: Vec::new(),
            run_to: None,
            compare: None,
        };
        w.start_run();
        Ok(w)
    }

    /// The current run's recorded rows.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// Empty records for a run of [`Self::params`] from t = 0, and the driver's start: the
    /// observers see the current state.
    fn start_run(&mut self) {
        let p = &self.params;
        self.recorder = recorder_for(p);
        let grid = FieldGrid::new(FIELD_EVERY_HOURS, p.time.dt_hours);
        self.series = Series::new("explorer", p.time.end_days, p.culture.c_ext, grid).bounded();
        self.stats = StepStats::new();
        self.feed = Feed::default();
        // The observers keep what they see in memory, or spill it to temporary files (a
        // spill that fails is reported when the run is saved, `Recorder::write_csvs`):
        // none of them fails.
        let observers: &mut [&mut dyn Observer] = &mut [
            &mut self.recorder,
            &mut self.series,
            &mut self.stats,
            &mut self.feed,
        ];
        self.driver = Driver::start(&self.sim, observers).unwrap_or_default();
    }

    /// Takes one step of the main run through its driver.
    fn step_main(&mut self) {
        let observers: &mut [&mut dyn Observer] = &mut [
            &mut self.recorder,
            &mut self.series,
            &mut self.stats,
            &mut self.feed,
        ];
        let _ = self.driver.step(&mut self.sim, observers);
        if self.driver.is_over(&self.sim) {
            let _ = self.driver.finish(&self.sim, observers);
        }
    }

    /// The summary of the run so far, as `poromix run` writes it: `completed` only once
    /// the run reached its end (a run saved midway says where it was), the wall and solver
    /// times those of the worker's steps (a session's pauses are not the run's).
    fn summary(&self, preset: &str, overrides: &[String]) -> crate::artifacts::summary::Summary {
        let outcome = RunOutcome::driven(
            preset,
            self.params.clone(),
            &self.sim,
            (self.series.clone(), self.stats.clone()),
            self.driver.end(&self.sim),
            FIELD_EVERY_HOURS,
        );
        let mut summary = outcome.summary("explorer", overrides);
        if !self.sim.is_finished() && self.driver.stop().is_none() {
            summary.completed = false;
            summary.warnings.push(format!(
                "saved from the explorer at day {} of {}: the run had not reached its end",
                self.sim.time_days(),
                self.params.time.end_days
            ));
        }
        summary
    }

    /// Writes the recorded run into a new folder `out_dir/STEM-stepN` (or `-2`, `-3`, …
    /// when that is taken: an earlier save is never overwritten), locked and committed as
    /// a set, so two explorers saving at once never mix their files.
    fn save_run(
        &mut self,
        out_dir: &std::path::Path,
        stem: &str,
        (preset, overrides): (&str, &[String]),
    ) -> Result<String, Failure> {
        let base = format!("{stem}-step{}", self.sim.steps());
        let rows = self.recorder.probe_rows();
        let (_lock, staged) =
            crate::artifacts::atomic::new_folder(out_dir, &base).map_err(|e| Failure::Save {
                path: out_dir.join(&base),
                reason: e.to_string(),
            })?;
        let dir = staged.target().to_path_buf();
        let summary = self
            .summary(preset, overrides)
            .to_json()
            .map_err(std::io::Error::other);
        self.recorder
            .write_csvs(&staged)
            .and_then(|()| {
                use std::io::Write as _;
                staged
                    .file(crate::artifacts::names::SUMMARY_JSON)?
                    .write_all(summary?.as_bytes())
            })
            .and_then(|()| staged.commit())
            .map(|()| {
                format!(
                    "saved probe.csv ({rows} rows) and fields.csv in {}",
                    dir.display()
                )
            })
            .map_err(|e| Failure::Save {
                path: dir.clone(),
                reason: e.to_string(),
            })
    }

    /// True while it should advance on its own (running, not finished, not stopped).
    pub fn is_active(&self) -> bool {
        (!self.paused || self.run_to.is_some()) && !self.all_done()
    }

    /// Nothing more to step: the main run and the compared one finished or stopped.
    fn all_done(&self) -> bool {
        self.done && self.compare.as_ref().is_none_or(|l| l.done)
    }

    /// The speed it steps at: as fast as it goes while running to a day.
    pub(crate) fn effective_speed(&self) -> Speed {
        if self.run_to.is_some() {
            Speed::Max
        } else {
            self.speed
        }
    }

    /// The current speed.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// The current epoch (restarts so far).
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// True when there are events to hand out.
    pub(crate) fn has_output(&self) -> bool {
        self.feed.has_output()
            || !self.out.is_empty()
            || self
                .compare
                .as_ref()
                .is_some_and(|l| l.feed.has_output() || l.stopped.is_some())
    }

    /// Obeys one command; false on [`SimCommand::Quit`].
    pub fn handle(&mut self, cmd: SimCommand) -> bool {
        match cmd {
            SimCommand::Pause => {
                self.paused = true;
                self.run_to = None;
            }
            SimCommand::Resume => {
                self.paused = false;
                self.run_to = None;
            }
            SimCommand::RunTo(day) => {
                self.run_to = Some(day);
                self.check_arrival();
            }
            SimCommand::SetCompare(params) => {
                self.compare = None;
                let main = self.params.clone();
                self.restart(main);
                if let Some(p) = params {
                    self.set_lane(*p);
                }
            }
            SimCommand::Step(n) => {
                for _ in 0..n {
                    self.advance();
                }
            }
            SimCommand::Reset => self.restart(self.params.clone()),
            SimCommand::Load(preset) => self.restart(preset.params),
            SimCommand::SetParams(params) => self.restart(*params),
            SimCommand::Continue(set) => {
                let result = self.continue_with(set);
                self.emit(SimEvent::Continued {
                    epoch: self.epoch,
                    result,
                });
            }
            SimCommand::SetSpeed(s) => self.speed = s,
            SimCommand::SaveRun {
                out_dir,
                stem,
                preset,
                overrides,
            } => {
                let result = self.save_run(&out_dir, &stem, (&preset, &overrides));
                self.emit(SimEvent::Saved(result));
            }
            SimCommand::Quit => return false,
        }
        true
    }

    /// Starts `params` from t = 0 in a new epoch; refused parameters restart the old ones.
    fn restart(&mut self, params: Params) {
        self.epoch += 1;
        self.done = false;
        self.run_to = None;
        if let Some(lane) = self.compare.take() {
            self.set_lane(lane.params);
        }
        match Simulation::new(params.clone()) {
            Ok(sim) => {
                self.sim = sim;
                self.params = params;
            }
            Err(error) => {
                self.out.push(SimEvent::Invalid {
                    epoch: self.epoch,
                    error,
                    running: Box::new(self.params.clone()),
                });
                // The old parameters were accepted once, so they are accepted again.
                if let Ok(sim) = Simulation::new(self.params.clone()) {
                    self.sim = sim;
                }
            }
        }
        self.start_run();
    }

    /// Adds `set` as a protocol step at the current day and lets the simulation continue
    /// with it from its current state ([`Simulation::adopt_protocol`]); the run's
    /// parameters then hold the step, so a reset replays it.
    fn continue_with(
        &mut self,
        set: std::collections::BTreeMap<Key, Value>,
    ) -> Result<(Box<Params>, f64), ContinueError> {
        if self.done {
            return Err(if self.sim.is_finished() {
                ContinueError::AtTheEnd
            } else {
                ContinueError::Stopped
            });
        }
        let day = self.sim.time_days();
        let mut params = self.params.clone();
        let set = set
            .into_iter()
            .map(|(k, v)| (k.name().to_string(), v.to_toml()));
        crate::model::protocol::add_step(&mut params.protocol, day, set);
        self.sim.adopt_protocol(params.clone())?;
        self.params = params.clone();
        Ok((Box::new(params), day))
    }

    /// Starts a compared run of `params` from t = 0 (refused parameters: none, said as
    /// a stopped compared run).
    fn set_lane(&mut self, params: Params) {
        match Lane::new(params) {
            Ok(lane) => self.compare = Some(lane),
            Err(e) => self
                .out
                .push(SimEvent::Saved(Err(Failure::CompareStart(e)))),
        }
    }

    /// Pauses once the run reached the day it runs to (the compared run too).
    fn check_arrival(&mut self) {
        if let Some(day) = self.run_to {
            let t = self.sim.time_days();
            if self.done || t >= day - 1e-9 {
                if let Some(lane) = &mut self.compare {
                    lane.catch_up(t.min(day));
                }
                self.run_to = None;
                self.paused = true;
            }
        }
    }

    /// Pushes a status event after the snapshots that precede it.
    fn emit(&mut self, ev: SimEvent) {
        self.flush_batch();
        self.out.push(ev);
    }

    fn flush_batch(&mut self) {
        if let Some(lane) = &mut self.compare
            && (lane.feed.has_output() || lane.stopped.is_some())
        {
            self.out.push(SimEvent::Compare {
                epoch: self.epoch,
                snapshots: lane.feed.take(),
                stopped: lane.stopped.take(),
            });
        }
        if self.feed.has_output() {
            let snapshots = self.feed.take();
            self.out.push(SimEvent::Update {
                epoch: self.epoch,
                snapshots,
            });
        }
    }

    /// Takes one step (if not finished or stopped), keeping its snapshot for the next update.
    pub fn advance(&mut self) {
        if self.done {
            // The compared run goes on to its own end.
            if let Some(lane) = &mut self.compare {
                lane.step();
            }
            return;
        }
        self.advance_main();
        let t = self.sim.time_days();
        if let Some(lane) = &mut self.compare {
            lane.catch_up(t);
        }
        self.check_arrival();
    }

    fn advance_main(&mut self) {
        if self.sim.is_finished() {
            self.done = true;
            self.emit(SimEvent::Finished { epoch: self.epoch });
            return;
        }
        self.step_main();
        if let Some(error) = self.driver.stop().cloned() {
            self.done = true;
            self.emit(SimEvent::Stopped {
                epoch: self.epoch,
                error,
            });
        } else if self.sim.is_finished() {
            self.done = true;
            self.emit(SimEvent::Finished { epoch: self.epoch });
        }
    }

    /// Hands out every pending event, oldest first.
    pub fn take_events(&mut self) -> Vec<SimEvent> {
        self.flush_batch();
        std::mem::take(&mut self.out)
    }
}

/// An empty recorder for a run of `params`, full fields every [`FIELD_EVERY_HOURS`].
fn recorder_for(params: &Params) -> Recorder {
    Recorder::spilling(FieldGrid::new(FIELD_EVERY_HOURS, params.time.dt_hours))
}

/// Sends `SimEvent::Gone` when the worker thread ends, however it ends.
struct Farewell(SyncSender<Event>);

impl Drop for Farewell {
    fn drop(&mut self) {
        let _ = self.0.send(Event::Sim(SimEvent::Gone));
    }
}

/// Runs `worker` on a thread: commands come in on `commands`, events go out on `events`.
/// While paused, finished or stopped the thread sleeps on the command channel. `events`
/// is bounded: when the UI falls behind, the worker waits for it (the simulation never
/// runs ahead of what can be shown, so no backlog builds up).
pub fn spawn(
    worker: Worker,
    commands: Receiver<SimCommand>,
    events: SyncSender<Event>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("poromix-worker".into())
        .spawn(move || run(worker, &commands, &events))
}

/// Lowers the calling thread's scheduling priority by [`MAX_SPEED_NICENESS`] (on Linux,
/// nice values are per thread): the worker at full speed then yields the cores to the
/// screen, the user's shell and, on a shared server, the other users' explorers. A lower
/// priority cannot be raised again without privileges, so it stays for the session.
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: nice(2) takes an int and touches only the calling thread's priority.
    unsafe {
        libc::nice(MAX_SPEED_NICENESS);
    }
}

/// How much the worker lowers its priority once it runs as fast as the solver goes.
pub(crate) const MAX_SPEED_NICENESS: i32 = 10;

fn run(mut w: Worker, commands: &Receiver<SimCommand>, events: &SyncSender<Event>) {
    let _farewell = Farewell(events.clone());
    let mut lowered = false;
    let mut last_send: Option<Instant> = None;
    let mut next_step = Instant::now();
    loop {
        let due = last_send.is_none_or(|t| t.elapsed() >= FRAME);
        if w.has_output() && (due || !w.is_active()) {
            for ev in w.take_events() {
                if events.send(Event::Sim(ev)).is_err() {
                    return;
                }
            }
            last_send = Some(Instant::now());
        }
        if !w.is_active() {
            match commands.recv() {
                Ok(cmd) => {
                    if !w.handle(cmd) {
                        return;
                    }
                }
                Err(_) => return,
            }
            next_step = Instant::now();
            continue;
        }
        let speed = w.effective_speed();
        loop {
            match commands.try_recv() {
                Ok(cmd) => {
                    if !w.handle(cmd) {
                        return;
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            }
        }
        if w.effective_speed() != speed {
            next_step = Instant::now();
        }
        if !w.is_active() {
            continue;
        }
        match w.effective_speed() {
            Speed::Max => {
                if !std::mem::replace(&mut lowered, true) {
                    lower_priority();
                }
                w.advance();
            }
            Speed::StepsPerSecond(sps) => {
                let now = Instant::now();
                if now < next_step {
                    let mut until = next_step;
                    if let Some(t) = last_send.filter(|_| w.has_output()) {
                        until = until.min(t + FRAME);
                    }
                    match commands.recv_timeout(until.saturating_duration_since(now)) {
                        Ok(cmd) => {
                            if !w.handle(cmd) {
                                return;
                            }
                        }
                        Err(RecvTimeoutError::Timeout) => {}
                        Err(RecvTimeoutError::Disconnected) => return,
                    }
                    continue;
                }
                w.advance();
                let interval = Duration::from_secs_f64(1.0 / sps.max(1e-3));
                next_step += interval;
                if next_step < now {
                    next_step = now + interval;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::history::History;
    use crate::presets;
    use std::sync::mpsc;

    /// The thread's own nice value (Linux: per thread).
    #[cfg(target_os = "linux")]
    fn niceness() -> i32 {
        // SAFETY: getpriority reads the calling thread's priority (who = 0).
        unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn lowering_the_priority_lowers_only_the_calling_thread() {
        let before = niceness();
        let inside = std::thread::spawn(|| {
            let start = niceness();
            lower_priority();
            (start, niceness())
        })
        .join()
        .unwrap();
        assert_eq!(
            inside.1,
            (inside.0 + MAX_SPEED_NICENESS).min(19),
            "{inside:?}"
        );
        assert_eq!(niceness(), before);
    }

    fn params(end_days: f64) -> Params {
        let mut p = presets::builtin("static-ic1-kg1-csat").unwrap().params;
        p.domain.elements = 10;
        p.time.end_days = end_days;
        p
    }

    fn snapshots(ev: &Event) -> Option<&[Snapshot]> {
        match ev {
            Event::Sim(SimEvent::Update { snapshots, .. }) => Some(snapshots),
            _ => None,
        }
    }

    #[test]
    fn threaded_worker_obeys_while_paused_and_says_goodbye() {
        let (cmd_tx, cmd_rx) = mpsc::channel();
        let (ev_tx, ev_rx) = mpsc::sync_channel(super::super::EVENT_QUEUE);
        let w = Worker::new(params(1.0), true, Speed::Max).unwrap();
        let h = spawn(w, cmd_rx, ev_tx).unwrap();
        let first = ev_rx.recv().unwrap();
        assert_eq!(snapshots(&first).map(|s| s[0].step), Some(0));
        cmd_tx.send(SimCommand::Step(3)).unwrap();
        let ev = ev_rx.recv().unwrap();
        let steps: Vec<u64> = snapshots(&ev).unwrap().iter().map(|s| s.step).collect();
        assert_eq!(steps, [1, 2, 3]);
        cmd_tx.send(SimCommand::Reset).unwrap();
        match ev_rx.recv().unwrap() {
            Event::Sim(SimEvent::Update { epoch, snapshots }) => {
                assert_eq!((epoch, snapshots.len(), snapshots[0].step), (1, 1, 0));
            }
            other => panic!("{other:?}"),
        }
        cmd_tx.send(SimCommand::Quit).unwrap();
        assert!(matches!(ev_rx.recv().unwrap(), Event::Sim(SimEvent::Gone)));
        h.join().unwrap();
    }

    #[test]
    fn threaded_worker_at_max_speed_sends_every_step_then_finishes() {
        let (cmd_tx, cmd_rx) = mpsc::channel();
        let (ev_tx, ev_rx) = mpsc::sync_channel(super::super::EVENT_QUEUE);
        let w = Worker::new(params(0.5), false, Speed::Max).unwrap();
        let h = spawn(w, cmd_rx, ev_tx).unwrap();
        let mut steps = Vec::new();
        loop {
            let ev = ev_rx.recv().unwrap();
            if let Some(s) = snapshots(&ev) {
                steps.extend(s.iter().map(|s| s.step));
            } else {
                assert!(
                    matches!(ev, Event::Sim(SimEvent::Finished { epoch: 0 })),
                    "{ev:?}"
                );
                break;
            }
        }
        assert_eq!(steps, (0..=12).collect::<Vec<_>>());
        drop(cmd_tx);
        assert!(matches!(ev_rx.recv().unwrap(), Event::Sim(SimEvent::Gone)));
        h.join().unwrap();
    }

    /// Steps `w` to its end, handing out events every `every` steps (as frames would).
    fn run_out(w: &mut Worker, every: usize) -> Vec<SimEvent> {
        let mut evs = w.take_events();
        let mut k = 0;
        while w.is_active() {
            w.advance();
            k += 1;
            if k % every == 0 {
                evs.extend(w.take_events());
            }
        }
        evs.extend(w.take_events());
        evs
    }

    #[test]
    fn it_sends_what_the_history_keeps_and_the_newest_state() {
        // 4800 steps: the history thins once, so it keeps every other step.
        let mut p = params(20.0);
        p.time.dt_hours = 0.1;
        let mut driven = History::default();
        crate::sim::observe::run(&mut Simulation::new(p.clone()).unwrap(), &mut [&mut driven])
            .unwrap();
        assert_eq!(driven.stride, 2);
        let mut w = Worker::new(p, false, Speed::Max).unwrap();
        let mut fed = History::default();
        let (mut sent, mut newest) = (0, Vec::new());
        for ev in run_out(&mut w, 7) {
            if let SimEvent::Update { snapshots, .. } = ev {
                sent += snapshots.len();
                for s in &snapshots {
                    fed.push(s);
                }
                newest.push(snapshots.last().unwrap().step);
            }
        }
        assert_eq!(fed, driven);
        // Each update ends on the newest state: the steps handed out so far.
        assert!(newest.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(newest.last(), Some(&4800));
        // The 4097 states to the thinning and every other one after it (4449), and the
        // odd steps that ended an update, of 4801.
        let kept = 4097 + (4800 - 4096) / 2;
        assert!(sent > kept && sent < kept + 4800 / 7, "{sent}");
        // The summary is that of the run driven alone.
        let summary = w.summary("x", &[]);
        assert!(summary.completed);
        assert_eq!(summary.steps, 4800);
    }

    #[test]
    fn refused_parameters_restart_the_old_ones() {
        let mut w = Worker::new(params(1.0), true, Speed::Max).unwrap();
        w.take_events();
        let mut bad = params(1.0);
        bad.time.dt_hours = -1.0;
        w.handle(SimCommand::SetParams(Box::new(bad)));
        let evs = w.take_events();
        assert!(
            matches!(&evs[0], SimEvent::Invalid { epoch: 1, error: SetupError::Invalid(e), .. } if e.key() == "time.dt_hours")
        );
        assert!(matches!(&evs[1], SimEvent::Update { epoch: 1, .. }));
    }

    #[test]
    fn running_to_a_day_pauses_at_the_first_step_at_or_after_it() {
        let mut w = Worker::new(params(1.0), true, Speed::StepsPerSecond(1.0)).unwrap();
        w.take_events();
        w.handle(SimCommand::RunTo(0.3));
        assert!(w.is_active() && w.effective_speed() == Speed::Max);
        while w.is_active() {
            w.advance();
        }
        // Steps of 1 h: day 0.3 is 7.2 h, the first step at or after it the 8th.
        assert_eq!(w.sim.steps(), 8);
        assert!(w.paused && w.run_to.is_none());
        assert_eq!(w.effective_speed(), Speed::StepsPerSecond(1.0));
        // A day already reached pauses at once; Resume cancels a run to a day.
        w.handle(SimCommand::RunTo(0.1));
        assert!(!w.is_active());
        w.handle(SimCommand::RunTo(0.9));
        w.handle(SimCommand::Resume);
        assert!(w.run_to.is_none() && !w.paused);
    }

    #[test]
    fn a_compared_run_keeps_in_step_and_restarts_with_the_main_one() {
        let mut w = Worker::new(params(0.5), false, Speed::Max).unwrap();
        let mut other = params(0.5);
        other.cells.k_g = 1e-6;
        w.handle(SimCommand::SetCompare(Some(Box::new(other.clone()))));
        assert_eq!(w.epoch(), 1);
        w.take_events();
        for _ in 0..5 {
            w.advance();
        }
        let lane = w.compare.as_ref().unwrap();
        assert_eq!(lane.sim.steps(), w.sim.steps());
        let evs = w.take_events();
        let compared: Vec<u64> = evs
            .iter()
            .filter_map(|e| match e {
                SimEvent::Compare {
                    epoch: 1,
                    snapshots,
                    ..
                } => Some(snapshots.iter().map(|s| s.step)),
                _ => None,
            })
            .flatten()
            .collect();
        assert_eq!(compared, [1, 2, 3, 4, 5]);
        // The same run alone gives the same states: the lane is the simulation of its
        // parameters, stepped as a run of them would be.
        let mut alone = Simulation::new(other).unwrap();
        for _ in 0..5 {
            alone.step().unwrap();
        }
        assert_eq!(w.compare.as_ref().unwrap().sim.state(), alone.state());
        w.handle(SimCommand::Reset);
        assert_eq!(w.compare.as_ref().unwrap().sim.steps(), 0);
        w.handle(SimCommand::SetCompare(None));
        assert!(w.compare.is_none());
    }
}
