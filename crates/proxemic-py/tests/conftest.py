"""Paths shared by the tests: the repository root (worlds/, examples/python/, scripts/)."""

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "examples" / "python"))
sys.path.insert(0, str(ROOT / "scripts"))
