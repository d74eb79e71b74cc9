"""Durable result files: one row per trial, appended and flushed as each trial finishes.

A row is a flat dict of the file's `Column` set plus a ``config_hash``, the key by which
``--resume`` recognises a finished trial (`config_hash`: SHA-256 of a canonical JSON of
every field of the `TrialConfig`, and of the model's overridden constants if any, the same
in every process and on every machine that runs the same model).

Formats, chosen by suffix:

* ``.jsonl``: one JSON object per line, written with one ``write`` and flushed;
* ``.csv``: a header, then one line per row (strings never hold a newline);
* ``.parquet``: Parquet cannot be appended to (its footer is written last), so while a
  run goes on its rows go to a journal (JSON lines, flushed per trial) in a folder beside
  the file (``.NAME.parquet.parts/``), moved every `PART_ROWS` rows into a Parquet part
  file written under a temporary name and renamed; at the end the parts become FILE.

A kill at any moment leaves at most a torn last line, which the reader drops (and the
writer cuts off before appending): completed rows are never lost or corrupted. When a
run finishes, `ResultStore.finish` rewrites the file in the trials' order (under a
temporary name, then renamed), so a resumed run ends with the same file as an
uninterrupted one.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from bistable_gripper.exceptions import ConfigError
from bistable_gripper.params import GripperParams

__all__ = ["FORMATS", "HASH_FIELD", "Column", "ResultStore", "config_hash", "read_rows"]

FORMATS = (".jsonl", ".csv", ".parquet")
#: Name of the key column every durable row carries.
HASH_FIELD = "config_hash"
#: Journal rows of a Parquet output moved into one part file (a part per ~10 s of a
#: 2-core suite; a kill loses nothing either way, the journal is flushed per row).
PART_ROWS = 256
KINDS = ("float", "int", "bool", "str")


class Column(NamedTuple):
    """One column of a result file: its name and kind (every value may also be None)."""

    name: str
    kind: str  # One of KINDS.


def _canonical(value: Any) -> Any:
    """A JSON-ready, order-independent form of a config value (floats kept exact).

    A `GripperParams` field is left out: `config_hash` keys the model by its difference
    from the default instead.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"__type__": type(value).__name__,
                **{f.name: _canonical(getattr(value, f.name))
                   for f in dataclasses.fields(value)
                   if not isinstance(getattr(value, f.name), GripperParams)}}
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        # repr is the shortest round-trip form, the same on every IEEE-754 machine; a
        # non-finite value (not valid JSON) gets a tag.
        return value if math.isfinite(value) else {"__float__": repr(value)}
    if value is None or isinstance(value, (bool, int, str)):
        return value
    raise TypeError(f"cannot hash a config field of type {type(value).__name__}")


def config_hash(config: Any) -> str:
    """Stable key of a trial config: 16 hex digits of SHA-256 over its canonical JSON.

    Every dataclass field but the model takes part (nested dataclasses too), at its
    value even when that is the default: a field added to `TrialConfig` later, or a
    changed default, changes every config's key, so a file written before is not resumed
    into rows of other settings (the runner names its trials as not in this run).
    Python's ``hash`` is not used (it is salted per process for strings). The model's
    constants take part too where they differ from the default (the config's ``params``,
    `GripperParams.overrides`), so a file written under another model holds other trials
    (the runner refuses to resume it) instead of mixing two models' rows; for the default
    model the key is the config's alone, as before the model was a value.
    """
    payload = _canonical(config)
    p = getattr(config, "params", None)
    overrides = p.overrides() if isinstance(p, GripperParams) else {}
    if overrides:
        payload = {"config": payload, "params_overrides": _canonical(overrides)}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _suffix(path: Path) -> str:
    s = path.suffix.lower()
    if s not in FORMATS:
        raise ConfigError(f"--out {str(path)!r} must end in {' or '.join(FORMATS)} "
                          "to be written as it goes")
    return s


def _parts_dir(path: Path) -> Path:
    return path.with_name(f".{path.name}.parts")


def _clean(value: Any) -> Any:
    """A row value as stored: strings on one line (CSV rows are one line each)."""
    if isinstance(value, str):
        return value.replace("\r", " ").replace("\n", " ")
    if isinstance(value, float) and not math.isfinite(value):
        return None  # JSON has no NaN; a non-finite figure is stored as missing
    return value


def _parse(kind: str, text: str) -> Any:
    """A CSV cell back to its value (empty: None)."""
    if text == "":
        return None
    if kind == "float":
        return float(text)
    if kind == "int":
        return int(text)
    if kind == "bool":
        if text not in ("True", "False"):
            raise ValueError(f"{text!r} is not a bool")
        return text == "True"
    return text


