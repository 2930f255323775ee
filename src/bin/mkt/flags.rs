//! How the CLI shows the options the core names in its messages.
//!
//! The core names a joint-path option in an error, a warning or a hint as the options documents
//! and the JS API spell it, in backticks (`` `maxTimeScale` ``, one of
//! [`PathOptions::FIELDS`], and `` `task` `` / `` `format` ``); it knows no front end. The CLI
//! shows the flag that sets it instead (`` `--max-time-scale` ``), here and nowhere else:
//! `mkt ur5 path` passes its errors and warnings (the core's joint-path messages) through
//! [`in_cli_words`], before it prefixes a file name, so that a file name or any other
//! command's message (an unknown field `speed` in a demonstration file) is never rewritten.

use mkt_gmm::kinematics::PathOptions;

/// The options the core names that are not fields of [`PathOptions`]: `mkt ur5 path`'s task
/// and export format (arguments of `ur5Path` and `JointPath.export` in JS).
const ARGUMENTS: [&str; 2] = ["task", "format"];

/// The long flag of `mkt ur5 path` that sets the option `name` (a JS / JSON name).
fn flag(name: &str) -> String {
    if name == "safetyPlanes" {
        // One flag per plane, repeated.
        return "--safety-plane".to_owned();
    }
    let mut out = String::from("--");
    for c in name.chars() {
        if c.is_ascii_uppercase() {
            out.push('-');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

/// `message` with every option it names in backticks written as its flag: the text the CLI
/// prints for a core error or warning.
pub fn in_cli_words(message: &str) -> String {
    let mut out = String::with_capacity(message.len() + 16);
    let mut rest = message;
    // Backticks pair up in order; only a span that is exactly an option name is rewritten.
    while let Some(open) = rest.find('`') {
        let Some(len) = rest[open + 1..].find('`') else { break };
        let (span, after) = (&rest[open + 1..open + 1 + len], &rest[open + 2 + len..]);
        out.push_str(&rest[..open]);
        if PathOptions::FIELDS.contains(&span) || ARGUMENTS.contains(&span) {
            out.push('`');
            out.push_str(&flag(span));
            out.push('`');
        } else {
            out.push_str(&rest[open..open + 2 + len]);
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn every_option_the_core_names_is_a_flag_of_mkt_ur5_path() {
        let cli = crate::Cli::command();
        let path = cli.find_subcommand("ur5").and_then(|c| c.find_subcommand("path")).expect("mkt ur5 path");
        let longs: Vec<String> = path.get_arguments().filter_map(|a| a.get_long()).map(|l| format!("--{l}")).collect();
        for name in PathOptions::FIELDS.iter().chain(&ARGUMENTS) {
            assert!(longs.contains(&flag(name)), "`{name}` → {} is not a flag of mkt ur5 path: {longs:?}", flag(name));
        }
    }

    #[test]
    fn only_backticked_option_names_are_rewritten() {
        assert_eq!(
            in_cli_words("give a shorter `duration`, a larger `maxTimeScale` or `safetyPlanes`; `writing` stays"),
            "give a shorter `--duration`, a larger `--max-time-scale` or `--safety-plane`; `writing` stays"
        );
        assert_eq!(in_cli_words("invalid parameter `task`: `drawing`"), "invalid parameter `--task`: `drawing`");
        // An unpaired backtick and text without any are kept as they are.
        assert_eq!(in_cli_words("a ` b `speed"), "a ` b `speed");
        assert_eq!(in_cli_words("no option here"), "no option here");
        assert_eq!(in_cli_words("`speed`"), "`--speed`");
    }
}
