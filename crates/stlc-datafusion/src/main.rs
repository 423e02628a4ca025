//! `stlc-sql QUERY…`: run SQL with the STL window functions registered, files
//! and globs usable as tables (`FROM 'logs/*.parquet'`), and print each
//! result as a table (`--csv` for CSV). Exit code 2 on an error.

use std::process::ExitCode;

use datafusion::arrow::csv::Writer;
use datafusion::arrow::util::pretty::pretty_format_batches;
use datafusion::prelude::SessionContext;

#[tokio::main]
async fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let csv = args.iter().any(|a| a == "--csv");
    args.retain(|a| a != "--csv");
    if args.is_empty() || args.iter().any(|a| a == "--help" || a == "-h") {
        eprintln!("usage: stlc-sql [--csv] QUERY…\n  e.g. stlc-sql \"SELECT log, t, stl_robustness('mission.stl', 'mission', x, y) OVER (PARTITION BY log ORDER BY t) AS rho FROM 'logs/*.parquet'\"");
        return ExitCode::from(2);
    }
    let ctx = SessionContext::new().enable_url_table();
    stlc_datafusion::register(&ctx);
    for query in &args {
        let batches = match ctx.sql(query).await {
            Ok(df) => df.collect().await,
            Err(e) => Err(e),
        };
        let batches = match batches {
            Ok(b) => b,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        if csv {
            let mut w = Writer::new(std::io::stdout());
            for b in &batches {
                if let Err(e) = w.write(b) {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            }
        } else {
            match pretty_format_batches(&batches) {
                Ok(table) => println!("{table}"),
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            }
        }
    }
    ExitCode::SUCCESS
}
