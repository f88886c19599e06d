import sys

if sys.argv[1:2] == ["evaluate"]:
    # A short process (rp2b.cli.script): without the cyclic garbage collector,
    # which importing numba would otherwise run again and again over its
    # growing heap (0.07 s CPU of evaluate's start-up; docs/evaluate.md).
    import gc
    gc.disable()

from .cli import script

script()
