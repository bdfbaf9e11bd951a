//! The docs stay true to the tree: every repository path that README.md and `docs/*.md` name
//! exists, every link between them lands on a file and a heading that exist, and every
//! `proxemic ...` command line in them parses with the binary's own argument parser
//! (`proxemic::args`).
//!
//! What counts as a path: a word that starts with one of the repository's top-level folders
//! (`worlds/`, `crates/`, `docs/`, ...; `./` in front is allowed), a `.rs` or `.py` file named
//! by a shorter path (`sim/drive.rs`, `classroom.rs`), which must be the end of some file's
//! path, and the target of a relative Markdown link. A `*` matches within one path component
//! and must match something. What counts as a command: a code block line or a code span that
//! starts with `proxemic ` (or `target/release/proxemic `), cut at `;`, `|`, `&`, `>` and `#`,
//! with `\` continuations joined. Synopses may use `[optional parts]`, `a|b` (the first is
//! parsed) and `...`, and placeholders in capitals from [`placeholder`].

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The repository root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every `docs/*.md`, as (path relative to the root, text).
fn docs() -> Vec<(PathBuf, String)> {
    let mut files = vec![PathBuf::from("README.md")];
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .map(|p| PathBuf::from("docs").join(p.file_name().expect("name")))
        .collect();
    pages.sort();
    files.extend(pages);
    files
        .into_iter()
        .map(|f| {
            let text = std::fs::read_to_string(root().join(&f)).expect("a doc");
            (f, text)
        })
        .collect()
}

/// Paths the docs name that a run or a tool writes, so a fresh clone lacks them, with why.
const WRITTEN_BY_RUNS: &[(&str, &str)] = &[
    ("fuzz/artifacts", "cargo fuzz writes its crashes there"),
    ("fuzz/corpus", "scripts/fuzz seeds it"),
    (
        "tests/snapshots/*-actual.png",
        "render_golden writes it on a mismatch",
    ),
    (
        "tests/snapshots/*-diff.png",
        "render_golden writes it on a mismatch",
    ),
];

/// The top-level folders of the repository that a path in the docs may start with.
fn top_folders() -> BTreeSet<String> {
    std::fs::read_dir(root())
        .expect("the root")
        .map(|e| e.expect("root entry"))
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !matches!(n.as_str(), ".git" | "target" | "out"))
        .collect()
}

/// Every file of the repository (not `.git`, `target` or `out`), relative to the root.
fn repo_files() -> Vec<String> {
    fn walk(dir: &Path, rel: &str, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).expect("a folder") {
            let e = e.expect("an entry");
            let name = e.file_name().to_string_lossy().into_owned();
            if rel.is_empty() && matches!(name.as_str(), ".git" | "target" | "out") {
                continue;
            }
            let path = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            if e.path().is_dir() {
                walk(&e.path(), &path, out);
            } else {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root(), "", &mut out);
    out
}

/// Whether `name` matches `pattern`, where `*` stands for any run of characters.
fn glob_match(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            let Some(rest) = name.strip_prefix(head) else {
                return false;
            };
            (0..=rest.len()).any(|i| rest.is_char_boundary(i) && glob_match(tail, &rest[i..]))
        }
    }
}

/// Whether the repository path `path` (relative to the root, `*` within components) names
/// something that exists.
fn exists(path: &str) -> bool {
    let path = path.trim_end_matches('/');
    if !path.contains('*') {
        return root().join(path).exists();
    }
    let mut dirs = vec![root()];
    for part in path.split('/') {
        let mut next = Vec::new();
        for d in &dirs {
            if !part.contains('*') {
                if d.join(part).exists() {
                    next.push(d.join(part));
                }
                continue;
            }
            let Ok(entries) = std::fs::read_dir(d) else {
                continue;
            };
            for e in entries.flatten() {
                if glob_match(part, &e.file_name().to_string_lossy()) {
                    next.push(e.path());
                }
            }
        }
        dirs = next;
    }
    !dirs.is_empty()
}

/// The characters of a path word.
fn path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | '*')
}

