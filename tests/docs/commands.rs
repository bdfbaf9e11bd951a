//! The `proxemic ...` command lines the docs hold, and whether the binary's parser takes them.

/// Whether a code block with this language tag holds shell lines (an untagged block does).
pub(crate) fn shell_block(tag: &str) -> bool {
    matches!(tag, "" | "sh" | "bash" | "shell" | "console")
}

/// The command lines of a doc: (line number, text after `proxemic`, whether it comes from a
/// code span in prose rather than a code block).
pub(crate) fn commands(text: &str) -> Vec<(usize, String, bool)> {
    let mut found = Vec::new();
    // Some(whether it is shell) inside a code block.
    let mut block: Option<bool> = None;
    let mut pending: Option<(usize, String)> = None;
    // The prose, line by line (code blocks as empty lines), for its code spans.
    let mut prose: Vec<(usize, &str)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let n = n + 1;
        if let Some(tag) = line.trim_start().strip_prefix("```") {
            block = match block {
                None => Some(shell_block(tag.trim())),
                Some(_) => None,
            };
            prose.push((n, ""));
            continue;
        }
        match block {
            None => prose.push((n, line)),
            Some(false) => {}
            Some(true) => {
                let cmd = match pending.take() {
                    Some((start, mut cmd)) => {
                        cmd.truncate(cmd.trim_end().len());
                        cmd.push(' ');
                        cmd.push_str(line.trim());
                        Some((start, cmd))
                    }
                    None => command_in(line).map(|c| (n, c)),
                };
                if let Some((start, cmd)) = cmd {
                    match cmd.strip_suffix('\\') {
                        Some(c) => pending = Some((start, c.to_string())),
                        None => found.push((start, cut(&cmd), false)),
                    }
                }
            }
        }
    }
    // Code spans of prose (`proxemic ...`), which may run over a line break.
    let mut span: Option<(usize, String)> = None;
    for (n, line) in prose {
        if line.is_empty() {
            // A blank line ends a paragraph, and a span with it.
            span = None;
            continue;
        }
        for (i, part) in line.split('`').enumerate() {
            if i > 0 {
                span = match span.take() {
                    Some((start, text)) => {
                        if let Some(cmd) = command_in(&text) {
                            found.push((start, cut(&cmd), true));
                        }
                        None
                    }
                    None => Some((n, String::new())),
                };
            }
            if let Some((_, text)) = span.as_mut() {
                if !text.is_empty() || i == 0 {
                    text.push(' ');
                }
                text.push_str(part);
            }
        }
    }
    found.sort();
    found
}

/// The command after `proxemic ` (or `target/release/proxemic `, or a prompt's `$ `) at the
/// start of `line`, if the line runs the program.
pub(crate) fn command_in(line: &str) -> Option<String> {
    let line = line.trim();
    let line = line.strip_prefix("$ ").unwrap_or(line);
    let line = line.strip_prefix("target/release/").unwrap_or(line);
    line.strip_prefix("proxemic ")
        .map(|rest| rest.trim().to_string())
}

/// `command` up to the first unquoted `;`, or `|`, `&`, `>` or `#` after a space (a shell's
/// end of command; `physics|model` in a synopsis is one word).
pub(crate) fn cut(command: &str) -> String {
    let mut quote = None;
    let mut after_space = false;
    for (i, c) in command.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, ';') => return command[..i].trim().to_string(),
            (None, '|' | '&' | '>' | '#') if after_space => {
                return command[..i].trim().to_string();
            }
            _ => {}
        }
        after_space = c.is_whitespace();
    }
    command.trim().to_string()
}

/// What a capitalised placeholder of a synopsis stands for when the line is parsed.
pub(crate) fn placeholder(name: &str) -> Option<&'static str> {
    Some(match name {
        "WORLD" => "worlds/s_curve.toml",
        "LESSON" => "lessons/01_halls_zones.toml",
        "DIR" | "OUT" | "RUN_DIR" => "out/docs",
        "FILE" => "out/docs/file",
        "N" | "I" => "1",
        "S" | "T" | "EVERY" => "5",
        "PX_PER_M" => "40",
        "WxH" => "640x360",
        "PATH" => "seed",
        "VALUES" => "1..2",
        // `run --set PATH=VALUE`, `lesson --set PATH=VALUE`: one value.
        "VALUE" => "2",
        // `lesson --font-scale SCALE`.
        "SCALE" => "1.5",
        "COMMAND" => "check",
        // `bench crowd --room-m L`: a side, metres.
        "L" => "40",
        // teaching.md's "with X": one change of the world.
        "X" => "seed=2",
        _ => return None,
    })
}

