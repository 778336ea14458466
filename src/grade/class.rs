//! A class's submissions: one folder per student, read as the student's own regular files only,
//! and the student's name as every output shows it.
//!
//! * A submission is a sub-folder of the class folder (not a symbolic link to one) holding one
//!   `*.frag` and/or one `*.vert`. A shader that is a symbolic link is read only when it leads to
//!   a regular file inside the same student's folder; one leading into another student's folder
//!   or out of the class is that student's problem, reported in their row (as includes, which
//!   `shader_compiler` keeps inside the shader's folder).
//! * A folder name is the user's bytes: [`student_label`] writes it so that no two folders share
//!   a label (invalid UTF-8 bytes as `\xFF`, a backslash as `\\`) and no label holds a control
//!   character (a newline as `\n`), so a verdict line cannot be forged and each student has their
//!   own pictures folder. [`csv_cell`] keeps a label that starts like a formula from being one
//!   in a spreadsheet.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};

use super::GradeError;

/// One student's submission: a folder with a fragment and/or a vertex shader.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submission {
    /// The folder's name as [`student_label`] writes it: distinct for distinct folders, no
    /// control characters.
    pub student: String,
    /// The student's folder.
    pub folder: PathBuf,
    pub fragment: Option<PathBuf>,
    pub vertex: Option<PathBuf>,
    /// Why the folder cannot be graded, if it cannot (no shader, two of a kind, a link that
    /// leaves the folder).
    pub problem: Option<String>,
}

/// A folder name as messages, `grades.csv`, `grades.json` and the pictures' folder show it: valid
/// UTF-8 as it is, except a backslash (`\\`) and the characters [`crate::escape`] escapes
/// (`\n`, `\u{1b}`, …); each byte that is not UTF-8 as `\xHH`. Distinct names give distinct
/// labels, and no label holds a control character or a `/`.
pub fn student_label(name: &OsStr) -> String {
    let mut out = String::new();
    let push_text = |text: &str, out: &mut String| {
        for c in text.chars() {
            if c == '\\' {
                out.push_str("\\\\");
            } else if crate::escape::is_unsafe(c) {
                out.extend(c.escape_debug());
            } else {
                out.push(c);
            }
        }
    };
    for chunk in name.as_encoded_bytes().utf8_chunks() {
        push_text(chunk.valid(), &mut out);
        for byte in chunk.invalid() {
            out.push_str(&format!("\\x{byte:02X}"));
        }
    }
    out
}

/// `text` as one field of a CSV line: quoted (a `"` doubled), and, when it starts with a
/// character a spreadsheet reads as the start of a formula (`=`, `+`, `-`, `@`, a tab or a
/// carriage return), after an apostrophe, as OWASP advises against CSV injection.
pub fn csv_cell(text: &str) -> String {
    let formula = text.starts_with(['=', '+', '-', '@', '\t', '\r']);
    let apostrophe = if formula { "'" } else { "" };
    format!("\"{apostrophe}{}\"", text.replace('"', "\"\""))
}

/// Whether `path`, once every link is followed, is a regular file inside `folder` (canonical).
fn inside(path: &Path, folder: &Path) -> Result<(), &'static str> {
    let target = path
        .canonicalize()
        .map_err(|_| "a symbolic link that leads nowhere")?;
    if !target.starts_with(folder) {
        return Err("a symbolic link out of the student's folder");
    }
    match std::fs::metadata(&target) {
        Ok(m) if m.is_file() => Ok(()),
        _ => Err("not a regular file"),
    }
}

/// The shaders of one student's `folder`, as a [`Submission`].
fn submission(student: String, folder: PathBuf) -> Submission {
    let mut problems = Vec::new();
    let canonical = folder.canonicalize().ok();
    let mut files: Vec<PathBuf> = Vec::new();
    match std::fs::read_dir(&folder) {
        Ok(entries) => {
            for entry in entries.flatten() {
                let path = entry.path();
                let shader = path.extension().is_some_and(|e| e == "frag" || e == "vert");
                let Ok(kind) = entry.file_type() else {
                    continue;
                };
                if !shader || kind.is_dir() {
                    continue;
                }
                if kind.is_file() {
                    files.push(path);
                    continue;
                }
                let name = student_label(&entry.file_name());
                match (kind.is_symlink(), &canonical) {
                    (true, Some(root)) => match inside(&path, root) {
                        Ok(()) => files.push(path),
                        Err(why) => problems.push(format!(
                            "{name} is {why}: hand in the file itself, in your own folder"
                        )),
                    },
                    _ => problems.push(format!("{name} is not a regular file")),
                }
            }
        }
        Err(e) => problems.push(format!("cannot read the folder: {e}")),
    }
    files.sort();
    let of = |ext: &str| -> Vec<PathBuf> {
        files
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .cloned()
            .collect()
    };
    let (frags, verts) = (of("frag"), of("vert"));
    problems.sort();
    let problem = match (frags.len(), verts.len()) {
        _ if !problems.is_empty() => Some(problems.join("; ")),
        (0, 0) => Some("no .frag or .vert file".to_string()),
        (f, v) if f > 1 || v > 1 => Some(format!(
            "{f} .frag and {v} .vert files: at most one of each"
        )),
        _ => None,
    };
    Submission {
        student,
        folder,
        fragment: frags.into_iter().next(),
        vertex: verts.into_iter().next(),
        problem,
    }
}

