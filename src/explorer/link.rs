//! The explorer on a slow link: each frame goes out as one write, marked as a frame
//! ([`Frames`], synchronized output, DEC mode 2026), and the frames of news are paced by
//! what the link was seen to take ([`Pacer`]).

use std::io::{self, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The start of a frame: DEC private mode 2026, synchronized output. A terminal that knows
/// it shows the frame at once when it is whole (no half-drawn screen over a slow link); one
/// that does not ignores it, as it does any mode it does not know.
pub const FRAME_START: &[u8] = b"\x1b[?2026h";
/// The end of a frame ([`FRAME_START`]).
pub const FRAME_END: &[u8] = b"\x1b[?2026l";

/// A writer that keeps what it is given until [`Write::flush`] (ratatui flushes once a
/// frame) and then writes it as one frame, between [`FRAME_START`] and [`FRAME_END`],
/// counting the bytes it wrote ([`Frames::counter`]).
#[derive(Debug)]
pub struct Frames<W: Write> {
    inner: W,
    pending: Vec<u8>,
    written: Arc<AtomicU64>,
}

impl<W: Write> Frames<W> {
    /// A writer of frames to `inner`.
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            pending: Vec::new(),
            written: Arc::new(AtomicU64::new(0)),
        }
    }

    /// The bytes written so far, shared (the session reads each frame's from it).
    pub fn counter(&self) -> Arc<AtomicU64> {
        Arc::clone(&self.written)
    }

    /// The writer it writes to.
    pub fn get_ref(&self) -> &W {
        &self.inner
    }
}

impl<W: Write> Write for Frames<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if is_mode_change(&self.pending) {
            // The cursor hidden after each frame: one sequence, not a frame to mark.
            self.inner.write_all(&self.pending)?;
            self.written
                .fetch_add(self.pending.len() as u64, Ordering::Relaxed);
            self.pending.clear();
        } else if !self.pending.is_empty() {
            let mut frame = Vec::with_capacity(self.pending.len() + 16);
            frame.extend_from_slice(FRAME_START);
            frame.append(&mut self.pending);
            frame.extend_from_slice(FRAME_END);
            self.inner.write_all(&frame)?;
            self.written
                .fetch_add(frame.len() as u64, Ordering::Relaxed);
        }
        self.inner.flush()
    }
}

/// True when `bytes` are one private mode's set or reset alone (`ESC [ ? 25 l`, the
/// cursor hidden), not a frame.
fn is_mode_change(bytes: &[u8]) -> bool {
    match bytes {
        [0x1b, b'[', b'?', params @ .., b'h' | b'l'] => {
            !params.is_empty() && params.iter().all(|b| b.is_ascii_digit() || *b == b';')
        }
        _ => false,
    }
}

/// The longest interval between two frames of news, however slow the link.
pub const SLOWEST_FRAME: Duration = Duration::from_secs(1);

/// A write that takes this long was held by the link (the terminal's buffers were full);
/// a frame handed to buffers with room takes microseconds.
pub const BLOCKED: Duration = Duration::from_millis(20);

/// How long a rate the link was seen at is trusted whole: after each such time without a
/// blocked write, the pace is allowed twice the rate (the link may have got faster).
pub(crate) const TRUST: Duration = Duration::from_secs(10);

/// The pace of the frames of news on the link. A frame whose writes blocked ([`BLOCKED`])
/// says how fast the link takes bytes (the frame's bytes over the time they took: the
/// terminal, or the pseudo-terminal of an SSH session, takes bytes only as fast as the link
/// carries them once its buffers are full). The next frames of news wait until that rate
/// would carry twice the last frame's bytes, from 1/`--fps` up to [`SLOWEST_FRAME`]: the
/// news takes at most half of the link, the buffers drain, and a key's frame finds them
/// nearly empty. The rate is remembered, not only while the writes block: the buffers
/// would fill again.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pacer {
    /// The link's rate, bytes a second, and when it was seen.
    rate: Option<(f64, Instant)>,
    /// The last frame's bytes.
    last: u64,
}

