"""Run every benchmark module in this folder, one after the other."""

import pkgutil
import runpy
from pathlib import Path

for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent)]), key=lambda i: i.name):
    if not info.name.startswith("_"):
        print(f"\n=== benchmarks.{info.name} ===", flush=True)
        runpy.run_module(f"benchmarks.{info.name}", run_name="__main__")
