# SPDX-License-Identifier: BSD-3-Clause
"""Particle snapshots (CONTRACT.md): one HDF5 file per snapshot under `particles/`, each written to a temporary
name and renamed; `particles.h5`, an index whose groups are external links to them (h5py and h5dump read it
as one file), and `particles.xdmf`, which ParaView opens as a time series. Writing snapshot k copies nothing of
snapshots 0..k-1, so a long run's output costs O(1) per snapshot, and a run killed at any moment leaves every
earlier snapshot and both index files readable. VTU files through meshio on request (`output_vtu`), with a
`particles.pvd` collection."""

from __future__ import annotations

import contextlib
from pathlib import Path

import h5py
import numpy as np

from ..support.atomic import atomic_h5, atomic_path, write_text

#: Fields of every snapshot; per-particle effect fields (alpha of viscosity=vorticity) are added when a run has them.
FIELDS = ("pos", "vel", "rho", "pressure", "id", "kind")
FOLDER = "particles"


class SnapshotWriter:
    """Writes snapshots of a run folder. `entries` lists (group, time, step, n, fields) of the snapshots on disk."""

    def __init__(
        self,
        run_dir: Path,
        dim: int,
        precision: str = "double",
        extra_fields: tuple = (),
        vtu: bool = False,
        entries: list | None = None,
    ):
        self.run_dir = Path(run_dir)
        self.dim = dim
        self.dtype = np.float32 if precision == "float" else np.float64
        self.fields = FIELDS + tuple(extra_fields)
        self.vtu = vtu
        self.h5_path = self.run_dir / "particles.h5"
        self.xdmf_path = self.run_dir / "particles.xdmf"
        self.entries: list[list] = [list(e) for e in (entries or [])]

    def write(self, time: float, step: int, data: dict[str, np.ndarray]) -> None:
        index = len(self.entries)
        group = f"snapshot_{index:05d}"
        folder = self.run_dir / FOLDER
        folder.mkdir(exist_ok=True)
        n = len(data["id"])
        with atomic_h5(folder / f"{group}.h5") as f:
            f.attrs["time_s"] = time
            f.attrs["step"] = step
            for count in ("particles_in", "particles_out", "particles_lost"):  # cumulative, since t = 0
                if count in data:
                    f.attrs[count] = int(data[count])
            for name in self.fields:
                values = data[name]
                if values.dtype.kind == "f":
                    values = values.astype(self.dtype, copy=False)
                f.create_dataset(name, data=values)
        self._write_vertices(n)
        if self.vtu:
            self._write_vtu(group, data)
        self.entries.append([group, float(time), int(step), n])
        self.write_indexes()

    def write_indexes(self) -> None:
        """particles.h5 (external links), particles.xdmf and, with VTU, particles.pvd, for the current entries."""
        with atomic_h5(self.h5_path) as f:
            for group, time, step, _ in self.entries:
                f[group] = h5py.ExternalLink(f"{FOLDER}/{group}.h5", "/")
        write_text(self.xdmf_path, self._xdmf())
        if self.vtu:
            write_text(self.run_dir / "particles.pvd", self._pvd())

    def truncate(self, step: int) -> None:
        """Forgets the snapshots after `step` (a resume from a checkpoint at that step) and removes their files."""
        keep = [e for e in self.entries if e[2] <= step]
        names = {e[0] for e in keep}
        for pattern in ("snapshot_*.h5", "snapshot_*.vtu"):
            for path in (self.run_dir / FOLDER).glob(pattern):
                if path.stem not in names:
                    with contextlib.suppress(FileNotFoundError):
                        path.unlink()
        self.entries = keep
        self.write_indexes()

    def _write_vertices(self, n: int) -> None:
        """The XDMF topology: one vertex per particle, shared by every snapshot of n particles (readers such as
        meshio need the connectivity written out)."""
        path = self.run_dir / FOLDER / f"vertices_{n}.h5"
        if path.exists():
            return
        with atomic_h5(path) as f:
            f.create_dataset("vertices", data=np.arange(n, dtype=np.int32).reshape(n, 1))

    def _write_vtu(self, group: str, data: dict) -> None:
        import meshio  # only for VTU output, on request (heavy: a tenth of a second at every start otherwise)

        n = len(data["id"])
        points = np.zeros((n, 3))
        points[:, : self.dim] = data["pos"]
        point_data = {}
        for name in self.fields[1:]:
            values = np.asarray(data[name])
            if name == "vel":
                padded = np.zeros((n, 3))
                padded[:, : self.dim] = values
                values = padded
            point_data[name] = values.astype(np.float64) if name in ("id", "kind") else values
        mesh = meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1))], point_data=point_data)
        with atomic_path(self.run_dir / FOLDER / f"{group}.vtu") as tmp:
            mesh.write(tmp, file_format="vtu")

    def _pvd(self) -> str:
        rows = [
            f'    <DataSet timestep="{time:.9g}" file="{FOLDER}/{group}.vtu"/>' for group, time, _, _ in self.entries
        ]
        return "\n".join(
            [
                '<?xml version="1.0"?>',
                '<VTKFile type="Collection" version="0.1">',
                "  <Collection>",
                *rows,
                "  </Collection>",
                "</VTKFile>",
                "",
            ]
        )

    def _xdmf(self) -> str:
        geometry = "XY" if self.dim == 2 else "XYZ"
        real = 4 if self.dtype == np.float32 else 8
        parts = [
            '<?xml version="1.0" ?>',
            '<Xdmf Version="3.0">',
            "  <Domain>",
            '    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">',
        ]
        for group, time, _, n in self.entries:
            h5 = f"{FOLDER}/{group}.h5"
            parts += [
                f'      <Grid Name="{group}" GridType="Uniform">',
                f'        <Time Value="{time:.9g}"/>',
                f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">',
                f'          <DataItem Dimensions="{n} 1" NumberType="Int" Precision="4" Format="HDF">'
                f"{FOLDER}/vertices_{n}.h5:/vertices</DataItem>",
                "        </Topology>",
                f'        <Geometry GeometryType="{geometry}">',
                f'          <DataItem Dimensions="{n} {self.dim}" NumberType="Float" Precision="{real}" Format="HDF">'
                f"{h5}:/pos</DataItem>",
                "        </Geometry>",
            ]
            for name in self.fields[1:]:
                if name == "vel":
                    kind, dims, ntype, prec = "Vector", f"{n} {self.dim}", "Float", real
                elif name == "id":
                    kind, dims, ntype, prec = "Scalar", f"{n}", "UInt", 8
                elif name == "kind":
                    kind, dims, ntype, prec = "Scalar", f"{n}", "UChar", 1
                else:
                    kind, dims, ntype, prec = "Scalar", f"{n}", "Float", real
                parts += [
                    f'        <Attribute Name="{name}" AttributeType="{kind}" Center="Node">',
                    f'          <DataItem Dimensions="{dims}" NumberType="{ntype}" Precision="{prec}" Format="HDF">'
                    f"{h5}:/{name}</DataItem>",
                    "        </Attribute>",
                ]
            parts.append("      </Grid>")
        parts += ["    </Grid>", "  </Domain>", "</Xdmf>", ""]
        return "\n".join(parts)
