//! Refusals quote what they refuse. A hostile input's 100 000-character value, its 300-digit
//! number or its line of 50 000 braces is cut here, so that the message still names the field
//! and the reason and stays short enough to read ([`clip`]).

/// A number as a refusal quotes it: as Rust writes it when that is short (`7`, `0.35`), in
/// scientific notation otherwise (`1e300`, not 301 digits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let plain = format!("{}", self.0);
        if plain.len() <= 24 {
            f.write_str(&plain)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Words (runs without spaces) longer than this are cut.
pub const MAX_WORD: usize = 48;

/// Messages longer than this (after the words are cut) are cut.
pub const MAX_MESSAGE: usize = 400;

/// `message` with every run of more than [`MAX_WORD`] non-space characters cut to its first 24
/// and last 8 characters around `…(N characters)…`, and the whole cut to [`MAX_MESSAGE`]
/// characters (ending in `…`).
pub fn clip(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(MAX_MESSAGE + 64));
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        let n = word.chars().count();
        if n > MAX_WORD {
            let head: String = word.chars().take(24).collect();
            let tail: String = word.chars().skip(n - 8).collect();
            out.push_str(&format!("{head}…({n} characters)…{tail}"));
        } else {
            out.push_str(word);
        }
        word.clear();
    };
    for c in message.chars() {
        if c.is_whitespace() {
            flush(&mut word, &mut out);
            out.push(c);
        } else {
            word.push(c);
        }
        if out.chars().count() > MAX_MESSAGE {
            break;
        }
    }
    flush(&mut word, &mut out);
    if out.chars().count() > MAX_MESSAGE {
        out = out.chars().take(MAX_MESSAGE).collect();
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_quoted_short() {
        assert_eq!(Num(7.0).to_string(), "7");
        assert_eq!(Num(-0.35).to_string(), "-0.35");
        assert_eq!(Num(1e300).to_string(), "1e300");
        assert_eq!(Num(-1.5e-300).to_string(), "-1.5e-300");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
    }

    #[test]
    fn a_short_message_is_kept_as_it_is() {
        let m = "nodes[3].data: must be > 0, got -2";
        assert_eq!(clip(m), m);
    }

    #[test]
    fn a_long_quoted_value_is_cut_and_counted() {
        let m = format!(
            "policy file: unknown variant `{}`, expected `d3qn`",
            "x".repeat(100_000)
        );
        let c = clip(&m);
        assert!(c.len() < 150, "{c}");
        assert!(c.starts_with("policy file: unknown variant `xxx"), "{c}");
        assert!(c.contains("(100003 characters)"), "{c}");
        assert!(c.ends_with("expected `d3qn`"), "{c}");
    }

    #[test]
    fn a_long_message_is_cut_at_its_limit() {
        let m = "word ".repeat(1000);
        let c = clip(&m);
        assert_eq!(c.chars().count(), MAX_MESSAGE + 1);
        assert!(c.ends_with('…'));
    }
}