/// Splits a shell command into words: quotes group, `$VAR` and `${VAR}` read as `1`.
pub(crate) fn shell_words(command: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut quote = None;
    let mut has_word = false;
    let mut chars = command.chars().peekable();
    while let Some(c) = chars.next() {
        match (quote, c) {
            (None, '"' | '\'') => {
                quote = Some(c);
                has_word = true;
            }
            (Some(q), c) if c == q => quote = None,
            (q, '$') if q != Some('\'') => {
                // A shell variable (a job array's index, a core count): any small number.
                if chars.peek() == Some(&'{') {
                    for c in chars.by_ref() {
                        if c == '}' {
                            break;
                        }
                    }
                } else {
                    while chars
                        .peek()
                        .is_some_and(|c| c.is_ascii_alphanumeric() || *c == '_')
                    {
                        chars.next();
                    }
                }
                word.push('1');
                has_word = true;
            }
            (None, c) if c.is_whitespace() => {
                if has_word {
                    words.push(std::mem::take(&mut word));
                    has_word = false;
                }
            }
            _ => {
                word.push(c);
                has_word = true;
            }
        }
    }
    if has_word {
        words.push(word);
    }
    words
}

/// A synopsis's words as a command line: brackets dropped (their contents kept), `...`
/// dropped, `a|b` read as `a`, placeholders replaced. An unknown placeholder is an error.
pub(crate) fn expand(words: Vec<String>) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for w in words {
        let w = w.replace(['[', ']'], "");
        if w.is_empty() || w == "..." {
            continue;
        }
        let w = w.trim_end_matches("...").to_string();
        let w = w.split('|').next().unwrap_or("").to_string();
        out.push(replace_placeholders(&w)?);
    }
    Ok(out)
}

/// `word` with each run of capitals (and `_`, and `WxH`) that names a placeholder replaced.
pub(crate) fn replace_placeholders(word: &str) -> Result<String, String> {
    if let Some(v) = placeholder(word) {
        return Ok(v.to_string());
    }
    let mut out = String::new();
    let mut run = String::new();
    let flush = |run: &mut String, out: &mut String| -> Result<(), String> {
        if run.is_empty() {
            return Ok(());
        }
        // A lone capital inside a word (`I/N`, `FILE.png`) or a longer run: a placeholder.
        match placeholder(run) {
            Some(v) => out.push_str(v),
            None => return Err(format!("unknown placeholder {run} in `{word}`")),
        }
        run.clear();
        Ok(())
    };
    for c in word.chars() {
        if c.is_ascii_uppercase() || (c == '_' && !run.is_empty()) {
            run.push(c);
        } else {
            flush(&mut run, &mut out)?;
            out.push(c);
        }
    }
    flush(&mut run, &mut out)?;
    Ok(out)
}

/// Whether `words` (after `proxemic`) name a subcommand and perhaps some of its options, and
/// nothing else: a code span such as `proxemic run`, `proxemic sweep merge` or
/// `proxemic sweep --set` that speaks of the command, not a command line.
pub(crate) fn names_subcommand(words: &[String]) -> bool {
    use clap::CommandFactory;
    let mut cmd = proxemic::args::Cli::command();
    let mut named = 0;
    for w in words {
        if let Some(long) = w.strip_prefix("--") {
            if named == 0 || !cmd.get_arguments().any(|a| a.get_long() == Some(long)) {
                return false;
            }
            continue;
        }
        match cmd.find_subcommand(w) {
            Some(sub) => {
                cmd = sub.clone();
                named += 1;
            }
            None => return false,
        }
    }
    named > 0
}

/// Why `command` (the words after `proxemic`) does not parse, if it does not.
pub(crate) fn command_problem(command: &str, in_prose: bool) -> Option<String> {
    let words = match expand(shell_words(command)) {
        Ok(w) => w,
        Err(e) => return Some(e),
    };
    if in_prose && names_subcommand(&words) {
        return None;
    }
    let args = std::iter::once("proxemic".to_string()).chain(words);
    match proxemic::args::parse_args(args) {
        Ok(_) => None,
        Err(e) => {
            use clap::error::ErrorKind::{DisplayHelp, DisplayVersion};
            if matches!(e.kind(), DisplayHelp | DisplayVersion) {
                return None;
            }
            let first = e.to_string();
            Some(first.lines().next().unwrap_or("").to_string())
        }
    }
}

/// Every subcommand path (`["run"]`, `["bench", "crowd"]`, ...) that takes no further
/// subcommand, with its long options (not `--help` or `--version`).
pub(crate) fn leaf_commands() -> Vec<(Vec<String>, Vec<String>)> {
    use clap::CommandFactory;
    fn walk(cmd: &clap::Command, path: Vec<String>, out: &mut Vec<(Vec<String>, Vec<String>)>) {
        let longs: Vec<String> = cmd
            .get_arguments()
            .filter_map(|a| a.get_long())
            .filter(|l| !matches!(*l, "help" | "version"))
            .map(str::to_string)
            .collect();
        if !path.is_empty() && (cmd.get_subcommands().next().is_none() || !longs.is_empty()) {
            out.push((path.clone(), longs));
        }
        for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
            let mut p = path.clone();
            p.push(sub.get_name().to_string());
            walk(sub, p, out);
        }
    }
    let mut out = Vec::new();
    walk(&proxemic::args::Cli::command(), Vec::new(), &mut out);
    out
}
