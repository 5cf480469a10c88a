//! Units in brackets (`16 [kN/m]`), converted to SI scale factors at compile time.
//!
//! Only the scale is computed: no dimensional analysis of expressions is done. Decimal
//! prefixes are kept as an integer power of ten until the end, so `[mm^2]` is exactly
//! the double nearest to 1e-6 rather than an accumulation of rounded `1e-3` products.

use bgc_parser::Diagnostic;
use bgc_parser::ast::Unit;

use super::codes;
use super::names::close_matches;

/// How one unit name scales to SI: `10^decimal * numerator / denominator`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scale {
    decimal: i32,
    numerator: f64,
    denominator: f64,
}

impl Scale {
    const ONE: Scale = Scale {
        decimal: 0,
        numerator: 1.0,
        denominator: 1.0,
    };

    fn decimal(decimal: i32) -> Scale {
        Scale {
            decimal,
            ..Scale::ONE
        }
    }

    fn times(numerator: f64) -> Scale {
        Scale {
            numerator,
            ..Scale::ONE
        }
    }
}

/// Units that take a prefix (`kN`, `mm`, `uF`, `mL`, `mbar`, `mg`).
const PREFIXABLE: &[&str] = &[
    "m", "g", "s", "A", "K", "mol", "cd", "N", "Pa", "J", "W", "V", "Ohm", "C", "F", "H", "Hz",
    "rad", "bar", "L",
];

/// Units that never take a prefix (`kg` already carries one; `min`, `h` are not `m·in`).
const UNPREFIXED: &[&str] = &["kg", "deg", "rpm", "min", "h"];

const PREFIXES: &[(&str, i32)] = &[
    ("G", 9),
    ("M", 6),
    ("k", 3),
    ("c", -2),
    ("m", -3),
    ("u", -6),
    ("n", -9),
];

fn base_scale(name: &str) -> Option<Scale> {
    let scale = match name {
        "m" | "s" | "A" | "K" | "mol" | "cd" | "N" | "Pa" | "J" | "W" | "V" | "Ohm" | "C" | "F"
        | "H" | "Hz" | "rad" | "kg" | "1" => Scale::ONE,
        "g" => Scale::decimal(-3),
        "bar" => Scale::decimal(5),
        "L" => Scale::decimal(-3),
        "deg" => Scale {
            numerator: std::f64::consts::PI,
            denominator: 180.0,
            decimal: 0,
        },
        "rpm" => Scale {
            numerator: std::f64::consts::PI,
            denominator: 30.0,
            decimal: 0,
        },
        "min" => Scale::times(60.0),
        "h" => Scale::times(3600.0),
        _ => return None,
    };
    Some(scale)
}

/// The scale of one unit name: an exact name first (so `min`, `h`, `cd`, `Pa` keep
/// their own meaning), then a prefix followed by a prefixable unit.
fn unit_scale(name: &str) -> Option<Scale> {
    if let Some(scale) = base_scale(name) {
        return Some(scale);
    }
    let (prefix, exponent) = PREFIXES.iter().find(|(p, _)| name.starts_with(p))?;
    let rest = &name[prefix.len()..];
    if !PREFIXABLE.contains(&rest) {
        return None;
    }
    let scale = base_scale(rest)?;
    Some(Scale {
        decimal: scale.decimal + exponent,
        ..scale
    })
}

/// Every spelling the converter accepts, for "did you mean" hints.
fn known_names() -> Vec<String> {
    let mut names: Vec<String> = PREFIXABLE
        .iter()
        .chain(UNPREFIXED)
        .map(|s| (*s).to_string())
        .collect();
    for (prefix, _) in PREFIXES {
        names.extend(PREFIXABLE.iter().map(|base| format!("{prefix}{base}")));
    }
    names
}

/// The SI factor of a bracketed unit; an unknown name is a diagnostic at that name.
pub fn si_factor(unit: &Unit) -> Result<f64, Box<Diagnostic>> {
    let (decimal, numerator, denominator) = split_scale(unit)?;
    Ok(power_of_ten(decimal) * numerator / denominator)
}

/// A unit's scale as a power of ten, times a numerator over a denominator (`deg`,
/// `rpm`, `min`, `h`; both 1 for the purely decimal units).
fn split_scale(unit: &Unit) -> Result<(i32, f64, f64), Box<Diagnostic>> {
    let mut decimal = 0i32;
    let mut numerator = 1.0f64;
    let mut denominator = 1.0f64;
    for factor in &unit.factors {
        let Some(scale) = unit_scale(&factor.name.name) else {
            let names = known_names();
            let matches = close_matches(&factor.name.name, names.iter().map(String::as_str));
            let mut diag = Diagnostic::error(
                codes::UNKNOWN_UNIT,
                factor.name.span,
                format!("unknown unit `{}`", factor.name.name),
            );
            // `mm2` for `mm^2`: a known unit followed by digits is a power written
            // without its `^` (the closest names, `mm`, `mA`, `mC`, miss the point).
            let name = factor.name.name.as_str();
            let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
            let power_without_caret =
                base.len() < name.len() && !base.is_empty() && unit_scale(base).is_some();
            diag = if power_without_caret {
                diag.with_hint(format!(
                    "a power is written with `^`: `{base}^{}`",
                    &name[base.len()..]
                ))
            } else if matches.is_empty() {
                diag.with_hint(
                    "units are SI names (m kg s A K mol cd N Pa J W V Ohm C F H Hz rad) with \
                     prefixes G M k c m u n, or bar deg rpm L min h",
                )
            } else {
                diag.with_hint(format!("did you mean {}?", matches.join(", ")))
            };
            return Err(Box::new(diag));
        };
        let power = factor.power;
        decimal += scale.decimal * power;
        let (up, down) = if power >= 0 {
            (scale.numerator, scale.denominator)
        } else {
            (scale.denominator, scale.numerator)
        };
        numerator *= up.powi(power.abs());
        denominator *= down.powi(power.abs());
    }
    Ok((decimal, numerator, denominator))
}

/// `10^decimal`, correctly rounded (`1e{n}` parsed from text is).
fn power_of_ten(decimal: i32) -> f64 {
    format!("1e{decimal}")
        .parse()
        .expect("a valid float literal")
}

/// `value·10^decimal` as the double nearest the decimal number the user wrote:
/// the shortest digits of `value` (those of the literal) with the exponent moved, so
/// `5 [mL]` is exactly `5e-6` and `3 [nm]` exactly `3e-9`, where the product with
/// the rounded factor `1e-6` or `1e-9` is one ulp off (4.9999999999999996e-6).
fn shift_decimal(value: f64, decimal: i32) -> f64 {
    if decimal == 0 || value == 0.0 || !value.is_finite() {
        return value;
    }
    let text = format!("{value:e}");
    text.split_once('e')
        .and_then(|(digits, exponent)| {
            let exponent: i32 = exponent.parse().ok()?;
            format!("{digits}e{}", exponent.checked_add(decimal)?)
                .parse::<f64>()
                .ok()
        })
        .unwrap_or(value * power_of_ten(decimal))
}

/// `value [unit]` in SI.
pub fn to_si(value: f64, unit: &Unit) -> Result<f64, Box<Diagnostic>> {
    let (decimal, numerator, denominator) = split_scale(unit)?;
    if numerator == 1.0 && denominator == 1.0 {
        return Ok(shift_decimal(value, decimal));
    }
    // `deg`, `rpm`, `min`, `h`: one product with the whole factor, which puts
    // `180 [deg]` on π and `36 [km/h]` on 10.
    Ok(value * (power_of_ten(decimal) * numerator / denominator))
}
