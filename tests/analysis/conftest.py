"""The repository root on sys.path once, so that the tests import analysis/ as the package
(`from analysis import stats`) however pytest is started (python3 -m pytest from the root puts
it there already)."""
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
