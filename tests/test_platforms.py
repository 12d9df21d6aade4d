"""What the builders know of the machine they run on, and the prebuilt files' digest, the same on every system."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from builders import native, platforms
from builders.platforms import LINUX, WINDOWS, host


@pytest.mark.parametrize(("system", "machine", "expected"), [
    ("linux", "x86_64", LINUX), ("win32", "AMD64", WINDOWS), ("linux", "aarch64", None),
    ("darwin", "arm64", None), ("darwin", "x86_64", None), ("win32", "ARM64", None)])
def test_the_builders_know_the_machine(system, machine, expected):
    assert host(system, machine) is expected


def test_gcc_compiles_for_linux_only_on_linux(monkeypatch):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(native, "host", lambda: WINDOWS)
    assert native.compiler(LINUX) is None  # a Windows gcc writes PE files: only zig crosses to Linux there
    monkeypatch.setattr(native, "host", lambda: None)
    assert native.compiler(LINUX) is None


def _copy_sources(folder: Path) -> Path:
    shutil.copytree(native.CSRC, folder, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def test_the_digest_does_not_depend_on_line_endings_or_the_listing_order(monkeypatch, tmp_path):
    expected = native.sources_digest()
    crlf = _copy_sources(tmp_path / "crlf")
    for path in crlf.rglob("*"):
        if path.suffix in (".c", ".h"):
            path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n"))  # a checkout with core.autocrlf
    monkeypatch.setattr(native, "CSRC", crlf)
    assert native.sources_digest() == expected

    listed = sorted(crlf.rglob("*"), key=lambda p: str(p).lower())  # Windows' order: fmi2Functions.h first
    assert listed != sorted(crlf.rglob("*"))
    monkeypatch.setattr(Path, "rglob", lambda self, pattern: iter(listed))
    assert native.sources_digest() == expected

    with open(crlf / "pyruntime.c", "ab") as f:
        f.write(b"/* changed */\r\n")
    monkeypatch.undo()
    monkeypatch.setattr(native, "CSRC", crlf)
    assert native.sources_digest() != expected


def test_build_on_a_machine_without_our_binaries_says_where_the_fmus_run(monkeypatch, capsys, tmp_path):
    from cosim.cli import main

    monkeypatch.setattr(platforms, "host", lambda *a: None)
    monkeypatch.setattr(platforms, "host_name", lambda: "Darwin arm64")
    assert main(["build", "wind", "--platforms", "linux64", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "this machine (Darwin arm64) has no binaries of ours: the FMUs run in FMI hosts on Linux x86-64, " \
           "not here" in out, out
