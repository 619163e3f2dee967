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
    // One pass: each word is a slice of `message`, counted once (a refusal quoting 10^5
    // characters is clipped in linear time).
    let mut out = String::with_capacity(message.len().min(MAX_MESSAGE + 64));
    let mut count = 0;
    let push_word = |word: &str, out: &mut String, count: &mut usize| {
        let n = word.chars().count();
        if n > MAX_WORD {
            let head: String = word.chars().take(24).collect();
            let tail: String = word.chars().skip(n - 8).collect();
            let piece = format!("{head}…({n} characters)…{tail}");
            *count += piece.chars().count();
            out.push_str(&piece);
        } else {
            *count += n;
            out.push_str(word);
        }
    };
    let mut start = 0;
    let mut full = false;
    for (i, c) in message.char_indices() {
        if c.is_whitespace() {
            push_word(&message[start..i], &mut out, &mut count);
            out.push(c);
            count += 1;
            start = i + c.len_utf8();
            if count > MAX_MESSAGE {
                full = true;
                break;
            }
        }
    }
    if !full {
        push_word(&message[start..], &mut out, &mut count);
    }
    if count > MAX_MESSAGE {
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

    /// The definition, one character at a time (quadratic: the test's reference only).
    fn reference(message: &str) -> String {
        let mut out = String::new();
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

    #[test]
    fn clipping_in_one_pass_matches_the_definition() {
        use rand::{RngExt, SeedableRng};
        let mut rng = crate::rng::WorldRng::seed_from_u64(3);
        for _ in 0..2000 {
            let mut m = String::new();
            for _ in 0..rng.random_range(0..40) {
                let len = match rng.random_range(0..4) {
                    0 => rng.random_range(0..5),
                    1 => rng.random_range(40..60),
                    2 => rng.random_range(0..300),
                    _ => rng.random_range(0..20),
                };
                for _ in 0..len {
                    m.push(['a', 'é', '9', '"', '…'][rng.random_range(0..5)]);
                }
                m.push([' ', '\n', '\t'][rng.random_range(0..3)]);
            }
            assert_eq!(clip(&m), reference(&m), "{m:?}");
        }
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
