//! `stlc split FILE [--spec NAME] [--kappa …] [--tau …] [--form …] [--emit …] [-o OUT]`

use stlc::lower::{self, Form};

use super::args;
use super::context::Context;
use super::io;

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum Emit {
    Text,
    Json,
    Yaml,
    Svg,
}

#[derive(clap::Args)]
pub struct SplitArgs {
    /// The `.stl` file.
    pub file: String,
    /// Which spec (needed when the file has several).
    #[arg(long)]
    pub spec: Option<String>,
    /// Split points κ₀,…,κ_l, comma-separated (override the file's `split`).
    #[arg(long, allow_hyphen_values = true, value_name = "K0,K1,…")]
    pub kappa: Option<String>,
    /// τ for every progress conjunct, or one per progress conjunct in order.
    #[arg(long, allow_hyphen_values = true, value_name = "T,…")]
    pub tau: Option<String>,
    #[arg(long, value_enum, default_value_t = FormArg::Complete)]
    pub form: FormArg,
    #[arg(long, value_enum, default_value_t = Emit::Text)]
    pub emit: Emit,
    /// Write to this file instead of standard output.
    #[arg(short, long)]
    pub out: Option<String>,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum FormArg {
    Syntactic,
    Complete,
}

pub fn run(ctx: &Context, a: &SplitArgs) -> u8 {
    let loaded = match io::load(ctx, &a.file) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let spec = match loaded.spec(ctx, a.spec.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let fragment = match args::fragment(ctx, &loaded, spec, "splitting") {
        Ok(f) => f,
        Err(c) => return c,
    };
    let plan = match args::split_plan(ctx, &loaded, &fragment, &a.kappa, &a.tau) {
        Ok(p) => p,
        Err(c) => return c,
    };
    let form = match a.form {
        FormArg::Syntactic => Form::Syntactic,
        FormArg::Complete => Form::Complete,
    };
    let split = lower::lower(&fragment, &plan, form);
    let program = &loaded.program;
    let text = match a.emit {
        Emit::Text => stlc::emit::split::text(&loaded.file, program, spec, &split, &loaded.name),
        Emit::Json => stlc::emit::split::json(&stlc::emit::split::document(program, spec, &split)),
        Emit::Yaml => stlc::emit::split::yaml(&stlc::emit::split::document(program, spec, &split)),
        Emit::Svg => stlc::emit::timeline::svg(program, spec, &split),
    };
    match io::write_output(a.out.as_deref(), &text) {
        Ok(()) => super::context::EXIT_OK,
        Err(d) => ctx.fail(&[d], None),
    }
}
