"""Result files: written whole or not at all (temporary file, then rename)."""
from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import numpy as np


def _atomic_write_bytes(path: Path, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def remove_stale_temporaries(folder) -> list:
    """Remove the temporary files of writes that a killed process left unfinished (named
    ``.NAME.tmp-PID``, PID not a live process); returns their names."""
    gone = []
    for f in Path(folder).glob(".*.tmp-*"):
        try:
            pid = int(f.name.rsplit("-", 1)[1])
        except ValueError:
            continue
        if pid != os.getpid() and not _alive(pid):
            f.unlink(missing_ok=True)
            gone.append(f.name)
    return gone


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_json(path, obj) -> Path:
    return _atomic_write_bytes(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


def write_csv(path, header, rows) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for r in rows:
        w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])
    return _atomic_write_bytes(path, buf.getvalue().encode())


def write_npz(path, **arrays) -> Path:
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return _atomic_write_bytes(path, buf.getvalue())
