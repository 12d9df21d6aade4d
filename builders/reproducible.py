"""Reproducible archives: the same members give the same bytes, and a digest of the content.

Entries are sorted, carry one date (1980-01-01, or ``SOURCE_DATE_EPOCH`` when set), fixed modes
(0755 for shared libraries, 0644 otherwise) as a Unix system writes them, on every system, and one
compression level.
"""

from __future__ import annotations

import datetime
import hashlib
import os
import zipfile
from pathlib import Path

__all__ = ["content_digest", "write_reproducible_zip"]

_UNIX = 3  # the zip format's "made by" system whose file modes the entries carry
# zip entries carry this date (the earliest a zip can hold) unless SOURCE_DATE_EPOCH says otherwise
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


def content_digest(members: dict[str, bytes]) -> str:
    """Hash of the members (names and bytes); the builder passes every one but the model description."""
    h = hashlib.sha256()
    for name in sorted(members):
        h.update(name.encode() + b"\0" + hashlib.sha256(members[name]).digest())
    return h.hexdigest()


def _zip_date() -> tuple[int, int, int, int, int, int]:
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if not epoch:
        return _ZIP_EPOCH
    when = datetime.datetime.fromtimestamp(max(int(epoch), 315532800), datetime.UTC)
    return (when.year, when.month, when.day, when.hour, when.minute, when.second)


def write_reproducible_zip(path: Path, members: dict[str, bytes], stored: bool = False) -> None:
    """A zip whose bytes depend on ``members`` only: sorted names, one date, fixed modes and compression. With
    ``stored``, nothing is compressed, so that the bytes do not depend on the zlib either (zlib releases may
    deflate alike data differently)."""
    date = _zip_date()
    with zipfile.ZipFile(path, "w") as zf:
        for name in sorted(members):
            info = zipfile.ZipInfo(name, date_time=date)
            info.create_system = _UNIX  # what Linux writes; Windows would write 0 (FAT), and its modes would not count
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_STORED if stored else zipfile.ZIP_DEFLATED
            zf.writestr(info, members[name], compresslevel=None if stored else 9)
