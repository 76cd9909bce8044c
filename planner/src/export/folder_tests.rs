//! Tests of the output folder: what it replaces, what it refuses, what it cleans up.

use super::*;

fn files(text: &str) -> Vec<(String, String)> {
    vec![
        ("a.txt".to_owned(), format!("a {text}")),
        ("b.txt".to_owned(), format!("b {text}")),
    ]
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_new_folder_is_written_whole_with_its_manifest_and_nothing_else_is_left() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let f = OutputFolder::prepare(&out, &[], false).unwrap();
    assert_eq!(f.write(&files("1")).unwrap(), None);
    assert_eq!(listing(&out), [MANIFEST, "a.txt", "b.txt"]);
    assert_eq!(std::fs::read_to_string(out.join("a.txt")).unwrap(), "a 1");
    assert_eq!(listing(root.path()), ["out"], "temporary folder left");
}

#[test]
fn tamps_own_folder_and_an_empty_one_are_replaced() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    OutputFolder::prepare(&out, &[], false)
        .unwrap()
        .write(&files("1"))
        .unwrap();
    let fewer = vec![("c.txt".to_owned(), "c".to_owned())];
    OutputFolder::prepare(&out, &[], false)
        .unwrap()
        .write(&fewer)
        .unwrap();
    assert_eq!(listing(&out), [MANIFEST, "c.txt"]);
    let empty = root.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    OutputFolder::prepare(&empty, &[], false)
        .unwrap()
        .write(&files("2"))
        .unwrap();
    assert_eq!(listing(&empty), [MANIFEST, "a.txt", "b.txt"]);
    assert_eq!(listing(root.path()), ["empty", "out"]);
}

#[test]
fn a_folder_with_a_users_file_or_a_changed_file_is_refused_and_kept() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    OutputFolder::prepare(&out, &[], false)
        .unwrap()
        .write(&files("1"))
        .unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let err = OutputFolder::prepare(&out, &[], false).unwrap_err();
    assert!(
        err.to_string()
            .contains("notes.txt is not a file tamp wrote"),
        "{err}"
    );
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    std::fs::write(out.join("a.txt"), "a 9").unwrap(); // same size, other bytes
    let err = OutputFolder::prepare(&out, &[], false).unwrap_err();
    assert!(err.to_string().contains("a.txt was changed"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("a.txt")).unwrap(), "a 9");
    // a folder without manifest
    let user = root.path().join("user");
    std::fs::create_dir_all(user.join("src")).unwrap();
    let err = OutputFolder::prepare(&user, &[], false).unwrap_err();
    assert!(matches!(err, FolderError::NotTampOutput { .. }), "{err}");
    assert!(user.join("src").is_dir());
}

#[test]
fn force_replaces_a_foreign_folder_and_keeps_its_contents_beside() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let kept = OutputFolder::prepare(&out, &[], true)
        .unwrap()
        .write(&files("1"))
        .unwrap()
        .unwrap();
    assert_eq!(
        kept,
        root.path().canonicalize().unwrap().join("out.replaced-1")
    );
    assert_eq!(
        std::fs::read_to_string(kept.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(listing(&out), [MANIFEST, "a.txt", "b.txt"]);
}

#[test]
fn files_links_inputs_and_missing_parents_are_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("file");
    std::fs::write(&file, "x").unwrap();
    for force in [false, true] {
        let err = OutputFolder::prepare(&file, &[], force).unwrap_err();
        assert!(
            matches!(err, FolderError::NotAFolder { what: "a file", .. }),
            "{err}"
        );
    }
    let cell_dir = root.path().join("mycell");
    std::fs::create_dir(&cell_dir).unwrap();
    let cell = cell_dir.join("cell.toml");
    std::fs::write(&cell, "").unwrap();
    let err = OutputFolder::prepare(&cell_dir, &[&cell], true).unwrap_err();
    assert!(matches!(err, FolderError::HoldsInput { .. }), "{err}");
    let err = OutputFolder::prepare(&root.path().join("no/such/out"), &[], false).unwrap_err();
    assert!(matches!(err, FolderError::NoParent { .. }), "{err}");
    assert!(err.to_string().contains("no/such"), "{err}");
    let err = OutputFolder::prepare(Path::new("."), &[], true).unwrap_err();
    assert!(matches!(err, FolderError::WorkingDirectory { .. }), "{err}");
    let err = OutputFolder::prepare(Path::new("/"), &[], true).unwrap_err();
    assert!(
        matches!(
            err,
            FolderError::WorkingDirectory { .. } | FolderError::BadName { .. }
        ),
        "{err}"
    );
    #[cfg(unix)]
    {
        let link = root.path().join("link");
        std::os::unix::fs::symlink(&cell_dir, &link).unwrap();
        let err = OutputFolder::prepare(&link, &[], true).unwrap_err();
        assert!(matches!(err, FolderError::NotAFolder { .. }), "{err}");
    }
    let mut expect = vec!["file", "mycell"];
    if cfg!(unix) {
        expect.insert(1, "link");
    }
    assert_eq!(listing(root.path()), expect);
    assert_eq!(listing(&cell_dir), ["cell.toml"]);
}

#[test]
fn the_temporary_folders_of_dead_runs_are_removed_and_nothing_else() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    // pid 4194305 is above Linux's largest pid: never alive
    let stale = root.path().join(".out.tamp-tmp-4194305-0");
    write_folder(&stale, &files("old")).unwrap();
    std::fs::remove_file(stale.join("b.txt")).unwrap(); // killed mid-write
    let foreign = root.path().join(".out.tamp-tmp-4194305-1");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("mine.txt"), "not tamp's").unwrap();
    OutputFolder::prepare(&out, &[], false)
        .unwrap()
        .write(&files("1"))
        .unwrap();
    let expect: &[&str] = if cfg!(target_os = "linux") {
        &[".out.tamp-tmp-4194305-1", "out"]
    } else {
        &[".out.tamp-tmp-4194305-0", ".out.tamp-tmp-4194305-1", "out"]
    };
    assert_eq!(listing(root.path()), expect);
    assert!(foreign.join("mine.txt").is_file());
}

#[test]
fn a_file_name_with_a_folder_is_refused_and_nothing_written() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let f = OutputFolder::prepare(&out, &[], false).unwrap();
    let bad = vec![("../x".to_owned(), "x".to_owned())];
    assert!(matches!(f.write(&bad), Err(FolderError::BadName { .. })));
    assert!(listing(root.path()).is_empty());
}

#[test]
fn the_manifest_reads_back_what_it_lists() {
    let m = manifest(&files("1"));
    let entries = parse_manifest(&m).unwrap();
    assert_eq!(entries.len(), 2);
    assert_eq!(entries[0].1, 3);
    assert_eq!(entries[1].2, "b.txt");
    assert!(parse_manifest("something else\n").is_none());
    assert!(parse_manifest(&format!("{MANIFEST_HEADER}\n0 1 ../x\n")).is_none());
}
