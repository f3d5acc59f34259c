"""VTK output of the blade lattice and the particle wake (ParaView opens the .vtu files).

Written with meshio; each file goes to a temporary name first and is renamed into place,
so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

from pathlib import Path

import meshio
import numpy as np

from .files import atomic_path


def _write_atomic(mesh: meshio.Mesh, path: Path):
    with atomic_path(path, suffix=".vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_vtk(sim, directory, *, step: int | None = None) -> list[Path]:
    """Write blades.vtu (quads: ring circulation) and particles.vtu (points: alpha, |alpha|,
    sigma, age, tags) for the current state of `sim`. Returns the paths written."""
    directory = Path(directory)
    suffix = "" if step is None else f"_{step:06d}"
    geo = sim.blade_geometry()
    nodes = geo["panel_nodes"]  # (nb, nc+1, ns+1, 3)
    nb, ncp, nsp, _ = nodes.shape
    points = nodes.reshape(-1, 3)
    quads = []
    for b in range(nb):
        base = b * ncp * nsp
        for i in range(ncp - 1):
            for j in range(nsp - 1):
                a = base + i * nsp + j
                quads.append([a, a + 1, a + nsp + 1, a + nsp])
    quads = np.asarray(quads, dtype=np.int64)
    blade_id = np.repeat(np.arange(nb), (ncp - 1) * (nsp - 1))
    blades = meshio.Mesh(
        points,
        [("quad", quads)],
        cell_data={"gamma": [sim.gamma.reshape(-1)], "blade": [blade_id.astype(np.int32)]},
    )
    paths = [directory / f"blades{suffix}.vtu", directory / f"particles{suffix}.vtu"]
    _write_atomic(blades, paths[0])

    wake = sim.particles()  # every blade's, also under blade symmetry
    n = wake["sigma"].shape[0]
    dpsi_deg = np.degrees(sim.omega * sim.dt)
    age_deg = (sim.step_index - wake["birth"]) * dpsi_deg
    ppts = wake["pos"].T.copy() if n else np.zeros((0, 3))
    particles = meshio.Mesh(
        ppts,
        [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))],
        point_data={
            "alpha": wake["alpha"].T.copy() if n else np.zeros((0, 3)),
            "alpha_magnitude": np.linalg.norm(wake["alpha"], axis=0),
            "sigma": wake["sigma"].copy(),
            "age_deg": age_deg,
            "blade": wake["blade"].astype(np.int32),
            "span_index": wake["span"].astype(np.int32),
            "birth_step": wake["birth"].copy(),
        },
    )
    _write_atomic(particles, paths[1])
    return paths
