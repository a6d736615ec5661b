//! Validation of config values: every error names the field, the value and the
//! allowed range, so that a user can fix the input without reading code.

use std::fmt;

/// A config value outside its allowed range (or otherwise unusable).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid value for `{field}`: {value} (allowed: {allowed})")]
pub struct ConfigError {
    /// Dotted path of the field, e.g. `physics.diameter`.
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// The allowed range or set, in words, e.g. `> 0` or `(0, 1]`.
    pub allowed: String,
}

impl ConfigError {
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Result of a validation.
pub type Valid = Result<(), ConfigError>;

/// A number as an error message shows it: plain decimals between 1e-4 and
/// 1e15 in magnitude (`0.25`, `-1`, `40000`), scientific notation outside
/// (`1e300`, `1e-9`), where `Display` would print hundreds of digits.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `text` as a message echoes it: whole up to `max` characters, else its
/// first `max` characters, an ellipsis and the length, so that a value of
/// 100 000 digits does not fill the terminal.
pub fn shorten(text: &str, max: usize) -> String {
    let n = text.chars().count();
    if n <= max {
        return text.to_string();
    }
    let head: String = text.chars().take(max).collect();
    format!("{head}... ({n} characters)")
}

/// Longest number a message spells out in decimals; a longer one (`1e308`
/// printed by `Display` has 309 digits) is shown as [`number`] shows it.
const MAX_NUMBER_CHARS: usize = 24;

/// Longest word a message echoes whole; a longer one is [`shorten`]ed.
const MAX_WORD_CHARS: usize = 100;

/// `message` with every overlong word made short: a number of more than 24
/// characters in scientific notation ([`number`]), any other word of more
/// than 100 characters (a value echoed back, quotes and all) [`shorten`]ed.
/// For the last line of defence, the error a command prints.
pub fn shorten_message(message: &str) -> String {
    let edge = |c: char| "\"'`()[]{},;:".contains(c);
    message
        .split(' ')
        .map(|word| {
            let core = word.trim_matches(edge);
            let n = core.chars().count();
            let numeric = core
                .chars()
                .all(|c| c.is_ascii_digit() || "+-.eE".contains(c));
            let short = match core.parse::<f64>() {
                Ok(v) if numeric && n > MAX_NUMBER_CHARS => number(v),
                _ if n > MAX_WORD_CHARS => shorten(core, MAX_WORD_CHARS / 2),
                _ => return word.to_string(),
            };
            word.replacen(core, &short, 1)
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The work a command's options ask for (`estimate` of `what`, e.g.
/// `impacts`, from `how`, e.g. `8901 angles x 100000 impacts`) within
/// `bound`, which the user raises with the option `raise`: the refusal
/// names the estimate, its factors, the bound and the option.
pub fn total(raise: &str, what: &str, how: &str, estimate: f64, bound: f64) -> Valid {
    if estimate.is_finite() && estimate <= bound {
        return Ok(());
    }
    Err(ConfigError::new(
        raise,
        format!(
            "{} (the options ask for {} {what}: {how})",
            number(bound),
            number(estimate),
        ),
        format!(
            "at least the work asked for: raise {raise} to run {} {what}",
            number(estimate)
        ),
    ))
}

/// `v` finite and `> 0`.
pub fn positive(field: &str, v: f64) -> Valid {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, number(v), "finite and > 0"))
    }
}

/// `v` finite and `>= 0`.
pub fn non_negative(field: &str, v: f64) -> Valid {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, number(v), "finite and >= 0"))
    }
}

/// `lo <= v <= hi`.
pub fn closed(field: &str, v: f64, lo: f64, hi: f64) -> Valid {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            number(v),
            format!("[{}, {}]", number(lo), number(hi)),
        ))
    }
}

/// `lo < v <= hi`.
pub fn left_open(field: &str, v: f64, lo: f64, hi: f64) -> Valid {
    if v.is_finite() && v > lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            number(v),
            format!("({}, {}]", number(lo), number(hi)),
        ))
    }
}

/// `lo < v < hi`.
pub fn open(field: &str, v: f64, lo: f64, hi: f64) -> Valid {
    if v.is_finite() && v > lo && v < hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            number(v),
            format!("({}, {})", number(lo), number(hi)),
        ))
    }
}

/// Integer `lo <= n <= hi`.
pub fn count(field: &str, n: usize, lo: usize, hi: usize) -> Valid {
    if n >= lo && n <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            n,
            format!("integer in [{lo}, {hi}]"),
        ))
    }
}

/// A grid axis: non-empty, finite, strictly increasing, every value in `[lo, hi]`.
pub fn axis(field: &str, values: &[f64], lo: f64, hi: f64) -> Valid {
    axis_of(field, values, |f, v| closed(f, v, lo, hi))
}

