"""``generate_all``: the ``ssp/*.ssp`` files (build products), written from ``ssp/src/*.toml``.

Checked-in archives are self-contained: every FMU is embedded, so they run as they are
in this master, in libcosim and in fmpy.ssp (which look only inside the archive). A
component with a ``unit`` is built from it for the purpose (builds are reproducible, so
the archive's bytes change only when the unit's code or the source changes; the FMUs do
not record this machine's Python paths, so native hosts running them need the
``AEROFMU_*`` variables); a component without one embeds the FMU file its ``fmu`` names.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from .authoring import load_authoring
from .writer import write_ssp


def generate_all(ssp_dir: str | Path, *, fmu_dir: str | Path | None = None,
                 out_dir: str | Path | None = None) -> list[Path]:
    """Write ``<out_dir or ssp_dir>/<name>.ssp`` for every ``<ssp_dir>/src/<name>.toml``.

    ``fmu_dir`` takes already built FMUs from that folder (by file name) instead of
    building the units.
    """
    from fmus.toolkit.build import build_fmu

    ssp_dir = Path(ssp_dir)
    written = []
    with tempfile.TemporaryDirectory(prefix="aerofmu_ssp_") as scratch:
        built: dict[str, Path] = {}
        for source in sorted((ssp_dir / "src").glob("*.toml")):
            authored = load_authoring(source, fmu_dir=fmu_dir)
            if fmu_dir is None:
                for name, unit in authored.units.items():
                    if unit not in built:
                        built[unit] = build_fmu(unit, Path(scratch) / str(len(built)), record_python=False)
                    authored.system.components[name].source = built[unit]
            target = Path(out_dir or ssp_dir) / f"{source.stem}.ssp"
            written.append(write_ssp(authored.system, target, embed_fmus=True))
    return written
