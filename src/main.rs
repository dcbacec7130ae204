//! `pecert`: a thin command line over the library. Exit codes: 0 ok, 1 a claim refused, a
//! requirement not met or an input changed, 2 bad input or a work limit (each subcommand's
//! `--help` says what they mean for it). Every error goes to stderr: clap's `error: …` for a
//! flag or a value it refuses (exit 2), else `pecert: FILE[:LINE[:COL]]: message`, with the
//! flag as FILE for a value given on the command line (`pecert: --window: …`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use pecert::app::{self, exit, CertifyArgs, CheckFormat};
use pecert::bounds::selection::BoundName;
use pecert::model::Decimal;
use pecert::report::progress::{enabled, Spinner};

/// The end of the top-level `--help`: the exit codes of every subcommand, and where errors go.
const EXIT_CODES: &str = "\
Exit codes:
  0  done; every claim checked holds and every requirement is met
  1  a claim was refused, a requirement of the network file's [require] is not met (certify
     still writes the certificate, with the verdicts), or an input changed since its
     certificate was written (simulate: the simulation crossed an envelope)
  2  bad input or a work limit, so nothing is certified (check: a certificate is not
     checked): a file cannot be read or parsed, an argument is invalid, or the work asked
     for is above a limit (--limit NAME=VALUE raises it)
Each subcommand's --help says what they mean for it.

Errors go to stderr: `error: …` (naming the flag) for a flag or a value refused as given,
else `pecert: FILE[:LINE[:COL]]: message`, the flag standing for FILE when the value is
one given on the command line (`pecert: --window: …`).";

const CERTIFY_EXIT_CODES: &str = "\
Exit codes:
  0  done: what was proved is printed (and written with --out), and every requirement of the
     network file's [require] is met
  1  a requirement of [require] is not met; the certificate is still written (with --out),
     with the verdicts
  2  bad input or a work limit: a file cannot be read or parsed, an argument is invalid, the
     work asked for is above a limit (--limit), or the certificate cannot be written; no
     certificate is written (an existing --out file is left as it was)";

const CHECK_EXIT_CODES: &str = "\
Exit codes:
  0  every claim of every certificate holds and every requirement of their network files is
     met
  1  a claim was refused, a requirement is not met, or an input changed since its
     certificate was written (its SHA-256 differs)
  2  a certificate cannot be checked: it or an input it names is unreadable, malformed, not a
     regular file, above the size cap or outside the allowed folders, or checking it needs
     work above a limit (--limit); or an argument is invalid. Its error goes to stderr (the
     json and junit reports list it too)
With several certificates the worst code wins (2 over 1 over 0).";

const SIMULATE_EXIT_CODES: &str = "\
Exit codes:
  0  the exact simulation stayed under every certified envelope at every output time
  1  the simulation crossed a certified envelope: a soundness bug, please report it
  2  bad input or a work limit: a file cannot be read or parsed, an argument is invalid, the
     work asked for is above a limit (--limit), or an output file cannot be written";

const COMPARE_EXIT_CODES: &str = "\
Exit codes:
  0  done: every gain certified, the comparison printed (a rate not proved is shown as `-`;
     the requirements of [require] are not judged)
  2  bad input or a work limit: a file cannot be read or parsed, an argument is invalid, the
     work asked for is above a limit (--limit), or the plot cannot be written";

const FIXTURE_EXIT_CODES: &str = "\
Exit codes:
  0  the fixture's network.toml and weights.csv are written
  2  they cannot be written, or an argument is invalid";