impl Pacer {
    /// Records a frame of `bytes` whose writes took `took`, ending `now`.
    pub fn wrote(&mut self, bytes: u64, took: Duration, now: Instant) {
        self.last = bytes;
        if took >= BLOCKED && bytes > 0 {
            self.rate = Some((bytes as f64 / took.as_secs_f64(), now));
        }
    }

    /// The rate the pace allows at `now`: the rate seen, doubled for every [`TRUST`] since.
    fn rate(&self, now: Instant) -> Option<f64> {
        let (rate, seen) = self.rate?;
        let trusted = now.saturating_duration_since(seen).as_secs_f64() / TRUST.as_secs_f64();
        Some(rate * 2f64.powf(trusted.floor()))
    }

    /// The interval between two frames of news at `now`: `base` (1/`--fps`), or the time
    /// the link takes to carry twice the last frame's bytes, at most [`SLOWEST_FRAME`] (never
    /// less than `base`).
    pub fn interval(&self, base: Duration, now: Instant) -> Duration {
        let Some(rate) = self.rate(now) else {
            return base;
        };
        let need = Duration::from_secs_f64((2.0 * self.last as f64 / rate).min(1e6));
        need.clamp(base, SLOWEST_FRAME.max(base))
    }
}

/// How long the terminal may leave a question unanswered before frames stop waiting for
/// answers (it stopped answering: scroll lock, a detached multiplexer). A slow link takes
/// seconds to carry a whole screen; this is well past that.
pub const GIVE_UP: Duration = Duration::from_secs(20);

/// How often the input thread looks for a new frame to ask about while frames come (and for
/// 2 s after the last one or the last key); otherwise once a second.
pub const GLANCE: Duration = Duration::from_millis(10);

/// The frames written so far, shared by the loop (which writes them) and the input thread
/// (which asks the terminal about them). After each frame the input thread asks the
/// terminal where its cursor is (DSR 6, `ESC [ 6 n`). A terminal answers a question only
/// once it has taken everything written before it, so an answer says that the frames
/// before the question arrived ([`crate::explorer::Event::Delivered`]), over any link,
/// however deep the buffers of an SSH session between. The loop sends no frame while one
/// is on its way: this is mosh's rule, the newest state at the pace of the link, with at
/// most one frame in flight.
#[derive(Debug, Default)]
pub struct Acks {
    written: AtomicU64,
}

impl Acks {
    /// Records that `frames` frames have been written.
    pub fn wrote(&self, frames: u64) {
        self.written.store(frames, Ordering::SeqCst);
    }

    /// The frames written so far.
    pub fn written(&self) -> u64 {
        self.written.load(Ordering::SeqCst)
    }
}

/// The questions asked of the terminal and not answered yet, oldest first, each with the
/// newest frame written when it was asked (which its answer confirms). The terminal answers
/// in order. A late answer is read only by asking again (crossterm reads the answers), so
/// while one is unanswered the input thread asks again; each new question confirms no more
/// than the frames written before it.
#[derive(Debug, Default)]
pub struct Questions {
    asked: std::collections::VecDeque<(u64, Instant)>,
    /// The newest frame a question followed (0 before any).
    newest: u64,
}

impl Questions {
    /// Whether to ask now, with `written` frames written: a frame came after the newest
    /// question, or a question is unanswered (asking again reads a late answer).
    pub fn should_ask(&self, written: u64) -> bool {
        !self.asked.is_empty() || written > self.newest
    }

    /// Records a question asked at `now` with `written` frames written.
    pub fn asked(&mut self, written: u64, now: Instant) {
        self.newest = self.newest.max(written);
        self.asked.push_back((self.newest, now));
    }

    /// An answer came: the frames it confirms (those written before the oldest question).
    pub fn answered(&mut self) -> Option<u64> {
        self.asked.pop_front().map(|(f, _)| f)
    }

    /// How long the oldest question has waited at `now` (zero when none waits).
    pub fn waiting(&self, now: Instant) -> Duration {
        self.asked
            .front()
            .map_or(Duration::ZERO, |&(_, at)| now.saturating_duration_since(at))
    }

