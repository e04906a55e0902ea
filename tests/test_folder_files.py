"""hexapod_env.folder_files: files of a folder read and written without following a link out of
it, regular files only, bounded, atomically; the folder lock."""

from __future__ import annotations

import errno
import json
import os
import pickle
import socket
import subprocess
import sys

import pytest

from hexapod_env import folder_files as F


@pytest.fixture
def folder(tmp_path):
    """A folder with a file, a subfolder, and a victim file outside it."""
    run = tmp_path / "run"
    (run / "sub").mkdir(parents=True)
    (run / "sub" / "a.json").write_text('{"a": 1}')
    (tmp_path / "victim.txt").write_text("precious")
    return run


def test_reads_a_regular_file_by_its_name_inside_the_folder(folder):
    assert F.read_json_inside(folder, "sub/a.json") == {"a": 1}
    assert F.read_text_inside(folder, "sub/a.json") == '{"a": 1}'
    assert F.kind_inside(folder, "sub") == "dir" and F.kind_inside(folder, "sub/a.json") == "file"
    assert F.kind_inside(folder, "missing/x") is None
    assert F.list_inside(folder, "sub") == {"a.json": "file"} and F.list_inside(folder, "no") == {}


def test_a_link_as_the_file_is_refused(folder, tmp_path):
    (folder / "link.json").symlink_to(tmp_path / "victim.txt")
    with pytest.raises(F.FolderFileError, match=r"link\.json: is a symbolic link") as exc:
        F.read_bytes_inside(folder, "link.json")
    assert exc.value.path == str(folder / "link.json")
    assert F.kind_inside(folder, "link.json") == "symlink"  # reported, not followed


def test_a_link_on_the_way_is_refused(folder, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "a.json").write_text("{}")
    (folder / "linked").symlink_to(outside, target_is_directory=True)
    for call in (
        lambda: F.read_bytes_inside(folder, "linked/a.json"),
        lambda: F.kind_inside(folder, "linked/a.json"),
        lambda: F.atomic_write_text(folder, "linked/new.json", "{}"),
        lambda: F.make_dirs_inside(folder, "linked/deeper"),
        lambda: F.remove_inside(folder, "linked/a.json"),
    ):
        with pytest.raises(F.FolderFileError, match=r"linked: is a symbolic link"):
            call()
    assert sorted(p.name for p in outside.iterdir()) == ["a.json"]  # nothing written there


@pytest.mark.parametrize("name", ["../victim.txt", "/etc/passwd", "sub/../../victim.txt", ""])
def test_names_that_leave_the_folder_are_refused(folder, name):
    with pytest.raises(F.FolderFileError):
        F.read_bytes_inside(folder, name)


@pytest.mark.timeout(20)
def test_a_fifo_is_refused_without_blocking(folder):
    os.mkfifo(folder / "state.json")
    with pytest.raises(F.FolderFileError, match=r"state\.json: is a FIFO"):
        F.read_json_inside(folder, "state.json")
    with pytest.raises(F.FolderFileError, match="FIFO"):
        F.lock_inside(folder, "state.json")


def test_a_socket_is_refused(tmp_path):
    folder = tmp_path / "s"  # a short path: AF_UNIX names are limited to ~100 bytes
    folder.mkdir()
    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(folder / "run.json"))
        with pytest.raises(F.FolderFileError, match="is a socket"):
            F.read_bytes_inside(folder, "run.json")


def test_reads_are_bounded_in_size(folder):
    (folder / "big.json").write_text("[" + "0," * 1000 + "0]")
    with pytest.raises(F.FolderFileError, match="more than the 100") as exc:
        F.read_bytes_inside(folder, "big.json", max_bytes=100)
    assert exc.value.errno == errno.EFBIG
    (folder / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ValueError, match="nested too deeply"):
        F.read_json_inside(folder, "deep.json")


def test_a_write_replaces_a_link_at_the_target_never_its_target(folder, tmp_path):
    (folder / "curve.png").symlink_to(tmp_path / "victim.txt")
    (folder / "dangling.png").symlink_to(tmp_path / "created.txt")
    F.atomic_write_bytes(folder, "curve.png", b"png")
    F.atomic_write_bytes(folder, "dangling.png", b"png")
    assert (tmp_path / "victim.txt").read_text() == "precious"
    assert not (tmp_path / "created.txt").exists()
    assert F.kind_inside(folder, "curve.png") == "file"
    assert (folder / "curve.png").read_bytes() == b"png"


def test_writes_make_missing_folders_and_write_json_text_and_streams(folder):
    F.atomic_write_json(folder, "a/b/c.json", {"x": [1, 2]}, indent=1)
    assert json.loads((folder / "a" / "b" / "c.json").read_text()) == {"x": [1, 2]}
    F.atomic_write(folder, "rows.csv", lambda fh: fh.write("a,b\n"), text=True, newline="")
    assert (folder / "rows.csv").read_text() == "a,b\n"
    F.atomic_write(folder, "closes.bin", lambda fh: (fh.write(b"x"), fh.close()))  # like SB3
    assert (folder / "closes.bin").read_bytes() == b"x"


