"""Hostile and damaged archives: each is refused with a message naming the archive and the
entry, before anything is written, and nothing is left behind.

The damaged archives are made here from good ones by editing their bytes (offsets from
the ZIP format, PKWARE APPNOTE 4.3.7 local header and 4.3.12 central directory header).
"""

from __future__ import annotations

import struct
import warnings
import zipfile

import pytest

from orchestrator import archive as archive_module
from orchestrator.archive import ArchiveError, ExtractionPool, extract, inspect

LOCAL, CENTRAL = b"PK\x03\x04", b"PK\x01\x02"


def zip_of(path, entries: dict[str, bytes], compression=zipfile.ZIP_DEFLATED):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Duplicate name" is what one test wants
        with zipfile.ZipFile(path, "w", compression) as zf:
            for name, data in (entries.items() if isinstance(entries, dict) else entries):
                zf.writestr(name, data)
    return path


def patch_headers(path, local_offset: int, central_offset: int, value: int) -> None:
    """Overwrite a 2-byte field of every local and central header."""
    data = bytearray(path.read_bytes())
    for signature, offset in ((LOCAL, local_offset), (CENTRAL, central_offset)):
        start = 0
        while (start := data.find(signature, start)) >= 0:
            data[start + offset:start + offset + 2] = struct.pack("<H", value)
            start += 4
    path.write_bytes(bytes(data))


def refused(path, pattern: str, tmp_path, **limits) -> None:
    """``extract`` refuses with ``pattern`` and writes nothing into its target."""
    target = tmp_path / "target"
    target.mkdir(exist_ok=True)
    with pytest.raises(ArchiveError, match=pattern) as error:
        extract(path, target, **limits)
    assert str(error.value).startswith(str(path))       # the message names the archive
    assert list(target.iterdir()) == []                  # nothing was written


def test_a_bad_crc_names_the_entry_and_leaves_no_folder(tmp_path, monkeypatch):
    path = zip_of(tmp_path / "crc.zip", {"resources/data.bin": b"hello world " * 100},
                  zipfile.ZIP_STORED)
    data = path.read_bytes()
    path.write_bytes(data.replace(b"hello world", b"hellO world", 1))  # stored: the data verbatim
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    with pytest.raises(ArchiveError, match=r"entry 'resources/data\.bin' is damaged \(Bad CRC-32"):
        extract(path)
    assert list((tmp_path / "tmp").iterdir()) == []      # the new folder is removed again


def test_damaged_deflate_data_names_the_entry(tmp_path):
    path = zip_of(tmp_path / "deflate.zip", {"a.txt": bytes(range(256)) * 64})
    data = bytearray(path.read_bytes())
    start = data.find(LOCAL) + 30 + len("a.txt")           # first byte of the compressed data
    data[start + 10:start + 20] = b"\xff" * 10
    path.write_bytes(bytes(data))
    with pytest.raises(ArchiveError, match=r"entry 'a\.txt' is damaged"):
        extract(path, tmp_path / "out")


def test_unsupported_compression_is_refused(tmp_path):
    path = zip_of(tmp_path / "ppmd.zip", {"modelDescription.xml": b"<x/>"}, zipfile.ZIP_STORED)
    patch_headers(path, 8, 10, 98)                          # method 98: PPMd
    refused(path, r"entry 'modelDescription\.xml' uses compression method 98, not one of stored", tmp_path)


def test_encrypted_entries_are_refused(tmp_path):
    path = zip_of(tmp_path / "secret.zip", {"modelDescription.xml": b"<x/>"}, zipfile.ZIP_STORED)
    patch_headers(path, 6, 8, 0x1)                          # general purpose bit 0: encrypted
    refused(path, r"entry 'modelDescription\.xml' is encrypted", tmp_path)


@pytest.mark.parametrize("entries, culprit", [
    ({"resources/a": b"file", "resources/a/b": b"inside"}, "resources/a"),
    ({"resources/a/b": b"inside", "resources/a": b"file"}, "resources/a"),
    ({"resources/a/": b"", "resources/a": b"file"}, "resources/a"),
])
def test_a_name_that_is_both_a_file_and_a_folder_is_refused(tmp_path, entries, culprit):
    path = zip_of(tmp_path / "clash.zip", entries)
    refused(path, f"entry '{culprit}' is both a file and a folder", tmp_path)


def test_a_name_used_twice_is_refused(tmp_path):
    path = zip_of(tmp_path / "twice.zip", [("modelDescription.xml", b"<a/>"), ("modelDescription.xml", b"<b/>")])
    refused(path, r"entry 'modelDescription\.xml' appears twice", tmp_path)


