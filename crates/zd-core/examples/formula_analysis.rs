//! A formula analysis: the catalogue and one formula of your own, with
//! their orders, error constants, stable gain ranges and best gains.
//!
//! `cargo run -p zd-core --example formula_analysis [-- "a_0, a_1, …"]`

use zd_core::{Formula, CATALOGUE};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut formulas: Vec<Formula> = CATALOGUE.iter().map(|e| e.formula()).collect();
    if let Some(text) = std::env::args().nth(1) {
        formulas.push(Formula::parse(&text)?);
    }
    println!(
        "{:<14} {:>2} {:>5} {:>8} {:>10} {:>9} {:>9}",
        "formula", "N", "order", "M_p+1", "0-stable", "h_max", "h_best"
    );
    for f in &formulas {
        let a = f.analyze()?;
        let h_max = a
            .gain_range()
            .map_or("none".into(), |r| format!("{:.6}", r.hi));
        let h_best = a.best_gain().map_or("-".into(), |(h, _)| format!("{h:.4}"));
        println!(
            "{:<14} {:>2} {:>5} {:>8} {:>10} {:>9} {:>9}",
            f.name(),
            f.instants(),
            f.order(),
            f.error_constant().to_string(),
            a.zero_stable(),
            h_max,
            h_best
        );
    }
    // A formula typed in by hand is recognised when it is a catalogue entry.
    let typed = Formula::parse("8/18, 1/18, -6/18, -5/18, 2/18")?;
    println!("\ntyped in: {typed}");
    assert_eq!(typed.name(), "lzlm-2018");
    Ok(())
}
