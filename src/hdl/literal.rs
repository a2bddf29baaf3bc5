//! Literals: read rust-hdl's `VerilogLiteral` (its fields are private, so its
//! `Display` form `<bits>'h<hex>` / `<bits>'b<bin>`, possibly with a `-`, is
//! parsed) and print them back at an explicit width.

use num_bigint::{BigInt, Sign};
use num_traits::{One, Zero};
use rust_hdl::core::ast::VerilogLiteral;

/// A literal's value (may be negative for signed values) and its own width.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Lit {
    pub value: BigInt,
    pub width: usize,
}

pub(crate) fn parse(l: &VerilogLiteral) -> Result<Lit, String> {
    parse_text(&l.to_string())
}

/// A sized literal as text: `12'd1279`, `8'h3f`, `4'b1010` (and rust-hdl's
/// `-` after the base for negative values).
pub(crate) fn parse_text(s: &str) -> Result<Lit, String> {
    let bad = || format!("unreadable literal {s:?}");
    let (w, rest) = s.split_once('\'').ok_or_else(bad)?;
    let width: usize = w.parse().map_err(|_| bad())?;
    let mut chars = rest.chars();
    let radix = match chars.next() {
        Some('h') => 16,
        Some('b') => 2,
        Some('d') => 10,
        _ => return Err(bad()),
    };
    let digits: String = chars.collect();
    let (neg, digits) = match digits.strip_prefix('-') {
        Some(d) => (true, d),
        None => (false, digits.as_str()),
    };
    let mag = BigInt::parse_bytes(digits.as_bytes(), radix).ok_or_else(bad)?;
    Ok(Lit {
        value: if neg { -mag } else { mag },
        width,
    })
}

/// Parses a Rust integer literal as rust-hdl hands it over in `match` arms
/// (`3`, `0x1f`, `0b1010`, `1_000usize`, `true`).
pub(crate) fn parse_rust_int(s: &str) -> Option<BigInt> {
    let s: String = s
        .chars()
        .filter(|c| *c != '_' && !c.is_whitespace())
        .collect();
    match s.as_str() {
        "true" => return Some(BigInt::one()),
        "false" => return Some(BigInt::zero()),
        _ => {}
    }
    let (radix, body) = if let Some(b) = s.strip_prefix("0x") {
        (16, b)
    } else if let Some(b) = s.strip_prefix("0b") {
        (2, b)
    } else if let Some(b) = s.strip_prefix("0o") {
        (8, b)
    } else {
        (10, s.as_str())
    };
    // Drop a type suffix (u8, usize, i32, ...): it starts at the first 'u'/'i'.
    let body = match body.find(['u', 'i']) {
        Some(p) => &body[..p],
        None => body,
    };
    BigInt::parse_bytes(body.as_bytes(), radix)
}

/// `v` reduced to `width` bits, two's complement (always in `0..2^width`).
pub(crate) fn wrap(v: &BigInt, width: usize) -> BigInt {
    let m = BigInt::one() << width;
    let r = v % &m;
    if r.sign() == Sign::Minus {
        r + m
    } else {
        r
    }
}

/// Does `v` fit in `width` bits (unsigned, or two's complement when negative)?
pub(crate) fn fits(v: &BigInt, width: usize) -> bool {
    if v.sign() == Sign::Minus {
        let min = -(BigInt::one() << width.saturating_sub(1));
        *v >= min
    } else {
        v.bits() as usize <= width
    }
}

/// Prints `v` at exactly `width` bits: `1'b1`, `12'd1279`, `48'h...`, and the
/// signed form `8'shfb` (bit pattern in hex). Small unsigned values are decimal (they are counts
/// and limits); large ones hexadecimal (they are masks and patterns).
pub(crate) fn fmt(v: &BigInt, width: usize, signed: bool) -> String {
    let u = wrap(v, width);
    let s = if signed { "s" } else { "" };
    if width == 1 && !signed {
        return format!("1'b{u}");
    }
    if !signed && u < BigInt::from(10_000) {
        format!("{width}'{s}d{u}")
    } else {
        format!("{width}'{s}h{}", u.to_str_radix(16))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rust_hdl::core::prelude::{Bits, Signed};

    #[test]
    fn round_trips() {
        let l = parse(&VerilogLiteral::from(Bits::<12>::from(1279))).unwrap();
        assert_eq!((l.value.clone(), l.width), (BigInt::from(1279), 12));
        let l = parse(&VerilogLiteral::from(Signed::<8>::from(-5i64))).unwrap();
        assert_eq!(l.value, BigInt::from(-5));
        assert_eq!(fmt(&l.value, 8, true), "8'shfb");
        assert_eq!(
            fmt(&BigInt::from(0xdead_beefu32), 32, false),
            "32'hdeadbeef"
        );
        assert_eq!(fmt(&BigInt::from(1), 1, false), "1'b1");
        let l = parse(&VerilogLiteral::from(true)).unwrap();
        assert_eq!((l.value, l.width), (BigInt::one(), 1));
    }

    #[test]
    fn rust_ints() {
        assert_eq!(parse_rust_int("0x1f"), Some(BigInt::from(31)));
        assert_eq!(parse_rust_int("1_000usize"), Some(BigInt::from(1000)));
        assert_eq!(parse_rust_int("7 u8"), Some(BigInt::from(7)));
        assert_eq!(parse_rust_int("State$Idle"), None);
    }
}
