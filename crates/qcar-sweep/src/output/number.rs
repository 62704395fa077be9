//! Numbers as the CSV rows (and cells read back) write them.

/// Append `v` in its shortest round-trip decimal form, laid out as Rust's `{}` lays it
/// out: never an exponent, no trailing `.0` (`1`, `0.0000001`, `-0`, `NaN`, `inf`).
///
/// The digits come from `zmij` rather than `{}`: the standard library's formatter took
/// about 110 ns a number, a third of a linear case's whole cost in the batch engine;
/// `zmij` takes about a third of that. Both give the fewest digits that read back as
/// `v`; where two such strings are equally near `v` (an exact tie in the seventeenth
/// significant digit) `zmij` rounds to even and `{}` upwards, so the two texts can
/// differ in that last digit, never in the value they read back as.
pub fn push_number(out: &mut String, v: f64) {
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format(v);
    // zmij writes no exponent from 1e-5 up to 1e16: well inside that, the text needs no
    // scan for one (a tenth of writing a number). Elsewhere its exponent, when it writes
    // one, is `e` and at most four more bytes (`e-324`): only those are scanned
    // (`str::find` would cost a call to memchr).
    let exponent_at = if (1e-4..1e15).contains(&v.abs()) {
        None
    } else {
        let bytes = text.as_bytes();
        let tail = bytes.len().saturating_sub(5);
        bytes[tail..]
            .iter()
            .rposition(|&b| b == b'e')
            .map(|k| tail + k)
    };
    let Some(e) = exponent_at else {
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    };
    // d.ddde±x (zmij's form below 1e-5 and from 1e16 on): the digits, then the point
    // moved x places.
    let (mantissa, exponent) = (&text[..e], &text[e + 1..]);
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    // zmij writes a decimal exponent within ±400; were it ever otherwise, its own text
    // (the same value, with an exponent) is written.
    let Ok(exponent) = exponent.parse::<i32>() else {
        out.push_str(text);
        return;
    };
    let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits = whole.len() + fraction.len();
    let point = whole.len() as i32 + exponent; // digits before the decimal point
    out.push_str(sign);
    if point <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', point.unsigned_abs() as usize));
        out.push_str(whole);
        out.push_str(fraction);
    } else if point as usize >= digits {
        out.push_str(whole);
        out.push_str(fraction);
        out.extend(std::iter::repeat_n('0', point as usize - digits));
    } else {
        // Not reached (zmij's exponent form has one digit before its point, so a positive
        // exponent puts every digit before the decimal point), but correct.
        let split = point as usize - whole.len();
        out.push_str(whole);
        out.push_str(&fraction[..split]);
        out.push('.');
        out.push_str(&fraction[split..]);
    }
}