def _entries(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_full_disk_leaves_the_old_file_and_no_temporary_one(folder, monkeypatch):
    (folder / "metrics.json").write_text('{"old": true}')

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(F, "_sync", full)
    with pytest.raises(F.FolderFileError, match=r"metrics\.json: cannot be written") as exc:
        F.atomic_write_text(folder, "metrics.json", '{"new": true}')
    assert F.is_disk_full(exc.value) and "the disk is full" in str(exc.value)
    assert (folder / "metrics.json").read_text() == '{"old": true}'
    assert _entries(folder) == ["metrics.json", "sub"]
    with pytest.raises(F.FolderFileError):
        F.atomic_write_text(folder, "fresh.json", "{}")
    assert _entries(folder) == ["metrics.json", "sub"]  # nothing half-written


def test_a_failing_writer_leaves_nothing(folder):
    def broken(fh):
        fh.write(b"half")
        raise ValueError("not JSON")

    with pytest.raises(ValueError, match="not JSON"):
        F.atomic_write(folder, "x.json", broken)
    assert _entries(folder) == ["sub"]


def test_a_path_writer_writes_through_a_private_folder(folder, tmp_path):
    (folder / "fig.png").symlink_to(tmp_path / "victim.txt")
    with F.atomic_path(folder, "fig.png") as path:
        assert path.name == "fig.png" and path.parent.parent == folder
        assert oct(path.parent.stat().st_mode & 0o777) == "0o700"
        path.write_bytes(b"png")
    assert (folder / "fig.png").read_bytes() == b"png" and F.kind_inside(
        folder, "fig.png"
    ) == "file"
    assert (tmp_path / "victim.txt").read_text() == "precious"
    with pytest.raises(RuntimeError), F.atomic_path(folder, "other.png") as path:
        path.write_bytes(b"half")
        raise RuntimeError("plot failed")
    assert _entries(folder) == ["fig.png", "sub"]


def test_removing_a_link_or_a_tree_never_touches_what_links_point_to(folder, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("keep")
    (folder / "sub" / "out").symlink_to(outside, target_is_directory=True)
    (folder / "best").symlink_to(outside, target_is_directory=True)
    assert F.remove_inside(folder, "best") and not (folder / "best").is_symlink()
    assert F.remove_inside(folder, "sub") and not (folder / "sub").exists()
    assert (outside / "keep.txt").read_text() == "keep"
    assert not F.remove_inside(folder, "sub")


def test_copying_a_tree_refuses_a_link_in_it(folder, tmp_path):
    F.copy_tree_inside(folder, "sub", folder, "copy")
    assert (folder / "copy" / "a.json").read_text() == '{"a": 1}'
    (folder / "sub" / "evil").symlink_to(tmp_path / "victim.txt")
    with pytest.raises(F.FolderFileError, match=r"evil: is a symbolic link"):
        F.copy_tree_inside(folder, "sub", folder, "copy2")
    with pytest.raises(F.FolderFileError, match="exists already"):
        F.copy_tree_inside(folder, "sub", folder, "copy")
    assert not (folder / "copy2" / "evil").exists()


def test_renaming_a_folder_inside(folder):
    F.replace_inside(folder, "sub", "checkpoints/step_1")
    assert (folder / "checkpoints" / "step_1" / "a.json").exists() and not (folder / "sub").exists()


def test_a_lock_is_exclusive_between_processes_and_names_the_holder(folder):
    lock = F.lock_inside(folder, "train.lock")
    try:
        assert (folder / "train.lock").read_text() == str(os.getpid())
        probe = subprocess.run(
            [
                sys.executable,
                "-c",
                "import sys; from hexapod_env.folder_files import lock_inside, "
                "FolderLockedError\ntry:\n    lock_inside(sys.argv[1], 'train.lock')\n"
                "except FolderLockedError as e:\n    print(e.holder)",
                str(folder),
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        assert probe.stdout.strip() == str(os.getpid())
    finally:
        lock.close()
    F.lock_inside(folder, "train.lock").close()  # free again


def test_a_linked_lock_file_is_refused_and_its_target_untouched(folder, tmp_path):
    (folder / "sweep.lock").symlink_to(tmp_path / "victim.txt")
    with pytest.raises(F.FolderFileError, match="symbolic link"):
        F.lock_inside(folder, "sweep.lock")
    assert (tmp_path / "victim.txt").read_text() == "precious"


def test_errors_pickle_across_processes(folder):
    err = F.FolderFileError(folder / "x", "is a FIFO", errno.ENOSPC)
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.errno == errno.ENOSPC and again.reason == "is a FIFO"
    locked = pickle.loads(pickle.dumps(F.FolderLockedError(folder / "l", "42")))
    assert locked.holder == "42" and "pid 42" in str(locked)