/// Every sub-folder of `dir` as a [`Submission`], in name order: its `*.frag` and `*.vert`
/// (at most one of each). A folder without a shader, with two of a kind, or whose shader is a
/// link out of the folder, and a symbolic link standing for a folder, are kept with their
/// problem, so that they are reported, not skipped. `skip` (the run's output folder, when it is
/// inside the class folder) is not a submission.
pub fn submissions_in(dir: &Path, skip: Option<&Path>) -> Result<Vec<Submission>, GradeError> {
    let folder_error = |e: std::io::Error| GradeError::Folder {
        dir: dir.to_path_buf(),
        message: e.to_string(),
    };
    let skip = skip.and_then(|p| p.canonicalize().ok());
    let mut folders = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(folder_error)?.flatten() {
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        let linked_folder = kind.is_symlink() && path.is_dir();
        if !(kind.is_dir() || linked_folder) {
            continue;
        }
        if kind.is_dir() && skip.is_some() && path.canonicalize().ok() == skip {
            continue;
        }
        folders.push((entry.file_name(), path, linked_folder));
    }
    folders.sort();
    if folders.is_empty() {
        return Err(GradeError::NoSubmissions(dir.to_path_buf()));
    }
    Ok(folders
        .into_iter()
        .map(|(name, folder, linked)| {
            let student = student_label(&name);
            if linked {
                return Submission {
                    student,
                    folder,
                    fragment: None,
                    vertex: None,
                    problem: Some(
                        "the folder is a symbolic link: a submission is a folder of its own".into(),
                    ),
                };
            }
            submission(student, folder)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn labels_are_distinct_and_free_of_controls() {
        use std::os::unix::ffi::OsStrExt;
        let label = |bytes: &[u8]| student_label(OsStr::from_bytes(bytes));
        assert_eq!(label(b"ada"), "ada");
        assert_eq!(label("é ✓".as_bytes()), "é ✓");
        assert_eq!(label(b"s\xff"), "s\\xFF");
        assert_eq!(label(b"s\xfe"), "s\\xFE");
        assert_ne!(label(b"s\xff"), label(b"s\\xFF"));
        assert_eq!(label(b"s\\xFF"), "s\\\\xFF");
        assert_eq!(label(b"mallory\nPASS alice"), "mallory\\nPASS alice");
        assert_eq!(label(b"\x1b[2J"), "\\u{1b}[2J");
    }

    #[test]
    fn formulas_get_an_apostrophe() {
        assert_eq!(csv_cell("ada"), "\"ada\"");
        assert_eq!(csv_cell("=HYPERLINK(\"x\")"), "\"'=HYPERLINK(\"\"x\"\")\"");
        for start in ["+", "-", "@", "\t"] {
            assert_eq!(csv_cell(&format!("{start}1")), format!("\"'{start}1\""));
        }
        assert_eq!(csv_cell(""), "\"\"");
    }

    #[cfg(unix)]
    #[test]
    fn shaders_are_the_students_own_regular_files() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().unwrap();
        let class = dir.path().join("class");
        let folder = |name: &str| {
            let f = class.join(name);
            std::fs::create_dir_all(&f).unwrap();
            f
        };
        let ada = folder("ada");
        std::fs::write(ada.join("s.frag"), "void main() {}").unwrap();
        let bob = folder("bob");
        symlink(ada.join("s.frag"), bob.join("s.frag")).unwrap();
        let cy = folder("cy");
        std::fs::write(dir.path().join("secret.frag"), "secret").unwrap();
        symlink(dir.path().join("secret.frag"), cy.join("s.frag")).unwrap();
        let dee = folder("dee");
        std::fs::write(dee.join("mine.txt"), "void main() {}").unwrap();
        symlink(dee.join("mine.txt"), dee.join("s.frag")).unwrap();
        symlink(&ada, class.join("eve")).unwrap();
        let out = folder("out");
        let all = submissions_in(&class, Some(&out)).unwrap();
        let names: Vec<&str> = all.iter().map(|s| s.student.as_str()).collect();
        assert_eq!(names, ["ada", "bob", "cy", "dee", "eve"]);
        assert_eq!(all[0].problem, None);
        assert_eq!(all[0].fragment, Some(ada.join("s.frag")));
        for other in [&all[1], &all[2]] {
            let problem = other.problem.as_deref().unwrap_or_default();
            assert!(problem.contains("out of the student's folder"), "{problem}");
            assert_eq!(other.fragment, None);
        }
        assert_eq!(all[3].problem, None, "a link inside the own folder is read");
        assert!(all[4].problem.as_deref().unwrap().contains("symbolic link"));
    }
}
