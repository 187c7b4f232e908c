//! The documentation holds: the README is a front page, every link into the docs resolves,
//! the command reference is the program's own help, and every command shown runs as written.
//!
//! `UPDATE_DOCS=1 cargo test --test docs` rewrites `docs/cli.md` from the help.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use clap::CommandFactory;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// README.md, ARCHITECTURE.md and every page of docs/.
fn pages() -> Vec<PathBuf> {
    let mut v = vec![root().join("README.md"), root().join("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

/// GitHub's anchor of a heading.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == '-' || *c == ' ' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The lines of a page outside its fenced blocks, and the fenced blocks (info string, lines).
fn split_fences(text: &str) -> (Vec<&str>, Vec<(String, Vec<&str>)>) {
    let (mut prose, mut blocks) = (Vec::new(), Vec::new());
    let mut open: Option<(String, Vec<&str>)> = None;
    for line in text.lines() {
        if let Some(info) = line.strip_prefix("```") {
            match open.take() {
                Some(b) => blocks.push(b),
                None => open = Some((info.trim().to_string(), Vec::new())),
            }
        } else if let Some((_, b)) = open.as_mut() {
            b.push(line);
        } else {
            prose.push(line);
        }
    }
    (prose, blocks)
}

fn anchors(page: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(page).unwrap();
    let (prose, _) = split_fences(&text);
    prose
        .iter()
        .filter_map(|l| {
            l.trim_start_matches('#')
                .strip_prefix(' ')
                .filter(|_| l.starts_with('#'))
        })
        .map(slug)
        .collect()
}

#[test]
fn the_readme_is_a_front_page() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let n = readme.lines().count();
    assert!(
        n <= 400,
        "README.md has {n} lines: move the detail into docs/"
    );
    // the two set-up commands
    assert!(readme.contains("`cargo run --release`") && readme.contains("`scripts/test`"));
}

#[test]
fn every_link_into_the_docs_resolves() {
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let (prose, _) = split_fences(&text);
        let prose = prose.join("\n");
        let dir = page.parent().unwrap();
        for (i, _) in prose.match_indices("](") {
            let rest = &prose[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
            let path = if file.is_empty() {
                page.clone()
            } else {
                dir.join(file)
            };
            assert!(
                path.exists(),
                "{}: the link ({target}) names no file",
                page.display()
            );
            if !anchor.is_empty() {
                assert!(
                    anchors(&path).iter().any(|a| a == anchor),
                    "{}: the link ({target}) names no heading of {}",
                    page.display(),
                    path.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 30, "only {checked} links found");
}

/// The command reference as the program's help prints it.
fn reference() -> String {
    let mut cmd = hydropos::cli::Cli::command();
    let mut out = String::from(
        "# Command reference\n\nEvery flag of every command, as `hydropos help` prints it \
         (this page is generated from the\nprogram's help: `UPDATE_DOCS=1 cargo test --test docs` \
         rewrites it, and the test fails when it\ndiffers). What each command writes: \
         [commands.md](commands.md).\n",
    );
    let mut section = |title: &str, c: &mut clap::Command| {
        let help = c.render_long_help().to_string();
        let help: Vec<&str> = help.lines().map(str::trim_end).collect();
        out.push_str(&format!(
            "\n## {title}\n\n```text\n{}\n```\n",
            help.join("\n")
        ));
    };
    section("hydropos", &mut cmd);
    let names: Vec<String> = cmd
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    for name in names {
        let sub = cmd.find_subcommand_mut(&name).unwrap();
        let mut sub = sub.clone().bin_name(format!("hydropos {name}"));
        section(&format!("hydropos {name}"), &mut sub);
    }
    out
}

#[test]
fn the_command_reference_is_the_programs_help() {
    let path = root().join("docs/cli.md");
    let now = reference();
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::write(&path, &now).unwrap();
    }
    let shown = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        shown == now,
        "docs/cli.md differs from the program's help: run UPDATE_DOCS=1 cargo test --test docs"
    );
    for flag in [
        "--scenario",
        "--rtol",
        "--video",
        "--vary",
        "--free",
        "--at",
    ] {
        assert!(now.contains(flag), "the reference lacks {flag}");
    }
}

/// One command shown in the docs: the page, and its words as a shell would split them.
#[derive(Debug)]
struct Shown {
    page: String,
    line: String,
    words: Vec<String>,
}

/// Splits a shown command as sh does for the quoting the docs use ("…" and '…').
fn words(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quote, mut any) = (Vec::new(), String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '"' | '\'') => {
                quote = Some(c);
                any = true;
            }
            (Some(q), c) if c == q => quote = None,
            (None, ' ') => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            (_, c) => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

/// Every command in a fenced block of the README and docs (not in ```text blocks, which are
/// synopses), continuation lines joined.
fn shown_commands() -> Vec<Shown> {
    let mut out = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let (_, blocks) = split_fences(&text);
        for (info, lines) in blocks {
            // python blocks are the Python module's examples (tests/python runs its API)
            if info == "text" || info == "toml" || info == "python" {
                continue;
            }
            let mut i = 0;
            while i < lines.len() {
                let l = lines[i].trim();
                let is_cmd = [
                    "hydropos",
                    "cargo run",
                    "target/debug/hydropos",
                    "xvfb-run ",
                ]
                .iter()
                .any(|p| l.starts_with(p));
                if is_cmd {
                    let mut line = l.to_string();
                    while line.ends_with('\\') && i + 1 < lines.len() {
                        line.pop();
                        i += 1;
                        line.push(' ');
                        line.push_str(lines[i].trim());
                    }
                    let name = page.file_name().unwrap().to_string_lossy().to_string();
                    out.push(Shown {
                        page: name,
                        words: words(&line),
                        line,
                    });
                }
                i += 1;
            }
        }
    }
    out
}

/// The program's arguments of a shown command, and whether it opens the window.
fn program_args(s: &Shown) -> (Vec<String>, bool) {
    let mut w: &[String] = &s.words;
    if w.first().is_some_and(|x| x == "xvfb-run") {
        // xvfb-run's own options, then the program
        let k = w
            .iter()
            .position(|x| x.ends_with("hydropos"))
            .expect("xvfb-run runs hydropos");
        w = &w[k..];
    }
    let args: Vec<String> = if w.first().is_some_and(|x| x == "cargo") {
        let k = w.iter().position(|x| x == "--").map_or(w.len(), |k| k + 1);
        w[k..].to_vec()
    } else {
        w[1..].to_vec()
    };
    let subcommands = [
        "simulate",
        "report",
        "sweep",
        "fit",
        "render",
        "bondgraph",
        "modes",
        "spectrum",
        "fmu",
        "bode",
        "help",
    ];
    let window = !args
        .first()
        .is_some_and(|a| subcommands.contains(&a.as_str()));
    (args, window)
}

/// A folder to run the shown commands in: the repository's inputs, and room for outputs
/// (outputs the docs write into docs/figures land in this folder's copy, not the repo's).
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for input in ["assets", "tests"] {
        std::os::unix::fs::symlink(root().join(input), dir.path().join(input)).unwrap();
    }
    std::fs::create_dir_all(dir.path().join("docs/figures")).unwrap();
    std::fs::create_dir_all(dir.path().join("recordings")).unwrap();
    dir
}

fn run_bounded(mut cmd: Command, what: &str) {
    let mut child = cmd
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let o = child.wait_with_output().unwrap();
            assert!(
                status.success(),
                "{what}: exit {status}\n{}",
                String::from_utf8_lossy(&o.stderr)
            );
            return;
        }
        if t0.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            panic!("{what}: still running after 300 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn every_headless_command_in_the_docs_runs_as_written() {
    let shown = shown_commands();
    let headless: Vec<&Shown> = shown.iter().filter(|s| !program_args(s).1).collect();
    assert!(
        headless.len() >= 15,
        "only {} commands found",
        headless.len()
    );
    let dir = workdir();
    for s in headless {
        let (args, _) = program_args(s);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_hydropos"));
        cmd.args(&args).current_dir(dir.path());
        run_bounded(cmd, &format!("{}: {}", s.page, s.line));
    }
}

#[test]
#[ignore = "needs Xvfb (scripts/test installs it and runs the ignored tests)"]
fn every_window_command_in_the_docs_opens_the_window() {
    let shown = shown_commands();
    let window: Vec<&Shown> = shown.iter().filter(|s| program_args(s).1).collect();
    assert!(!window.is_empty());
    let dir = workdir();
    for (k, s) in window.iter().enumerate() {
        let (mut args, _) = program_args(s);
        if !args.iter().any(|a| a == "--screenshot") {
            let shot = format!("doc-window-{k}.png");
            args.extend(["--screenshot".into(), shot, "--quit-after-frames".into()]);
            args.push("10".into());
        }
        let mut cmd = Command::new("xvfb-run");
        cmd.args(["-a", "-s", "-screen 0 1280x800x24"])
            .arg(env!("CARGO_BIN_EXE_hydropos"))
            .args(&args)
            .current_dir(dir.path());
        run_bounded(cmd, &format!("{}: {}", s.page, s.line));
    }
}
