"""An append-only JSON-lines log of finished runs, for studies that resume where they stopped."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

__all__ = ["RunLog"]


class RunLog:
    """Runs appended to ``path`` one JSON line each, as they finish, keyed by ``key(record)``.

    With ``resume`` the runs already in the file are read into :attr:`done` (so a study skips
    them); otherwise an existing file is removed and the study starts afresh.
    """

    def __init__(self, path: str | Path, key: Callable[[dict], tuple], resume: bool):
        self.path = Path(path)
        self.key = key
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.done: dict[tuple, dict] = {}
        if resume and self.path.exists():
            for line in self.path.read_text().splitlines():
                d = json.loads(line)
                self.done[key(d)] = d
        elif self.path.exists():
            self.path.unlink()

    def add(self, record: dict) -> None:
        """Store a finished run: in :attr:`done`, and as a line of the file (flushed)."""
        self.done[self.key(record)] = record
        with self.path.open("a") as fh:
            fh.write(json.dumps(record, default=float) + "\n")
