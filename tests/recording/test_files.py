"""`recording.files`: whole files or none, and no name taken twice."""

from __future__ import annotations

import threading

import pytest

from cosmos_lang.recording.files import DestinationError, Existing, check_destination, sibling, write_atomically


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part") or ".cosmos-probe" in p.name)


@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt("SIGTERM")],
                         ids=["disk full", "signal"])
def test_a_write_that_fails_half_way_leaves_no_file_under_the_name(tmp_path, failure):
    def half(out):
        out.write(b"half of the data")
        raise failure

    expected = DestinationError if isinstance(failure, OSError) else KeyboardInterrupt
    with pytest.raises(expected):
        write_atomically(tmp_path / "r.npz", half)
    assert not (tmp_path / "r.npz").exists() and _leftovers(tmp_path) == []
    (tmp_path / "r.npz").write_bytes(b"the earlier file")
    with pytest.raises(expected):
        write_atomically(tmp_path / "r.npz", half)  # replacing: the old file stays whole until the new one is
    assert (tmp_path / "r.npz").read_bytes() == b"the earlier file" and _leftovers(tmp_path) == []


def test_replace_refuse_and_next_free(tmp_path):
    path = tmp_path / "r.npz"
    assert write_atomically(path, lambda f: f.write(b"1")) == path
    assert write_atomically(path, lambda f: f.write(b"2"), existing=Existing.REPLACE) == path and path.read_bytes() == b"2"
    with pytest.raises(DestinationError, match="exists already"):
        write_atomically(path, lambda f: f.write(b"3"), existing=Existing.REFUSE)
    assert path.read_bytes() == b"2"
    assert write_atomically(path, lambda f: f.write(b"4"), existing=Existing.NEXT_FREE) == tmp_path / "r-2.npz"
    assert write_atomically(path, lambda f: f.write(b"5"), existing=Existing.NEXT_FREE) == tmp_path / "r-3.npz"
    assert [p.read_bytes() for p in (path, sibling(path, 2), sibling(path, 3))] == [b"2", b"4", b"5"]
    assert _leftovers(tmp_path) == []


def test_writers_racing_for_one_name_each_get_their_own(tmp_path):
    barrier, names, n = threading.Barrier(8), [], 8

    def writer(i):
        barrier.wait()  # all publish at once
        names.append(write_atomically(tmp_path / "r.npz", lambda f: f.write(str(i).encode()), existing=Existing.NEXT_FREE))

    threads = [threading.Thread(target=writer, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(names)) == n
    assert sorted(p.read_bytes() for p in names) == sorted(str(i).encode() for i in range(n))  # nothing lost


def test_the_umask_applies_as_for_open(tmp_path):
    path = write_atomically(tmp_path / "r.npz", lambda f: f.write(b"x"))
    plain = tmp_path / "plain"
    plain.write_bytes(b"x")
    assert path.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_check_destination_says_what_is_in_the_way(tmp_path):
    (tmp_path / "notes.txt").write_text("")
    with pytest.raises(DestinationError, match=r"notes.txt is a file, not a folder"):
        check_destination(tmp_path / "notes.txt" / "deeper" / "r.npz", "--record")
    with pytest.raises(DestinationError, match="is a folder"):
        check_destination(tmp_path, "--json")
    (tmp_path / "r.npz").write_bytes(b"")
    with pytest.raises(DestinationError, match="exists already") as refused:
        check_destination(tmp_path / "r.npz", "--record", existing=Existing.REFUSE, hint_exists="--overwrite")
    assert refused.value.hint == "--overwrite"
    assert check_destination(tmp_path / "new" / "folders" / "r.npz", "--record") == tmp_path / "new" / "folders" / "r.npz"
    assert not (tmp_path / "new").exists() and _leftovers(tmp_path) == []  # the check creates nothing
    with pytest.raises(DestinationError, match=r"cannot write in /sys \("):
        check_destination("/sys/r.npz", "--record")