def _read_lines(path: Path) -> tuple[list[str], int]:
    """Complete lines of ``path`` and the byte length they cover (a torn tail excluded)."""
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1  # 0 if no complete line
    return data[:end].decode("utf-8", errors="replace").splitlines(), end


def _read_jsonl(path: Path, columns: Sequence[Column]) -> tuple[list[dict[str, Any]], int]:
    """Rows of a JSON-lines file and the byte offset after the last good one."""
    lines, _ = _read_lines(path)
    rows: list[dict[str, Any]] = []
    good = 0
    names = [c.name for c in columns]
    for i, line in enumerate(lines):
        try:
            row = json.loads(line)
            if not isinstance(row, dict) or HASH_FIELD not in row:
                raise ValueError("not a row")
        except ValueError:
            if i == len(lines) - 1:
                break  # a torn last line (a kill mid-write): dropped and redone
            raise ConfigError(f"--resume: {str(path)!r} line {i + 1} is not a result row; "
                              "valid: one JSON object per line with "
                              f"{HASH_FIELD!r}") from None
        missing = [n for n in names if n not in row]
        if missing:
            raise ConfigError(f"--resume: {str(path)!r} rows lack {', '.join(missing)}; "
                              "it was written by another kind of run")
        rows.append({n: row[n] for n in names})
        good += len(line.encode()) + 1
    return rows, good


def _read_csv(path: Path, columns: Sequence[Column]) -> tuple[list[dict[str, Any]], int]:
    lines, _ = _read_lines(path)
    if not lines:
        return [], 0
    names = [c.name for c in columns]
    header = next(csv.reader([lines[0]]))
    if header != names:
        raise ConfigError(f"--resume: {str(path)!r} has columns {','.join(header)[:80]}...; "
                          f"valid: {','.join(names)[:80]}... (another kind of run)")
    rows = []
    good = len(lines[0].encode()) + 1
    kinds = [c.kind for c in columns]
    for i, line in enumerate(lines[1:], start=1):
        try:
            cells = next(csv.reader([line]))
            if len(cells) != len(names):
                raise ValueError("wrong number of cells")
            row = {n: _parse(k, v) for n, k, v in zip(names, kinds, cells, strict=True)}
        except (ValueError, StopIteration):
            if i == len(lines) - 1:
                break
            raise ConfigError(f"--resume: {str(path)!r} line {i + 1} is not a result "
                              "row") from None
        rows.append(row)
        good += len(line.encode()) + 1
    return rows, good


def _arrow_schema(columns: Sequence[Column]) -> Any:
    import pyarrow as pa

    types = {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}
    return pa.schema([(c.name, types[c.kind]) for c in columns])


def _read_parquet_file(path: Path, columns: Sequence[Column]) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises several types for a bad file
        raise ConfigError(f"--resume: {str(path)!r} is not a readable Parquet file "
                          f"({exc})") from None
    names = [c.name for c in columns]
    missing = [n for n in names if n not in table.column_names]
    if missing:
        raise ConfigError(f"--resume: {str(path)!r} lacks columns {', '.join(missing)}; "
                          "it was written by another kind of run")
    return table.select(names).to_pylist()


