"""Run every benchmark module in this folder (names not starting with "_"), one after
the other; exit non-zero if any of them did."""

import pkgutil
import runpy
import sys
from pathlib import Path

failed = []
for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda i: i.name):
    if info.name.startswith("_"):
        continue
    print(f"\n=== benchmarks.{info.name} ===", flush=True)
    try:
        runpy.run_module(f"benchmarks.{info.name}", run_name="__main__", alter_sys=True)
    except SystemExit as stop:  # a benchmark may end with raise SystemExit(main())
        if stop.code not in (None, 0):
            failed.append(info.name)
sys.argv = sys.argv[:1]
if failed:
    print(f"\nbenchmarks that failed: {', '.join(failed)}")
    sys.exit(1)
