//! Axis ticks for the SVG pictures: round numbers (1, 2 or 5 times a power of
//! ten) that a reader can use to read values off a plot.

/// The tick step and the ticks covering \[lo, hi\] with at most about `most` ticks.
pub fn ticks(lo: f64, hi: f64, most: usize) -> (f64, Vec<f64>) {
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let raw = span / most.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * magnitude).find(|s| *s >= raw).unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|i| i as f64 * step).map(|v| if v == 0.0 { 0.0 } else { v }).collect();
    (step, ticks)
}

/// A tick value with as many decimals as its step needs (`2`, `0.5`, `-1.25`).
pub fn label(v: f64, step: f64) -> String {
    // Steps are 1, 2 or 5 times a power of ten: that power's decimals suffice.
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

/// Escape text for SVG.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
