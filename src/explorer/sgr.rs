//! The 16 basic colours as a 16-colour terminal expects them: SGR 30–37 / 90–97 (and
//! 40–47 / 100–107 for backgrounds). crossterm writes ratatui's named colours as
//! `38;5;N` / `48;5;N`, the 256-colour form, which the Linux console and old terminals
//! approximate instead of showing their own 16; [`Basic16`] rewrites those sequences as
//! they go out.

use std::io::{self, Write};

/// A writer that, when `basic16`, rewrites every SGR colour `38;5;N` / `48;5;N` with N
/// below 16 as the basic SGR code (`38;5;1` → `31`, `38;5;9` → `91`, `48;5;4` → `44`,
/// `48;5;12` → `104`); everything else, and everything when not `basic16`, passes
/// unchanged. It keeps what it is given until [`Write::flush`] (ratatui flushes once a
/// frame), so a sequence written in pieces is whole when it is rewritten.
#[derive(Debug)]
pub struct Basic16<W: Write> {
    inner: W,
    basic16: bool,
    pending: Vec<u8>,
}

impl<W: Write> Basic16<W> {
    /// A writer to `inner`, rewriting only when `basic16`.
    pub fn new(inner: W, basic16: bool) -> Self {
        Self {
            inner,
            basic16,
            pending: Vec::new(),
        }
    }

    /// The writer it writes to.
    pub fn get_ref(&self) -> &W {
        &self.inner
    }
}

impl<W: Write> Write for Basic16<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if !self.basic16 {
            return self.inner.write(buf);
        }
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    /// Whole to the writer's own `write_all`: stdout's holds its lock for all of `buf`, so
    /// that a frame is not split by what another thread writes (the input thread's
    /// question to the terminal, [`crate::explorer::link::Acks`]).
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        if !self.basic16 {
            return self.inner.write_all(buf);
        }
        self.pending.extend_from_slice(buf);
        Ok(())
    }

    fn flush(&mut self) -> io::Result<()> {
        if !self.pending.is_empty() {
            let out = rewrite(&self.pending);
            self.pending.clear();
            self.inner.write_all(&out)?;
        }
        self.inner.flush()
    }
}

/// `bytes` with every SGR colour of the 16 basic ones in its basic form (see [`Basic16`]).
pub fn rewrite(bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == 0x1b && bytes.get(i + 1) == Some(&b'[') {
            // A CSI: parameters (digits and `;`) up to its final byte.
            let start = i + 2;
            let mut end = start;
            while end < bytes.len() && (bytes[end].is_ascii_digit() || bytes[end] == b';') {
                end += 1;
            }
            if bytes.get(end) == Some(&b'm') {
                out.extend_from_slice(b"\x1b[");
                out.extend_from_slice(&sgr(&bytes[start..end]));
                out.push(b'm');
                i = end + 1;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    out
}

/// The parameters of one SGR sequence with its basic colours rewritten.
fn sgr(params: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(params);
    let parts: Vec<&str> = text.split(';').collect();
    let mut out: Vec<String> = Vec::with_capacity(parts.len());
    let mut k = 0;
    while k < parts.len() {
        match (parts[k], parts.get(k + 1), parts.get(k + 2)) {
            (lead @ ("38" | "48"), Some(&"5"), Some(n)) => {
                match n.parse::<u8>() {
                    Ok(n) if n < 16 => {
                        let base = match (lead, n < 8) {
                            ("38", true) => 30,
                            ("38", false) => 90 - 8,
                            (_, true) => 40,
                            (_, false) => 100 - 8,
                        };
                        out.push((base + u32::from(n)).to_string());
                    }
                    _ => out.extend(parts[k..k + 3].iter().map(|s| s.to_string())),
                }
                k += 3;
            }
            // An RGB colour: its three values are not codes.
            ("38" | "48" | "58", Some(&"2"), _) => {
                let end = (k + 5).min(parts.len());
                out.extend(parts[k..end].iter().map(|s| s.to_string()));
                k = end;
            }
            ("58", Some(&"5"), Some(_)) => {
                out.extend(parts[k..k + 3].iter().map(|s| s.to_string()));
                k += 3;
            }
            (p, _, _) => {
                out.push(p.to_string());
                k += 1;
            }
        }
    }
    out.join(";").into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_colours_are_written_as_the_basic_codes() {
        let r = |s: &str| String::from_utf8(rewrite(s.as_bytes())).unwrap();
        assert_eq!(r("\x1b[38;5;1mx"), "\x1b[31mx");
        assert_eq!(r("\x1b[38;5;9m"), "\x1b[91m");
        assert_eq!(r("\x1b[48;5;4m"), "\x1b[44m");
        assert_eq!(r("\x1b[48;5;15m"), "\x1b[107m");
        // fg and bg in one sequence, as crossterm's SetColors writes them.
        assert_eq!(r("\x1b[38;5;11;48;5;0m"), "\x1b[93;40m");
        // The cube, RGB, resets, other sequences: unchanged.
        for s in [
            "\x1b[38;5;196m",
            "\x1b[38;2;5;5;1m",
            "\x1b[39m",
            "\x1b[0m",
            "\x1b[2J",
            "\x1b[10;4H",
            "plain 38;5;1m",
            "\x1b[58;5;1m",
        ] {
            assert_eq!(r(s), s);
        }
    }

    #[test]
    fn the_writer_rewrites_what_it_was_given_at_each_flush() {
        let mut w = Basic16::new(Vec::new(), true);
        // Written in pieces, as crossterm formats a sequence.
        for piece in ["\x1b[", "38;", "5;3", "m", "a"] {
            w.write_all(piece.as_bytes()).unwrap();
        }
        assert!(w.get_ref().is_empty(), "kept until the frame is flushed");
        w.flush().unwrap();
        assert_eq!(w.get_ref().as_slice(), b"\x1b[33ma");
        let mut plain = Basic16::new(Vec::new(), false);
        plain.write_all(b"\x1b[38;5;3m").unwrap();
        assert_eq!(plain.get_ref().as_slice(), b"\x1b[38;5;3m");
    }
}