/// A grid axis whose values lie in `(lo, hi]` (e.g. impact speeds and
/// angles, which must be `> 0`): as [`axis`], with every value's error
/// stating that range.
pub fn axis_left_open(field: &str, values: &[f64], lo: f64, hi: f64) -> Valid {
    axis_of(field, values, |f, v| left_open(f, v, lo, hi))
}

/// A list of values in any order: non-empty, each value passing
/// `check(name, value)` with `name` = `field[i]` (e.g. `|f, v| left_open(f,
/// v, 0.0, 90.0)`).
pub fn list(field: &str, values: &[f64], check: impl Fn(&str, f64) -> Valid) -> Valid {
    if values.is_empty() {
        return Err(ConfigError::new(field, "[]", "a non-empty list"));
    }
    for (i, &v) in values.iter().enumerate() {
        check(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

/// [`list`], strictly increasing (each value checked for its range, then
/// against the one before, so the first faulty value is the one named).
fn axis_of(field: &str, values: &[f64], check: impl Fn(&str, f64) -> Valid) -> Valid {
    if values.is_empty() {
        return Err(ConfigError::new(field, "[]", "a non-empty list"));
    }
    for (i, &v) in values.iter().enumerate() {
        check(&format!("{field}[{i}]"), v)?;
        if i > 0 && v <= values[i - 1] {
            return Err(ConfigError::new(
                format!("{field}[{i}]"),
                number(v),
                "strictly increasing values",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlong_words_of_a_message_are_shortened() {
        let big = format!("{}", 1e308);
        assert_eq!(big.len(), 309);
        assert_eq!(
            shorten_message(&format!("stored {big}, recomputed 2.5: bad")),
            "stored 1e308, recomputed 2.5: bad"
        );
        let digits = "9".repeat(100_000);
        let m = shorten_message(&format!(
            "invalid type: string \"{digits}x\", expected usize"
        ));
        assert!(m.len() < 200 && m.contains("(100001 characters)"), "{m}");
        assert_eq!(shorten_message("a b  c"), "a b  c");
    }

    #[test]
    fn long_text_is_shortened_with_its_length() {
        assert_eq!(shorten("abc", 3), "abc");
        let long = "9".repeat(100_000);
        assert_eq!(shorten(&long, 5), "99999... (100000 characters)");
    }

    /// Every value of a left-open axis is refused with the same range, the
    /// one that holds: `table.angles = [0]` said "(0, 90]" and `[95]` said
    /// "[0, 90]" when the two ends were checked by two functions.
    #[test]
    fn a_left_open_axis_states_one_range() {
        for (values, at) in [(vec![0.0], 0), (vec![95.0], 0), (vec![10.0, 10.0], 1)] {
            let e = axis_left_open("table.angles", &values, 0.0, 90.0).unwrap_err();
            assert_eq!(e.field, format!("table.angles[{at}]"));
            if at == 0 {
                assert!(e.to_string().contains("(0, 90]"), "{e}");
            }
        }
        axis_left_open("table.angles", &[1e-3, 90.0], 0.0, 90.0).unwrap();
        assert!(axis_left_open("a", &[], 0.0, 1.0).is_err());
    }

    /// A list may be in any order; it must not be empty, and the value
    /// that fails is named by its index.
    #[test]
    fn a_list_names_the_failing_element() {
        let check = |f: &str, v: f64| left_open(f, v, 0.0, 90.0);
        list("--angles", &[20.0, 10.0], check).unwrap();
        assert_eq!(list("--angles", &[], check).unwrap_err().field, "--angles");
        let e = list("--angles", &[20.0, 95.0], check).unwrap_err();
        assert_eq!(e.field, "--angles[1]");
    }

    /// Huge and tiny numbers are shown in scientific notation, the others
    /// as plain decimals (the value and the range of an error message).
    #[test]
    fn numbers_in_messages_stay_short() {
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(-1.0), "-1");
        assert_eq!(number(40000.0), "40000");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(1e-6), "1e-6");
        assert_eq!(number(-2.5e-9), "-2.5e-9");
        assert_eq!(number(f64::NAN), "NaN");
        let msg = closed("physics.viscosity", 1e300, 1e-8, 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("1e300") && msg.contains("[1e-8, 1]") && msg.len() < 120,
            "{msg}"
        );
    }

    #[test]
    fn errors_name_field_value_and_range() {
        let e = positive("physics.diameter", -1.0).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("physics.diameter") && msg.contains("-1") && msg.contains("> 0"),
            "{msg}"
        );
        assert!(positive("x", f64::NAN).is_err());
        assert!(left_open("e", 0.0, 0.0, 1.0).is_err());
        assert!(left_open("e", 1.0, 0.0, 1.0).is_ok());
        assert!(axis("a", &[1.0, 1.0], 0.0, 2.0).is_err());
        assert!(axis("a", &[1.0, 1.5], 0.0, 2.0).is_ok());
    }
}
