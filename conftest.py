"""pytest's collection at the repository root (the tests and the modules' doctests, pyproject.toml).

Without torch (RP2B_NO_TORCH=1 set-up, scripts/setup.sh), the one module that imports it at the top,
DQSMODE-literal's network, is not collected for doctests; its tests are skipped, saying why."""
import importlib.util

collect_ignore = [] if importlib.util.find_spec("torch") else ["planners/_dqn.py"]
