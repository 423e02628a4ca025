//! `stlc split FILE [--spec NAME] [--kappa …] [--tau …] [--form …] [--emit …] [-o OUT]`

use stlc::lower::{self, Form};

use super::args;
use super::context::{Context, Exit};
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
    /// Split points κ₀,…,κ_l, comma-separated, or `auto` to choose them (override
    /// the file's `split`).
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
    /// With `--kappa auto`: list the splits compared and their estimated MILP
    /// sizes (on standard output before a text split, else on standard error).
    #[arg(long)]
    pub explain: bool,
}

#[derive(Clone, Copy, clap::ValueEnum, PartialEq)]
pub enum FormArg {
    Syntactic,
    Complete,
}

pub fn run(ctx: &Context, a: &SplitArgs) -> Exit {
    let loaded = io::load(ctx, &a.file)?;
    let spec = loaded.spec(ctx, a.spec.as_deref())?;
    let fragment = args::fragment(ctx, &loaded, spec, "splitting")?;
    let planned = args::split_plan(ctx, &loaded, &fragment, &a.kappa, &a.tau, args::Missing::Refuse)?;
    let plan = planned.plan;
    let mut explanation = String::new();
    if a.explain {
        match &planned.auto {
            Some(auto) => {
                let others = stlc::synth::autosplit::alternatives(&fragment, loaded.program.model_of(spec), &auto.plan, stlc::synth::Objective::Effort { weight: 1.0 }, &ctx.limits);
                explanation = stlc::emit::report::autosplit_text(&spec.name, spec.length, auto, &others);
            }
            None => return Err(ctx.fail(&[stlc::diagnostics::Diagnostic::unlocated(stlc::diagnostics::codes::USAGE, "--explain explains an automatic split").help("add --kappa auto")], None)),
        }
    }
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
    // The explanation goes where it does not corrupt a machine-readable output.
    let written = if explanation.is_empty() {
        io::write_output(a.out.as_deref(), &text)
    } else if a.out.is_some() || a.emit == Emit::Text {
        io::print(&explanation).and_then(|()| io::write_output(a.out.as_deref(), &format!("\n{text}")))
    } else {
        eprint!("{explanation}");
        io::write_output(None, &text)
    };
    match written {
        Ok(()) => Ok(super::context::EXIT_OK),
        Err(d) => Err(ctx.fail(&[d], None)),
    }
}