/// The words of `text` that may be paths: runs of path characters that start after a space,
/// a quote, a bracket or the like (not inside a URL or an identifier).
fn path_words(text: &str) -> Vec<String> {
    let mut words = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let boundary = i == 0
            || matches!(
                chars[i - 1],
                ' ' | '\t' | '\n' | '`' | '(' | '[' | '"' | '\'' | '=' | ',' | '{' | '|' | ';'
            );
        if !boundary || !path_char(chars[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i < chars.len() && path_char(chars[i]) {
            i += 1;
        }
        let word: String = chars[start..i].iter().collect();
        let word = word.trim_start_matches("./");
        let word = word.trim_end_matches(['.', ',']);
        words.push(word.to_string());
    }
    words
}

/// The problems with the repository paths `text` (the doc `doc`) names.
fn path_problems(doc: &Path, text: &str, tops: &BTreeSet<String>, files: &[String]) -> Vec<String> {
    let mut problems = Vec::new();
    for word in path_words(text) {
        let first = word.split('/').next().unwrap_or("");
        if word.contains('/') && tops.contains(first) {
            let written = WRITTEN_BY_RUNS
                .iter()
                .any(|(p, _)| word == *p || word.starts_with(&format!("{p}/")));
            if !written && !exists(&word) {
                problems.push(format!("{}: `{word}` does not exist", doc.display()));
            }
        } else if (word.ends_with(".rs") || word.ends_with(".py")) && !word.contains('*') {
            let found = files
                .iter()
                .any(|f| f == &word || f.ends_with(&format!("/{word}")));
            if !found {
                problems.push(format!(
                    "{}: `{word}` is the end of no file's path in the repository",
                    doc.display()
                ));
            }
        }
    }
    problems
}

/// GitHub's anchor for a heading: lower case, spaces to `-`, punctuation but `-` and `_` gone.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown text's headings (outside code blocks), numbered as GitHub
/// numbers repeats (`name`, `name-1`, ...).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut in_code = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code || !line.starts_with('#') {
            continue;
        }
        let base = slug(line.trim_start_matches('#'));
        let mut name = base.clone();
        let mut n = 0;
        while seen.contains(&name) {
            n += 1;
            name = format!("{base}-{n}");
        }
        seen.insert(name);
    }
    seen
}

/// `text` without its code blocks and code spans (where `[a](b)` is code, not a link).
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if !in_code {
            let spans: Vec<&str> = line.split('`').collect();
            out.extend(spans.iter().step_by(2).copied());
            out.push('\n');
        }
    }
    out
}

/// The targets of the Markdown links `[text](target)` in `text`, outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let text = prose(text);
    let mut rest = text.as_str();
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            targets.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    targets
}

/// The problems with the relative links of the doc `doc`: a file that is not there, or a
/// `#anchor` that is no heading of the file it points into.
fn link_problems(doc: &Path, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    for target in link_targets(text) {
        if target.contains("://") || target.starts_with("mailto:") {
            continue;
        }
        let (file, anchor) = match target.split_once('#') {
            Some((f, a)) => (f, Some(a)),
            None => (target.as_str(), None),
        };
        let path = if file.is_empty() {
            doc.to_path_buf()
        } else {
            doc.parent().unwrap_or(Path::new("")).join(file)
        };
        let full = root().join(&path);
        if !full.exists() {
            problems.push(format!(
                "{}: the link ({target}) leads to no file",
                doc.display()
            ));
            continue;
        }
        if let Some(anchor) = anchor {
            let text = std::fs::read_to_string(&full).unwrap_or_default();
            if !anchors(&text).contains(anchor) {
                problems.push(format!(
                    "{}: the link ({target}) names no heading of {}",
                    doc.display(),
                    path.display()
                ));
            }
        }
    }
    problems
}

/// Whether a code block with this language tag holds shell lines (an untagged block does).
fn shell_block(tag: &str) -> bool {
    matches!(tag, "" | "sh" | "bash" | "shell" | "console")
}

