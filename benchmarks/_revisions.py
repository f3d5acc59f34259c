"""The package as it was at another commit, for the side-by-side benchmarks."""

from __future__ import annotations

import subprocess
import tarfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def unpack(rev: str, into: Path, package: str = "rotor_gym") -> str:
    """Unpack rotor_gym/ at rev under into, as the package `package` (renamed when it is not
    rotor_gym, so that both can be imported in one process); returns the full commit."""
    commit = subprocess.run(["git", "rev-parse", rev], cwd=ROOT, check=True, capture_output=True,
                            text=True).stdout.strip()
    archive = into / "src.tar"
    subprocess.run(["git", "archive", "--format=tar", "-o", str(archive), commit, "rotor_gym"], cwd=ROOT, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter="data")
    archive.unlink()
    if package != "rotor_gym":
        (into / "rotor_gym").rename(into / package)
    return commit