#[derive(Parser)]
#[command(
    name = "pecert",
    version,
    about = "Certified consensus convergence rates for time-varying networks",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print each stage's wall time and the peak memory on stderr (measurement only).
    #[arg(long, global = true)]
    timings: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Prove the PE constants and rates of a network and write a certificate.
    #[command(after_help = CERTIFY_EXIT_CODES)]
    Certify {
        /// The network file (network.toml).
        network: PathBuf,
        /// Gain k (overrides the network file).
        // Negative numbers are values, so `--gain -1` reaches our own "> 0" check.
        #[arg(long, allow_negative_numbers = true, value_parser = app::args::gain)]
        gain: Option<String>,
        /// Window length T (overrides [certify] window).
        #[arg(long, allow_negative_numbers = true, value_parser = app::args::window)]
        window: Option<String>,
        /// Spanning tree edges, comma-separated (overrides [certify] tree).
        #[arg(long, value_delimiter = ',')]
        tree: Option<Vec<String>>,
        /// Where to write the certificate (JSON). Without it only the report is printed.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also run the Clarabel programs (μ₁ program, Lyapunov SDP) and prove their answers.
        #[arg(long)]
        optimize: bool,
        /// The bounds to compute, comma-separated (default: every one that applies). `pe` is
        /// always computed (`paper` alone means `pe,paper`); `periodic` includes the chain
        /// form and the Floquet estimate and needs periodic signals; `lyapunov` needs
        /// --optimize.
        #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
        bounds: Option<Vec<BoundName>>,
        /// Raise (or lower) a work limit, e.g. `--limit grid_windows=100000` (repeatable;
        /// the limits and their defaults are listed in the README).
        #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = app::args::limit)]
        limit: Vec<String>,
        /// No progress spinner.
        #[arg(long, short)]
        quiet: bool,
        /// Largest input file read, in bytes (each of network.toml, the signals CSV).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        max_input_bytes: Option<u64>,
        /// The ε of the settling-time claims, comma-separated decimals, each 0 < ε < 1 (the
        /// ε of [require] settle are added).
        #[arg(
            long,
            value_name = "LIST",
            value_delimiter = ',',
            allow_hyphen_values = true,
            default_value = app::DEFAULT_EPS,
            value_parser = app::parse_eps
        )]
        eps: Vec<Decimal>,
    },
    /// Re-prove every claim of the certificates from their inputs, and judge the requirements
    /// of their network files.
    #[command(after_help = CHECK_EXIT_CODES)]
    Check {
        /// Certificate files.
        #[arg(required = true)]
        certificates: Vec<PathBuf>,
        /// A folder (besides the working directory's tree) that the input files named by a
        /// certificate may be in; repeatable.
        #[arg(long, value_name = "DIR")]
        allow_inputs: Vec<PathBuf>,
        /// Largest file read, in bytes (each certificate and each input it names).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        max_input_bytes: Option<u64>,
        /// Raise (or lower) a work limit, e.g. `--limit grid_windows=100000` (repeatable;
        /// the limits and their defaults are listed in the README).
        #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = app::args::limit)]
        limit: Vec<String>,
        /// The report: text (a line per claim and per requirement), json (one object with a
        /// `version`), or junit (JUnit XML: a test case per claim and per requirement).
        #[arg(long, value_enum, default_value_t = CheckFormat::Text)]
        format: CheckFormat,
    },
    /// Propagate the held dynamics exactly and check them against every certified envelope.
    #[command(after_help = SIMULATE_EXIT_CODES)]
    Simulate {
        /// The network file (network.toml).
        network: PathBuf,
        /// Initial state, one value per agent, comma-separated (e.g. `--x0 0.1,0.1,0.77,0.8`).
        #[arg(long, allow_hyphen_values = true, value_parser = app::args::state)]
        x0: String,
        /// Initial second coordinates, for 2-D positions (each coordinate evolves alike).
        #[arg(long, allow_hyphen_values = true, value_parser = app::args::state)]
        y0: Option<String>,
        /// Simulate until this time (at most t_N for a finite horizon).
        #[arg(long, allow_hyphen_values = true, value_parser = app::args::until)]
        until: String,
        /// Gain k (overrides the network file).
        #[arg(long, allow_negative_numbers = true, value_parser = app::args::gain)]
        gain: Option<String>,
        /// Write an SVG plot: the agents, and the norms under every certified envelope.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the trace as CSV (`t,x1..xn[,y1..yn]`, one row per output time).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Raise (or lower) a work limit, e.g. `--limit grid_windows=100000` (repeatable;
        /// the limits and their defaults are listed in the README).
        #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = app::args::limit)]
        limit: Vec<String>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Largest input file read, in bytes (each of network.toml, the signals CSV).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        max_input_bytes: Option<u64>,
    },
    /// Certify at several gains and compare every proved rate with the Floquet limit.
    #[command(after_help = COMPARE_EXIT_CODES)]
    Compare {
        /// The network file (network.toml).
        network: PathBuf,
        /// Gains k, comma-separated.
        #[arg(
            long,
            allow_hyphen_values = true,
            default_value = app::DEFAULT_GAINS,
            value_parser = app::args::gains
        )]
        gains: String,
        /// Window length T (overrides [certify] window).
        #[arg(long, allow_negative_numbers = true, value_parser = app::args::window)]
        window: Option<String>,
        /// Write an SVG plot: rate versus k on log–log axes, one line per bound.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Print the comparison as JSON.
        #[arg(long)]
        json: bool,
        /// Also run the Clarabel programs at every gain (adds the Lyapunov SDP's rate).
        #[arg(long)]
        optimize: bool,
        /// The bounds to compute, comma-separated (default: every one that applies). `pe` is
        /// always computed (`paper` alone means `pe,paper`); `periodic` includes the chain
        /// form and the Floquet estimate and needs periodic signals; `lyapunov` needs
        /// --optimize.
        #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
        bounds: Option<Vec<BoundName>>,
        /// Raise (or lower) a work limit, e.g. `--limit grid_windows=100000` (repeatable;
        /// the limits and their defaults are listed in the README).
        #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = app::args::limit)]
        limit: Vec<String>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        /// Largest input file read, in bytes (each of network.toml, the signals CSV).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        max_input_bytes: Option<u64>,
    },
    /// Write a fixture's input files.
    #[command(after_help = FIXTURE_EXIT_CODES)]
    Fixture {
        /// Which fixture.
        #[arg(value_enum)]
        which: FixtureName,
        /// Folder to write network.toml and weights.csv into.
        dir: PathBuf,
    },
}