/// The command lines of a doc: (line number, text after `proxemic`, whether it comes from a
/// code span in prose rather than a code block).
fn commands(text: &str) -> Vec<(usize, String, bool)> {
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
fn command_in(line: &str) -> Option<String> {
    let line = line.trim();
    let line = line.strip_prefix("$ ").unwrap_or(line);
    let line = line.strip_prefix("target/release/").unwrap_or(line);
    line.strip_prefix("proxemic ")
        .map(|rest| rest.trim().to_string())
}

/// `command` up to the first unquoted `;`, or `|`, `&`, `>` or `#` after a space (a shell's
/// end of command; `physics|model` in a synopsis is one word).
fn cut(command: &str) -> String {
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
fn placeholder(name: &str) -> Option<&'static str> {
    Some(match name {
        "WORLD" => "worlds/s_curve.toml",
        "LESSON" => "lessons/01_halls_zones.toml",
        "DIR" | "OUT" => "out/docs",
        "FILE" => "out/docs/file",
        "N" | "I" => "1",
        "S" | "T" | "EVERY" => "5",
        "PX_PER_M" => "40",
        "WxH" => "640x360",
        "PATH" => "seed",
        "VALUES" => "1..2",
        "COMMAND" => "check",
        // `bench crowd --room-m L`: a side, metres.
        "L" => "40",
        // teaching.md's "with X": one change of the world.
        "X" => "seed=2",
        _ => return None,
    })
}

/// Splits a shell command into words: quotes group, `$VAR` and `${VAR}` read as `1`.
fn shell_words(command: &str) -> Vec<String> {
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
fn expand(words: Vec<String>) -> Result<Vec<String>, String> {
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
fn replace_placeholders(word: &str) -> Result<String, String> {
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
fn names_subcommand(words: &[String]) -> bool {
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
fn command_problem(command: &str, in_prose: bool) -> Option<String> {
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

#[test]
fn every_path_and_link_in_the_docs_exists() {
    let tops = top_folders();
    let files = repo_files();
    let mut problems = Vec::new();
    for (doc, text) in docs() {
        problems.extend(path_problems(&doc, &text, &tops, &files));
        problems.extend(link_problems(&doc, &text));
    }
    assert!(
        problems.is_empty(),
        "{} problem(s):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn every_command_line_in_the_docs_parses() {
    let mut problems = Vec::new();
    let mut checked = 0;
    for (doc, text) in docs() {
        for (line, command, in_prose) in commands(&text) {
            checked += 1;
            if let Some(why) = command_problem(&command, in_prose) {
                problems.push(format!(
                    "{}:{line}: `proxemic {command}`: {why}",
                    doc.display()
                ));
            }
        }
    }
    assert!(
        checked > 30,
        "only {checked} command lines found: is the scan broken?"
    );
    assert!(
        problems.is_empty(),
        "{} of {checked} command line(s) do not parse:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_checks_catch_what_they_are_for() {
    // A path that is not there, and one that is.
    let tops = top_folders();
    let files = repo_files();
    let doc = Path::new("README.md");
    assert_eq!(
        path_problems(doc, "see `src/control/pid.rs`", &tops, &files).len(),
        1
    );
    assert!(path_problems(doc, "(`worlds/*.toml`, ./check)", &tops, &files).is_empty());
    assert!(path_problems(doc, "`sim/drive.rs`", &tops, &files).is_empty());
    assert_eq!(
        path_problems(doc, "`sim/nothing.rs`", &tops, &files).len(),
        1
    );
    assert_eq!(
        path_problems(doc, "`worlds/*.nothing`", &tops, &files).len(),
        1
    );
    // URLs and identifiers are not paths.
    assert!(path_problems(doc, "https://x.org/docs/none.md", &tops, &files).is_empty());
    // Links and anchors.
    assert_eq!(link_problems(doc, "[x](docs/none.md)").len(), 1);
    assert_eq!(link_problems(doc, "[x](#no-such-heading)").len(), 1);
    assert!(link_problems(doc, "[x](docs/design.md)").is_empty());
    assert_eq!(slug("Outputs of `proxemic run`"), "outputs-of-proxemic-run");
    // Command lines: the README's old animation line lacked --out.
    assert!(command_problem("run worlds/stop_and_step_back.toml --animation", false).is_some());
    assert!(
        command_problem(
            "run WORLD --out DIR [--seed N] [--plant physics|model]",
            false
        )
        .is_none()
    );
    assert!(command_problem("run", true).is_none());
    assert!(command_problem("run", false).is_some());
    assert!(command_problem("sweep WORLD --set PATH=VALUES ... [--shard I/N]", false).is_none());
    assert!(command_problem("frobnicate", true).is_some());
    assert!(command_problem("sweep --set", true).is_none());
    assert!(command_problem("sweep --nothing", true).is_some());
    assert!(command_problem("run WORLD --out DIR --speed NEVER", false).is_some());
    let found = commands(
        "```sh\nproxemic sweep W \\\n  --set seed=1..2 | head # x\n```\n`proxemic check a.toml` and \
         `proxemic.run()`, `proxemic run a.toml\n--out b`\n```text\nproxemic (root) --> x\n```\n",
    );
    assert_eq!(
        found,
        vec![
            (2, "sweep W --set seed=1..2".to_string(), false),
            (5, "check a.toml".to_string(), true),
            (5, "run a.toml --out b".to_string(), true)
        ]
    );
}

/// Every subcommand path (`["run"]`, `["bench", "crowd"]`, ...) that takes no further
/// subcommand, with its long options (not `--help` or `--version`).
fn leaf_commands() -> Vec<(Vec<String>, Vec<String>)> {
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

#[test]
fn the_cli_reference_lists_every_subcommand_and_option() {
    let text = std::fs::read_to_string(root().join("docs/cli.md")).expect("docs/cli.md");
    let lines: Vec<Vec<String>> = commands(&text)
        .into_iter()
        .filter(|(_, _, in_prose)| !in_prose)
        .map(|(_, c, _)| shell_words(&c))
        .collect();
    let mut missing = Vec::new();
    for (path, longs) in leaf_commands() {
        let mine: Vec<&Vec<String>> = lines
            .iter()
            .filter(|w| w.len() >= path.len() && w[..path.len()] == path[..])
            .collect();
        if mine.is_empty() {
            missing.push(format!("`proxemic {}` has no line", path.join(" ")));
            continue;
        }
        for long in longs {
            let flag = format!("--{long}");
            let listed = mine
                .iter()
                .any(|w| w.iter().any(|x| x.trim_matches(['[', ']']) == flag));
            if !listed {
                missing.push(format!("`proxemic {}` lacks {flag}", path.join(" ")));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/cli.md's synopsis is out of date:\n{}",
        missing.join("\n")
    );
}
