//! Argument parsers shared by the subcommands.

/// `N` comma-separated finite numbers, e.g. `-8,0,-8` (arguments that take them also accept a
/// leading minus sign: `allow_hyphen_values`).
pub fn floats<const N: usize>(s: &str) -> Result<[f32; N], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("expected {N} comma-separated numbers: {e}"))?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("expected {N} finite numbers, got {s:?}"));
    }
    v.try_into().map_err(|_| format!("expected {N} comma-separated numbers, got {s:?}"))
}