/// The fixtures `pecert fixture` can write.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FixtureName {
    /// The paper's 4-agent example.
    Paper,
    /// Piecewise-constant graphs, none connected on its own (the paper's corollary).
    Switching,
    /// A finite, irregularly sampled log.
    FiniteLog,
}

/// Runs the command of the command line, one function each; the exit code is theirs.
fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.timings {
        pecert::timings::enable();
    }
    let code = match cli.command {
        Command::Certify {
            network,
            gain,
            window,
            tree,
            out,
            optimize,
            bounds,
            limit,
            quiet,
            max_input_bytes,
            eps,
        } => with_limits(&limit, |limits| {
            let args = CertifyArgs {
                network,
                gain,
                window,
                tree,
                out,
                optimize,
                bounds,
                max_input_bytes,
                limits,
                eps,
            };
            certify(&args, quiet)
        }),
        Command::Check {
            certificates,
            allow_inputs,
            max_input_bytes,
            limit,
            format,
        } => with_limits(&limit, |limits| {
            check(
                &certificates,
                &allow_inputs,
                max_input_bytes,
                &limits,
                format,
            )
        }),
        Command::Simulate {
            network,
            x0,
            y0,
            until,
            gain,
            plot,
            csv,
            json,
            limit,
            quiet,
            max_input_bytes,
        } => with_limits(&limit, |limits| {
            let args = app::SimulateArgs {
                network,
                x0,
                y0,
                until,
                gain,
                plot,
                csv,
                quiet,
                max_input_bytes,
                limits,
            };
            simulate(&args, json)
        }),
        Command::Compare {
            network,
            gains,
            window,
            plot,
            json,
            optimize,
            bounds,
            limit,
            quiet,
            max_input_bytes,
        } => with_limits(&limit, |limits| {
            let args = app::CompareArgs {
                network,
                gains: Some(gains),
                window,
                plot,
                optimize,
                bounds,
                quiet,
                max_input_bytes,
                limits,
            };
            compare(&args, json)
        }),
        Command::Fixture { which, dir } => fixture(which, &dir),
    };
    ExitCode::from(code as u8)
}

/// `pecert certify`: the report, then the certificate written to `--out` (if given). Exit 1
/// when a requirement of the network file is not met (once the certificate recording the
/// verdicts is written), 2 on bad input.
fn certify(args: &CertifyArgs, quiet: bool) -> i32 {
    // Shown only on a terminal and only once the work takes a noticeable time.
    let mut spinner = Spinner::new("certifying", enabled(quiet));
    let result = pecert::timings::stage("certify (all stages)", || app::certify(args));
    spinner.finish();
    let c = match result {
        Ok(c) => c,
        Err(e) => {
            eprintln!("pecert: {e}");
            return exit::BAD_INPUT;
        }
    };
    print!("{}", app::certify_report(&c));
    // An unmet requirement is exit 1, once the certificate (recording the verdicts) is
    // written.
    let done = if c.requirements_met() {
        exit::OK
    } else {
        let v = &c.certificate.requirements;
        let unmet = v.iter().filter(|v| !v.met).count();
        eprintln!(
            "pecert: {}: requirements of the network file not met: {unmet} of {}",
            c.network.path.display(),
            v.len()
        );
        exit::REFUSED
    };
    match &args.out {
        Some(path) => match pecert::timings::stage("write", || app::write_certificate(path, &c)) {
            Ok(()) => {
                println!("certificate written to {}", path.display());
                done
            }
            Err(e) => {
                eprintln!("pecert: {e}");
                exit::BAD_INPUT
            }
        },
        None => {
            println!("(no --out FILE: certificate not written)");
            done
        }
    }
}

