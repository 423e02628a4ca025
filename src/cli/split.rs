//! `stlc split FILE [--spec NAME] [--kappa …] [--tau …] [--form …] [--emit …] [-o OUT]`

use stlc::check::split::{validate, Given};
use stlc::diagnostics::{codes, Diagnostic};
use stlc::lower::{self, Form};
use stlc::syntax::ast;

use super::{io, Context, EXIT_ERROR, EXIT_FINDINGS};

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
    /// Split points κ₀,…,κ_l (override the file's `split`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub kappa: Option<Vec<f64>>,
    /// τ for every progress conjunct, or one per progress conjunct in order.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tau: Option<Vec<f64>>,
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

/// Pick the spec named by `--spec`, or the only one.
pub fn choose_spec<'p>(program: &'p stlc::check::Program, wanted: Option<&str>) -> Result<&'p stlc::check::Spec, String> {
    let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
    match wanted {
        Some(n) => program.spec(n).ok_or_else(|| format!("[{}] no spec `{n}` in the file; its specs are: {}", codes::SPEC_NOT_FOUND.0, names.join(", "))),
        None if program.specs.len() == 1 => Ok(&program.specs[0]),
        None => Err(format!("[{}] the file has several specs ({}); choose one with --spec NAME", codes::SPEC_NOT_FOUND.0, names.join(", "))),
    }
}

/// The split plan from flags over the file's declaration.
pub fn plan_for(
    ctx: &Context,
    file: &ast::File,
    spec: &stlc::check::Spec,
    kappa: &Option<Vec<f64>>,
    tau: &Option<Vec<f64>>,
) -> Result<stlc::check::SplitPlan, (Vec<Diagnostic>, u8)> {
    spec.require_fragment("splitting").map_err(|d| (vec![d], EXIT_FINDINGS))?;
    let decl = file.items.iter().find_map(|i| match i {
        ast::Item::Split(s) if s.spec.node == spec.name => Some(s),
        _ => None,
    });
    if kappa.is_none() && tau.is_none() {
        if let Some(plan) = &spec.split {
            return Ok(plan.clone());
        }
    }
    let from_flags = |v: &Vec<f64>| v.iter().map(|x| Given { value: *x, span: spec.name_span }).collect::<Vec<_>>();
    let from_decl = |v: &Vec<ast::Number>| v.iter().map(|n| Given { value: n.value, span: n.span }).collect::<Vec<_>>();
    let points = match (kappa, decl) {
        (Some(k), _) => from_flags(k),
        (None, Some(d)) => from_decl(&d.points),
        (None, None) => {
            return Err((
                vec![Diagnostic::new(codes::SPLIT_MISSING, spec.name_span, format!("no split points for spec `{}`", spec.name))
                    .label("this spec has no `split` declaration")
                    .help(format!("pass --kappa 0,…,{} or declare `split {} at 0, …, {};`", spec.length, spec.name, spec.length))],
                EXIT_ERROR,
            ))
        }
    };
    let taus = match (tau, decl) {
        (Some(t), _) => from_flags(t),
        (None, Some(d)) => from_decl(&d.tau),
        (None, None) => Vec::new(),
    };
    let at = decl.map_or(spec.name_span, |d| d.span);
    let flags_used = kappa.is_some() || tau.is_some();
    validate(spec, &points, &taus, at, &ctx.limits).map_err(|errs| {
        let errs = if flags_used {
            errs.into_iter().map(|d| Diagnostic { message: format!("{} (from the command line)", d.message), ..d }).collect()
        } else {
            errs
        };
        (errs, if flags_used { EXIT_ERROR } else { EXIT_FINDINGS })
    })
}

pub fn run(ctx: &Context, args: &SplitArgs) -> u8 {
    let loaded = match io::load(ctx, &args.file) {
        Ok(l) => l,
        Err(c) => return c,
    };
    let (program, file, name) = (loaded.program(), loaded.file(), &loaded.name);
    let spec = match loaded.spec(args.spec.as_deref()) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let plan = match plan_for(ctx, file, spec, &args.kappa, &args.tau) {
        Ok(p) => p,
        Err((diags, code)) => {
            loaded.report(&diags, ctx.color);
            return code;
        }
    };
    let form = match args.form {
        FormArg::Syntactic => Form::Syntactic,
        FormArg::Complete => Form::Complete,
    };
    let split = match lower::lower(spec, &plan, form) {
        Ok(s) => s,
        Err(d) => {
            loaded.report(&[d], ctx.color);
            return EXIT_FINDINGS;
        }
    };
    let text = match args.emit {
        Emit::Text => stlc::emit::split::text(file, program, spec, &split, name),
        Emit::Json => stlc::emit::split::json(&stlc::emit::split::document(program, spec, &split)),
        Emit::Yaml => stlc::emit::split::yaml(&stlc::emit::split::document(program, spec, &split)),
        Emit::Svg => stlc::emit::timeline::svg(program, spec, &split),
    };
    io::write_output(args.out.as_deref(), &text)
}