def _write_parquet(path: Path, rows: Sequence[dict[str, Any]],
                   columns: Sequence[Column]) -> None:
    """Writes ``rows`` as one Parquet file, under a temporary name and then renamed."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = _arrow_schema(columns)
    table = pa.Table.from_pylist([{c.name: r.get(c.name) for c in columns} for r in rows],
                                 schema=schema)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def read_rows(path: str | os.PathLike[str], columns: Sequence[Column]) -> list[dict[str, Any]]:
    """Every intact row of a result file (torn tails dropped, duplicates by hash dropped).

    Raises:
        ConfigError: If the file is not a result file of this column set.
    """
    p = Path(path)
    suffix = _suffix(p)
    rows: list[dict[str, Any]] = []
    if suffix == ".jsonl":
        if p.exists():
            rows = _read_jsonl(p, columns)[0]
    elif suffix == ".csv":
        if p.exists():
            rows = _read_csv(p, columns)[0]
    else:
        if p.exists():
            rows = _read_parquet_file(p, columns)
        parts = _parts_dir(p)
        if parts.is_dir():
            for part in sorted(parts.glob("part-*.parquet")):
                rows.extend(_read_parquet_file(part, columns))
            journal = parts / "journal.jsonl"
            if journal.exists():
                rows.extend(_read_jsonl(journal, columns)[0])
    seen: set[str] = set()
    out = []
    for r in rows:
        if r[HASH_FIELD] not in seen:  # a part written just before a kill is also journalled
            seen.add(r[HASH_FIELD])
            out.append(r)
    return out


class ResultStore:
    """Appends rows to a result file, each flushed as it comes (see the module docstring).

    Args:
        path: The output file (``.jsonl``, ``.csv`` or ``.parquet``).
        columns: Its columns; one must be ``config_hash``.
        resume: Keep the rows already in the file (`done`); otherwise start it anew.

    Raises:
        ConfigError: On a wrong suffix, or (resume) a file of another column set.
    """

    def __init__(self, path: str | os.PathLike[str], columns: Sequence[Column],
                 resume: bool = False) -> None:
        self.path = Path(path)
        self.suffix = _suffix(self.path)
        self.columns = tuple(columns)
        self.names = [c.name for c in self.columns]
        if HASH_FIELD not in self.names:
            raise ValueError(f"a result file needs a {HASH_FIELD!r} column")
        self.done: dict[str, dict[str, Any]] = {}
        if resume:
            self.done = {r[HASH_FIELD]: r for r in read_rows(self.path, self.columns)}
        self._rows_in_journal = 0
        self._open(resume)

    def _open(self, resume: bool) -> None:
        if self.suffix == ".parquet":
            parts = _parts_dir(self.path)
            if not resume:
                shutil.rmtree(parts, ignore_errors=True)
                if self.path.exists():
                    self.path.unlink()
            parts.mkdir(exist_ok=True)
            journal = parts / "journal.jsonl"
            keep = _read_jsonl(journal, self.columns)[1] if journal.exists() else 0
            self._file = open(journal, "r+b" if journal.exists() else "wb")
            self._file.truncate(keep)  # a torn last line goes before we append
            self._file.seek(keep)
            self._rows_in_journal = sum(1 for _ in _read_jsonl(journal, self.columns)[0])
            return
        keep = 0
        if resume and self.path.exists():
            reader = _read_jsonl if self.suffix == ".jsonl" else _read_csv
            keep = reader(self.path, self.columns)[1]
        self._file = open(self.path, "r+b" if keep else "wb")
        self._file.truncate(keep)
        self._file.seek(keep)
        if self.suffix == ".csv" and keep == 0:
            self._write(self._csv_line(dict(zip(self.names, self.names, strict=True))))

    def _csv_line(self, row: dict[str, Any]) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(
            ["" if row.get(n) is None else _clean(row.get(n)) for n in self.names])
        return buf.getvalue()

    def _write(self, text: str) -> None:
        # One write of a whole line, then flushed to the OS: a kill of this process (even
        # SIGKILL) keeps it; a kill during the write can tear only this last line.
        self._file.write(text.encode())
        self._file.flush()

    def append(self, row: dict[str, Any]) -> None:
        """Appends one row (it must carry every column) and flushes it."""
        missing = [n for n in self.names if n not in row]
        if missing:
            raise ValueError(f"row lacks {', '.join(missing)}")
        clean = {n: _clean(row[n]) for n in self.names}
        if self.suffix == ".csv":
            self._write(self._csv_line(clean))
        else:
            self._write(json.dumps(clean, allow_nan=False) + "\n")
        self.done[clean[HASH_FIELD]] = clean
        if self.suffix == ".parquet":
            self._rows_in_journal += 1
            if self._rows_in_journal >= PART_ROWS:
                self._journal_to_part()

    def _journal_to_part(self) -> None:
        parts = _parts_dir(self.path)
        journal = parts / "journal.jsonl"
        self._file.flush()
        rows = _read_jsonl(journal, self.columns)[0]
        if rows:
            n = len(list(parts.glob("part-*.parquet")))
            _write_parquet(parts / f"part-{n:06d}.parquet", rows, self.columns)
        # The part is complete before the journal is emptied; a kill in between leaves
        # the rows twice, which the reader drops by hash.
        self._file.seek(0)
        self._file.truncate(0)
        self._file.flush()
        self._rows_in_journal = 0

    def close(self) -> None:
        """Flushes and closes the file (the rows written so far stay; no reordering)."""
        if not self._file.closed:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()

    def finish(self, order: Iterable[str]) -> list[dict[str, Any]]:
        """Ends the run: rewrites the file with the rows of ``order`` (hashes), in order.

        Returns:
            The rows written.
        """
        self.close()
        rows = [self.done[h] for h in order]
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        if self.suffix == ".parquet":
            _write_parquet(self.path, rows, self.columns)
            shutil.rmtree(_parts_dir(self.path), ignore_errors=True)
            return rows
        try:
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                if self.suffix == ".csv":
                    f.write(self._csv_line(dict(zip(self.names, self.names, strict=True))))
                    for r in rows:
                        f.write(self._csv_line(r))
                else:
                    for r in rows:
                        f.write(json.dumps(r, allow_nan=False) + "\n")
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, self.path)
        finally:
            if tmp.exists():
                tmp.unlink()
        return rows
