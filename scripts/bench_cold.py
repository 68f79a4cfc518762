"""First run against second run of each stage, as a new user sees them: the jobs of
scripts/warm_cache.py run twice on an empty numba cache (NUMBA_CACHE_DIR set to a new folder),
so the first run compiles every kernel and the second loads them from the cache.

    .venv/bin/python scripts/bench_cold.py

``make install`` warms the real cache, so a user's first run is the second column here.
"""

import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from warm_cache import run_all  # noqa: E402


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        first = run_all(Path(tmp) / "first", env)
        second = run_all(Path(tmp) / "second", env)
    print(f"{'stage (empty numba cache, then cached)':<40} {'first s':>8} {'second s':>9}")
    for label in first:
        print(f"{label:<40} {first[label]:8.2f} {second[label]:9.2f}")
    print(f"{'total':<40} {sum(first.values()):8.2f} {sum(second.values()):9.2f}")


if __name__ == "__main__":
    main()