    /// True when no question waits for its answer.
    pub fn is_empty(&self) -> bool {
        self.asked.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_answer_confirms_the_frames_before_its_question_and_no_more() {
        let t0 = Instant::now();
        let mut q = Questions::default();
        assert!(!q.should_ask(0), "nothing written: nothing to ask");
        assert!(q.should_ask(1));
        q.asked(1, t0);
        assert!(
            q.should_ask(1),
            "unanswered: ask again to read a late answer"
        );
        // Not answered within a wait: asked again, two frames written by then.
        q.asked(2, t0 + Duration::from_secs(2));
        assert_eq!(
            q.waiting(t0 + Duration::from_secs(3)),
            Duration::from_secs(3)
        );
        // The first answer is the first question's: frame 1 only.
        assert_eq!(q.answered(), Some(1));
        assert_eq!(
            q.waiting(t0 + Duration::from_secs(3)),
            Duration::from_secs(1)
        );
        assert_eq!(q.answered(), Some(2));
        assert!(
            q.is_empty() && !q.should_ask(2),
            "answered: no question until a frame"
        );
        assert!(q.should_ask(3));
        assert_eq!(q.answered(), None);
        // A question never confirms less than an earlier one did.
        q.asked(3, t0);
        q.asked(1, t0);
        assert_eq!((q.answered(), q.answered()), (Some(3), Some(3)));
        let acks = Acks::default();
        acks.wrote(7);
        assert_eq!(acks.written(), 7);
    }

    #[test]
    fn a_frame_goes_out_whole_between_its_marks_and_is_counted() {
        let mut w = Frames::new(Vec::new());
        let count = w.counter();
        for piece in ["\x1b[", "2;3H", "ab"] {
            w.write_all(piece.as_bytes()).unwrap();
        }
        assert!(w.get_ref().is_empty(), "kept until the frame is flushed");
        w.flush().unwrap();
        let mut want = FRAME_START.to_vec();
        want.extend_from_slice(b"\x1b[2;3Hab");
        want.extend_from_slice(FRAME_END);
        assert_eq!(w.get_ref(), &want);
        assert_eq!(count.load(Ordering::Relaxed), want.len() as u64);
        // Nothing to send: nothing sent.
        w.flush().unwrap();
        assert_eq!(w.get_ref().len(), want.len());
        // The cursor hidden alone is not a frame.
        w.write_all(b"\x1b[?25l").unwrap();
        w.flush().unwrap();
        assert!(w.get_ref().ends_with(b"\x1b[?2026l\x1b[?25l"));
        assert_eq!(count.load(Ordering::Relaxed), want.len() as u64 + 6);
    }

    #[test]
    fn a_link_whose_writes_block_paces_the_news_up_to_a_second() {
        let base = Duration::from_millis(250);
        let t0 = Instant::now();
        let mut p = Pacer::default();
        assert_eq!(p.interval(base, t0), base);
        // Fast writes: the interval of --fps.
        p.wrote(5000, Duration::from_micros(80), t0);
        assert_eq!(p.interval(base, t0), base);
        // 600 bytes held 300 ms: 2 kB/s, and the next frame of 600 bytes waits 600 ms.
        p.wrote(600, Duration::from_millis(300), t0);
        let i = p.interval(base, t0);
        assert!((i.as_secs_f64() - 0.6).abs() < 1e-9, "{i:?}");
        // The rate holds while the writes no longer block (the buffers drain).
        p.wrote(600, Duration::from_micros(50), t0);
        let i = p.interval(base, t0 + Duration::from_secs(5));
        assert!((i.as_secs_f64() - 0.6).abs() < 1e-9, "{i:?}");
        // Trusted 10 s: then twice the rate, and so on back to --fps.
        let i = p.interval(base, t0 + TRUST);
        assert!((i.as_secs_f64() - 0.3).abs() < 1e-9, "{i:?}");
        assert_eq!(p.interval(base, t0 + 3 * TRUST), base);
        // Never over a second.
        p.wrote(20_000, Duration::from_secs(2), t0);
        assert_eq!(p.interval(base, t0), SLOWEST_FRAME);
        // --fps 1 is never made faster.
        p.wrote(100, Duration::ZERO, t0);
        assert_eq!(
            p.interval(Duration::from_secs(1), t0),
            Duration::from_secs(1)
        );
    }
}