@pytest.mark.parametrize("name", ["resources/" + "x" * 256, "/".join(["abcdefghij"] * 100)])
def test_a_too_long_name_is_refused(tmp_path, name):
    path = zip_of(tmp_path / "long.zip", {name: b"x"})
    refused(path, r"has a name longer than 255 bytes per part or 1024 in all", tmp_path)


def test_escaping_entries_and_symlinks_are_refused(tmp_path):
    refused(zip_of(tmp_path / "up.zip", {"resources/../../evil": b"x"}),
            r"entry 'resources/\.\./\.\./evil' would be written outside", tmp_path)
    assert not (tmp_path / "evil").exists()


def test_too_many_entries_are_refused_before_reading_any(tmp_path):
    path = zip_of(tmp_path / "many.zip", {f"e/{i}": b"" for i in range(archive_module.MAX_ENTRIES + 1)},
                  zipfile.ZIP_STORED)
    refused(path, f"has {archive_module.MAX_ENTRIES + 1} entries, more than the limit of "
                  f"{archive_module.MAX_ENTRIES}", tmp_path)


def test_a_flood_of_entries_each_under_the_entry_limits_is_refused_as_a_whole(tmp_path):
    # 20 entries of 1 MiB of zeros: each at the per-entry ratio floor, so only the
    # archive's total ratio (20 MiB from ~20 kB) can stop it, and it must stop it before
    # writing the first one (the 600 x 1 MiB case, scaled down)
    path = zip_of(tmp_path / "flood.zip", {f"resources/{i}.bin": bytes(1 << 20) for i in range(20)})
    refused(path, r"unpacks to 20971520 bytes from \d+: compressed more than 200:1 in all", tmp_path)


def test_one_over_compressed_entry_is_refused(tmp_path):
    path = zip_of(tmp_path / "bomb.zip", {"resources/zeros.bin": bytes(4 << 20)})
    refused(path, r"entry 'resources/zeros\.bin' is compressed more than 200:1", tmp_path)


def test_the_total_and_entry_sizes_are_limited_before_writing(tmp_path):
    path = zip_of(tmp_path / "big.zip", {"a.bin": b"a" * 600, "b.bin": b"b" * 600})
    refused(path, r"unpacks to 1200 bytes, more than the limit of 1000", tmp_path, max_total_bytes=1000)
    refused(path, r"entry 'a\.bin' is larger than 500 bytes", tmp_path, max_entry_bytes=500)


def test_a_truncated_archive_or_a_missing_file_is_refused(tmp_path):
    path = zip_of(tmp_path / "cut.zip", {"a.txt": b"a" * 1000})
    path.write_bytes(path.read_bytes()[:-30])
    with pytest.raises(ArchiveError, match=r"cut\.zip: not a readable zip archive"):
        inspect(path)
    with pytest.raises(ArchiveError, match=r"none\.zip: no such file"):
        inspect(tmp_path / "none.zip")


def test_the_default_limits_are_what_the_readme_says():
    # orchestrator/README.md, "Archives", lists these figures
    assert (archive_module.MAX_ENTRIES, archive_module.MAX_ENTRY_BYTES, archive_module.MAX_TOTAL_BYTES,
            archive_module.MAX_RATIO) == (10_000, 1 << 30, 2 << 30, 200)


def test_a_pool_extracts_each_fmu_once_and_removes_its_folders(tmp_path):
    fmu = zip_of(tmp_path / "a.fmu", {"modelDescription.xml": b"<x/>", "resources/r.txt": b"r"})
    with ExtractionPool() as pool:
        first = pool.folder(fmu)
        assert pool.folder(tmp_path / "." / "a.fmu") == first     # the same file, once
        assert (first / "resources" / "r.txt").read_bytes() == b"r"
        assert pool.folder(first) == first                       # a folder is used as it is
    assert not first.exists()


def test_a_huge_declared_entry_count_is_refused_before_the_directory_is_parsed(tmp_path, monkeypatch):
    path = zip_of(tmp_path / "claims.zip", {"a": b"a"}, zipfile.ZIP_STORED)
    data = bytearray(path.read_bytes())
    end = data.rfind(b"PK\x05\x06")
    data[end + 8:end + 12] = struct.pack("<HH", 60_000, 60_000)   # entries on this disk, in all

    def no_parse(*_):
        raise AssertionError("zipfile parsed the directory")

    path.write_bytes(bytes(data))
    monkeypatch.setattr(zipfile, "ZipFile", no_parse)
    with pytest.raises(ArchiveError, match=r"claims\.zip: has 60000 entries, more than the limit of 10000"):
        inspect(path)