/// `pecert check`: re-proves each certificate, its inputs confined to the working
/// directory's tree and the `--allow-inputs` folders; the exit code of the report.
fn check(
    certificates: &[PathBuf],
    allow_inputs: &[PathBuf],
    max_input_bytes: Option<u64>,
    limits: &pecert::model::WorkLimits,
    format: CheckFormat,
) -> i32 {
    match pecert::model::Confinement::new(allow_inputs) {
        Ok(confinement) => {
            let policy = pecert::model::InputPolicy {
                max_bytes: max_input_bytes.unwrap_or(pecert::model::DEFAULT_MAX_INPUT_BYTES),
                confinement: Some(confinement),
            };
            let checked = pecert::timings::stage("check (all certificates)", || {
                app::check_as(certificates, &policy, limits, format)
            });
            print!("{}", checked.report);
            for e in &checked.errors {
                eprintln!("pecert: {e}");
            }
            checked.code
        }
        Err(e) => {
            eprintln!("pecert: {e}");
            exit::BAD_INPUT
        }
    }
}

/// Prints a command's result on stdout: its JSON (pretty) with `--json`, else its text.
fn print_result(json: bool, value: &serde_json::Value, text: &str) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(value).expect("a JSON value serialises")
        );
    } else {
        print!("{text}");
    }
}

/// `pecert simulate`: the summary (text, or JSON with `--json`); a violated envelope is a
/// soundness bug, said on stderr too.
fn simulate(args: &app::SimulateArgs, json: bool) -> i32 {
    match app::simulate(args) {
        Ok(s) => {
            print_result(json, &s.json, &s.text);
            if s.code != exit::OK {
                eprintln!(
                    "pecert: SOUNDNESS BUG: a certified envelope lies below the exact \
                     simulation (see the summary); please report it"
                );
            }
            s.code
        }
        Err(e) => {
            eprintln!("pecert: {e}");
            exit::BAD_INPUT
        }
    }
}

/// `pecert compare`: the table (text, or JSON with `--json`).
fn compare(args: &app::CompareArgs, json: bool) -> i32 {
    match app::compare(args) {
        Ok(c) => {
            print_result(json, &c.json, &c.text);
            exit::OK
        }
        Err(e) => {
            eprintln!("pecert: {e}");
            exit::BAD_INPUT
        }
    }
}

/// `pecert fixture`: writes one of the built-in example networks into `dir`.
fn fixture(which: FixtureName, dir: &std::path::Path) -> i32 {
    use pecert::fixture;
    let written = match which {
        FixtureName::Paper => fixture::write_paper_fixture(dir),
        FixtureName::Switching => fixture::write_switching_fixture(dir),
        FixtureName::FiniteLog => fixture::write_finite_log_fixture(dir),
    };
    match written {
        Ok(()) => {
            println!("wrote {}/network.toml and weights.csv", dir.display());
            exit::OK
        }
        Err(e) => {
            eprintln!("pecert: {}: {e}", dir.display());
            exit::BAD_INPUT
        }
    }
}

/// Runs `command` with the work limits of `--limit NAME=VALUE` flags, or returns exit code 2
/// after printing why they are bad.
fn with_limits(specs: &[String], command: impl FnOnce(pecert::model::WorkLimits) -> i32) -> i32 {
    match limits_or_exit(specs) {
        Ok(limits) => command(limits),
        Err(code) => code,
    }
}

/// The work limits of `--limit NAME=VALUE` flags, or the exit code 2 after printing why.
fn limits_or_exit(specs: &[String]) -> Result<pecert::model::WorkLimits, i32> {
    pecert::model::WorkLimits::from_specs(specs).map_err(|e| {
        eprintln!("pecert: {e}");
        exit::BAD_INPUT
    })
}
