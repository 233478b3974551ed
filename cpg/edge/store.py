"""The trial store: every finished trial of a batch, appended to one JSON-lines file at once.

I/O edge of the batch layer (beside :mod:`cpg.edge.executor`; the numerical modules never import it).
One format for every batch (``cpg table``, ``cpg study``, ``robots table``, ``robots study``):

* line 1, the header: ``{"store": "cpg8-trials", "format": 1, "params": {...}, "code": ...,
  "created": ...}``; ``params`` are every parameter of the batch (what ``--resume`` compares);
* then one line per trial: its ``key`` (unique in the batch), every input (plan, pulse and
  its curve, dt, checks, couplings, ...), its outcomes and metrics, and ``code``, the version
  of the code that wrote it (``git describe --always --dirty``, else the package version).

Crash safety: each row is one ``write`` of a whole line, then ``flush`` and ``os.fsync``
(about 1 ms a row on this machine). A crash can only leave the last line torn (no newline,
or not JSON); reading ignores such a line and opening for ``--resume`` cuts it off before
appending. Floats are written by ``json`` as the shortest repr that reads back to the same
double, so rows read back bit for bit; NaN is written as null.

Why JSON lines and not Parquet (pyarrow): a Parquet file is written in row groups with its
footer at the end, so appending one row at a time means a file per row or rewriting the
file; a line per trial is one append, readable with any tool (``pandas.read_json(lines=True)``).
"""

from __future__ import annotations

import datetime
import functools
import json
import math
import os
import subprocess
from pathlib import Path

STORE_KIND = "cpg8-trials"
STORE_FORMAT = 1


class StoreError(ValueError):
    """A store that cannot be used for this batch (one line: which file, what is wrong)."""


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``git describe --always --dirty`` of the project, else the installed package's version."""
    here = Path(__file__).resolve().parents[2]  # the repository: cpg/edge/store.py
    try:
        out = subprocess.run(["git", "-C", str(here), "describe", "--always", "--dirty", "--abbrev=12"],
                             capture_output=True, text=True, timeout=10)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        from importlib.metadata import version

        return "cpg8 " + version("cpg8")
    except Exception:  # noqa: BLE001 - no version to be had
        return "unknown"


def normalised(params: dict) -> dict:
    """params as they read back from JSON (tuples become lists)."""
    return json.loads(json.dumps(params, allow_nan=False))


def read_store(path: str) -> tuple[dict, dict[str, dict], int]:
    """(header, rows by key, bytes of complete lines) of a store; a torn last line is ignored.
    StoreError (one line) if the file is missing or not a store."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except FileNotFoundError:
        raise StoreError(f"store {path!r}: does not exist") from None
    except IsADirectoryError:
        raise StoreError(f"store {path!r}: is a directory, need a file") from None
    return parse_store(data, path)


def parse_store(data: bytes, name: str) -> tuple[dict, dict[str, dict], int]:
    """:func:`read_store` of a store's bytes (a file's, or an upload's), ``name`` naming it in
    the StoreError (one line) when they are not a store."""
    lines = bytes(data).split(b"\n")
    header_line = lines[0]
    not_store = f"file {name!r}: not a trial store (its first line is not a {STORE_KIND} header)"
    try:
        header = json.loads(header_line)
    except (ValueError, UnicodeDecodeError, RecursionError):
        raise StoreError(not_store) from None
    if not isinstance(header, dict) or header.get("store") != STORE_KIND or len(lines) < 2:
        raise StoreError(not_store)
    if header.get("format") != STORE_FORMAT:
        raise StoreError(f"store {name!r}: format {header.get('format')!r}, this code reads format {STORE_FORMAT}")
    if not isinstance(header.get("params"), dict):
        raise StoreError(f"store {name!r}: its header holds no parameters")
    rows: dict[str, dict] = {}
    good = len(header_line) + 1
    complete = lines[1:-1]  # the last piece has no newline after it: empty, or a torn line
    for n, line in enumerate(complete, start=2):
        try:
            row = json.loads(line)
            key = row["key"]
            if not isinstance(key, str):
                raise TypeError
        except (ValueError, UnicodeDecodeError, KeyError, TypeError, RecursionError):
            if n == len(lines) - 1 and lines[-1] == b"":  # last line, newline written, text torn: ignore
                break
            raise StoreError(f"store {name!r} line {n}: not a trial row (JSON with a key)") from None
        rows[key] = row
        good += len(line) + 1
    return header, rows, good


def stored_params(path: str) -> dict:
    """The batch parameters a store's header holds (for ``--from-store``)."""
    return read_store(path)[0]["params"]


class TrialStore:
    """A store open for appending the rows of one batch.

    New file (or an empty one): the header is written. Existing store: refused unless
    ``resume``, and refused if its parameters differ from ``params`` (one line naming the
    first that differs); its torn last line, if any, is cut off.
    """

    def __init__(self, path: str, params: dict, resume: bool = False):
        self.path = path
        self.params = normalised(params)
        self.code = code_version()
        self.rows: dict[str, dict] = {}
        exists = os.path.exists(path) and os.path.getsize(path) > 0
        if exists:
            header, self.rows, good = read_store(path)
            if not resume:
                raise StoreError(f"store {path!r}: exists with {len(self.rows)} trials; add --resume to "
                                 "continue it, or name a new file")
            if header["params"] != self.params:
                raise StoreError(f"store {path!r}: holds trials of other parameters ({_first_difference(header['params'], self.params)}); "
                                 "allowed: the same parameters as the store, or a new file")
            self.stored_code = header.get("code")
            self._fh = open(path, "r+b")
            self._fh.truncate(good)
            self._fh.seek(good)
        else:
            self.stored_code = None
            self._fh = open(path, "wb")
            header = {"store": STORE_KIND, "format": STORE_FORMAT, "params": self.params, "code": self.code,
                      "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
            self._write(header)

    def _write(self, obj: dict) -> None:
        self._fh.write((json.dumps(obj, separators=(",", ":"), allow_nan=False) + "\n").encode())
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def __contains__(self, key: str) -> bool:
        return key in self.rows

    def append(self, rows: list[dict]) -> None:
        """Append rows not yet stored, each written, flushed and fsynced before the next."""
        for row in rows:
            if row["key"] in self.rows:
                continue
            row = json_ready({**row, "code": self.code})
            self._write(row)
            self.rows[row["key"]] = row

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> "TrialStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def json_ready(value):
    """value as it reads back from a store: NaN and infinities None, tuples lists, numpy scalars
    and arrays plain Python, so that fresh rows and stored rows compare equal."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    import numpy as np

    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, np.generic):
        return json_ready(value.item())
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _first_difference(stored: dict, wanted: dict) -> str:
    for name in sorted(set(stored) | set(wanted)):
        if stored.get(name) != wanted.get(name):
            return f"{name} {json.dumps(stored.get(name))} there, {json.dumps(wanted.get(name))} here"
    return "same parameters"


def store_text(params: dict, rows: list[dict]) -> str:
    """A whole store as text (header and rows, as :class:`TrialStore` writes them): for a log
    kept in memory and downloaded at once (the dashboard's probe log)."""
    header = {"store": STORE_KIND, "format": STORE_FORMAT, "params": normalised(params), "code": code_version(),
              "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    code = header["code"]
    lines = [json.dumps(header, separators=(",", ":"), allow_nan=False)]
    lines += [json.dumps(json_ready({**row, "code": code}), separators=(",", ":"), allow_nan=False) for row in rows]
    return "\n".join(lines) + "\n"
